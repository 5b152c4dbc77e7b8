//! The stepping core of `cirl.gym` and `cirl.pettingzoo`: N copies of a game against a
//! simulated human (`cirl::env::VecEnv`), stepped in Rust with the GIL released, into the
//! caller's numpy arrays.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use cirl::env::{Batch, BeliefView, VecEnv as Core};
use cirl::eval::humans::{self, SimulatedHuman};
use cirl::game::{ObjectiveId, TabularGame, Views};
use cirl::human::LiteralHuman;
use cirl::solver::Solution as _;
use cirl::spec::solve::{self as run};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray3, PyReadonlyArray4, PyUntypedArrayMethods,
};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use crate::errors::{OrRaise, parameter};
use crate::game::{Game, calling, or_stash};
use crate::solve::Human;

type Simulated = Box<dyn SimulatedHuman<TabularGame> + Send>;

/// A simulated human of `game` that owns what she plays: `"uniform"`, or a `Human` of
/// kind `"literal"` (the time-indexed literal human of her β) or `"pedagogic"` (the exact
/// equilibrium of her model, solved once and shared by the copies).
enum Spec {
    Uniform,
    /// `policy(turn, state, robot_action, objective, human_actions)`, in the game's labels:
    /// her distribution over `human_actions`, called with the GIL at each turn.
    Callable(Arc<Py<PyAny>>, Arc<Py<Game>>),
    /// The human is an agent too: copy `i` answers what `answers[i]` holds (set by
    /// `VecEnv.set_human_action` before each step).
    Agent(Arc<Vec<AtomicUsize>>),
    /// The literal table is shared by the copies: one table stays in cache, where a
    /// copy each would not.
    Literal(Arc<LiteralHuman>, cirl::human::HumanModel),
    Pedagogic(Arc<cirl::solver::TreeSolution>, Arc<LiteralHuman>),
}

impl Spec {
    fn new(py: Python<'_>, game_obj: &Py<Game>, human: &Bound<'_, PyAny>) -> PyResult<Self> {
        let game = &game_obj.get().compiled;
        if let Ok(s) = human.extract::<String>() {
            return match s.as_str() {
                "uniform" => Ok(Spec::Uniform),
                "agent" => Ok(Spec::Agent(Arc::new(Vec::new()))),
                other => Err(parameter(
                    py,
                    format!("human must be a cirl.Human (literal or pedagogic) or \"uniform\", not {other:?}"),
                )),
            };
        }
        let Ok(h) = human.cast::<Human>() else {
            if human.is_callable() {
                return Ok(Spec::Callable(Arc::new(human.clone().unbind()), Arc::new(game_obj.clone_ref(py))));
            }
            return Err(parameter(py, format!("human must be a cirl.Human, \"uniform\" or a callable, not {human}")));
        };
        let h = h.get();
        if let Some(table) = h.given_table() {
            return Ok(Spec::Literal(Arc::clone(table), h.model(py)?));
        }
        let rule = h.beta_spec().rule().or_raise(py)?;
        let lit = Arc::new(LiteralHuman::new(game.tables(), rule.as_ref()).or_raise(py)?);
        match h.kind() {
            "literal" => Ok(Spec::Literal(lit, h.model(py)?)),
            "pedagogic" => {
                let model = h.model(py)?;
                let tree = py.detach(|| run::tree(game, model)).or_raise(py)?;
                Ok(Spec::Pedagogic(Arc::new(tree), lit))
            }
            other => Err(parameter(
                py,
                format!(
                    "a {other} human cannot be simulated: give cirl.Human.literal or cirl.Human.pedagogic (or \"uniform\")"
                ),
            )),
        }
    }

    fn human(&self, copy: usize) -> Simulated {
        match self {
            Spec::Agent(answers) => Box::new(Puppet { answers: Arc::clone(answers), copy }),
            Spec::Uniform => Box::new(humans::Uniform),
            Spec::Callable(f, game) => {
                let (f, game) = (Arc::clone(f), Arc::clone(game));
                Box::new(humans::FromFn::new(move |t: usize, s: &String, r: &String, o: &String, a: &[String]| {
                    Python::attach(|py| or_stash(call_human(py, &f, &game, (t, s, r, o, a))))
                }))
            }
            Spec::Literal(lit, _) => Box::new(humans::Literal::new(Arc::clone(lit))),
            Spec::Pedagogic(tree, lit) => Box::new(humans::Equilibrium::shared(Arc::clone(tree), Arc::clone(lit))),
        }
    }
}

