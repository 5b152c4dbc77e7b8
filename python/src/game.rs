//! `cirl.Game`: a compiled game from a game file, a built-in domain, arrays or Python
//! callables, and the labels that turn its indices back into the user's Python objects.

use std::cell::RefCell;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

use cirl::game::{
    CirlGame, CompiledGame, HumanActionId, Label, ObjectiveId, RobotActionId, StateId, TabularGame, TabularState, Views,
};
use cirl::limits::Limits;
use cirl::spec::BuiltIn;
use cirl::spec::file as format;
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString, PyTuple};

use crate::errors::{OrRaise, parameter};

/// A finite CIRL game, compiled once into the crate's dense tables.
///
/// Build one with `Game.load` (a `cirl-game/2` or `cirl-game/1` file), `Game.from_json`,
/// `Game.from_dict`, `Game.builtin` (ChefWorld and the other built-ins), `Game.from_arrays`
/// (numpy arrays or nested lists) or `Game.from_callables` (Python functions). Every result names
/// states, actions and objectives with the game's own labels: strings for files, arrays
/// and built-ins, the user's Python objects for a game from callables.
#[pyclass(module = "cirl._cirl", frozen)]
pub struct Game {
    pub(crate) compiled: CompiledGame<TabularGame>,
    /// The user's objects, for a game from callables (shared by its `with_prior` copies).
    objects: Option<Arc<Objects>>,
    /// The game's own human (a file's `human_policy` section, the human of the code a
    /// built-in comes from), for `Human.given(game)` and a `solve` with no human.
    pub(crate) own_human: Option<Arc<cirl::human::LiteralHuman>>,
}

/// A game from callables' labels, indexed as the compiled game: states, human actions and
/// robot actions per state, objectives (a pickle carries them as this tuple).
type Labels = (Vec<Py<PyAny>>, Vec<Vec<Py<PyAny>>>, Vec<Vec<Py<PyAny>>>, Vec<Py<PyAny>>);

struct Objects {
    states: Vec<Py<PyAny>>,
    human: Vec<Vec<Py<PyAny>>>,
    robot: Vec<Vec<Py<PyAny>>>,
    objectives: Vec<Py<PyAny>>,
    /// state object → state index.
    index: Py<PyDict>,
}

impl Objects {
    fn new(py: Python<'_>, (states, human, robot, objectives): Labels) -> PyResult<Arc<Self>> {
        let index = PyDict::new(py);
        for (i, s) in states.iter().enumerate() {
            index.set_item(s, i)?;
        }
        Ok(Arc::new(Self { states, human, robot, objectives, index: index.unbind() }))
    }
}

/// `Unknown` for the `what` labelled `label`.
fn unknown(py: Python<'_>, what: &'static str, label: String) -> PyErr {
    crate::errors::cirl_error(py, cirl::Error::Unknown { what, label })
}

/// `Unknown` for the `what` that Python object `obj` is not.
fn unknown_obj(py: Python<'_>, what: &'static str, obj: &Bound<'_, PyAny>) -> PyErr {
    unknown(py, what, obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into()))
}

impl Game {
    fn wrap(compiled: CompiledGame<TabularGame>) -> Self {
        Self { compiled, objects: None, own_human: None }
    }

    /// The user's object `user` picks for a game from callables, else the game's `name`.
    fn label(
        &self,
        py: Python<'_>,
        user: impl FnOnce(&Objects) -> &Py<PyAny>,
        name: cirl::Result<&String>,
    ) -> PyResult<Py<PyAny>> {
        match &self.objects {
            Some(o) => Ok(user(o).clone_ref(py)),
            None => Ok(PyString::new(py, name.or_raise(py)?).into_any().unbind()),
        }
    }

    /// Whether the labels are the user's objects (a game from callables), whose compiled
    /// names are positions.
    pub(crate) fn has_objects(&self) -> bool {
        self.objects.is_some()
    }

    /// A game file's game, with its own human if it gives one.
    fn from_file(file: format::FileGame) -> Self {
        Self { own_human: file.human.map(Arc::new), ..Self::wrap(file.game) }
    }

