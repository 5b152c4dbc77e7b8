//! Episodes of a solved game: seeded Monte Carlo rollouts and the most likely episode.

use nalgebra::DVector;
use rand::Rng;

use crate::belief;
use crate::error::{Error, Result};
use crate::game::{ActionPair, Tables};
use crate::solver::Solution;

/// One turn of an episode.
///
/// # Example
/// See [`rollout`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Step {
    /// The turn, from 0.
    pub turn: usize,
    /// The state at the start of the turn.
    pub state: usize,
    /// The robot's belief at the start of the turn (before the human acts).
    pub belief: DVector<f64>,
    /// The robot's action (index into `A_R(state)`).
    pub robot_action: usize,
    /// The human's action (index into `A_H(state)`).
    pub human_action: usize,
    /// `r(s, a_H, a_R; θ)` for the true θ.
    pub reward: f64,
    /// The state after the turn.
    pub next_state: usize,
}

/// An episode for one true objective.
///
/// # Example
/// See [`rollout`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Trajectory {
    /// The true objective θ.
    pub objective: usize,
    /// The turns played.
    pub steps: Vec<Step>,
    /// The state the episode ended in.
    pub final_state: usize,
    /// The robot's belief at the end (after the last human action).
    pub final_belief: DVector<f64>,
    /// `Σ_t γ^t r_t`.
    pub discounted_return: f64,
    /// The probability of this episode under the policies and T (for
    /// [`most_likely_episode`]; the product of the sampled branches' probabilities for
    /// [`rollout`]).
    pub probability: f64,
}

/// A Monte Carlo episode for the true objective `objective`: the robot plays the
/// solution's action at each node, the human samples `a_H ~ π(· | θ)`, nature samples
/// `s' ~ T`, and the belief moves by eq. 2 (unchanged on zero evidence). The same `rng`
/// state gives the same episode, bit for bit.
///
/// # Errors
/// [`Error::Unknown`] if `objective` is not an objective index, or if a reached node is
/// not in the solution or does not fit the game (a solution of another game);
/// [`Error::LengthMismatch`] if the number of objectives differs.
///
/// # Example
/// ```
/// use rand::{SeedableRng, rngs::StdRng};
/// use cirl::{domains::CountChefWorld, eval, game::CompiledGame, human::Rationality, solver::ExactSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
/// let sol = ExactSolver::pedagogic(Rationality::rational()).solve(&game).unwrap();
/// let a = eval::rollout(game.tables(), &sol, 2, &mut StdRng::seed_from_u64(7)).unwrap();
/// let b = eval::rollout(game.tables(), &sol, 2, &mut StdRng::seed_from_u64(7)).unwrap();
/// assert_eq!(a, b);
/// assert_eq!(a.discounted_return, 1.0); // the rational team always succeeds
/// ```
pub fn rollout<R: Rng + ?Sized>(
    tables: &Tables,
    solution: &Solution,
    objective: usize,
    rng: &mut R,
) -> Result<Trajectory> {
    play(tables, solution, objective, |weights| crate::prob::sample(weights.len(), |i| weights[i], rng))
}

/// The most likely episode for `objective`: at each turn the human action with the
/// largest `π(a_H | θ)` and the most likely next state (the first in order on ties).
///
/// # Errors
/// As [`rollout`].
///
/// # Example
/// ```
/// use cirl::{domains::CountChefWorld, eval, game::CompiledGame, human::Rationality, solver::ExactSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
/// let sol = ExactSolver::pedagogic(Rationality::boltzmann(5.0).unwrap()).solve(&game).unwrap();
/// let ep = eval::most_likely_episode(game.tables(), &sol, 0).unwrap();
/// assert_eq!(ep.steps.len(), 2);
/// assert!(ep.probability > 0.5);
/// ```
pub fn most_likely_episode(tables: &Tables, solution: &Solution, objective: usize) -> Result<Trajectory> {
    play(tables, solution, objective, |weights| {
        let mut best = 0;
        for (i, w) in weights.iter().enumerate() {
            if *w > weights[best] {
                best = i;
            }
        }
        best
    })
}

fn play(
    tables: &Tables,
    solution: &Solution,
    theta: usize,
    mut pick: impl FnMut(&[f64]) -> usize,
) -> Result<Trajectory> {
    let nt = tables.num_objectives();
    if theta >= nt {
        return Err(Error::Unknown { what: "objective index", label: theta.to_string() });
    }
    super::check_objectives(tables, solution)?;
    let mut s = tables.initial_state();
    let mut b: Vec<f64> = solution.prior().iter().copied().collect();
    let mut steps = Vec::new();
    let mut ret = 0.0;
    let mut disc = 1.0;
    let mut probability = 1.0;
    for t in 0..solution.horizon() {
        if tables.is_terminal(s) {
            break;
        }
        let node = super::node_at(tables, solution, t, s, &b)?;
        b = node.belief.iter().copied().collect();
        let r = node.robot_action;
        let pi: Vec<f64> = node.human_policy.row(theta).iter().copied().collect();
        let h = pick(&pi);
        let a = ActionPair { robot: r, human: h };
        let (next, prob) = tables.transition(s, a);
        let k = pick(prob);
        let reward = tables.reward(s, a)[theta];
        ret += disc * reward;
        disc *= tables.discount();
        probability *= pi[h] * prob[k];
        steps.push(Step {
            turn: t,
            state: s,
            belief: node.belief.clone(),
            robot_action: r,
            human_action: h,
            reward,
            next_state: next[k],
        });
        let lik = node.human_policy.column(h);
        let mut post = vec![0.0; nt];
        belief::transition_into(&b, |j| lik[j], &mut post);
        b = post;
        s = next[k];
    }
    Ok(Trajectory {
        objective: theta,
        steps,
        final_state: s,
        final_belief: DVector::from_vec(b),
        discounted_return: ret,
        probability,
    })
}
