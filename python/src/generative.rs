//! `cirl.GenerativeGame`: a game of Python functions read on demand by POMCP (the crate's
//! `GenerativeGame` and `Pomcp::search` on a `GenerativeGame`), for games too large to compile.

use cirl::eval::{self, humans};
use cirl::game::{CirlGame, EpisodeStep, GenerativeGame as Lazy, Model, Views};
use cirl::human::LiteralModel;
use cirl::solver::Run;
use cirl::solver::{Budget, Pomcp, PomcpRobot, Rollout};
use pyo3::prelude::*;

use crate::errors::{OrRaise, cirl_error, parameter};
use crate::game::{Callables, Key, calling, or_stash};
use crate::solve::{Human, episode_result, kwargs, result};

/// A CIRL game of Python functions, read only as far as searches need it.
///
/// The arguments are those of `Game.from_callables`. Nothing is called up front but `hash`
/// and `is_terminal` on the initial state: `human_actions(s)` and `robot_actions(s)` are
/// called when a search first stands on `s`, `reward` (for every objective) and
/// `transition` when a simulation first plays an action pair there, and `is_terminal` on
/// each new successor. What was read is kept for later searches.
/// `num_states`, `num_expanded` and `num_pairs_read` count it.
///
/// An exception raised by a callable propagates unchanged from the search that called it.
#[pyclass(module = "cirl._cirl")]
pub struct GenerativeGame {
    lazy: Lazy<Callables>,
}

#[pymethods]
impl GenerativeGame {
    #[new]
    #[pyo3(signature = (initial_state, objectives, prior, human_actions, robot_actions, transition, reward,
                        discount = 1.0, horizon = None, is_terminal = None))]
    fn new(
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
        Ok(Self { lazy: calling(|| Lazy::new(game))?.or_raise(py)? })
    }

    /// POMCP from `state` (default: the initial state) at `turn` with `belief` (default:
    /// the prior): `Pomcp::search` on the `GenerativeGame`, the search the compiled game would run,
    /// with a simulated `human` (pedagogic, Boltzmann or rational), `rollout` `"uniform"`
    /// or `"none"`, and no literal prior; `simulations` is 100 000 by default, as for
    /// `cirl.solve`. Returns `results.Search`.
    ///
    /// Raises `UnsupportedError` for a literal human, `ParameterError` for another rollout
    /// or a bad setting, `InvalidInputError` for a bad root or belief, `GameError` for what
    /// a callable returns, `BudgetExceededError` past the crate's limits.
    #[pyo3(signature = (human, simulations = 100_000, seed = 0, *, state = None, turn = 0, belief = None,
                        rollout = "uniform", max_depth = None))]
    fn search(
        &mut self,
        py: Python<'_>,
        human: &Human,
        simulations: u64,
        seed: u64,
        state: Option<Py<PyAny>>,
        turn: usize,
        belief: Option<Vec<f64>>,
        rollout: &str,
        max_depth: Option<usize>,
    ) -> PyResult<Py<PyAny>> {
        let planner = planner(py, human, simulations, seed, rollout, max_depth)?;
        let b = match belief {
            Some(b) => cirl::belief::Belief::new(b).or_raise(py)?,
            None => self.lazy.prior().clone(),
        };
        let lazy = &mut self.lazy;
        let (root, found) = calling(|| {
            let root = match &state {
                Some(obj) => Key::new(obj.bind(py).clone()),
                None => lazy.game().initial_state(),
            };
            let found = lazy.discover(&root).and_then(|s| {
                py.detach(|| planner.search(&mut *lazy, turn, s, &b, Run::default())).map(|found| (s, found))
            });
            (root, found)
        })?;
        let (s, search) = found.or_raise(py)?;
        let actions = self.lazy.robot_actions(s).or_raise(py)?;
        let robot_action = self.lazy.robot_action(s, search.robot_action).or_raise(py)?.obj.clone_ref(py);
        let kw = kwargs!(py, { turn, state: root.obj.clone_ref(py), robot_action, value: search.value,
            std_error: search.std_error, robot_actions: actions.iter().map(|a| a.obj.clone_ref(py)).collect::<Vec<_>>(),
            visits: search.actions.iter().map(|a| a.visits).collect::<Vec<_>>(),
            means: search.actions.iter().map(|a| a.mean.unwrap_or(f64::NAN)).collect::<Vec<_>>(),
            simulations: search.simulations, tree_nodes: search.tree_nodes });
        result(py, "Search", kw)
    }

    /// A closed-loop episode (`cirl::eval::closed_loop` of a `PomcpRobot` against
    /// `humans::FromFn` on the `GenerativeGame`): a robot that runs
    /// `search` from each state it reaches (seeded `seed + turn`, `simulations` each) and
    /// updates its belief by eq. 2 on the search's simulated-human frequencies, against a
    /// simulated human who knows `objective` and answers from
    /// `policy(turn, state, robot_action, objective, human_actions)`, a sequence of
    /// probabilities over `human_actions`. Her answers and nature's draws come from `seed`.
    /// The episode ends at a terminal state or the horizon; a game without a horizon needs
    /// `max_turns`. Returns `results.Episode`.
    ///
    /// Raises the errors of `search`; `InvalidInputError` for an objective not in the game;
    /// `GameError` for a policy that is not a distribution over `human_actions`; an
    /// exception from `policy` itself propagates unchanged.
    #[pyo3(signature = (human, policy, objective, simulations = 2000, seed = 0, *, rollout = "uniform",
                        max_turns = None))]
    fn closed_loop(
        &mut self,
        py: Python<'_>,
        human: &Human,
        policy: Py<PyAny>,
        objective: Py<PyAny>,
        simulations: u64,
        seed: u64,
        rollout: &str,
        max_turns: Option<usize>,
    ) -> PyResult<Py<PyAny>> {
        let planner = planner(py, human, simulations, seed, rollout, None)?;
        let theta = calling(|| Key::new(objective.bind(py).clone()))?;
        let answer = |t: usize, s: &Key, r: &Key, o: &Key, actions: &[Key]| -> Vec<f64> {
            Python::attach(|py| {
                let list = actions.iter().map(|a| a.obj.clone_ref(py)).collect::<Vec<_>>();
                let args = (t, s.obj.bind(py), r.obj.bind(py), o.obj.bind(py), list);
                or_stash(policy.bind(py).call1(args).and_then(|v| v.extract()))
            })
        };
        let lazy = &mut self.lazy;
        let (mut robot, mut simulated) = (PomcpRobot::new(planner, seed), humans::FromFn::new(answer));
        let found = calling(|| {
            py.detach(|| {
                eval::closed_loop(lazy, &mut robot, &mut simulated, &theta, max_turns, &mut eval::seeded(seed))
            })
        })?;
        let ep = found.or_raise(py)?;
        let labels = |st: &EpisodeStep<Callables>| -> PyResult<[Py<PyAny>; 4]> {
            let [a, b, c, d] = [&st.state, &st.robot_action, &st.human_action, &st.next_state];
            Ok([a, b, c, d].map(|k| k.obj.clone_ref(py)))
        };
        episode_result(py, &ep, labels, (ep.objective.obj.clone_ref(py), ep.final_state.obj.clone_ref(py)))
    }

    /// The number of states discovered so far.
    #[getter]
    fn num_states(&self) -> usize {
        self.lazy.num_states()
    }

    /// The number of states whose actions have been read.
    #[getter]
    fn num_expanded(&self) -> usize {
        self.lazy.num_expanded()
    }

    /// The number of (state, robot action, human action) pairs whose rewards and
    /// transition have been read.
    #[getter]
    fn num_pairs_read(&self) -> usize {
        self.lazy.num_pairs_read()
    }

    /// The objectives, as given.
    #[getter]
    fn objectives(&self, py: Python<'_>) -> Vec<Py<PyAny>> {
        self.lazy.objectives().iter().map(|o| o.obj.clone_ref(py)).collect()
    }

    /// The prior over the objectives.
    #[getter]
    fn prior(&self) -> Vec<f64> {
        self.lazy.prior().as_slice().to_vec()
    }

    fn __repr__(&self) -> String {
        let (states, expanded, pairs) = (self.num_states(), self.num_expanded(), self.num_pairs_read());
        format!("GenerativeGame(states={states}, expanded={expanded}, pairs_read={pairs})")
    }
}