    /// The user's label of state `s`.
    pub(crate) fn state_obj(&self, py: Python<'_>, s: StateId) -> PyResult<Py<PyAny>> {
        self.label(py, |o| &o.states[s.index()], self.compiled.state(s))
    }

    /// The user's label of human action `h` of state `s`.
    pub(crate) fn human_obj(&self, py: Python<'_>, s: StateId, h: HumanActionId) -> PyResult<Py<PyAny>> {
        self.label(py, |o| &o.human[s.index()][h.index()], self.compiled.human_action(s, h))
    }

    /// The user's label of robot action `r` of state `s`.
    pub(crate) fn robot_obj(&self, py: Python<'_>, s: StateId, r: RobotActionId) -> PyResult<Py<PyAny>> {
        self.label(py, |o| &o.robot[s.index()][r.index()], self.compiled.robot_action(s, r))
    }

    /// The user's label of objective `o`.
    pub(crate) fn objective_obj(&self, py: Python<'_>, o: ObjectiveId) -> PyResult<Py<PyAny>> {
        self.label(py, |x| &x.objectives[o.index()], self.compiled.objective(o))
    }

    /// The labels of every objective, in order.
    pub(crate) fn objective_list(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        (0..self.compiled.objectives().len()).map(|o| self.objective_obj(py, ObjectiveId::new(o))).collect()
    }

    /// The index of the state labelled `obj`.
    pub(crate) fn state_id(&self, py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<StateId> {
        let found = match &self.objects {
            Some(o) => match o.index.bind(py).get_item(obj) {
                Ok(Some(i)) => Some(StateId::new(i.extract()?)),
                Ok(None) | Err(_) => None,
            },
            None => obj.extract::<String>().ok().and_then(|s| self.compiled.state_id(&s)),
        };
        found.ok_or_else(|| unknown_obj(py, "state", obj))
    }

    /// The index of the objective labelled `obj`.
    pub(crate) fn objective_id(&self, py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<ObjectiveId> {
        for (i, label) in self.objective_list(py)?.iter().enumerate() {
            if label.bind(py).eq(obj)? {
                return Ok(ObjectiveId::new(i));
            }
        }
        Err(unknown_obj(py, "objective", obj))
    }

    /// The user's labels of a compiled state's name, a human action's, a robot action's and
    /// an objective's (episodes of the tabular form name them by their own labels).
    pub(crate) fn state_named(&self, py: Python<'_>, name: &str) -> PyResult<(StateId, Py<PyAny>)> {
        let s = self.compiled.state_id(&name.to_string()).ok_or_else(|| unknown(py, "state", name.into()))?;
        Ok((s, self.state_obj(py, s)?))
    }

    pub(crate) fn human_named(&self, py: Python<'_>, s: StateId, name: &str) -> PyResult<Py<PyAny>> {
        let h = self.compiled.human_action_id(s, &name.to_string()).or_raise(py)?;
        self.human_obj(py, s, h.ok_or_else(|| unknown(py, "human action", name.into()))?)
    }

    pub(crate) fn robot_named(&self, py: Python<'_>, s: StateId, name: &str) -> PyResult<Py<PyAny>> {
        let r = self.compiled.robot_action_id(s, &name.to_string()).or_raise(py)?;
        self.robot_obj(py, s, r.ok_or_else(|| unknown(py, "robot action", name.into()))?)
    }

    pub(crate) fn objective_named(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let o = self.compiled.objective_id(&name.to_string());
        self.objective_obj(py, o.ok_or_else(|| unknown(py, "objective", name.into()))?)
    }
}

/// The most items a built-in's list setting is read to (a prior, recipes).
const MAX_KEY_ITEMS: usize = 1 << 20;

/// A built-in's key in the text form of the `cirl` tool's keys, for [`BuiltIn::set_text`]
/// to read (or to name in its error): a string as it is, a bool as `true` or `false`, a
/// list of numbers or names joined by commas, a list of lists (count recipes) by `;`,
/// anything else as Python's `str` (which prints a float as the shortest text that reads
/// back to the same float). `depth` is how many lists deep the value is (0 for a key's
/// value): a key's value is a scalar, a list or a list of lists (count recipes), so
/// anything deeper is a `ParameterError`, not a recursion as deep as the caller's nesting.
fn key_text(v: &Bound<'_, PyAny>, depth: usize) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.is_truthy()? { "true" } else { "false" }.to_string());
    }
    let list = |x: &Bound<'_, PyAny>| !x.is_instance_of::<PyString>() && x.try_iter().is_ok();
    if !list(v) {
        return Ok(v.str()?.to_string());
    }
    if depth == 2 {
        return Err(parameter(v.py(), "a built-in's setting is a value, a list or a list of lists, not deeper"));
    }
    // An iterator may be endless: at most MAX_KEY_ITEMS items are read.
    let items = v.try_iter()?.take(MAX_KEY_ITEMS + 1).collect::<PyResult<Vec<_>>>()?;
    if items.len() > MAX_KEY_ITEMS {
        return Err(parameter(v.py(), format!("a built-in's setting has more than {MAX_KEY_ITEMS} items")));
    }
    let sep = if items.first().is_some_and(list) { ";" } else { "," };
    Ok(items.iter().map(|x| key_text(x, depth + 1)).collect::<PyResult<Vec<_>>>()?.join(sep))
}

/// `x` (a numpy array or nested lists) as a float64 array, read through numpy's C API.
/// Raises `ParameterError` for anything numpy cannot read as a rectangular float array.
pub(crate) fn floats<'py>(x: &Bound<'py, PyAny>, what: &str) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    x.extract().map_err(|e| parameter(x.py(), format!("{what}: not a float array: {e}")))
}

