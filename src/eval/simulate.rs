//! Episodes of a policy with the human it assumes: seeded Monte Carlo rollouts and the
//! most likely episode.

use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, Episode, HumanActionId, ObjectiveId, Step, Trajectory};
use crate::robot::{self, Policy};

/// A Monte Carlo episode for the true objective `objective`: the robot plays the policy's
/// decision at each turn, the human samples `a_H ~ π(· | θ)` from the human policy the
/// decision assumes, nature samples `s' ~ T`, and the belief moves by eq. 2 (unchanged on
/// zero evidence). The same `rng` state gives the same episode, bit for bit.
///
/// # Errors
/// [`Error::Unknown`] if `objective` is not an objective of the game;
/// [`Error::WrongGame`] if the policy belongs to another game;
/// [`Error::MissingHorizon`] if neither has a horizon; the policy's errors;
/// [`Error::BudgetExceeded`] past the game's work budget (one step per turn) or memory
/// budget (the episode's steps), see [`crate::limits`]; [`Error::NonFinite`] if the
/// return overflows.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{rollout, seeded};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// let a = rollout(&game, &sol, &vec![2, 1, 1], &mut seeded(7))?;
/// let b = rollout(&game, &sol, &vec![2, 1, 1], &mut seeded(7))?;
/// assert_eq!(a, b);
/// assert_eq!(a.discounted_return, 1.0); // the rational team always succeeds
/// assert_eq!(a.final_state, CountState::Counts(vec![2, 1, 1]));
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn rollout<G, P, R>(game: &CompiledGame<G>, policy: &P, objective: &G::Objective, rng: &mut R) -> Result<Episode<G>>
where
    G: CirlGame,
    P: Policy + ?Sized,
    R: rand::Rng + ?Sized,
{
    let theta = crate::game::require_objective(game, objective)?;
    let traj = play(game, policy, theta, |w| crate::prob::sample(w.len(), |i| w[i], rng))?;
    game.episode(&traj)
}

/// The most likely episode for `objective`: at each turn the human action with the
/// largest `π(a_H | θ)` and the most likely next state (the first in order on ties).
///
/// # Errors
/// As [`rollout`].
///
/// # Example
/// The paper's Figure 1 scenario: the robot believes salad (0.8), the human wants soup.
/// ```
/// use cirl::prelude::*;
/// let world = ChefWorld::paper().with_prior(vec![0.2, 0.8])?;
/// let game = CompiledGame::new(&world)?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default())?;
/// let ep = most_likely_episode(&game, &sol, &Recipe::soup())?;
/// assert_eq!(ep.steps.len(), 4);
/// assert_eq!(ep.final_state, Recipe::soup().target()); // soup is served
/// let p_soup = ep.belief_in_truth();
/// assert!(p_soup[0] < 0.3 && p_soup[4] > 0.95); // the pragmatic robot corrects its prior
/// println!("{ep}");
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn most_likely_episode<G, P>(game: &CompiledGame<G>, policy: &P, objective: &G::Objective) -> Result<Episode<G>>
where
    G: CirlGame,
    P: Policy + ?Sized,
{
    let theta = crate::game::require_objective(game, objective)?;
    // The first of the most likely choices.
    let traj = play(game, policy, theta, |w| crate::prob::first_max(w.iter().copied()))?;
    game.episode(&traj)
}

/// One episode of the policy with its assumed human; `pick` chooses among weighted
/// alternatives (the human's actions, then nature's next states).
fn play<G: CirlGame, P: Policy + ?Sized>(
    game: &CompiledGame<G>,
    policy: &P,
    theta: ObjectiveId,
    mut pick: impl FnMut(&[f64]) -> usize,
) -> Result<Trajectory> {
    game.check("policy", policy.tables())?;
    let tables = policy.tables();
    let horizon = policy.horizon().or(tables.horizon()).ok_or(Error::MissingHorizon { discount: tables.discount() })?;
    let th = theta.index();
    let mut s = tables.initial_state();
    let mut b = policy.prior().clone();
    let mut steps = Vec::new();
    let (mut ret, mut disc, mut probability) = (0.0, 1.0, 1.0);
    let mut meter = super::EpisodeMeter::with_limits(game.limits(), tables.num_objectives() * 8);
    for t in 0..horizon {
        if tables.terminal_at(s.index()) {
            break;
        }
        meter.turn(&mut steps)?;
        let d = policy.decide(t, s, &b)?;
        robot::check_decision(tables, s, &d)?;
        let pi: Vec<f64> = d.human_policy.column(th).iter().copied().collect();
        let h = pick(&pi);
        let (r, si) = (d.robot_action.index(), s.index());
        let (next, prob) = tables.trans(si, r, h);
        let k = pick(prob);
        let reward = tables.reward_at(si, r, h, th);
        ret += disc * reward;
        disc *= tables.discount();
        probability *= pi[h] * prob[k];
        steps.push(Step {
            turn: t,
            state: s,
            belief: d.belief.clone(),
            robot_action: d.robot_action,
            human_action: HumanActionId::new(h),
            reward,
            next_state: next[k],
        });
        b = robot::online::observe(&d.belief, &d.human_policy, HumanActionId::new(h))?;
        s = next[k];
    }
    Ok(Trajectory {
        objective: theta,
        steps,
        final_state: s,
        final_belief: b,
        discounted_return: super::check_return("an episode's discounted return", ret)?,
        probability,
        fingerprint: tables.fingerprint(),
    })
}
