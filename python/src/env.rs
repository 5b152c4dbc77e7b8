//! The stepping core of `cirl.gym` and `cirl.pettingzoo`: N copies of a game against a
//! simulated human (`cirl::env::VecEnv`), stepped in Rust with the GIL released, into the
//! caller's numpy arrays.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use cirl::env::{Batch, BeliefView, VecEnv as Core};
use cirl::eval::humans::{self, SimulatedHuman};
use cirl::game::{ObjectiveId, TabularGame, Views};
use cirl::human::LiteralHuman;
use cirl::solver::Solution as _;
use cirl::spec::solve::{self as run};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;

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
    Literal(LiteralHuman, cirl::human::HumanModel),
    Pedagogic(Arc<cirl::solver::TreeSolution>, LiteralHuman),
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
        let rule = h.beta_spec().rule().or_raise(py)?;
        let lit = LiteralHuman::new(game.tables(), rule.as_ref()).or_raise(py)?;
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
            Spec::Literal(lit, _) => Box::new(humans::Literal::new(lit.clone())),
            Spec::Pedagogic(tree, lit) => Box::new(humans::Equilibrium::shared(Arc::clone(tree), lit.clone())),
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
/// for the same human model (`None` for `"uniform"`).
///
/// Raises `ParameterError` for a bad human, `GameError` for a table of the wrong shape
/// and `InvalidInputError` for an entry that is not an action of its state.
#[pyfunction]
pub fn evaluate_table(
    py: Python<'_>,
    game: Py<Game>,
    table: PyReadonlyArray3<'_, i64>,
    human: &Bound<'_, PyAny>,
) -> PyResult<(f64, Vec<f64>, Option<f64>)> {
    let spec = Spec::new(py, &game, human)?;
    let g = &game.get().compiled;
    let flat = table.as_slice().map_err(|e| parameter(py, format!("table: {e}")))?;
    let t = g.tables();
    let want = [t.horizon().unwrap_or(0), t.num_states()];
    if table.shape()[..2] != want {
        let e = cirl::Error::LengthMismatch {
            what: "policy table (turns × states)",
            expected: want[0] * want[1],
            found: table.shape()[0] * table.shape()[1],
        };
        return Err(crate::errors::cirl_error(py, e));
    }
    let robot = cirl::env::TableRobot::new(g, flat).or_raise(py)?;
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
                    let optimum = run::tree(g, model.clone())?.expected_value();
                    (cirl::eval::evaluate_robot(g, &robot, &humans::Literal::new(lit.clone()))?, Some(optimum))
                }
                Spec::Pedagogic(tree, lit) => {
                    let her = humans::Equilibrium::shared(Arc::clone(tree), lit.clone());
                    (cirl::eval::evaluate_robot(g, &robot, &her)?, Some(tree.expected_value()))
                }
            };
            Ok::<_, cirl::Error>((eval.expected, eval.values.iter().copied().collect(), optimum))
        })
    })?
    .or_raise(py)
}

/// `num_envs` copies of `game` against the simulated `human`, copy `i` seeded with
/// `seed + i`, with the belief under the model `belief` (a `Human`, or `"uniform"`) in the
/// observation when it is given. Actions are indices into `robot_actions()`, the union of
/// the game's robot actions in the game's order.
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
    #[pyo3(signature = (game, human, num_envs, seed = 0, belief = None))]
    fn new(
        py: Python<'_>,
        game: Py<Game>,
        human: &Bound<'_, PyAny>,
        num_envs: usize,
        seed: u64,
        belief: Option<&Bound<'_, PyAny>>,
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
        let core = calling(|| {
            py.detach(|| {
                let core = Core::new(&g, num_envs, |i| spec.human(i), seed)?;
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
        Ok(Self { core: Mutex::new(core), game, answers, arrays })
    }

    /// The number of copies.
    #[getter]
    fn num_envs(&self) -> usize {
        self.core().len()
    }

    /// The game.
    #[getter]
    fn game(&self, py: Python<'_>) -> Py<Game> {
        self.game.clone_ref(py)
    }

    /// Whether the observation has the belief view.
    #[getter]
    fn has_belief(&self) -> bool {
        self.core().get(0).is_ok_and(|e| e.belief_view().is_some())
    }

    /// The most turns an episode lasts (the game's horizon).
    #[getter]
    fn max_turns(&self) -> usize {
        self.core().get(0).map_or(0, |e| e.max_turns())
    }

    /// The union of the game's robot actions, in order: the action space.
    fn robot_actions(&self) -> Vec<String> {
        self.core().robot_actions().labels().to_vec()
    }

    /// The union of the game's human actions, in order (what `last_human` indexes).
    fn human_actions(&self) -> Vec<String> {
        self.core().human_actions().labels().to_vec()
    }

    /// Each copy's true objective in its current episode, as an index into the game's
    /// objectives.
    fn objectives(&self) -> Vec<usize> {
        let core = self.core();
        (0..core.len()).filter_map(|i| core.get(i).ok()).map(|e| e.objective().index()).collect()
    }

    /// Starts every copy's episode and writes the first observations; with `seed`, seeds
    /// the copies again first (copy `i` with `seed + i`).
    #[pyo3(signature = (seed = None))]
    fn reset(&self, py: Python<'_>, seed: Option<u64>) -> PyResult<()> {
        self.run(py, Call::Reset(seed))
    }

    /// Steps every copy with its action (int64, one per copy) and writes the
    /// observations, rewards and flags.
    fn step(&self, py: Python<'_>, actions: PyReadonlyArray1<'_, i64>) -> PyResult<()> {
        let actions = actions.as_slice().map_err(|e| parameter(py, format!("actions: {e}")))?;
        self.run(py, Call::Step(actions))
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
        let core = self.core();
        let s = core.get(copy).or_raise(py)?.observation().state;
        let local = core.human_actions().local(s, action).or_raise(py)?;
        answers[copy].store(local, Ordering::Relaxed);
        Ok(())
    }

    /// Copy `copy`'s human action mask over `human_actions()` in its current state.
    fn human_mask(&self, py: Python<'_>, copy: usize) -> PyResult<Vec<bool>> {
        let core = self.core();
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
    Reset(Option<u64>),
    Step(&'a [i64]),
}

impl VecEnv {
    /// The copies (a panic in another call cannot leave them half-stepped in a way that
    /// matters more than the error it raised, so a poisoned lock is taken as it is).
    fn core(&self) -> MutexGuard<'_, Core<'static, TabularGame, Simulated>> {
        self.core.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Resets or steps every copy into the arrays, with the GIL released.
    fn run(&self, py: Python<'_>, call: Call<'_>) -> PyResult<()> {
        let a = &self.arrays;
        let (mut states, mut turns, mut last_human) =
            (a.states.bind(py).readwrite(), a.turns.bind(py).readwrite(), a.last_human.bind(py).readwrite());
        let (mut rewards, mut terminated, mut truncated, mut masks) = (
            a.rewards.bind(py).readwrite(),
            a.terminated.bind(py).readwrite(),
            a.truncated.bind(py).readwrite(),
            a.masks.bind(py).readwrite(),
        );
        let mut beliefs = a.beliefs.as_ref().map(|b| b.bind(py).readwrite());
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
        let mut core = self.core();
        let core = &mut *core;
        calling(|| {
            py.detach(|| match call {
                Call::Step(a) => core.step(a, &mut batch),
                Call::Reset(Some(seed)) => core.reseed(seed, &mut batch),
                Call::Reset(None) => core.reset(&mut batch),
            })
        })?
        .or_raise(py)
    }
}