/// An action set of `Game.from_arrays`: its names, or how many actions it has.
#[derive(FromPyObject)]
pub(crate) enum ActionSet {
    /// The number of actions.
    Count(usize),
    /// The actions' names.
    Names(Vec<String>),
}

impl ActionSet {
    /// The names, `prefix` and the index for a count.
    fn names(self, prefix: &str) -> Vec<String> {
        match self {
            Self::Count(n) => (0..n).map(|i| format!("{prefix}{i}")).collect(),
            Self::Names(v) => v,
        }
    }
}

/// `ParameterError` unless the array `what`, laid out as `layout`, has the axes `want`
/// (each axis's name and length): the message names the axis, and says when its length is
/// the other action axis's, the sign of arrays in another order.
fn check_shape(py: Python<'_>, what: &str, layout: &str, shape: &[usize], want: &[(&str, usize)]) -> PyResult<()> {
    if shape.len() != want.len() {
        let (n, m, axes) = (shape.len(), want.len(), want.iter().map(|w| w.0).collect::<Vec<_>>().join(", "));
        let message = format!("from_arrays: {what} has {n} axes (shape {shape:?}), expected {m} ({axes}): {layout}");
        return Err(parameter(py, message));
    }
    for (k, (&found, &(name, expected))) in shape.iter().zip(want).enumerate() {
        if found == expected {
            continue;
        }
        let other = match name {
            "human actions" => "robot actions",
            "robot actions" => "human actions",
            _ => "",
        };
        let swapped = match want.iter().find(|w| w.0 == other) {
            Some(&(o, n)) if n == found => format!(", and {found} is the number of {o}: are the action axes swapped?"),
            _ => String::new(),
        };
        let message = format!(
            "from_arrays: {what} axis {k} ({name}) has length {found}, expected {expected}; the layout is {layout} \
             (shape {shape:?}){swapped}"
        );
        return Err(parameter(py, message));
    }
    Ok(())
}

#[pymethods]
impl Game {
    /// Loads a `cirl-game/2` (or `cirl-game/1`) file (`docs/game-format.md`). Raises
    /// `GameFileError` with the file, line, column and JSON path of the first problem.
    #[staticmethod]
    fn load(py: Python<'_>, path: &str) -> PyResult<Self> {
        Ok(Self::from_file(format::read(path).or_raise(py)?))
    }

    /// A game from the text of a `cirl-game/2` (or `cirl-game/1`) file; `name` is what
    /// errors call it.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<json>"))]
    fn from_json(py: Python<'_>, text: &str, name: &str) -> PyResult<Self> {
        Ok(Self::from_file(format::parse(name, text).or_raise(py)?))
    }