/// The planner of a generative search: the simulated `human`, `rollout` `"uniform"` or
/// `"none"`, no literal prior.
fn planner(
    py: Python<'_>,
    human: &Human,
    simulations: u64,
    seed: u64,
    rollout: &str,
    max_depth: Option<usize>,
) -> PyResult<Pomcp> {
    let rollout = match rollout {
        "uniform" => Rollout::Uniform,
        "none" => Rollout::None,
        other => {
            return Err(parameter(py, format!("rollout {other:?}: a generative search takes \"uniform\" or \"none\"")));
        }
    };
    let planner = Pomcp::new(human.planner_model(py)?)
        .with_rollout(rollout)
        .with_literal_prior(0.0)
        .or_raise(py)?
        .with_budget(Budget::Simulations(simulations))
        .or_raise(py)?
        .with_seed(seed);
    let planner = if let Some(d) = max_depth { planner.with_max_depth(d).or_raise(py)? } else { planner };
    // The crate would search a literal human on the subgame below each root, compiled
    // whole; a generative game is for games too large for that. (A team-optimal literal
    // model is the crate's own refusal, in the search.)
    if planner.needs_literal() && matches!(planner.human().literal_model(), LiteralModel::TimeIndexed) {
        let reason = format!(
            "the literal human reads Q_lit, which depends on every state below the root; use a Boltzmann or rational \
             human, or compile the game from the state (Game.from_callables with turn=) (this search's human: {:?})",
            human.kind()
        );
        let what = "a generative POMCP search that needs the literal human's table";
        return Err(cirl_error(py, cirl::Error::Unsupported { what, reason }));
    }
    Ok(planner)
}
