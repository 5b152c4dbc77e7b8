//! Human models, `solve` for every solver, and what a solution answers: decisions,
//! episodes, exact evaluation, simulation and closed loops, as numpy arrays and the game's
//! own labels.

use std::sync::Arc;
use std::time::Duration;

use cirl::eval::{self, seeded};
use cirl::game::{CirlGame, CompiledGame, Episode, EpisodeStep, TabularGame, Views};
use cirl::human::{HumanModel, LiteralHuman};
use cirl::robot::{BeliefRobot, Robot};
use cirl::solver::{Budget, Concept, Observer, Pomcp, Progress};
use cirl::spec::solve::{self as run, Simulated, Solved, SolverOptions};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::errors::{OrRaise, parameter};
use crate::game::{Game, floats};

/// A β given as a float (`math.inf` for the rational limit) or as text (`"rational"`).
fn beta_of(py: Python<'_>, beta: &Bound<'_, PyAny>) -> PyResult<run::Beta> {
    let text = match (beta.extract::<String>(), beta.extract::<f64>()) {
        (Ok(s), _) => s,
        (_, Ok(b)) if b == f64::INFINITY => "rational".into(),
        // Rust prints the shortest text that reads back to the same f64.
        (_, Ok(b)) => b.to_string(),
        _ => return Err(parameter(py, format!("beta must be a positive float or \"rational\", not {beta}"))),
    };
    text.parse().or_raise(py)
}

/// A model of the human the robot assumes: its kind, its choice rule (β) and, for the
/// pedagogic human, the equilibrium selection.
///
/// - `"pedagogic"`: eq. 4, the human's policy is a fixed point with the robot's belief
///   update; `selection` is `"payoff"` (default), `"literal"`, `"uniform"` or
///   `"enumerated"`;
/// - `"literal"`: the time-indexed literal human, `π ∝ exp(β·Q_θ)` of the team-optimal
///   MDP of each θ (eq. 1);
/// - `"irl"`: the authors' IRL baseline, the stationary team-optimal literal human with
///   discount `gamma_h` (Table 1's IRL row at 0.95).
///
/// `beta` is a positive float, or `math.inf` / `"rational"` for the rational limit.
/// Raises `ParameterError` for an unknown kind or selection, or a β out of range.
///
/// `Human.given(game, policy)` is a human whose policy is given as data (kind `"given"`).
#[pyclass(module = "cirl._cirl", frozen)]
pub struct Human {
    kind: run::ModelKind,
    beta: run::Beta,
    selection: Option<run::SelectionRule>,
    #[pyo3(get)]
    gamma_h: f64,
    /// A given human's table (`Human.given`), which replaces the kind and β.
    given: Option<Arc<LiteralHuman>>,
}

impl Human {
    /// Her β.
    pub(crate) fn beta_spec(&self) -> &run::Beta {
        &self.beta
    }

    /// The game's own human (`Human.given(game)`) if it has one, else the pedagogic human
    /// at β = 5: the human of a `solve` that names none, as in the `cirl` tool.
    fn own(py: Python<'_>, game: &Game) -> PyResult<Self> {
        if game.own_human.is_some() {
            return Self::given(py, game, None, false);
        }
        let (beta, gamma_h) = (run::DEFAULT_BETA, run::DEFAULT_GAMMA_H);
        Ok(Self { kind: run::ModelKind::Pedagogic, beta, selection: None, gamma_h, given: None })
    }

    pub(crate) fn model(&self, py: Python<'_>) -> PyResult<HumanModel> {
        match &self.given {
            Some(table) => Ok(HumanModel::given(LiteralHuman::clone(table))),
            None => run::human(self.kind, &self.beta, self.gamma_h).or_raise(py),
        }
    }

    /// A given human's table (`Human.given`).
    pub(crate) fn given_table(&self) -> Option<&Arc<LiteralHuman>> {
        self.given.as_ref()
    }

    /// The human of a POMCP planner, which has no equilibrium to select.
    ///
    /// # Errors
    /// `ParameterError` if the human was given a selection.
    pub(crate) fn planner_model(&self, py: Python<'_>) -> PyResult<HumanModel> {
        if self.selection.is_some() {
            return Err(parameter(
                py,
                "selection= is for the solvers that compute an equilibrium (solver=\"tree\" or \"grid\"); \
                 POMCP's simulated human has none",
            ));
        }
        self.model(py)
    }
}