    /// A game from a dict in the `cirl-game/2` (or `cirl-game/1`) layout (nested lists, as
    /// `json.load` gives).
    #[staticmethod]
    fn from_dict(py: Python<'_>, data: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text: String = py.import("json")?.call_method1("dumps", (data,))?.extract()?;
        Self::from_json(py, &text, "<dict>")
    }

    /// A built-in domain: `table1`, `chefworld:seed` (alias `chefworld`),
    /// `chefworld:counts`, `buttons`, `off-switch`, or one of the assistance games with its
    /// own human (`Human.given(game)`), `redblue`, `wormy-apples`, `meal-choice` or
    /// `wardrobe`, with the keys the `cirl` tool takes as keyword arguments (for instance
    /// `prior=[0.2, 0.8]`, `horizon=4`, `recipes=["soup", "salad"]`, for counts
    /// `recipes=[[0, 2, 1], [1, 0, 2]]`, `cap=2`, or `two_phase=True`, `feedback_time=4`;
    /// `docs/game-format.md`).
    #[staticmethod]
    #[pyo3(signature = (name, **params))]
    fn builtin(py: Python<'_>, name: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut spec = BuiltIn::named(name).or_raise(py)?;
        for (k, v) in params.into_iter().flat_map(|p| p.iter()) {
            let k: String = k.extract()?;
            spec.check_key(name, &k).or_raise(py)?;
            spec.set_text(&k, &key_text(&v, 0)?).or_raise(py)?;
        }
        let (game, human) = spec.compile_with_human().or_raise(py)?;
        Ok(Self { own_human: human.map(Arc::new), ..Self::wrap(game) })
    }