/// A Python human's distribution over `A_H(s)`: `f(turn, state, robot_action, objective,
/// human_actions)` in the game's own labels, read as floats.
fn call_human(
    py: Python<'_>,
    f: &Py<PyAny>,
    game: &Py<Game>,
    (t, s, r, o, actions): (usize, &String, &String, &String, &[String]),
) -> PyResult<Vec<f64>> {
    let g = game.get();
    let (sid, state) = g.state_named(py, s)?;
    let robot = g.robot_named(py, sid, r)?;
    let objective = g.objective_named(py, o)?;
    let labels = actions.iter().map(|a| g.human_named(py, sid, a)).collect::<PyResult<Vec<_>>>()?;
    f.bind(py).call1((t, state, robot, objective, labels))?.extract()
}

/// A human who plays the action an agent chose (a point mass on it): the other side of a
/// two-agent environment.
struct Puppet {
    answers: Arc<Vec<AtomicUsize>>,
    copy: usize,
}

impl SimulatedHuman<TabularGame> for Puppet {
    fn reset(&mut self, _: &dyn cirl::game::TypedModel<TabularGame>, _: ObjectiveId) -> cirl::Result<()> {
        Ok(())
    }

    fn policy(
        &mut self,
        game: &dyn cirl::game::TypedModel<TabularGame>,
        _: usize,
        s: cirl::game::StateId,
        _: cirl::game::RobotActionId,
    ) -> cirl::Result<cirl::nalgebra::DVector<f64>> {
        let n = game.human_actions(s)?.len();
        let h = self.answers[self.copy].load(Ordering::Relaxed);
        if h >= n {
            return Err(cirl::Error::IdOutOfRange { what: "human action (set it before the step)", index: h, len: n });
        }
        Ok(cirl::nalgebra::DVector::from_fn(n, |i, _| if i == h { 1.0 } else { 0.0 }))
    }
}