#[pymethods]
impl Human {
    #[new]
    #[pyo3(signature = (kind = "pedagogic", beta = None, selection = None, gamma_h = 0.95))]
    fn new(
        py: Python<'_>,
        kind: &str,
        beta: Option<&Bound<'_, PyAny>>,
        selection: Option<&str>,
        gamma_h: f64,
    ) -> PyResult<Self> {
        let Some(beta) = beta else {
            return Err(parameter(py, "Human needs beta (a positive float, or math.inf / \"rational\")"));
        };
        let h =
            Self { beta: beta_of(py, beta)?, kind: kind.parse().or_raise(py)?, selection: None, gamma_h, given: None };
        let model = h.model(py)?;
        let selection = selection.map(str::parse).transpose().or_raise(py)?;
        if selection.is_some() && !model.is_pedagogic() {
            return Err(parameter(py, "a selection is for the pedagogic human: the literal human's policy is fixed"));
        }
        Ok(Self { selection, ..h })
    }

    /// The pedagogic human of eq. 4.
    #[staticmethod]
    #[pyo3(signature = (beta, selection = None))]
    fn pedagogic(py: Python<'_>, beta: &Bound<'_, PyAny>, selection: Option<&str>) -> PyResult<Self> {
        Self::new(py, "pedagogic", Some(beta), selection, 0.95)
    }

    /// The time-indexed literal human (eq. 1 on each θ's team-optimal Q).
    #[staticmethod]
    fn literal(py: Python<'_>, beta: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::new(py, "literal", Some(beta), None, 0.95)
    }

    /// The authors' IRL baseline with discount `gamma_h`.
    #[staticmethod]
    #[pyo3(signature = (beta, gamma_h = 0.95))]
    fn irl(py: Python<'_>, beta: &Bound<'_, PyAny>, gamma_h: f64) -> PyResult<Self> {
        Self::new(py, "irl", Some(beta), None, gamma_h)
    }

    /// A human whose policy is given as data (`docs/python.md`): the robot's likelihood in
    /// every solver that takes a literal human, and the simulated human `"given"`.
    ///
    /// - `policy` a numpy array (or nested lists) of shape `(S, A_R, Θ, A_H)`, or
    ///   `(T, S, A_R, Θ, A_H)` for a policy per turn (`T` the horizon): `policy[s, r, θ, h]`
    ///   is `π_H(h | s, r; θ)` for the game's states, actions and objectives in order
    ///   (`game.states`, `game.robot_actions(s)`, ...), `A_R` and `A_H` the largest action
    ///   counts; entries past a state's own actions (and every entry of a terminal state)
    ///   are padding and must be 0;
    /// - `policy` a callable `policy(turn, state, robot_action, objective, human_actions)`
    ///   returning the probabilities of `human_actions` in their order, asked once per
    ///   `(s, a_R, θ)` (at `turn` 0) or, with `per_turn=True`, at every turn;
    /// - `policy` left out: the game's own human (a game file's `human_policy` section, or
    ///   the human of the code a built-in comes from, as `redblue`'s).
    ///
    /// Raises `GameError` for a row that is not a distribution, a NaN or a negative entry,
    /// an array of the wrong shape or non-zero padding; `ParameterError` for a game with no
    /// human of its own; the callable's own exception.
    #[staticmethod]
    #[pyo3(signature = (game, policy = None, *, per_turn = false))]
    fn given(py: Python<'_>, game: &Game, policy: Option<&Bound<'_, PyAny>>, per_turn: bool) -> PyResult<Self> {
        let table = crate::given::given(py, game, policy, per_turn)?;
        let (kind, beta) = (run::ModelKind::Literal, run::Beta::Rational);
        Ok(Self { kind, beta, selection: None, gamma_h: 0.95, given: Some(table) })
    }

