//! `cirl.equilibria`: the pedagogic human's equilibria at the root of a game, as the
//! crate's `ExactSolver::root_equilibria` lists them.

use cirl::game::RobotActionId;
use cirl::pedagogic::Enumeration;
use cirl::solver::ExactSolver;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, ToPyArray};
use pyo3::prelude::*;

use crate::errors::OrRaise;
use crate::game::Game;
use crate::solve::{Human, kwargs, result};

/// The equilibria of eq. 4 at the root of `game` (turn 0, the initial state, the prior)
/// for the pedagogic `human` (`Human.pedagogic(β)`): one `results.RootEquilibria` per robot
/// action of the initial state, in the game's order, each listing the distinct fixed
/// points reached from the literal and uniform starts, every deterministic signalling
/// convention (when there are at most `max_conventions`) and `random_starts` random starts
/// seeded `seed`, with their value, informativeness and the starts that reach them.
/// Runs that agree within `tolerance` reach the same equilibrium.
///
/// Raises `UnsupportedError` for the literal human (her policy is not a fixed point),
/// `ParameterError` for an option out of range, `BudgetExceededError` past the game's
/// budgets.
#[pyfunction]
#[pyo3(signature = (game, human, *, random_starts=16, seed=0, max_conventions=256, tolerance=1e-6))]
pub fn equilibria(
    py: Python<'_>,
    game: Py<Game>,
    human: &Human,
    random_starts: usize,
    seed: u64,
    max_conventions: usize,
    tolerance: f64,
) -> PyResult<Vec<Py<PyAny>>> {
    let enumeration = Enumeration::default()
        .with_random_starts(random_starts)
        .and_then(|e| e.with_max_conventions(max_conventions))
        .and_then(|e| e.with_seed(seed).with_tolerance(tolerance))
        .or_raise(py)?;
    let solver = ExactSolver::new(human.model(py)?);
    let g = game.get();
    let found = py.detach(|| solver.root_equilibria(&g.compiled, &enumeration)).or_raise(py)?;
    let s0 = g.compiled.tables().initial_state();
    let starts = |v: &[cirl::pedagogic::Start]| v.iter().map(ToString::to_string).collect::<Vec<_>>();
    let mut out = Vec::with_capacity(found.len());
    for (r, at) in found.iter().enumerate() {
        let mut equilibria = Vec::with_capacity(at.equilibria.len());
        for e in &at.equilibria {
            let kw = kwargs!(py, {
                expected: e.expected,
                values: e.value.as_slice().to_pyarray(py),
                information: e.information,
                entropy: e.entropy,
                signalling: e.signalling.to_string(),
                starts: starts(&e.starts),
                residual: e.residual,
                policy: Array2::from_shape_fn(e.policy.shape(), |ij| e.policy[ij]).into_pyarray(py),
            });
            equilibria.push(result(py, "Equilibrium", kw)?);
        }
        let kw = kwargs!(py, {
            robot_action: g.robot_obj(py, s0, RobotActionId::new(r))?,
            equilibria,
            nonconverged: starts(&at.nonconverged),
            runs: at.runs,
            iterations: at.iterations,
        });
        out.push(result(py, "RootEquilibria", kw)?);
    }
    Ok(out)
}