    /// A game from dense arrays (numpy arrays or nested lists), every state with the same
    /// action sets, each array indexed human action first, as `r(s, a_H, a_R; θ)` and the
    /// callables of `from_callables` take them:
    ///
    /// - `transition[s, a_H, a_R, s']` = `T(s' | s, a_H, a_R)`, shape `(S, A_H, A_R, S)`;
    /// - `reward[s, a_H, a_R, θ]` = `r(s, a_H, a_R; θ)`, shape `(S, A_H, A_R, Θ)`;
    /// - `prior[θ]` = `b0(θ)`; `initial` the start state's index;
    /// - `human_actions`, `robot_actions` (required): `A_H` and `A_R`, as their names or
    ///   their numbers (names `"h0"…`, `"r0"…`). The arrays' shapes are checked against
    ///   them, so arrays in another order are refused, naming the axis, whenever the two
    ///   sets differ in size;
    /// - `terminal[s]` (optional booleans): terminal states have no actions, and their rows
    ///   of `transition` and `reward` are not read;
    /// - names (optional): `states`, `objectives` (default `"0"…`, `"o0"…`).
    ///
    /// Only transitions with a positive probability are kept. Raises `ParameterError` for
    /// an array of the wrong shape and the crate's `GameError`s for tables that are not a
    /// game (rows that are not distributions, non-finite rewards, …).
    #[staticmethod]
    #[pyo3(signature = (transition, reward, prior, discount = 1.0, horizon = None, initial = 0, terminal = None,
                        states = None, *, human_actions, robot_actions, objectives = None))]
    fn from_arrays(
        py: Python<'_>,
        transition: &Bound<'_, PyAny>,
        reward: &Bound<'_, PyAny>,
        prior: &Bound<'_, PyAny>,
        discount: f64,
        horizon: Option<usize>,
        initial: usize,
        terminal: Option<Vec<bool>>,
        states: Option<Vec<String>>,
        human_actions: ActionSet,
        robot_actions: ActionSet,
        objectives: Option<Vec<String>>,
    ) -> PyResult<Self> {
        // An array's size is checked before it is converted (a view such as
        // `np.broadcast_to` may stand for far more entries than it holds) and read.
        let limits = Limits::default();
        // A transition entry may become a sparse (s', p) pair of 16 bytes; a reward is 8.
        for (x, bytes) in [(transition, 16.0), (reward, 8.0)] {
            if let Ok(shape) = x.getattr("shape").and_then(|s| s.extract::<Vec<usize>>()) {
                let entries = shape.iter().map(|&d| d as f64).product::<f64>();
                limits.check_memory("bytes of from_arrays' dense arrays", entries * bytes).or_raise(py)?;
                limits.check_work("entries of from_arrays' dense arrays", entries).or_raise(py)?;
            }
        }
        let (t, r, p) = (floats(transition, "transition")?, floats(reward, "reward")?, floats(prior, "prior")?);
        let (t, r, p) = (t.as_array(), r.as_array(), p.as_array());
        let (hn, rn) = (human_actions.names("h"), robot_actions.names("r"));
        let (nh, nr) = (hn.len(), rn.len());
        check_shape(py, "prior", "prior[θ]", p.shape(), &[("objectives", p.shape().first().copied().unwrap_or(0))])?;
        let nt = p.shape()[0];
        let ns = states.as_ref().map_or_else(|| t.shape().first().copied().unwrap_or(0), Vec::len);
        let (st, h, a) = (("states", ns), ("human actions", nh), ("robot actions", nr));
        check_shape(py, "transition", "transition[s, a_H, a_R, s']", t.shape(), &[st, h, a, ("next states", ns)])?;
        check_shape(py, "reward", "reward[s, a_H, a_R, θ]", r.shape(), &[st, h, a, ("objectives", nt)])?;
        let term = terminal.unwrap_or_else(|| vec![false; ns]);
        if term.len() != ns {
            return Err(parameter(py, format!("from_arrays: terminal has {} entries, expected {ns}", term.len())));
        }
        let names = |given: Option<Vec<String>>, n: usize, prefix: &str, what: &str| -> PyResult<Vec<String>> {
            match given {
                Some(v) if v.len() == n => Ok(v),
                Some(v) => Err(parameter(py, format!("from_arrays: {} {what} names, expected {n}", v.len()))),
                None => Ok((0..n).map(|i| format!("{prefix}{i}")).collect()),
            }
        };
        let state_names = names(states, ns, "", "state")?;
        let on = names(objectives, nt, "o", "objective")?;
        let mut table = Vec::with_capacity(ns);
        for (s, name) in state_names.into_iter().enumerate() {
            if term[s] {
                table.push(TabularState::terminal(name));
                continue;
            }
            let transitions = (0..nh)
                .map(|h| {
                    (0..nr)
                        .map(|a| (0..ns).map(|n| (n, t[[s, h, a, n]])).filter(|&(_, q)| q != 0.0).collect())
                        .collect()
                })
                .collect();
            let rewards =
                (0..nh).map(|h| (0..nr).map(|a| (0..nt).map(|o| r[[s, h, a, o]]).collect()).collect()).collect();
            let (human_actions, robot_actions) = (hn.clone(), rn.clone());
            table.push(TabularState { name, terminal: false, human_actions, robot_actions, transitions, rewards });
        }
        let game = TabularGame::new(on, table, initial, p.iter().copied().collect(), discount, horizon).or_raise(py)?;
        Ok(Self::wrap(CompiledGame::new(&game).or_raise(py)?))
    }

    /// A game from Python callables, which the crate calls while it discovers the
    /// reachable states from `initial_state` and compiles them once into its tables:
    ///
    /// - `human_actions(s)`, `robot_actions(s)`: `A_H(s)`, `A_R(s)` as sequences;
    /// - `transition(s, a_H, a_R)`: `T(· | s, a_H, a_R)` as `(s', p)` pairs or a dict
    ///   `{s': p}`;
    /// - `reward(s, a_H, a_R, θ)`: a float;
    /// - `is_terminal(s)` (optional): a bool.
    ///
    /// States must be hashable. An exception raised by a callable propagates unchanged.
    ///
    /// With `turn`, `initial_state` is a state reached at that turn, and only what play from
    /// it can reach before the horizon is compiled (the crate's `GenerativeGame::subgame`): the
    /// game has `horizon - turn` turns left, and a solve or search on it is the one from
    /// that state in the whole game, bit for bit. This is for games too large to compile.
    #[staticmethod]
    #[pyo3(signature = (initial_state, objectives, prior, human_actions, robot_actions, transition, reward,
                        discount = 1.0, horizon = None, is_terminal = None, *, turn = None))]
    fn from_callables(
        py: Python<'_>,
        initial_state: Py<PyAny>,
        objectives: Vec<Py<PyAny>>,
        prior: Vec<f64>,
        human_actions: Py<PyAny>,
        robot_actions: Py<PyAny>,
        transition: Py<PyAny>,
        reward: Py<PyAny>,
        discount: f64,
        horizon: Option<usize>,
        is_terminal: Option<Py<PyAny>>,
        turn: Option<usize>,
    ) -> PyResult<Self> {
        let game = Callables {
            initial_state,
            objectives,
            prior,
            human_actions,
            robot_actions,
            transition,
            reward,
            is_terminal,
            discount,
            horizon,
        };
        let compiled = calling(|| match turn {
            Some(turn) => {
                use cirl::game::Model;
                let lazy = cirl::game::GenerativeGame::new(game)?;
                lazy.subgame(lazy.initial_state(), turn)
            }
            None => CompiledGame::new(&game),
        })?
        .or_raise(py)?;
        let ids: Vec<StateId> = compiled.tables().states().collect();
        let keys = |ks: &[Key]| ks.iter().map(|k| k.obj.clone_ref(py)).collect::<Vec<_>>();
        let states = ids.iter().map(|&s| Ok(compiled.state(s)?.obj.clone_ref(py))).collect::<cirl::Result<_>>();
        let human = ids.iter().map(|&s| Ok(keys(compiled.human_actions(s)?))).collect::<cirl::Result<_>>();
        let robot = ids.iter().map(|&s| Ok(keys(compiled.robot_actions(s)?))).collect::<cirl::Result<_>>();
        let labels = (states.or_raise(py)?, human.or_raise(py)?, robot.or_raise(py)?, keys(compiled.objectives()));
        // The tabular form names everything by its index; the objects above map back.
        let table = TabularGame::from_compiled(&compiled, |l: Label<'_, Callables>| match l {
            Label::State(s, _) => s.index().to_string(),
            Label::Human(_, h, _) => h.index().to_string(),
            Label::Robot(_, r, _) => r.index().to_string(),
            Label::Objective(o, _) => o.index().to_string(),
        })
        .or_raise(py)?;
        let compiled = CompiledGame::new(&table).or_raise(py)?;
        Ok(Self { objects: Some(Objects::new(py, labels)?), ..Self::wrap(compiled) })
    }

    /// The same game with another prior `b0` (a distribution over the objectives).
    fn with_prior(&self, py: Python<'_>, prior: Vec<f64>) -> PyResult<Self> {
        Ok(Self {
            compiled: self.compiled.with_prior(prior).or_raise(py)?,
            objects: self.objects.clone(),
            own_human: self.own_human.clone(),
        })
    }

    /// The number of reachable states.
    #[getter]
    fn num_states(&self) -> usize {
        self.compiled.tables().num_states()
    }

    /// Θ, in the order of every per-objective array.
    #[getter]
    fn objectives(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        self.objective_list(py)
    }

    /// The robot's prior `b0(θ)`, a numpy array of shape `(Θ,)`.
    #[getter]
    fn prior<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.compiled.tables().prior().as_slice().to_pyarray(py)
    }

    /// γ.
    #[getter]
    fn discount(&self) -> f64 {
        self.compiled.tables().discount()
    }

    /// The number of turns (`None`: unbounded, γ < 1).
    #[getter]
    fn horizon(&self) -> Option<usize> {
        self.compiled.tables().horizon()
    }

    /// The start state `s0`.
    #[getter]
    fn initial_state(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.state_obj(py, self.compiled.tables().initial_state())
    }

    /// Every reachable state, in the compiled order (the start state first).
    #[getter]
    fn states(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        self.compiled.tables().states().map(|s| self.state_obj(py, s)).collect()
    }

    /// `A_H(s)` (empty for a terminal state).
    fn human_actions(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<Vec<Py<PyAny>>> {
        let s = self.state_id(py, state)?;
        let n = self.compiled.human_actions(s).or_raise(py)?.len();
        (0..n).map(|h| self.human_obj(py, s, HumanActionId::new(h))).collect()
    }

    /// `A_R(s)` (empty for a terminal state), in the tie-breaking order.
    fn robot_actions(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<Vec<Py<PyAny>>> {
        let s = self.state_id(py, state)?;
        let n = self.compiled.robot_actions(s).or_raise(py)?.len();
        (0..n).map(|r| self.robot_obj(py, s, RobotActionId::new(r))).collect()
    }

    /// Whether `state` is terminal.
    fn is_terminal(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<bool> {
        let s = self.state_id(py, state)?;
        self.compiled.tables().is_terminal(s).or_raise(py)
    }

    /// The game as the text of a `cirl-game/2` file (a game from callables names its
    /// states, actions and objectives by their indices there).
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        format::write(&self.compiled, self.own_human.as_deref()).or_raise(py)
    }

    /// Pickles through the game file (and, for a game from callables, its labels).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("cirl._cirl")?.getattr("_restore_game")?;
        let labels = self.objects.as_ref().map(|o| (&o.states, &o.human, &o.robot, &o.objectives));
        (restore, (self.to_json(py)?, labels)).into_pyobject(py)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let (states, objectives) = (self.num_states(), PyList::new(py, self.objective_list(py)?)?.repr()?);
        let horizon = self.horizon().map_or("None".to_string(), |h| h.to_string());
        Ok(format!("Game(states={states}, objectives={objectives}, discount={}, horizon={horizon})", self.discount()))
    }
}

