//! `cirl.fit_beta`: the maximum-likelihood β of the literal Boltzmann human from logged
//! play, as the crate's `human::fit_beta` computes it.

use cirl::game::{HumanActionId, RobotActionId, Views};
use cirl::human::{FitOptions, LoggedEpisode, LoggedStep};
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::prelude::*;

use crate::errors::OrRaise;
use crate::game::Game;
use crate::solve::{kwargs, result};

/// The index of the action labelled `obj` among `n` actions, whose labels `label(i)` gives.
fn action_id(
    py: Python<'_>,
    what: &str,
    n: usize,
    label: impl Fn(usize) -> PyResult<Py<PyAny>>,
    obj: &Bound<'_, PyAny>,
) -> PyResult<usize> {
    for i in 0..n {
        if label(i)?.bind(py).eq(obj)? {
            return Ok(i);
        }
    }
    let e = cirl::Error::Unknown { what: "action of the logged step", label: format!("{what} {obj}") };
    Err(crate::errors::cirl_error(py, e))
}

/// A logged step's turn: a count from 0, so an int that is negative or too large
/// (Python's or numpy's) is `InvalidInputError`, not Python's `OverflowError`.
fn turn_of(py: Python<'_>, turn: &Bound<'_, PyAny>) -> PyResult<usize> {
    turn.extract::<usize>().map_err(|e| {
        if !e.is_instance_of::<pyo3::exceptions::PyOverflowError>(py) {
            return e;
        }
        let e = cirl::Error::Unknown { what: "turn of the logged step (a count from 0)", label: turn.to_string() };
        crate::errors::cirl_error(py, e)
    })
}

/// The maximum-likelihood β of the time-indexed literal Boltzmann human
/// (`Human.literal(β)`) from logged play, with its 95 % likelihood-ratio interval:
/// `results.BetaFit`. `episodes` is a list of `results.Episode` (what `Solution.simulate`
/// and `closed_loop` give) or of `(objective, steps)` pairs, `steps` a list of `(turn,
/// state, robot_action, human_action)` in the game's labels; an objective of `None` is
/// unknown and marginalized under the game's prior. `docs/fit.md` has the formulas.
///
/// Raises `GameError` for no steps, `InvalidInputError` for a label the game does not
/// have or a turn that is negative or past the horizon, `BudgetExceededError` past the game's budgets.
#[pyfunction]
pub fn fit_beta(py: Python<'_>, game: Py<Game>, episodes: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let g = game.get();
    let c = &g.compiled;
    let mut logged = Vec::new();
    for item in episodes.try_iter()? {
        let item = item?;
        let (objective, steps) = match item.getattr("steps") {
            Ok(steps) => (item.getattr("objective")?, steps),
            Err(_) => item.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()?,
        };
        let objective = match objective.is_none() {
            true => None,
            false => Some(c.objective(g.objective_id(py, &objective)?).or_raise(py)?.clone()),
        };
        let mut out = Vec::new();
        for step in steps.try_iter()? {
            let step = step?;
            let (turn, state, robot, human) = match step.getattr("turn") {
                Ok(turn) => {
                    (turn, step.getattr("state")?, step.getattr("robot_action")?, step.getattr("human_action")?)
                }
                Err(_) => step.extract()?,
            };
            let s = g.state_id(py, &state)?;
            let nr = c.robot_actions(s).or_raise(py)?.len();
            let nh = c.human_actions(s).or_raise(py)?.len();
            let r = action_id(py, "robot", nr, |i| g.robot_obj(py, s, RobotActionId::new(i)), &robot)?;
            let h = action_id(py, "human", nh, |i| g.human_obj(py, s, HumanActionId::new(i)), &human)?;
            out.push(LoggedStep::new(
                turn_of(py, &turn)?,
                c.state(s).or_raise(py)?.clone(),
                c.robot_action(s, RobotActionId::new(r)).or_raise(py)?.clone(),
                c.human_action(s, HumanActionId::new(h)).or_raise(py)?.clone(),
            ));
        }
        logged.push(LoggedEpisode::new(objective, out));
    }
    let fit = py.detach(|| cirl::human::fit_beta(c, &logged, &FitOptions::default())).or_raise(py)?;
    let profile = Array2::from_shape_fn((fit.profile.len(), 2), |(i, j)| [fit.profile[i].0, fit.profile[i].1][j]);
    let kw = kwargs!(py, { beta: fit.beta, lower: fit.lower, upper: fit.upper, log_likelihood: fit.log_likelihood,
        uniform_log_likelihood: fit.uniform_log_likelihood, rational_log_likelihood: fit.rational_log_likelihood,
        steps: fit.steps, episodes: fit.episodes, evaluations: fit.evaluations, profile: profile.into_pyarray(py) });
    result(py, "BetaFit", kw)
}
