//! `cirl.GenerativeGame`: a game of Python functions read on demand by POMCP (the crate's
//! `GenerativeGame` and `Pomcp::search_generative`), for games too large to compile.

use cirl::game::{CirlGame, GenerativeGame as Lazy, StateId};
use cirl::nalgebra::DVector;
use cirl::solver::{Budget, Pomcp, Rollout};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{OrRaise, parameter};
use crate::game::{Callables, Key, take_pending};
use crate::solve::{Human, result};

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
    #[allow(clippy::too_many_arguments)]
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
            initial: initial_state,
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
        take_pending();
        let lazy = Lazy::new(game);
        if let Some(e) = take_pending() {
            return Err(e);
        }
        Ok(Self { lazy: lazy.or_raise(py)? })
    }

    /// POMCP from `state` (default: the initial state) at `turn` with `belief` (default:
    /// the prior): `Pomcp::search_generative`, the search the compiled game would run,
    /// with a simulated `human` (pedagogic, Boltzmann or rational), `rollout` `"uniform"`
    /// or `"none"`, and no literal prior. Returns `results.Search`.
    ///
    /// Raises `UnsupportedError` for a literal human, `ParameterError` for another rollout
    /// or a bad setting, `InvalidInputError` for a bad root or belief, `GameError` for what
    /// a callable returns, `BudgetExceededError` past the crate's limits.
    #[pyo3(signature = (human, simulations = 20000, seed = 0, *, state = None, turn = 0, belief = None,
                        rollout = "uniform", max_depth = None))]
    #[allow(clippy::too_many_arguments)]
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
        let rollout = match rollout {
            "uniform" => Rollout::Uniform,
            "none" => Rollout::None,
            other => {
                return Err(parameter(
                    py,
                    format!("rollout {other:?}: a generative search takes \"uniform\" or \"none\""),
                ));
            }
        };
        let mut planner = Pomcp::new(human.model(py)?)
            .with_rollout(rollout)
            .with_literal_prior(0.0)
            .or_raise(py)?
            .with_budget(Budget::Simulations(simulations))
            .or_raise(py)?
            .with_seed(seed);
        if let Some(d) = max_depth {
            planner = planner.with_max_depth(d).or_raise(py)?;
        }
        take_pending();
        let root = match &state {
            Some(obj) => Key::new(obj.bind(py).clone()),
            None => self.lazy.game().initial_state(),
        };
        let b = DVector::from_vec(belief.unwrap_or_else(|| self.lazy.prior().as_slice().to_vec()));
        let lazy = &mut self.lazy;
        let found = py.detach(|| planner.search_generative(lazy, turn, &root, &b));
        if let Some(e) = take_pending() {
            return Err(e);
        }
        let search = found.or_raise(py)?;
        let s = self.lazy.state_id(&root).unwrap_or(StateId::new(0));
        let actions = self.lazy.robot_actions(s).or_raise(py)?;
        let kw = PyDict::new(py);
        kw.set_item("turn", turn)?;
        kw.set_item("state", root.obj.clone_ref(py))?;
        kw.set_item("robot_action", self.lazy.robot_action(s, search.robot_action).or_raise(py)?.obj.clone_ref(py))?;
        kw.set_item("value", search.value)?;
        kw.set_item("std_error", search.std_error)?;
        kw.set_item("robot_actions", actions.iter().map(|a| a.obj.clone_ref(py)).collect::<Vec<_>>())?;
        kw.set_item("visits", search.actions.iter().map(|a| a.visits).collect::<Vec<_>>())?;
        kw.set_item("means", search.actions.iter().map(|a| a.mean.unwrap_or(f64::NAN)).collect::<Vec<_>>())?;
        kw.set_item("simulations", search.simulations)?;
        kw.set_item("tree_nodes", search.tree_nodes)?;
        result(py, "Search", &kw)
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
        format!(
            "GenerativeGame(states={}, expanded={}, pairs_read={})",
            self.lazy.num_states(),
            self.lazy.num_expanded(),
            self.lazy.num_pairs_read()
        )
    }
}
