//! Exact forward evaluation by branch enumeration.

use nalgebra::DVector;

use crate::belief;
use crate::error::Result;
use crate::game::{ActionPair, Tables};
use crate::solver::Solution;

/// The exact value of a solution's policies, per objective.
///
/// # Example
/// See [`evaluate`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Evaluation {
    /// `E[Σ_t γ^t r_t | θ]` for every objective.
    pub values: DVector<f64>,
    /// `Σ_θ b0(θ)·values[θ]`.
    pub expected: f64,
    /// Branches (full episodes with positive probability) enumerated.
    pub episodes: usize,
}

/// The exact expected return of the solution's robot and human policies.
///
/// For each θ it enumerates every episode: at turn t in state s with belief b it finds
/// the solution's node for `(t, s, b)` by [`Solution::lookup`], plays its robot action,
/// branches over every human action with `π(a_H | θ) > 0` and every next state with
/// `T > 0`, and moves the belief by the belief transition of eq. 2 (unchanged on zero
/// evidence). It sums `P(episode | θ)·Σ_t γ^t r_t`. It does not read the solver's
/// values, so it checks them: the two agree to rounding. Its cost is the number of
/// episodes (`Evaluation::episodes`), exponential in the horizon: it is a check for
/// games small enough to enumerate.
///
/// # Errors
/// [`crate::Error::Unknown`] if a reached `(t, s, b)` has no node in the solution, or its node
/// does not fit the game's action sets (the solution belongs to another game);
/// [`crate::Error::LengthMismatch`] if the number of objectives differs.
///
/// # Example
/// ```
/// use cirl::{domains::CountChefWorld, eval, game::CompiledGame, human::Rationality, solver::ExactSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
/// let sol = ExactSolver::pedagogic(Rationality::boltzmann(2.5).unwrap()).solve(&game).unwrap();
/// let ev = eval::evaluate(game.tables(), &sol).unwrap();
/// assert!((ev.expected - sol.expected_value()).abs() < 1e-9);
/// ```
pub fn evaluate(tables: &Tables, solution: &Solution) -> Result<Evaluation> {
    super::check_objectives(tables, solution)?;
    let nt = tables.num_objectives();
    let mut values = DVector::zeros(nt);
    let mut episodes = 0;
    let b0: Vec<f64> = solution.prior().iter().copied().collect();
    for theta in 0..nt {
        let mut walk = Walk { tables, solution, theta, episodes: 0 };
        values[theta] = walk.value(0, tables.initial_state(), &b0, 1.0, 1.0)?;
        episodes += walk.episodes;
    }
    let expected = solution.prior().dot(&values);
    Ok(Evaluation { values, expected, episodes })
}

struct Walk<'a> {
    tables: &'a Tables,
    solution: &'a Solution,
    theta: usize,
    episodes: usize,
}

impl Walk<'_> {
    /// `P(prefix)·Σ γ^t r` summed over the episodes that extend the prefix.
    fn value(&mut self, t: usize, s: usize, b: &[f64], p_prefix: f64, disc: f64) -> Result<f64> {
        if t >= self.solution.horizon() || self.tables.is_terminal(s) {
            self.episodes += 1;
            return Ok(0.0);
        }
        let node = super::node_at(self.tables, self.solution, t, s, b)?;
        // Continue from the node's own belief: the memo identifies beliefs within 1e-10.
        let b = node.belief.as_slice();
        let r = node.robot_action;
        let nt = b.len();
        let mut total = 0.0;
        let mut post = vec![0.0; nt];
        for h in 0..self.tables.num_human_actions(s) {
            let p_h = node.human_policy[(self.theta, h)];
            if p_h <= 0.0 {
                continue;
            }
            let lik = node.human_policy.column(h);
            belief::transition_into(b, |k| lik[k], &mut post);
            let a = ActionPair { robot: r, human: h };
            let reward = self.tables.reward(s, a)[self.theta];
            let (next, prob) = self.tables.transition(s, a);
            for (&sn, &p_s) in next.iter().zip(prob) {
                let p = p_prefix * p_h * p_s;
                total += p * disc * reward;
                total += self.value(t + 1, sn, &post, p, disc * self.tables.discount())?;
            }
        }
        Ok(total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Error;
    use crate::domains::CountChefWorld;
    use crate::game::CompiledGame;
    use crate::human::Rationality;
    use crate::solver::ExactSolver;

    #[test]
    fn counts_every_episode_and_rejects_foreign_solutions() {
        let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
        let sol = ExactSolver::pedagogic(Rationality::boltzmann(1.0).unwrap()).solve(&game).unwrap();
        let ev = evaluate(game.tables(), &sol).unwrap();
        // A Boltzmann human takes every action with positive probability: 4 objectives ×
        // 4 human actions in the first turn × (4 more, or 1 if ruined).
        assert!(ev.episodes > 4 * 4 && ev.episodes <= 4 * 4 * 4);
        // A solution of another prior does not fit the game's beliefs.
        let other = game.with_prior(vec![0.1, 0.2, 0.3, 0.4]).unwrap();
        let sol2 = ExactSolver::pedagogic(Rationality::boltzmann(1.0).unwrap()).solve(&other).unwrap();
        assert!(evaluate(game.tables(), &sol2).is_ok(), "the solution carries its own prior");
        let small = CompiledGame::new(&CountChefWorld::new(3, 2, vec![vec![1, 0, 0]], 2).unwrap()).unwrap();
        assert!(matches!(evaluate(small.tables(), &sol), Err(Error::LengthMismatch { .. })));
        // Same number of objectives, other action sets: an error, not a panic.
        let chef = CompiledGame::new(&crate::domains::ChefWorld::paper().with_horizon(2).unwrap()).unwrap();
        let chef_sol = ExactSolver::literal(Rationality::rational()).solve(&chef).unwrap();
        let two = CompiledGame::new(&CountChefWorld::new(2, 2, vec![vec![1, 0], vec![0, 1]], 2).unwrap()).unwrap();
        assert!(matches!(evaluate(two.tables(), &chef_sol), Err(Error::Unknown { .. })));
        assert!(matches!(
            crate::eval::rollout(two.tables(), &chef_sol, 0, &mut rand::rng()),
            Err(Error::Unknown { .. })
        ));
    }
}