/// Unpickles a game (`Game.__reduce__`).
#[pyfunction]
#[pyo3(signature = (text, labels = None))]
pub fn _restore_game(py: Python<'_>, text: &str, labels: Option<Labels>) -> PyResult<Game> {
    let mut g = Game::from_json(py, text, "<pickle>")?;
    if let Some(l) = labels {
        if l.0.len() != g.num_states() {
            return Err(parameter(py, "a pickled game's labels do not match its tables"));
        }
        g.objects = Some(Objects::new(py, l)?);
    }
    Ok(g)
}

// ---------------------------------------------------------------------------------------
// The callables game: the crate's `CirlGame` over Python objects.

thread_local! {
    /// The first exception a callable raised during a compile (the trait's methods cannot
    /// return one; the compile is checked for it when it returns).
    static PENDING: RefCell<Option<PyErr>> = const { RefCell::new(None) };
}

/// `r`'s value, or the default with `r`'s exception stashed for [`calling`] (unless an
/// earlier one is): the crate's traits cannot return an exception.
pub(crate) fn or_stash<T: Default>(r: PyResult<T>) -> T {
    r.unwrap_or_else(|e| {
        PENDING.with(|p| _ = p.borrow_mut().get_or_insert(e));
        T::default()
    })
}

/// Whether a callable has raised: then no other is called, and every read gives its
/// default (no actions, no successors), which the compile refuses at once. Without this, a
/// raising `__hash__` or `__eq__` made every state look new and the compile ran on.
fn pending() -> bool {
    PENDING.with(|p| p.borrow().is_some())
}