    /// `"pedagogic"`, `"literal"`, `"irl"` or `"given"`.
    #[getter]
    pub(crate) fn kind(&self) -> &'static str {
        if self.given.is_some() { "given" } else { self.kind.name() }
    }

    /// β as a float (`math.inf` for the rational limit).
    #[getter]
    fn beta(&self) -> f64 {
        if let run::Beta::Boltzmann(b) = self.beta { b } else { f64::INFINITY }
    }

    /// The pedagogic human's equilibrium selection, if one was given.
    #[getter]
    fn selection(&self) -> Option<&'static str> {
        self.selection.map(run::SelectionRule::name)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let h = slf.get();
        if h.given.is_some() {
            let reason = "a given human's table is not pickled; build it again with Human.given".to_string();
            return Err(crate::errors::cirl_error(
                slf.py(),
                cirl::Error::Unsupported { what: "pickling Human.given", reason },
            ));
        }
        (slf.get_type(), (h.kind(), h.beta.to_string(), h.selection(), h.gamma_h)).into_pyobject(slf.py())
    }

    fn __repr__(&self) -> String {
        if let Some(t) = &self.given {
            return format!("Human.given({})", t.rule());
        }
        let sel = self.selection().map(|s| format!(", selection={s:?}")).unwrap_or_default();
        let g = if self.kind == run::ModelKind::Irl { format!(", gamma_h={}", self.gamma_h) } else { String::new() };
        format!("Human({:?}, beta={}{sel}{g})", self.kind(), self.beta)
    }
}

/// Solves `game` for the robot that assumes `human`, with the GIL released while it runs.
/// With `human` left out, the robot assumes the game's own human (`Human.given(game)`: a
/// game file's `human_policy` section, the human of the code a built-in comes from) if it
/// has one, and otherwise the pedagogic human at β = 5, as the `cirl` tool does.
///
/// `solver` is `"tree"` (the exact belief-tree equilibrium of eq. 4), `"plans"`
/// (conditional plans), `"pbvi"` (point-based plans; `resolution`, `points`), `"grid"`
/// (the paper's discretized belief value iteration; `resolution`), `"coordinator"` (the
/// coordinator-POMDP baseline, rational human) or `"pomcp"` (Monte Carlo tree search;
/// `simulations`, 100 000 by default as in the `cirl` tool, and `seed`). Raises `ParameterError` for an unknown solver or setting,
/// `UnsupportedError` for a human model the solver does not take, `BudgetExceededError`
/// when the game is too large for the crate's limits and `NumericalError` when a value
/// overflows.
///
/// `memo_belief` (tree) is `"first"` (the default: a memo entry's value is computed at the
/// first belief that reached its key) or `"centre"` (at the centre of the key's 1e-10
/// cell, so that a value depends on its key alone; the two agree to 1e-9,
/// `MemoBelief`).
///
/// `progress`, if given, is called with a dict (`solver`, `unit`, `done`, `total`,
/// `elapsed` in seconds, `value`) as the solve goes on, at most every 0.1 s and at the
/// end. An exception it raises, or Ctrl-C, stops the solve and is raised.
#[pyfunction]
#[pyo3(signature = (game, human = None, solver = "tree", *, resolution = None, points = None, simulations = 100_000, seed = 0,
                    memo_belief = "first", progress = None))]
pub fn solve(
    py: Python<'_>,
    game: Py<Game>,
    human: Option<Py<Human>>,
    solver: &str,
    resolution: Option<usize>,
    points: Option<usize>,
    simulations: u64,
    seed: u64,
    memo_belief: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<Solution> {
    let memo_belief = memo_belief
        .parse::<run::MemoRule>()
        .map_err(|_| parameter(py, format!("memo_belief must be \"first\" or \"centre\", not {memo_belief:?}")))?
        .into();
    let human = human.map_or_else(|| Py::new(py, Human::own(py, game.get())?), Ok)?;
    let model = human.get().model(py)?;
    let selection = human.get().selection.map(Into::into);
    let solver = solver.parse::<run::SolverKind>().or_raise(py)?;
    let options = SolverOptions { solver, resolution, points, simulations, seed, memo_belief, selection };
    let tables = game.get().compiled.tables().clone();
    let mut observer = Watch { progress: progress.as_ref(), failed: None, last: None };
    let solved = py.detach(|| run::solve_tables(&tables, model, &options, &mut observer));
    if let Some(e) = observer.failed {
        return Err(e);
    }
    Ok(Solution { game, human, solver: solver.to_string(), solved: solved.or_raise(py)? })
}

/// The observer of a solve from Python: it hands the `progress` callback a dict at most
/// every 0.1 s (and at the end), checks for Ctrl-C as often, and stops the solve when the
/// callback raises or the user interrupts; the exception is raised when the solve returns.
struct Watch<'a> {
    progress: Option<&'a Py<PyAny>>,
    failed: Option<PyErr>,
    last: Option<Duration>,
}

