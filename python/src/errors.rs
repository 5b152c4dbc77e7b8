//! The crate's typed errors as Python exceptions of the `cirl.errors` hierarchy, with the
//! same messages, the variant's name as `kind` and its fields as `details`.

use cirl::Error as E;
use cirl::spec::{FileError, Setting, SpecError};
use pyo3::BoundObject;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Raises `class` of `cirl.errors` with `message`, `kind` and `details`.
fn raise(py: Python<'_>, class: &str, message: String, kind: &str, details: Vec<(&str, Py<PyAny>)>) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let cls = py.import("cirl.errors")?.getattr(class)?;
        let d = PyDict::new(py);
        for (k, v) in details {
            d.set_item(k, v)?;
        }
        let exc = cls.call1((message.clone(), kind, d))?;
        Ok(PyErr::from_value(exc))
    };
    build().unwrap_or_else(|e| e)
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Py<PyAny> {
    v.into_pyobject(py).map(|b| b.into_any().unbind()).unwrap_or_else(|_| py.None())
}

/// A `cirl::Error` as the matching Python exception.
pub fn cirl_error(py: Python<'_>, e: E) -> PyErr {
    let message = e.to_string();
    let (class, kind, details): (&str, &str, Vec<(&str, Py<PyAny>)>) = match &e {
        E::EmptySet { what, context } => {
            ("GameError", "EmptySet", vec![("what", obj(py, *what)), ("context", obj(py, context.clone()))])
        }
        E::NotADistribution { what, context, sum, tolerance } => (
            "GameError",
            "NotADistribution",
            vec![
                ("what", obj(py, *what)),
                ("context", obj(py, context.clone())),
                ("sum", obj(py, *sum)),
                ("tolerance", obj(py, *tolerance)),
            ],
        ),
        E::InvalidProbability { what, context, index, value } => (
            "GameError",
            "InvalidProbability",
            vec![
                ("what", obj(py, *what)),
                ("context", obj(py, context.clone())),
                ("index", obj(py, *index)),
                ("value", obj(py, *value)),
            ],
        ),
        E::LengthMismatch { what, expected, found } => (
            "GameError",
            "LengthMismatch",
            vec![("what", obj(py, *what)), ("expected", obj(py, *expected)), ("found", obj(py, *found))],
        ),
        E::NonFiniteReward { state, human_action, robot_action, objective, value } => (
            "GameError",
            "NonFiniteReward",
            vec![
                ("state", obj(py, state.as_str())),
                ("human_action", obj(py, human_action.as_str())),
                ("robot_action", obj(py, robot_action.as_str())),
                ("objective", obj(py, objective.as_str())),
                ("value", obj(py, *value)),
            ],
        ),
        E::NonFiniteValue { what, index, value } => (
            "GameError",
            "NonFiniteValue",
            vec![("what", obj(py, *what)), ("index", obj(py, *index)), ("value", obj(py, *value))],
        ),
        E::InvalidParameter { name, value, expected } => (
            "ParameterError",
            "InvalidParameter",
            vec![("name", obj(py, *name)), ("value", obj(py, *value)), ("expected", obj(py, *expected))],
        ),
        E::MissingHorizon { discount } => ("GameError", "MissingHorizon", vec![("discount", obj(py, *discount))]),
        E::DuplicateLabel { what, label } => {
            ("GameError", "DuplicateLabel", vec![("what", obj(py, *what)), ("label", obj(py, label.as_str()))])
        }
        E::TooManyStates { limit } => ("BudgetExceededError", "TooManyStates", vec![("limit", obj(py, *limit))]),
        E::OutsideStateSpace { what, label, detail } => (
            "GameError",
            "OutsideStateSpace",
            vec![("what", obj(py, *what)), ("label", obj(py, label.as_str())), ("detail", obj(py, detail.as_str()))],
        ),
        E::IdOutOfRange { what, index, len } => (
            "InvalidInputError",
            "IdOutOfRange",
            vec![("what", obj(py, *what)), ("index", obj(py, *index)), ("len", obj(py, *len))],
        ),
        E::NotRead { what, state } => {
            ("InvalidInputError", "NotRead", vec![("what", obj(py, *what)), ("state", obj(py, *state))])
        }
        E::WrongGame { what, expected, found } => (
            "InvalidInputError",
            "WrongGame",
            vec![("what", obj(py, *what)), ("expected", obj(py, *expected)), ("found", obj(py, *found))],
        ),
        E::Unknown { what, label } => {
            ("InvalidInputError", "Unknown", vec![("what", obj(py, *what)), ("label", obj(py, label.as_str()))])
        }
        E::ZeroEvidence => ("ZeroEvidenceError", "ZeroEvidence", vec![]),
        E::BudgetExceeded { what, needed, limit, setting } => (
            "BudgetExceededError",
            "BudgetExceeded",
            vec![
                ("what", obj(py, *what)),
                ("needed", obj(py, *needed)),
                ("limit", obj(py, *limit)),
                ("setting", obj(py, *setting)),
            ],
        ),
        E::NonFinite { what, context, value } => (
            "NumericalError",
            "NonFinite",
            vec![("what", obj(py, *what)), ("context", obj(py, context.clone())), ("value", obj(py, *value))],
        ),
        E::Unsupported { what, reason } => {
            ("UnsupportedError", "Unsupported", vec![("what", obj(py, *what)), ("reason", obj(py, reason.as_str()))])
        }
        E::NotConverged { what, context, iterations, residual } => (
            "NumericalError",
            "NotConverged",
            vec![
                ("what", obj(py, *what)),
                ("context", obj(py, context.clone())),
                ("iterations", obj(py, *iterations)),
                ("residual", obj(py, *residual)),
            ],
        ),
        E::Parse { line, message } => {
            ("GameFileError", "Parse", vec![("line", obj(py, *line)), ("message", obj(py, message.as_str()))])
        }
        // `cirl::Error` is non-exhaustive: a variant added later is still a CirlError.
        _ => ("CirlError", "Other", vec![]),
    };
    raise(py, class, message, kind, details)
}

