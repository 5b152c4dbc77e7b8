//! The closed-loop Monte Carlo estimate of a robot's value, with its standard error.

use super::closed_loop;
use super::humans::SimulatedHuman;
use crate::error::{Error, Result, check_param};
use crate::game::{CirlGame, CompiledGame, Episode, ObjectiveId, Views};
use crate::robot::Robot;

/// A Monte Carlo estimate of a robot's value from closed-loop episodes.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Estimate {
    /// The mean discounted return over the episodes: an unbiased estimate of
    /// `Σ_θ b0(θ)·E[Σ_t γ^t r_t | θ]` for the robot as deployed against the human.
    pub mean: f64,
    /// Its standard error, `sd / √n` (`None` below 2 episodes).
    pub std_error: Option<f64>,
    /// Episodes run.
    pub episodes: usize,
    /// The mean return per true objective (`None` for an objective never drawn).
    pub by_objective: Vec<Option<f64>>,
}

/// The value of `robot` against `human` estimated from `episodes` closed-loop episodes
/// ([`closed_loop`]): each draws the true objective from the game's prior, resets both,
/// and plays to the horizon (or `max_turns`).
///
/// Unlike a planner's own estimate of its root value (such as
/// [`Search::value`](crate::solver::Search::value), which mixes the search's exploration
/// and its rollout policy into the mean), this is the value of what the robot actually
/// does: an unbiased estimate, whose standard error is honest. For a robot whose actions
/// depend only on what it has observed (such as a seeded
/// [`PomcpRobot`](crate::solver::PomcpRobot)), [`evaluate_robot`](super::evaluate_robot)
/// computes the same value exactly on games small enough to enumerate.
///
/// # Errors
/// [`Error::InvalidParameter`] for 0 episodes; [`Error::BudgetExceeded`] if `episodes`
/// times the number of turns passes the game's work budget (checked first); the errors
/// of [`closed_loop`].
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{estimate, evaluate, humans, seeded};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let sol = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
/// let mut human = humans::Literal::rule(beta);
/// let e = estimate(&game, &mut BeliefRobot::new(&sol), &mut human, 4000, None, &mut seeded(3))?;
/// let exact = evaluate(&game, &sol)?.expected;
/// assert!((e.mean - exact).abs() < 4.0 * e.std_error.unwrap());
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn estimate<G, R>(
    game: &CompiledGame<G>,
    robot: &mut dyn Robot,
    human: &mut dyn SimulatedHuman<G>,
    episodes: usize,
    max_turns: Option<usize>,
    rng: &mut R,
) -> Result<Estimate>
where
    G: CirlGame,
    R: rand::Rng + ?Sized,
{
    estimate_observed(game, robot, human, episodes, max_turns, rng, &mut |_, _| {})
}

/// [`estimate`], handing every episode (its index and the typed episode) to `on_episode`
/// as it ends: the same episodes and the same estimate for the same `rng` state.
///
/// # Errors
/// As [`estimate`].
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{estimate, estimate_observed, humans, seeded};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// let mut human = humans::Literal::rule(Rational);
/// let mut returns = Vec::new();
/// let e = estimate_observed(&game, &mut BeliefRobot::new(&sol), &mut human, 50, None, &mut seeded(1), &mut |_, ep| {
///     returns.push(ep.discounted_return)
/// })?;
/// assert_eq!(returns.len(), 50);
/// assert_eq!(e, estimate(&game, &mut BeliefRobot::new(&sol), &mut human, 50, None, &mut seeded(1))?);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn estimate_observed<G, R>(
    game: &CompiledGame<G>,
    robot: &mut dyn Robot,
    human: &mut dyn SimulatedHuman<G>,
    episodes: usize,
    max_turns: Option<usize>,
    rng: &mut R,
    on_episode: &mut dyn FnMut(usize, &Episode<G>),
) -> Result<Estimate>
where
    G: CirlGame,
    R: rand::Rng + ?Sized,
{
    check_param(episodes != 0, "episodes", 0.0, "at least 1 episode")?;
    let tables = game.tables();
    let turns = tables.horizon().or(max_turns).ok_or(Error::MissingHorizon { discount: tables.discount() })?;
    game.limits().check_work("turns of the closed-loop episodes", episodes as f64 * turns as f64)?;
    let prior = tables.prior().clone();
    let nt = prior.len();
    let (mut sum, mut sumsq) = (0.0, 0.0);
    let mut per: Vec<(usize, f64)> = vec![(0, 0.0); nt];
    for i in 0..episodes {
        let theta = crate::prob::sample(nt, |i| prior[i], rng);
        let objective = game.objective(ObjectiveId::new(theta))?;
        let ep = closed_loop(game, robot, human, objective, max_turns, rng)?;
        on_episode(i, &ep);
        let g = ep.discounted_return;
        sum += g;
        sumsq += g * g;
        per[theta].0 += 1;
        per[theta].1 += g;
    }
    let n = episodes as f64;
    let mean = super::check_return("the closed-loop mean return", sum / n)?;
    let std_error = (episodes >= 2)
        .then(|| (((sumsq - n * mean * mean) / (n - 1.0)).max(0.0) / n).sqrt())
        .filter(|e| e.is_finite());
    let by_objective = per.iter().map(|&(k, s)| (k > 0).then(|| s / k as f64)).collect();
    Ok(Estimate { mean, std_error, episodes, by_objective })
}