impl Observer for Watch<'_> {
    fn progress(&mut self, p: &Progress) {
        let due = p.total == Some(p.done) || self.last.is_none_or(|l| p.elapsed >= l + Duration::from_millis(100));
        if self.failed.is_some() || !due {
            return;
        }
        self.last = Some(p.elapsed);
        let cb = self.progress;
        self.failed = Python::attach(|py| {
            py.check_signals()?;
            let Some(cb) = cb else { return Ok(()) };
            let (solver, unit, done, total, value) = (p.solver, p.unit, p.done, p.total, p.value);
            let d = kwargs!(py, { solver, unit, done, total, elapsed: p.elapsed.as_secs_f64(), value });
            cb.bind(py).call1((d,)).map(drop)
        })
        .err();
    }

    fn cancelled(&mut self) -> bool {
        self.failed.is_some()
    }
}

/// A solved game: the robot's policy (or, for POMCP, its root search) and the values.
#[pyclass(module = "cirl._cirl", frozen)]
pub struct Solution {
    /// The game it solves.
    #[pyo3(get)]
    game: Py<Game>,
    /// The human model the robot assumes.
    #[pyo3(get)]
    human: Py<Human>,
    /// The solver's name.
    #[pyo3(get)]
    solver: String,
    solved: Solved,
}

impl Solution {
    fn policy(&self, py: Python<'_>) -> PyResult<&(dyn cirl::solver::Solution + Send + Sync)> {
        self.solved.policy().ok_or_else(|| {
            let reason = "it is a root decision, not a policy: use cirl.PomcpRobot for closed loops".into();
            crate::errors::cirl_error(py, cirl::Error::Unsupported { what: "a POMCP search", reason })
        })
    }
}

/// A dict of the keyword arguments `$key: $value` (`$key` alone: the variable of that
/// name), set in order; the first error is returned from the enclosing function.
macro_rules! kwargs {
    (@value $key:ident $value:expr) => { $value };
    (@value $key:ident) => { $key };
    ($py:expr, { $($key:ident $(: $value:expr)?),* $(,)? }) => {{
        let kwargs = pyo3::types::PyDict::new($py);
        $(kwargs.set_item(stringify!($key), kwargs!(@value $key $($value)?))?;)*
        kwargs
    }};
}
pub(crate) use kwargs;

/// The results module's class `name` called with `kwargs`.
pub(crate) fn result<'py>(py: Python<'py>, name: &str, kwargs: Bound<'py, PyDict>) -> PyResult<Py<PyAny>> {
    Ok(py.import("cirl.results")?.getattr(name)?.call((), Some(&kwargs))?.unbind())
}

/// An episode in the game's labels.
fn episode(py: Python<'_>, game: &Game, ep: &Episode<TabularGame>) -> PyResult<Py<PyAny>> {
    let labels = |st: &EpisodeStep<TabularGame>| -> PyResult<[Py<PyAny>; 4]> {
        let (s, state) = game.state_named(py, &st.state)?;
        let (robot, human) = (game.robot_named(py, s, &st.robot_action)?, game.human_named(py, s, &st.human_action)?);
        Ok([state, robot, human, game.state_named(py, &st.next_state)?.1])
    };
    let ends = (game.objective_named(py, &ep.objective)?, game.state_named(py, &ep.final_state)?.1);
    episode_result(py, ep, labels, ends)
}

/// `results.Episode` of `ep`: `labels` gives a step's state, robot action, human action and
/// next state as Python objects, `objective` and `final_state` the episode's.
pub(crate) fn episode_result<G: CirlGame>(
    py: Python<'_>,
    ep: &Episode<G>,
    labels: impl Fn(&EpisodeStep<G>) -> PyResult<[Py<PyAny>; 4]>,
    (objective, final_state): (Py<PyAny>, Py<PyAny>),
) -> PyResult<Py<PyAny>> {
    let probabilities = |b: &[(G::Objective, f64)]| b.iter().map(|(_, p)| *p).collect::<Vec<_>>().into_pyarray(py);
    let steps = PyList::empty(py);
    for st in &ep.steps {
        let [state, robot_action, human_action, next_state] = labels(st)?;
        let belief = probabilities(&st.belief);
        let kw =
            kwargs!(py, { turn: st.turn, state, belief, robot_action, human_action, reward: st.reward, next_state });
        steps.append(result(py, "Step", kw)?)?;
    }
    let kw = kwargs!(py, { objective, steps, final_state, final_belief: probabilities(&ep.final_belief),
        discounted_return: ep.discounted_return, probability: ep.probability,
        belief_in_truth: ep.belief_in_truth().into_pyarray(py) });
    result(py, "Episode", kw)
}