/// Runs `f`, which calls the user's Python functions through the crate, and gives the
/// first exception one of them raised (stashed, as the crate's traits cannot return it)
/// instead of `f`'s result.
pub(crate) fn calling<T>(f: impl FnOnce() -> T) -> PyResult<T> {
    let take = || PENDING.with(|p| p.borrow_mut().take());
    take();
    let out = f();
    take().map_or(Ok(out), Err)
}

/// A Python object as a state, action or objective: hashed once by Python's `hash`,
/// compared by Python's `==`.
pub(crate) struct Key {
    pub(crate) obj: Py<PyAny>,
    hash: isize,
}

impl Key {
    pub(crate) fn new(obj: Bound<'_, PyAny>) -> Self {
        Self { hash: or_stash(obj.hash()), obj: obj.unbind() }
    }
}

impl Clone for Key {
    fn clone(&self) -> Self {
        Python::attach(|py| Self { obj: self.obj.clone_ref(py), hash: self.hash })
    }
}

impl PartialEq for Key {
    fn eq(&self, other: &Self) -> bool {
        self.hash == other.hash && !pending() && Python::attach(|py| or_stash(self.obj.bind(py).eq(other.obj.bind(py))))
    }
}

impl Eq for Key {}

impl Hash for Key {
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_isize(self.hash);
    }
}

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let repr = Python::attach(|py| self.obj.bind(py).repr().map(|r| r.to_string()));
        f.write_str(&repr.unwrap_or_else(|_| "<object>".into()))
    }
}