/// The exact value of the robot that plays `table[t, s, h]` (an index into the union of
/// robot actions, at turn `t`, state `s`, and `h` 0 at the first turn or 1 + the index of
/// the human's last action in the union of human actions) against the simulated `human`:
/// `(value, values by objective, optimum)`, the optimum being the exact solver's value
/// for the same human model (`None` for `"uniform"`). A float64 table of one more axis,
/// `table[t, s, h, a]`, is a stochastic robot, whose distributions are enumerated too.
///
/// Raises `ParameterError` for a bad human, `GameError` for a table of the wrong shape
/// or type and `InvalidInputError` for an entry that is not an action of its state (or
/// not a distribution over its state's actions).
#[pyfunction]
pub fn evaluate_table(
    py: Python<'_>,
    game: Py<Game>,
    table: &Bound<'_, PyAny>,
    human: &Bound<'_, PyAny>,
) -> PyResult<(f64, Vec<f64>, Option<f64>)> {
    let spec = Spec::new(py, &game, human)?;
    let g = &game.get().compiled;
    let t = g.tables();
    let horizon = t.horizon().ok_or(cirl::Error::MissingHorizon { discount: t.discount() }).or_raise(py)?;
    let want = [horizon, t.num_states()];
    let shape_error = |found: &[usize]| {
        let e = cirl::Error::LengthMismatch {
            what: "policy table (turns × states)",
            expected: want[0] * want[1],
            found: found.iter().take(2).product(),
        };
        crate::errors::cirl_error(py, e)
    };
    let objects = game.get().has_objects();
    // The unions by the user's objects, as the environment's.
    let unions = || match objects {
        true => object_actions(py, game.get()).map(|(_, u)| Some(u)),
        false => Ok(None),
    };
    let robot = if let Ok(ints) = table.extract::<PyReadonlyArray3<'_, i64>>() {
        if ints.shape()[..2] != want {
            return Err(shape_error(ints.shape()));
        }
        let flat = ints.as_slice().map_err(|e| parameter(py, format!("table: {e}")))?;
        match unions()? {
            Some((robot, human)) => cirl::env::TableRobot::with_actions(g, flat, &robot, &human),
            None => cirl::env::TableRobot::new(g, flat),
        }
    } else if let Ok(probs) = table.extract::<PyReadonlyArray4<'_, f64>>() {
        if probs.shape()[..2] != want {
            return Err(shape_error(probs.shape()));
        }
        let flat = probs.as_slice().map_err(|e| parameter(py, format!("table: {e}")))?;
        match unions()? {
            Some((robot, human)) => cirl::env::TableRobot::stochastic_with_actions(g, flat, &robot, &human),
            None => cirl::env::TableRobot::stochastic(g, flat),
        }
    } else {
        let e = cirl::Error::Unsupported {
            what: "policy table",
            reason: "expected a 3-d int64 array of action indices or a 4-d float64 array of distributions".into(),
        };
        return Err(crate::errors::cirl_error(py, e));
    }
    .or_raise(py)?;
    calling(|| {
        py.detach(|| {
            let (eval, optimum) = match &spec {
                Spec::Agent(_) => {
                    return Err(cirl::Error::Unsupported {
                        what: "human=\"agent\"",
                        reason: "a policy is certified against a simulated human".into(),
                    });
                }
                Spec::Uniform => (cirl::eval::evaluate_robot(g, &robot, &humans::Uniform)?, None),
                Spec::Callable(..) => {
                    return Err(cirl::Error::Unsupported {
                        what: "a Python human",
                        reason: "a policy is certified against cirl.Human.literal, cirl.Human.pedagogic or \"uniform\""
                            .into(),
                    });
                }
                Spec::Literal(lit, model) => {
                    // An optimum past the budget is unknown; the policy's value still is.
                    let optimum = match run::tree(g, model.clone()) {
                        Ok(tree) => Some(tree.expected_value()),
                        Err(cirl::Error::BudgetExceeded { .. }) => None,
                        Err(e) => return Err(e),
                    };
                    (cirl::eval::evaluate_robot(g, &robot, &humans::Literal::new(Arc::clone(lit)))?, optimum)
                }
                Spec::Pedagogic(tree, lit) => {
                    let her = humans::Equilibrium::shared(Arc::clone(tree), Arc::clone(lit));
                    (cirl::eval::evaluate_robot(g, &robot, &her)?, Some(tree.expected_value()))
                }
            };
            Ok::<_, cirl::Error>((eval.expected, eval.values.iter().copied().collect(), optimum))
        })
    })?
    .or_raise(py)
}

/// `num_envs` copies of `game` against the simulated `human`, copy `i` seeded with
/// `cirl::env::copy_seed(seed, i)`, with the belief under the model `belief` (a `Human`,
/// or `"uniform"`) in the observation when it is given. Actions are indices into
/// `robot_actions()`, the union of the game's robot actions in the game's order.
///
/// `reset` and `step` write into the environment's own numpy arrays, one entry or row
/// per copy, which the attributes of the same names give: `states`, `turns`, `last_human`
/// (an index into `human_actions()`, -1 at the first turn) as int64; `rewards` as float64;
/// `terminated`, `truncated` and the `masks` (copies × robot actions) as bool; `beliefs`
/// (copies × objectives, with `belief=`) as float64. A copy whose episode ended is reset at
/// its next step, whose action is ignored.
///
/// Raises `ParameterError` for a bad human or `num_envs = 0`, `BudgetExceededError` for
/// more copies than the memory budget holds, and `InvalidInputError` for an action outside
/// its copy's mask (before any copy moves) or `GameError` for a wrong number of actions.
#[pyclass(module = "cirl._cirl")]
pub struct VecEnv {
    /// Behind a lock so that the class is `Sync` (the humans are only `Send`); one call
    /// holds it at a time.
    core: Mutex<Core<'static, TabularGame, Simulated>>,
    game: Py<Game>,
    /// With `human="agent"`: each copy's next human action (its state's own index).
    answers: Option<Arc<Vec<AtomicUsize>>>,
    arrays: Arrays,
    /// The unions' labels, in the game's own labels (the user's objects for a game from
    /// callables), and what never changes: read without the lock.
    robot_labels: Vec<Py<PyAny>>,
    human_labels: Vec<Py<PyAny>>,
    num_envs: usize,
    has_belief: bool,
    max_turns: usize,
    /// Whether a reset or a step is running: a second one, from another thread or from a
    /// Python human inside the first, is refused, never waited for.
    stepping: AtomicBool,
    /// The union of robot actions (the core's, which never changes), read without the lock.
    robot_union: cirl::env::Actions<String>,
}