/// A per-objective dict in the game's labels.
fn by_objective<'py>(py: Python<'py>, game: &Game, v: &[Option<f64>]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (o, x) in game.objective_list(py)?.iter().zip(v) {
        d.set_item(o, *x)?;
    }
    Ok(d)
}

/// A vector with missing entries as a numpy masked array (masked where `None`).
fn masked<'py>(py: Python<'py>, v: &[Option<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let data: Vec<f64> = v.iter().map(|x| x.unwrap_or(0.0)).collect();
    let mask: Vec<bool> = v.iter().map(Option::is_none).collect();
    py.import("numpy")?.getattr("ma")?.call_method1("MaskedArray", (data.into_pyarray(py), mask.into_pyarray(py)))
}

/// Runs `f` with the simulated human `kind` (`"literal"`, `"pedagogic"` or `"uniform"`) at
/// `beta` (default the `assumed` human's β); the pedagogic one plays the exact equilibrium
/// of that β. `"given"` plays the `assumed` human's given table (`Human.given`).
fn with_simulated<T>(
    py: Python<'_>,
    game: &CompiledGame<TabularGame>,
    assumed: &Human,
    (kind, beta): (&str, Option<&Bound<'_, PyAny>>),
    f: impl FnOnce(&mut Simulated<'_>) -> PyResult<T>,
) -> PyResult<T> {
    if kind == "given" {
        let table = assumed.given_table().ok_or_else(|| {
            parameter(py, "human=\"given\" plays the assumed human's given table: solve with a Human.given")
        })?;
        return f(&mut Simulated::Literal(eval::humans::Literal::new(LiteralHuman::clone(table))));
    }
    if assumed.given.is_some() && beta.is_none() {
        return Err(parameter(py, "a given human has no β: pass beta= for this simulated human, or human=\"given\""));
    }
    let beta = beta.map(|b| beta_of(py, b)).transpose()?.unwrap_or(assumed.beta);
    let kind = kind.parse::<run::SimulatedKind>().or_raise(py)?;
    let pedagogic = || run::tree(game, run::human(run::ModelKind::Pedagogic, &beta, assumed.gamma_h)?);
    let equilibrium = (kind == run::SimulatedKind::Pedagogic).then(|| py.detach(pedagogic)).transpose().or_raise(py)?;
    f(&mut run::simulated(game, kind, &beta, equilibrium.as_ref()).or_raise(py)?)
}

/// Closed-loop episodes of `robot` against the simulated human `kind` (at `beta`, default
/// the `assumed` human's), as `results.Estimate`.
fn estimate(
    py: Python<'_>,
    game: &Game,
    robot: &mut (dyn Robot + Send),
    assumed: &Human,
    kind: &str,
    beta: Option<&Bound<'_, PyAny>>,
    episodes: usize,
    seed: u64,
) -> PyResult<Py<PyAny>> {
    let g = &game.compiled;
    // Every episode's return is kept (8 bytes; the vector becomes the numpy array without a
    // copy): checked against the game's memory budget before anything runs.
    g.limits().check_memory("bytes of the simulated episodes' returns", episodes as f64 * 8.0).or_raise(py)?;
    let mut returns = Vec::with_capacity(episodes);
    let e = with_simulated(py, g, assumed, (kind, beta), |human| {
        py.detach(|| {
            eval::estimate_observed(g, robot, human.as_dyn(), episodes, None, &mut seeded(seed), &mut |_, ep| {
                returns.push(ep.discounted_return)
            })
        })
        .or_raise(py)
    })?;
    let (by_objective, returns) = (by_objective(py, game, &e.by_objective)?, returns.into_pyarray(py));
    let kw = kwargs!(py, { mean: e.mean, std_error: e.std_error, episodes: e.episodes, by_objective, returns });
    result(py, "Estimate", kw)
}

/// One closed-loop episode of `robot` against the simulated human (as [`estimate`]), for
/// `objective`.
fn closed_loop(
    py: Python<'_>,
    game: &Game,
    robot: &mut (dyn Robot + Send),
    assumed: &Human,
    objective: &Bound<'_, PyAny>,
    kind: &str,
    beta: Option<&Bound<'_, PyAny>>,
    seed: u64,
) -> PyResult<Py<PyAny>> {
    let g = &game.compiled;
    let theta = g.objective(game.objective_id(py, objective)?).or_raise(py)?.clone();
    let ep = with_simulated(py, g, assumed, (kind, beta), |human| {
        py.detach(|| eval::closed_loop(g, robot, human.as_dyn(), &theta, None, &mut seeded(seed))).or_raise(py)
    })?;
    episode(py, game, &ep)
}

#[pymethods]
impl Solution {
    /// `V(s0, b0; θ)` per true objective, shape `(Θ,)`. For POMCP, the search's mean
    /// return per objective, a masked array (masked where no simulation drew θ).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.solved {
            Solved::Pomcp(s) => masked(py, &s.values_by_objective()),
            _ => Ok(self.policy(py)?.values().as_slice().to_pyarray(py).into_any()),
        }
    }

    /// `Σ_θ b0(θ)·V(θ)` (for POMCP, the search's mean return: a search statistic).
    #[getter]
    fn expected(&self) -> f64 {
        match &self.solved {
            Solved::Pomcp(s) => s.value,
            _ => self.solved.policy().expect("every solution but a search is a policy").expected_value(),
        }
    }

    /// POMCP: the standard error of its mean return; `None` for the other solvers.
    #[getter]
    fn std_error(&self) -> Option<f64> {
        if let Solved::Pomcp(s) = &self.solved { s.std_error } else { None }
    }

    /// The values as a dict keyed by the game's objectives.
    #[getter]
    fn by_objective<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let game = self.game.get();
        match &self.solved {
            Solved::Pomcp(s) => by_objective(py, game, &s.values_by_objective()),
            _ => by_objective(py, game, &self.policy(py)?.values().iter().map(|v| Some(*v)).collect::<Vec<_>>()),
        }
    }

    /// `"equilibrium"` (tree, grid), `"commitment"` (plan solvers) or `"sampled"` (POMCP).
    #[getter]
    fn concept(&self) -> &'static str {
        match self.solved.policy().map(|p| p.concept()) {
            Some(Concept::Equilibrium) => "equilibrium",
            Some(Concept::Commitment) => "commitment",
            _ => "sampled",
        }
    }

    /// How the solve ended, in words.
    #[getter]
    fn termination(&self) -> String {
        self.solved.summary(&self.game.get().compiled, &self.solver).termination
    }

    /// Whether every fixed point and sweep converged (POMCP: always `True`).
    #[getter]
    fn converged(&self) -> bool {
        self.solved.policy().is_none_or(|p| p.termination().is_converged())
    }

    /// The belief-tree solver's node count (`None` for the other solvers).
    #[getter]
    fn nodes(&self) -> Option<usize> {
        if let Solved::Tree(t) = &self.solved { Some(t.nodes().len()) } else { None }
    }

    /// The robot's first action, in the game's labels.
    #[getter]
    fn robot_action(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let game = self.game.get();
        let t = game.compiled.tables();
        let r = match &self.solved {
            Solved::Pomcp(s) => s.robot_action,
            _ => self.policy(py)?.decide(0, t.initial_state(), t.prior()).or_raise(py)?.robot_action,
        };
        game.robot_obj(py, t.initial_state(), r)
    }

    /// The decision at `(turn, state, belief)` (default: the start, the prior), as a
    /// `results.Decision`: the robot's action (eq. 3), the robot's value of each action,
    /// the human's policy `π(a_H | θ)` it assumes (shape `(A_H, Θ)`, column θ a
    /// distribution: eq. 2's likelihood), and the values.
    #[pyo3(signature = (turn = 0, state = None, belief = None))]
    fn decide(
        &self,
        py: Python<'_>,
        turn: usize,
        state: Option<&Bound<'_, PyAny>>,
        belief: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let game = self.game.get();
        let t = game.compiled.tables();
        let s = if let Some(x) = state { game.state_id(py, x)? } else { t.initial_state() };
        let b = match belief {
            Some(x) => match floats(x, "belief")?.as_array() {
                b if b.ndim() == 1 => cirl::belief::Belief::new(b.iter().copied().collect()).or_raise(py)?,
                b => {
                    let shape = b.shape().iter().map(ToString::to_string).collect::<Vec<_>>().join(", ");
                    return Err(parameter(py, format!("belief must be a vector (Θ,), not of shape ({shape})")));
                }
            },
            None => t.prior().clone(),
        };
        let d = self.policy(py)?.decide(turn, s, &b).or_raise(py)?;
        let policy = &d.human_policy;
        let kw = kwargs!(py, { turn, state: game.state_obj(py, s)?, belief: d.belief.as_slice().to_pyarray(py),
            robot_action: game.robot_obj(py, s, d.robot_action)?, robot_values: masked(py, &d.robot_values)?,
            human_policy: Array2::from_shape_fn(policy.shape(), |ij| policy[ij]).into_pyarray(py),
            values: d.values.as_slice().to_pyarray(py), expected: d.expected });
        result(py, "Decision", kw)
    }

    /// The exact expected return of the policy (every episode enumerated), as
    /// `results.Evaluation`. `human=None` plays the human the policy assumes; `"literal"`,
    /// `"pedagogic"` or `"uniform"` (at `beta`, default the assumed β) plays another one
    /// (misspecification).
    #[pyo3(signature = (human = None, beta = None))]
    fn evaluate(&self, py: Python<'_>, human: Option<&str>, beta: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
        let game = self.game.get();
        let g = &game.compiled;
        let p = self.policy(py)?;
        let ev = match human {
            None => py.detach(|| eval::evaluate(g, p)).or_raise(py)?,
            Some(kind) => with_simulated(py, g, self.human.get(), (kind, beta), |sim| {
                py.detach(|| match sim {
                    Simulated::Literal(x) => eval::evaluate_against(g, p, x),
                    Simulated::Pedagogic(x) => eval::evaluate_against(g, p, x),
                    Simulated::Uniform(x) => eval::evaluate_against(g, p, x),
                })
                .or_raise(py)
            })?,
        };
        let values = ev.values.as_slice().to_pyarray(py);
        result(py, "Evaluation", kwargs!(py, { values, expected: ev.expected, episodes: ev.episodes }))
    }

    /// The most likely episode when the human's objective is `objective`.
    fn most_likely_episode(&self, py: Python<'_>, objective: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let game = self.game.get();
        let theta = game.compiled.objective(game.objective_id(py, objective)?).or_raise(py)?.clone();
        let ep = eval::most_likely_episode(&game.compiled, self.policy(py)?, &theta).or_raise(py)?;
        episode(py, game, &ep)
    }

    /// One sampled episode (the human the policy assumes) for `objective`.
    #[pyo3(signature = (objective, seed = 0))]
    fn rollout(&self, py: Python<'_>, objective: &Bound<'_, PyAny>, seed: u64) -> PyResult<Py<PyAny>> {
        let game = self.game.get();
        let theta = game.compiled.objective(game.objective_id(py, objective)?).or_raise(py)?.clone();
        let ep = eval::rollout(&game.compiled, self.policy(py)?, &theta, &mut seeded(seed)).or_raise(py)?;
        episode(py, game, &ep)
    }

    /// The policy's value estimated from `episodes` closed-loop episodes against a
    /// simulated human (`"literal"`, `"pedagogic"` or `"uniform"` at `beta`, default the
    /// assumed β), objectives drawn from the prior: `results.Estimate`.
    #[pyo3(signature = (human = "literal", beta = None, episodes = 1000, seed = 0))]
    fn simulate(
        &self,
        py: Python<'_>,
        human: &str,
        beta: Option<&Bound<'_, PyAny>>,
        episodes: usize,
        seed: u64,
    ) -> PyResult<Py<PyAny>> {
        let mut robot = BeliefRobot::new(self.policy(py)?);
        estimate(py, self.game.get(), &mut robot, self.human.get(), human, beta, episodes, seed)
    }

    /// One closed-loop episode of the policy against a simulated human, for `objective`.
    #[pyo3(signature = (objective, human = "literal", beta = None, seed = 0))]
    fn closed_loop(
        &self,
        py: Python<'_>,
        objective: &Bound<'_, PyAny>,
        human: &str,
        beta: Option<&Bound<'_, PyAny>>,
        seed: u64,
    ) -> PyResult<Py<PyAny>> {
        let mut robot = BeliefRobot::new(self.policy(py)?);
        closed_loop(py, self.game.get(), &mut robot, self.human.get(), objective, human, beta, seed)
    }

    /// The solution as JSON (the crate's serde form).
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        serde_json::to_string(&self.solved).map_err(|e| parameter(py, e.to_string()))
    }

    /// Pickles through serde: the game, the human model, the solver and the solution's JSON.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("cirl._cirl")?.getattr("_restore_solution")?;
        let args = (self.game.clone_ref(py), self.human.clone_ref(py), self.solver.clone(), self.to_json(py)?)
            .into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }

    fn __repr__(&self) -> String {
        let human = self.human.get().__repr__();
        format!("Solution(solver={:?}, human={human}, expected={})", self.solver, self.expected())
    }
}