/// A game file's error: `GameFileError` with its file, JSON path, line and column.
pub fn file_error(py: Python<'_>, e: FileError) -> PyErr {
    let message = e.to_string();
    let details = vec![
        ("file", obj(py, e.file.as_str())),
        ("path", obj(py, e.path.as_str())),
        ("line", obj(py, e.line)),
        ("column", obj(py, e.column)),
        ("reason", obj(py, e.message.as_str())),
    ];
    raise(py, "GameFileError", message, "GameFile", details)
}

/// A spec's error: the typed exception of the library or game file error it is; a
/// setting given to a solver that does not read it in the bindings' argument names; else
/// (an unknown name or key, a bad value) `ParameterError`, and `CirlError` for a failure.
pub fn spec_error(py: Python<'_>, e: SpecError) -> PyErr {
    match e {
        SpecError::Cirl(c) => cirl_error(py, c),
        SpecError::File(f) => file_error(py, f),
        SpecError::NotApplicable { setting, solver } => {
            let message = match setting {
                Setting::MemoBelief => format!("memo_belief applies to solver=\"tree\" only, not {:?}", solver.name()),
                Setting::Selection => {
                    format!("a Human's selection applies to solver=\"tree\" and \"grid\" only, not {:?}", solver.name())
                }
            };
            raise(py, "ParameterError", message, "Input", vec![])
        }
        e => {
            let class = if e.is_input() { "ParameterError" } else { "CirlError" };
            raise(py, class, e.to_string(), "Input", vec![])
        }
    }
}

/// A bad argument found by the bindings themselves (a shape, a name, a type).
pub fn parameter(py: Python<'_>, message: impl Into<String>) -> PyErr {
    raise(py, "ParameterError", message.into(), "Input", vec![])
}

/// `Result<T, cirl::Error>` into `PyResult<T>`.
pub trait OrRaise<T> {
    /// The value, or the error as its Python exception.
    fn or_raise(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> OrRaise<T> for Result<T, E> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| cirl_error(py, e))
    }
}

impl<T> OrRaise<T> for Result<T, SpecError> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| spec_error(py, e))
    }
}

impl<T> OrRaise<T> for Result<T, FileError> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| file_error(py, e))
    }
}