/// Clears the `stepping` flag when the call ends, by return or by unwinding.
struct Stepping<'a>(&'a AtomicBool);

impl Drop for Stepping<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

/// One side's union: its labels, and each state's actions as indices into them.
type Union = (Vec<Py<PyAny>>, Vec<Vec<usize>>);

/// The union of one side's labels by Python's `==`, in the game's order, and each state's
/// actions as indices into it.
fn union_of(py: Python<'_>, per_state: Vec<Vec<Py<PyAny>>>) -> PyResult<Union> {
    let mut labels: Vec<Py<PyAny>> = Vec::new();
    let mut indices = Vec::with_capacity(per_state.len());
    for own in per_state {
        let mut row = Vec::with_capacity(own.len());
        for a in own {
            let mut found = None;
            for (i, l) in labels.iter().enumerate() {
                if l.bind(py).eq(a.bind(py))? {
                    found = Some(i);
                    break;
                }
            }
            row.push(match found {
                Some(i) => i,
                None => {
                    labels.push(a);
                    labels.len() - 1
                }
            });
        }
        indices.push(row);
    }
    Ok((labels, indices))
}

/// The unions of a game from callables, by its objects: the labels of each side, and each
/// side as the environment's [`cirl::env::Actions`] (labelled by position in the union).
type ObjectActions = ((Vec<Py<PyAny>>, Vec<Py<PyAny>>), (cirl::env::Actions<String>, cirl::env::Actions<String>));

fn object_actions(py: Python<'_>, game: &Game) -> PyResult<ObjectActions> {
    let t = game.compiled.tables();
    let (mut robot, mut human) = (Vec::new(), Vec::new());
    for s in t.states() {
        let nr = t.num_robot_actions(s).or_raise(py)?;
        let nh = t.num_human_actions(s).or_raise(py)?;
        robot.push((0..nr).map(|r| game.robot_obj(py, s, cirl::game::RobotActionId::new(r))).collect::<PyResult<_>>()?);
        human.push((0..nh).map(|h| game.human_obj(py, s, cirl::game::HumanActionId::new(h))).collect::<PyResult<_>>()?);
    }
    let ((r, ri), (h, hi)) = (union_of(py, robot)?, union_of(py, human)?);
    let positions = |n: usize| (0..n).map(|i| i.to_string()).collect::<Vec<_>>();
    let robot = cirl::env::Actions::from_indices(positions(r.len()), &ri).or_raise(py)?;
    let human = cirl::env::Actions::from_indices(positions(h.len()), &hi).or_raise(py)?;
    Ok(((r, h), (robot, human)))
}

/// The arrays the copies are written into.
struct Arrays {
    states: Py<PyArray1<i64>>,
    turns: Py<PyArray1<i64>>,
    last_human: Py<PyArray1<i64>>,
    rewards: Py<PyArray1<f64>>,
    terminated: Py<PyArray1<bool>>,
    truncated: Py<PyArray1<bool>>,
    masks: Py<PyArray2<bool>>,
    beliefs: Option<Py<PyArray2<f64>>>,
}