/// Unpickles a solution (`Solution.__reduce__`).
#[pyfunction]
pub fn _restore_solution(
    py: Python<'_>,
    game: Py<Game>,
    human: Py<Human>,
    solver: String,
    text: &str,
) -> PyResult<Solution> {
    let bad = |e: serde_json::Error| parameter(py, format!("a pickled solution does not read back: {e}"));
    let solved = match solver.as_str() {
        "tree" => Solved::Tree(serde_json::from_str(text).map_err(bad)?),
        "plans" | "pbvi" | "coordinator" => Solved::Plans(serde_json::from_str(text).map_err(bad)?),
        "grid" => Solved::Grid(serde_json::from_str(text).map_err(bad)?),
        "pomcp" => Solved::Pomcp(serde_json::from_str(text).map_err(bad)?),
        s => return Err(parameter(py, format!("unknown solver {s:?}"))),
    };
    Ok(Solution { game, human, solver, solved })
}

/// A POMCP robot that plans online at every turn (`simulations` per search), for closed
/// loops and closed-loop estimates; its planner assumes `human`. With `reuse_tree`, each
/// turn's search starts from the last one's subtree below what was observed
/// (`cirl::solver::PomcpRobot::with_tree_reuse`).
#[pyclass(module = "cirl._cirl", frozen)]
pub struct PomcpRobot {
    game: Py<Game>,
    human: Py<Human>,
    #[pyo3(get)]
    simulations: u64,
    #[pyo3(get)]
    seed: u64,
    #[pyo3(get)]
    reuse_tree: bool,
}

