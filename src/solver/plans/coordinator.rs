//! The coordinator-POMDP baseline (Hadfield-Menell et al. 2016) for the rational human.

use super::{Kept, Plan, PlanSolution, Pruning, backward, check_budget, combinations};
use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, Tables};
use crate::human::Rationality;

/// The coordinator POMDP of Hadfield-Menell et al. (2016), solved by the same exact value
/// iteration as [`super::PlanSolver`].
///
/// A coordinator who does not know θ picks, each turn, a decision rule `δ_H: Θ → A_H` for
/// the human and an action `a_R` for the robot: |A_H|^|Θ|·|A_R| actions. A plan is such an
/// action with a continuation per observation `(a_H, s')`, and
///
/// ```text
/// α(θ) = r(s, δ_H(θ), a_R; θ) + γ·Σ_s' T(s' | s, δ_H(θ), a_R)·α_σ(δ_H(θ), s')(θ)
/// ```
///
/// For the rational human this gives the same value as the generalized update (the
/// coordinator's best `δ_H` is the human's best response, θ by θ); it is here as the
/// baseline whose action space grows exponentially in |Θ|. The plans it returns carry the
/// rule `δ_H` as a 0/1 policy.
///
/// # Errors
/// [`Error::Unsupported`] for a Boltzmann rationality (the coordinator's human is
/// rational by construction); [`Error::MissingHorizon`] without a horizon;
/// [`Error::BudgetExceeded`] if one `(t, s)` would generate more than the budget of
/// candidate plans (default 10^7).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{CoordinatorSolver, PlanSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let coord = CoordinatorSolver::new(Rationality::rational())?.solve(&game)?;
/// let plans = PlanSolver::pedagogic(Rationality::rational()).solve(&game)?;
/// assert_eq!(coord.expected_value(), plans.expected_value());
/// assert!(CoordinatorSolver::new(Rationality::boltzmann(5.0)?).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatorSolver {
    pruning: Pruning,
    budget: u64,
}

impl CoordinatorSolver {
    /// The baseline for a human of the given rationality, which must be rational.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for β < ∞.
    ///
    /// # Example
    /// See [`CoordinatorSolver`].
    pub fn new(rationality: Rationality) -> Result<Self> {
        if !rationality.is_rational() {
            return Err(Error::Unsupported {
                what: "the coordinator POMDP with a Boltzmann human",
                reason: format!(
                    "the coordinator's human is rational (β = ∞), not β = {}; use PlanSolver for a Boltzmann human",
                    rationality.beta()
                ),
            });
        }
        Ok(Self { pruning: Pruning::default(), budget: super::PlanSolver::DEFAULT_BUDGET })
    }

    /// The same solver with another budget of candidate plans per `(t, s)`.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::CoordinatorSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let err = CoordinatorSolver::new(Rationality::rational())?.with_budget(1000).solve(&game);
    /// assert!(matches!(err, Err(Error::BudgetExceeded { .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_budget(mut self, budget: u64) -> Self {
        self.budget = budget;
        self
    }

    /// The same solver with another pruning rule (both are exact here).
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{CoordinatorSolver, Pruning}};
    /// let _ = CoordinatorSolver::new(Rationality::rational()).unwrap().with_pruning(Pruning::None);
    /// ```
    pub fn with_pruning(mut self, pruning: Pruning) -> Self {
        self.pruning = pruning;
        self
    }

    /// The number of coordinator actions at a state: `|A_H(s)|^|Θ|·|A_R(s)|`, as f64.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::CoordinatorSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// assert_eq!(CoordinatorSolver::num_actions(t, t.initial_state()), 4f64.powi(4) * 4.0);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn num_actions(tables: &Tables, s: usize) -> f64 {
        (tables.num_human_actions(s) as f64).powi(tables.num_objectives() as i32) * tables.num_robot_actions(s) as f64
    }

    /// Solves a compiled game. See [`CoordinatorSolver`] for the errors.
    ///
    /// # Example
    /// See [`CoordinatorSolver`].
    pub fn solve<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<PlanSolution> {
        self.solve_tables(game.tables())
    }

    /// Solves a game given as tables. See [`CoordinatorSolver`] for the errors.
    ///
    /// # Example
    /// See [`CoordinatorSolver::with_budget`].
    pub fn solve_tables(&self, tables: &Tables) -> Result<PlanSolution> {
        let horizon = super::finite_horizon(tables)?;
        let nt = tables.num_objectives();
        let gamma = tables.discount();
        let (layers, steps) = backward(tables, horizon, |_, s, next| {
            let mut kept = Kept::new(self.pruning);
            let (nr, nh) = (tables.num_robot_actions(s), tables.num_human_actions(s));
            let all: Vec<Vec<super::Slot<'_>>> = (0..nr).map(|r| super::slots(tables, s, r, next)).collect();
            let rules = (nh as f64).powi(nt as i32);
            check_budget(
                "candidate coordinator plans at one state",
                all.iter().map(|sl| rules * combinations(sl)).sum(),
                self.budget,
            )?;
            let (mut alpha, mut q) = (vec![0.0; nt], vec![0.0; nh * nt]);
            for (r, slots) in all.iter().enumerate() {
                let reward = tables.reward_block(s, r);
                let mut idx = vec![0; slots.len()];
                loop {
                    // Q(h, θ) = r + γ·Σ T·α_σ(h, s')(θ) for this continuation; the rule picks one h per θ.
                    super::continuation_values(slots, &idx, nt, &mut q);
                    for (qi, rw) in q.iter_mut().zip(reward) {
                        *qi = rw + gamma * *qi;
                    }
                    let mut rule = vec![0usize; nt];
                    loop {
                        for (th, &h) in rule.iter().enumerate() {
                            alpha[th] = q[h * nt + th];
                        }
                        kept.offer(&alpha, || {
                            let mut policy = vec![0.0; nh * nt];
                            for (th, &h) in rule.iter().enumerate() {
                                policy[h * nt + th] = 1.0;
                            }
                            Plan {
                                robot_action: r,
                                continuation: super::continuation_of(slots, &idx),
                                alpha: alpha.clone(),
                                policy,
                            }
                        });
                        if !next_rule(&mut rule, nh) {
                            break;
                        }
                    }
                    if !super::advance(&mut idx, slots) {
                        break;
                    }
                }
            }
            Ok(kept)
        })?;
        Ok(super::solution(tables, layers, Some(horizon), steps, None))
    }
}

/// Advances the rule δ_H (one human action per objective) as a base-|A_H| counter.
fn next_rule(rule: &mut [usize], nh: usize) -> bool {
    for h in rule.iter_mut() {
        *h += 1;
        if *h < nh {
            return true;
        }
        *h = 0;
    }
    false
}