impl Arrays {
    fn new(py: Python<'_>, n: usize, robot: usize, objectives: Option<usize>) -> Self {
        Self {
            states: PyArray1::zeros(py, n, false).unbind(),
            turns: PyArray1::zeros(py, n, false).unbind(),
            last_human: PyArray1::zeros(py, n, false).unbind(),
            rewards: PyArray1::zeros(py, n, false).unbind(),
            terminated: PyArray1::from_vec(py, vec![false; n]).unbind(),
            truncated: PyArray1::from_vec(py, vec![false; n]).unbind(),
            masks: PyArray2::from_owned_array(py, numpy::ndarray::Array2::from_elem((n, robot), false)).unbind(),
            beliefs: objectives.map(|nt| PyArray2::zeros(py, (n, nt), false).unbind()),
        }
    }
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (game, human, num_envs, seed = 0, belief = None, max_turns = None))]
    fn new(
        py: Python<'_>,
        game: Py<Game>,
        human: &Bound<'_, PyAny>,
        num_envs: usize,
        seed: u64,
        belief: Option<&Bound<'_, PyAny>>,
        max_turns: Option<usize>,
    ) -> PyResult<Self> {
        let g = game.get().compiled.clone();
        if num_envs == 0 {
            return Err(parameter(py, "num_envs must be at least 1"));
        }
        let mut spec = Spec::new(py, &game, human)?;
        if let Spec::Agent(answers) = &mut spec {
            g.limits().check_memory("bytes of the human agents' answers", num_envs as f64 * 8.0).or_raise(py)?;
            *answers = Arc::new((0..num_envs).map(|_| AtomicUsize::new(usize::MAX)).collect());
        }
        let view = belief.map(|b| Spec::new(py, &game, b)).transpose()?;
        if matches!(view, Some(Spec::Agent(_))) {
            return Err(parameter(py, "belief must be a cirl.Human or \"uniform\", not \"agent\""));
        }
        let (labels, unions) = match game.get().has_objects() {
            true => object_actions(py, game.get()).map(|(l, a)| (Some(l), Some(a)))?,
            false => (None, None),
        };
        let core = calling(|| {
            py.detach(|| {
                let core = match max_turns {
                    Some(m) => Core::with_max_turns(&g, num_envs, |i| spec.human(i), seed, m)?,
                    None => Core::new(&g, num_envs, |i| spec.human(i), seed)?,
                };
                // A game from callables names its actions by position: its unions are by
                // the user's objects.
                let core = match unions {
                    Some((robot, human)) => core.with_actions(robot, human)?,
                    None => core,
                };
                match &view {
                    Some(v) => core.with_beliefs(|_| BeliefView::new(g.tables().num_objectives(), |_| v.human(0))),
                    None => Ok(core),
                }
            })
        })?
        .or_raise(py)?;
        let answers = match spec {
            Spec::Agent(a) => Some(a),
            _ => None,
        };
        let (width, nt) = (core.robot_actions().len(), g.tables().num_objectives());
        let bytes = num_envs as f64 * (34.0 + width as f64 + 8.0 * nt as f64);
        g.limits().check_memory("bytes of the environment's arrays", bytes).or_raise(py)?;
        let arrays = Arrays::new(py, num_envs, width, view.as_ref().map(|_| nt));
        let strings = |l: &[String]| l.iter().map(|x| PyString::new(py, x).into_any().unbind()).collect::<Vec<_>>();
        let (robot_labels, human_labels) = match labels {
            Some(both) => both,
            None => (strings(core.robot_actions().labels()), strings(core.human_actions().labels())),
        };
        let has_belief = view.is_some();
        let max_turns = core.get(0).map_or(0, |e| e.max_turns());
        let robot_union = core.robot_actions().clone();
        Ok(Self {
            core: Mutex::new(core),
            game,
            answers,
            arrays,
            robot_labels,
            human_labels,
            num_envs,
            has_belief,
            max_turns,
            stepping: AtomicBool::new(false),
            robot_union,
        })
    }

    /// The number of copies.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// The game.
    #[getter]
    fn game(&self, py: Python<'_>) -> Py<Game> {
        self.game.clone_ref(py)
    }

    /// Whether the observation has the belief view.
    #[getter]
    fn has_belief(&self) -> bool {
        self.has_belief
    }

    /// The most turns an episode lasts (the game's horizon).
    #[getter]
    fn max_turns(&self) -> usize {
        self.max_turns
    }

    /// The union of the game's robot actions, in order, in the game's labels: the action
    /// space.
    fn robot_actions(&self, py: Python<'_>) -> Vec<Py<PyAny>> {
        self.robot_labels.iter().map(|l| l.clone_ref(py)).collect()
    }

    /// The union of the game's human actions, in order (what `last_human` indexes).
    fn human_actions(&self, py: Python<'_>) -> Vec<Py<PyAny>> {
        self.human_labels.iter().map(|l| l.clone_ref(py)).collect()
    }

    /// Each copy's true objective in its current episode, as an index into the game's
    /// objectives.
    fn objectives(&self, py: Python<'_>) -> PyResult<Vec<usize>> {
        let core = self.core(py)?;
        Ok((0..core.len()).filter_map(|i| core.get(i).ok()).map(|e| e.objective().index()).collect())
    }

    /// Starts every copy's episode and writes the first observations; with `seed`, seeds
    /// the copies again first (copy `i` with `cirl::env::copy_seed(seed, i)`), with `seeds`,
    /// copy `i` with `seeds[i]`.
    #[pyo3(signature = (seed = None, seeds = None))]
    fn reset(&self, py: Python<'_>, seed: Option<u64>, seeds: Option<Vec<u64>>) -> PyResult<()> {
        match (seed, seeds) {
            (Some(_), Some(_)) => Err(parameter(py, "give seed or seeds, not both")),
            (Some(s), None) => self.run(py, Call::Reset(Seeds::All(s))),
            (None, Some(each)) => self.run(py, Call::Reset(Seeds::Each(&each))),
            (None, None) => self.run(py, Call::Reset(Seeds::Same)),
        }
    }

    /// Steps every copy with its action (int64, one per copy) and writes the
    /// observations, rewards and flags.
    fn step(&self, py: Python<'_>, actions: PyReadonlyArray1<'_, i64>) -> PyResult<()> {
        let actions = actions.as_slice().map_err(|e| parameter(py, format!("actions: {e}")))?;
        self.run(py, Call::Step(actions))
    }

    /// Steps an environment of one copy with `action` and returns Gymnasium's step tuple,
    /// `(obs, reward, terminated, truncated, info)`: `obs` holds `"state"`, `"turn"`,
    /// `"last_human"` (the union index + 1, 0 at the first turn) and, with a belief view,
    /// `"belief"`; `info` holds `"action_mask"`, a fresh array. The arrays are left as
    /// they were (`Env` reads only what these calls return). Errors as `step`.
    fn step_one<'py>(&self, py: Python<'py>, action: i64) -> PyResult<Bound<'py, PyTuple>> {
        self.one(py, Call::Step(&[action]))?.into_pyobject(py)
    }

    /// Starts the episode of an environment of one copy (seeded again with `seed`, as
    /// `reset`) and returns Gymnasium's `(obs, info)`, as `step_one`.
    #[pyo3(signature = (seed = None))]
    fn reset_one<'py>(&self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyTuple>> {
        let call = Call::Reset(seed.map_or(Seeds::Same, Seeds::All));
        let (obs, _, _, _, info) = self.one(py, call)?;
        (obs, info).into_pyobject(py)
    }

    /// Each copy's state id.
    #[getter]
    fn states(&self, py: Python<'_>) -> Py<PyArray1<i64>> {
        self.arrays.states.clone_ref(py)
    }

    /// Each copy's turn.
    #[getter]
    fn turns(&self, py: Python<'_>) -> Py<PyArray1<i64>> {
        self.arrays.turns.clone_ref(py)
    }

    /// Each copy's last human action (-1 at the first turn).
    #[getter]
    fn last_human(&self, py: Python<'_>) -> Py<PyArray1<i64>> {
        self.arrays.last_human.clone_ref(py)
    }

    /// Each copy's reward of the last step.
    #[getter]
    fn rewards(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.arrays.rewards.clone_ref(py)
    }

    /// Whether each copy's episode ended at the last step.
    #[getter]
    fn terminated(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.arrays.terminated.clone_ref(py)
    }

    /// Whether each copy's episode was cut at the last step.
    #[getter]
    fn truncated(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.arrays.truncated.clone_ref(py)
    }

    /// Each copy's action mask over `robot_actions()`.
    #[getter]
    fn masks(&self, py: Python<'_>) -> Py<PyArray2<bool>> {
        self.arrays.masks.clone_ref(py)
    }

    /// Each copy's belief view (`None` without `belief=`).
    #[getter]
    fn beliefs(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.arrays.beliefs.as_ref().map(|b| b.clone_ref(py))
    }

    /// With `human="agent"`: copy `copy`'s human plays union human action `action` at its
    /// next step. Raises `InvalidInputError` for an action its state does not allow, and
    /// `UnsupportedError` for a simulated human.
    fn set_human_action(&self, py: Python<'_>, copy: usize, action: usize) -> PyResult<()> {
        let Some(answers) = &self.answers else {
            let e = cirl::Error::Unsupported {
                what: "set_human_action",
                reason: "the human is simulated: build the environment with human=\"agent\"".into(),
            };
            return Err(crate::errors::cirl_error(py, e));
        };
        let core = self.core(py)?;
        let s = core.get(copy).or_raise(py)?.observation().state;
        let local = core.human_actions().local(s, action).or_raise(py)?;
        answers[copy].store(local, Ordering::Relaxed);
        Ok(())
    }

    /// The robot action mask of state `state` (an index) over `robot_actions()`.
    fn state_mask(&self, py: Python<'_>, state: usize) -> PyResult<Vec<bool>> {
        let mut mask = vec![false; self.robot_union.len()];
        self.robot_union.mask(cirl::game::StateId::new(state), &mut mask).or_raise(py)?;
        Ok(mask)
    }

    /// Copy `copy`'s human action mask over `human_actions()` in its current state.
    fn human_mask(&self, py: Python<'_>, copy: usize) -> PyResult<Vec<bool>> {
        let core = self.core(py)?;
        let s = core.get(copy).or_raise(py)?.observation().state;
        let mut mask = vec![false; core.human_actions().len()];
        core.human_actions().mask(s, &mut mask).or_raise(py)?;
        Ok(mask)
    }

    /// The objective labels of the game, as `objectives()` indexes them.
    fn objective_labels(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        let g = self.game.get();
        (0..g.compiled.objectives().len()).map(|o| g.objective_obj(py, ObjectiveId::new(o))).collect()
    }
}