impl PomcpRobot {
    fn robot(&self, py: Python<'_>) -> PyResult<cirl::solver::PomcpRobot> {
        let planner = Pomcp::new(self.human.get().planner_model(py)?)
            .with_budget(Budget::Simulations(self.simulations))
            .or_raise(py)?;
        Ok(cirl::solver::PomcpRobot::new(planner, self.seed).with_tree_reuse(self.reuse_tree))
    }
}

#[pymethods]
impl PomcpRobot {
    #[new]
    #[pyo3(signature = (game, human, simulations = 2000, seed = 0, *, reuse_tree = false))]
    fn new(
        py: Python<'_>,
        game: Py<Game>,
        human: Py<Human>,
        simulations: u64,
        seed: u64,
        reuse_tree: bool,
    ) -> PyResult<Self> {
        let r = Self { game, human, simulations, seed, reuse_tree };
        r.robot(py)?;
        Ok(r)
    }

    /// As `Solution.simulate`.
    #[pyo3(signature = (human = "literal", beta = None, episodes = 100, seed = 0))]
    fn simulate(
        &self,
        py: Python<'_>,
        human: &str,
        beta: Option<&Bound<'_, PyAny>>,
        episodes: usize,
        seed: u64,
    ) -> PyResult<Py<PyAny>> {
        let mut robot = self.robot(py)?;
        estimate(py, self.game.get(), &mut robot, self.human.get(), human, beta, episodes, seed)
    }

    /// As `Solution.closed_loop`.
    #[pyo3(signature = (objective, human = "literal", beta = None, seed = 0))]
    fn closed_loop(
        &self,
        py: Python<'_>,
        objective: &Bound<'_, PyAny>,
        human: &str,
        beta: Option<&Bound<'_, PyAny>>,
        seed: u64,
    ) -> PyResult<Py<PyAny>> {
        let mut robot = self.robot(py)?;
        closed_loop(py, self.game.get(), &mut robot, self.human.get(), objective, human, beta, seed)
    }
}