/// A game given as Python functions (`Game.from_callables`, `GenerativeGame`).
pub(crate) struct Callables {
    pub(crate) initial_state: Py<PyAny>,
    pub(crate) objectives: Vec<Py<PyAny>>,
    pub(crate) prior: Vec<f64>,
    pub(crate) human_actions: Py<PyAny>,
    pub(crate) robot_actions: Py<PyAny>,
    pub(crate) transition: Py<PyAny>,
    pub(crate) reward: Py<PyAny>,
    pub(crate) is_terminal: Option<Py<PyAny>>,
    pub(crate) discount: f64,
    pub(crate) horizon: Option<usize>,
}

/// Calls `f(state)` and reads a sequence of keys from the result (an error is stashed and
/// gives an empty sequence, which the compile then refuses).
fn keys(f: &Py<PyAny>, state: &Key) -> Vec<Key> {
    if pending() {
        return Vec::new();
    }
    Python::attach(|py| {
        let out = f.bind(py).call1((state.obj.bind(py),));
        or_stash(out.and_then(|out| out.try_iter()?.map(|x| Ok(Key::new(x?))).collect()))
    })
}

impl CirlGame for Callables {
    type State = Key;
    type HumanAction = Key;
    type RobotAction = Key;
    type Objective = Key;
    type Reward = f64;

    fn initial_state(&self) -> Key {
        Python::attach(|py| Key::new(self.initial_state.bind(py).clone()))
    }

    fn objectives(&self) -> Vec<Key> {
        Python::attach(|py| self.objectives.iter().map(|o| Key::new(o.bind(py).clone())).collect())
    }

    fn prior(&self) -> Vec<f64> {
        self.prior.clone()
    }

    fn human_actions(&self, state: &Key) -> Vec<Key> {
        keys(&self.human_actions, state)
    }

    fn robot_actions(&self, state: &Key) -> Vec<Key> {
        keys(&self.robot_actions, state)
    }

    fn transition(&self, state: &Key, human: &Key, robot: &Key) -> Vec<(Key, f64)> {
        if pending() {
            return Vec::new();
        }
        Python::attach(|py| {
            let run = || -> PyResult<Vec<(Key, f64)>> {
                let out =
                    self.transition.bind(py).call1((state.obj.bind(py), human.obj.bind(py), robot.obj.bind(py)))?;
                let pairs = if let Ok(d) = out.cast::<PyDict>() { d.items().into_any() } else { out };
                pairs
                    .try_iter()?
                    .map(|pair| {
                        let (s, p): (Bound<'_, PyAny>, f64) = pair?.extract()?;
                        Ok((Key::new(s), p))
                    })
                    .collect()
            };
            or_stash(run())
        })
    }

    fn reward(&self, state: &Key, human: &Key, robot: &Key, objective: &Key) -> f64 {
        if pending() {
            return 0.0;
        }
        Python::attach(|py| {
            let args = (state.obj.bind(py), human.obj.bind(py), robot.obj.bind(py), objective.obj.bind(py));
            or_stash(self.reward.bind(py).call1(args).and_then(|v| v.extract::<f64>()))
        })
    }

    fn is_terminal(&self, state: &Key) -> bool {
        let Some(f) = self.is_terminal.as_ref().filter(|_| !pending()) else { return false };
        Python::attach(|py| or_stash(f.bind(py).call1((state.obj.bind(py),)).and_then(|v| v.is_truthy())))
    }

    fn discount(&self) -> f64 {
        self.discount
    }

    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
}