/// What one call does.
enum Call<'a> {
    Reset(Seeds<'a>),
    Step(&'a [i64]),
}

/// The seeds of a reset: none (the streams go on), one for every copy (mixed with the
/// copy's index), or each copy's own.
enum Seeds<'a> {
    Same,
    All(u64),
    Each(&'a [u64]),
}

/// The error of a call that finds the environment in use.
fn busy() -> cirl::Error {
    cirl::Error::Unsupported {
        what: "a call on an environment in use",
        reason: "another call is stepping it (in another thread, or a Python human reading her own environment \
                 during a step); make one call at a time"
            .into(),
    }
}

impl VecEnv {
    /// The copies (a panic in another call cannot leave them half-stepped in a way that
    /// matters more than the error it raised, so a poisoned lock is taken as it is).
    ///
    /// Taken with the GIL held, so never waited for: a step running in another thread, or a
    /// Python human reading her own environment from inside a step, gets an error instead
    /// of a deadlock.
    fn core(&self, py: Python<'_>) -> PyResult<MutexGuard<'_, Core<'static, TabularGame, Simulated>>> {
        match self.core.try_lock() {
            Ok(core) => Ok(core),
            Err(std::sync::TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => Err(crate::errors::cirl_error(py, busy())),
        }
    }

    /// Resets or steps an environment of one copy into buffers of its own, with the GIL
    /// released, and returns what it wrote as `step_one` does.
    #[allow(clippy::type_complexity)]
    fn one<'py>(
        &self,
        py: Python<'py>,
        call: Call<'_>,
    ) -> PyResult<(Bound<'py, PyDict>, f64, bool, bool, Bound<'py, PyDict>)> {
        if self.num_envs != 1 {
            return Err(parameter(py, format!("step_one and reset_one take one copy, not {}", self.num_envs)));
        }
        let nt = self.game.get().compiled.tables().num_objectives();
        let (mut state, mut turn, mut last, mut reward) = ([0i64], [0i64], [0i64], [0.0]);
        let (mut terminated, mut truncated) = ([false], [false]);
        let mut mask = vec![false; self.robot_labels.len()];
        let mut belief = self.has_belief.then(|| vec![0.0; nt]);
        let mut batch = Batch {
            states: &mut state,
            turns: &mut turn,
            last_human: &mut last,
            rewards: &mut reward,
            terminated: &mut terminated,
            truncated: &mut truncated,
            masks: Some(&mut mask),
            beliefs: belief.as_deref_mut(),
            features: None,
        };
        self.locked(py, call, &mut batch)?;
        let obs = PyDict::new(py);
        obs.set_item(intern!(py, "state"), state[0])?;
        obs.set_item(intern!(py, "turn"), turn[0])?;
        obs.set_item(intern!(py, "last_human"), last[0] + 1)?;
        if let Some(b) = belief {
            obs.set_item(intern!(py, "belief"), PyArray1::from_vec(py, b))?;
        }
        let info = PyDict::new(py);
        info.set_item(intern!(py, "action_mask"), PyArray1::from_vec(py, mask))?;
        Ok((obs, reward[0], terminated[0], truncated[0], info))
    }

    /// Runs `call` on the copies into `batch`, with the GIL released. A call while another
    /// runs (in another thread, or from a Python human during a step) is refused.
    fn locked(&self, py: Python<'_>, call: Call<'_>, batch: &mut Batch<'_>) -> PyResult<()> {
        if self.stepping.swap(true, Ordering::Acquire) {
            return Err(crate::errors::cirl_error(py, busy()));
        }
        let _stepping = Stepping(&self.stepping);
        let lock = &self.core;
        calling(|| {
            // Uncontended: the flag admits one call at a time, and the other methods only
            // try the lock.
            py.detach(|| {
                let mut core = lock.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                match call {
                    Call::Step(a) => core.step(a, batch),
                    Call::Reset(Seeds::Same) => core.reset(batch),
                    Call::Reset(Seeds::All(seed)) => core.reseed(seed, batch),
                    Call::Reset(Seeds::Each(seeds)) => core.reseed_each(seeds, batch),
                }
            })
        })?
        .or_raise(py)
    }

    /// Resets or steps every copy into the arrays, with the GIL released.
    fn run(&self, py: Python<'_>, call: Call<'_>) -> PyResult<()> {
        let a = &self.arrays;
        // Another call that holds the arrays (a step in another thread, or a Python human
        // stepping her own environment) is refused here, before the lock: never a panic.
        let busy = |_| crate::errors::cirl_error(py, busy());
        let (mut states, mut turns, mut last_human) = (
            a.states.bind(py).try_readwrite().map_err(busy)?,
            a.turns.bind(py).try_readwrite().map_err(busy)?,
            a.last_human.bind(py).try_readwrite().map_err(busy)?,
        );
        let (mut rewards, mut terminated, mut truncated, mut masks) = (
            a.rewards.bind(py).try_readwrite().map_err(busy)?,
            a.terminated.bind(py).try_readwrite().map_err(busy)?,
            a.truncated.bind(py).try_readwrite().map_err(busy)?,
            a.masks.bind(py).try_readwrite().map_err(busy)?,
        );
        let mut beliefs = a.beliefs.as_ref().map(|b| b.bind(py).try_readwrite()).transpose().map_err(busy)?;
        let contiguous = |e: numpy::AsSliceError| parameter(py, format!("an array of the environment: {e}"));
        let mut batch = Batch {
            states: states.as_slice_mut().map_err(contiguous)?,
            turns: turns.as_slice_mut().map_err(contiguous)?,
            last_human: last_human.as_slice_mut().map_err(contiguous)?,
            rewards: rewards.as_slice_mut().map_err(contiguous)?,
            terminated: terminated.as_slice_mut().map_err(contiguous)?,
            truncated: truncated.as_slice_mut().map_err(contiguous)?,
            masks: Some(masks.as_slice_mut().map_err(contiguous)?),
            beliefs: beliefs.as_mut().map(|b| b.as_slice_mut()).transpose().map_err(contiguous)?,
            features: None,
        };
        self.locked(py, call, &mut batch)
    }
}
