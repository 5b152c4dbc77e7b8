//! The crate's typed errors as Python exceptions of the `cirl.errors` hierarchy, with the
//! same messages, the variant's name as `kind` and its fields as `details`.

use cirl::Error as E;
use cirl::spec::{FileError, Setting, SpecError};
use pyo3::BoundObject;
use pyo3::prelude::*;
use pyo3::types::IntoPyDict;

/// Raises `class` of `cirl.errors` with `message`, `kind` and `details`.
fn raise(py: Python<'_>, class: &str, message: String, kind: &str, details: Vec<(&str, Py<PyAny>)>) -> PyErr {
    let exc =
        details.into_py_dict(py).and_then(|d| py.import("cirl.errors")?.getattr(class)?.call1((message, kind, d)));
    exc.map_or_else(|e| e, PyErr::from_value)
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Py<PyAny> {
    v.into_pyobject(py).map(|b| b.into_any().unbind()).unwrap_or_else(|_| py.None())
}

/// The exception class, kind (the variant's name) and details (its fields) of a
/// `cirl::Error`, from a table of `"Class": Variant { fields }`.
macro_rules! classify {
    ($py:ident, $e:expr, { $($class:literal: $variant:ident { $($field:ident),* }),* $(,)? }) => {
        match $e {
            $(E::$variant { $($field),* } => {
                ($class, stringify!($variant), vec![$((stringify!($field), obj($py, $field))),*])
            })*
            // `cirl::Error` is non-exhaustive: a variant added later is still a CirlError.
            _ => ("CirlError", "Other", vec![]),
        }
    };
}

/// A `cirl::Error` as the matching Python exception.
pub fn cirl_error(py: Python<'_>, e: E) -> PyErr {
    let (class, kind, details) = classify!(py, &e, {
        "GameError": EmptySet { what, context },
        "GameError": NotADistribution { what, context, sum, tolerance },
        "GameError": InvalidProbability { what, context, index, value },
        "GameError": LengthMismatch { what, expected, found },
        "GameError": AxisMismatch { table, context, layout, axis, axis_name, expected, found, swapped_with },
        "GameError": NonFiniteReward { state, human_action, robot_action, objective, value },
        "GameError": NonFiniteValue { what, index, value },
        "ParameterError": InvalidParameter { name, value, expected },
        "GameError": MissingHorizon { discount },
        "GameError": DuplicateLabel { what, label },
        "BudgetExceededError": TooManyStates { limit },
        "GameError": OutsideStateSpace { what, label, detail },
        "InvalidInputError": IdOutOfRange { what, index, len },
        "InvalidInputError": NotRead { what, state },
        "InvalidInputError": WrongGame { what, expected, found },
        "InvalidInputError": EpisodeOver { turns },
        "InvalidInputError": Unknown { what, label },
        "ZeroEvidenceError": ZeroEvidence {},
        "BudgetExceededError": BudgetExceeded { what, needed, limit, setting },
        "NumericalError": NonFinite { what, context, value },
        "UnsupportedError": Unsupported { what, reason },
        "NumericalError": NotConverged { what, context, iterations, residual },
        "GameFileError": Parse { line, message },
        "CirlError": Cancelled { solver, done, unit },
        "GameError": RewardNotConvertible { state, human_action, robot_action, objective, value },
    });
    let message = in_pythons_words(&e).unwrap_or_else(|| e.to_string());
    raise(py, class, message, kind, details)
}

/// The library's messages that name its Rust API (a type to use instead, a setting that
/// raises a budget, a parameter by its Rust name), in Python's words: its arguments and
/// `docs/limits.md`.
fn in_pythons_words(e: &E) -> Option<String> {
    Some(match e {
        E::BudgetExceeded { what, needed, limit, setting } => {
            let how = match *setting {
                _ if what.starts_with("POMCP simulations") => "the work budget of docs/limits.md: lower simulations=",
                "Limits::with_work" => "the work budget of docs/limits.md, which cirl for Python does not raise",
                "Limits::with_memory" => "the memory budget of docs/limits.md, which cirl for Python does not raise",
                _ => "a budget of docs/limits.md, which cirl for Python does not raise",
            };
            format!("{what}: {needed:e} needed, limit {limit} (past {how})")
        }
        E::Unsupported { what, .. } if what.starts_with("the coordinator POMDP with") => {
            "solver=\"coordinator\" takes Human.pedagogic(math.inf) only (the coordinator's human is rational); use \
             solver=\"plans\" for other human models"
                .to_string()
        }
        E::Unsupported { what, .. } if what.starts_with("POMCP with the team-optimal literal model") => {
            "solver=\"pomcp\" does not take Human.irl (its rollout and prior read the literal table's Q as the \
             game's value); use solver=\"tree\" or \"plans\" for it"
                .to_string()
        }
        E::InvalidParameter { name, value, expected } => {
            let (name, expected) = match *name {
                "beta" => ("beta", "a positive float, or math.inf / \"rational\""),
                "budget" => ("simulations", *expected),
                "literal discount" => ("gamma_h", *expected),
                _ => return None,
            };
            format!("{name} = {value} is out of range: expected {expected}")
        }
        _ => return None,
    })
}

/// A game file's error: `GameFileError` with its file, JSON path, line and column.
fn file_error(py: Python<'_>, e: FileError) -> PyErr {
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
        SpecError::NotApplicable { setting: Setting::MemoBelief, solver } => {
            parameter(py, format!("memo_belief applies to solver=\"tree\" only, not {:?}", solver.name()))
        }
        SpecError::NotApplicable { setting: Setting::Selection, solver } => parameter(
            py,
            format!("a Human's selection applies to solver=\"tree\" and \"grid\" only, not {:?}", solver.name()),
        ),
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

/// `Result<T, E>` into `PyResult<T>` for the crate's, a spec's and a game file's errors.
pub trait OrRaise<T> {
    /// The value, or the error as its Python exception.
    fn or_raise(self, py: Python<'_>) -> PyResult<T>;
}

impl<T, X> OrRaise<T> for Result<T, X>
where
    SpecError: From<X>,
{
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| spec_error(py, e.into()))
    }
}
