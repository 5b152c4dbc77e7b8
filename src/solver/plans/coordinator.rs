//! The coordinator-POMDP baseline (Hadfield-Menell et al. 2016) for the rational human.

use super::alpha::{self, Kept, backward, combinations};
use super::{PlanSolution, Pruning};
use crate::error::{Error, Result, unsupported};
use crate::game::{Compiled, StateId, Tables};
use crate::human::{HumanKind, HumanModel};
use crate::limits::check_budget;
use crate::solver::{Run, Solver, Termination};

/// The coordinator POMDP of Hadfield-Menell et al. (2016), solved by the same exact value
/// iteration as [`super::PlanSolver`]; its solution concept is a commitment
/// ([`Concept::Commitment`](crate::solver::Concept::Commitment)) of the whole team.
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
/// [`Error::Unsupported`] for a human model other than the pedagogic human with the
/// [`Rational`](crate::human::Rational) rule (the coordinator's human is rational by
/// construction); [`Error::MissingHorizon`] without a horizon;
/// [`Error::BudgetExceeded`] if one `(t, s)` would generate more than the budget of
/// candidate plans (default 10^7), or the plans pass the game's memory or work budget
/// ([`crate::limits`]); [`Error::NonFinite`] if a plan's value overflows.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{CoordinatorSolver, PlanSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let human = HumanModel::pedagogic(Rational);
/// let coord = CoordinatorSolver::new(human.clone())?.solve(&game, Run::default())?;
/// let plans = PlanSolver::new(human).solve(&game, Run::default())?;
/// assert_eq!(coord.expected_value(), plans.expected_value());
/// assert!(CoordinatorSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatorSolver {
    pruning: Pruning,
    budget: u64,
}

impl CoordinatorSolver {
    /// The baseline for a human model, which must be the pedagogic rational human.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for the literal human or a rule other than the rational one.
    pub fn new(human: HumanModel) -> Result<Self> {
        if human.kind() != HumanKind::Pedagogic {
            let reason = "the coordinator chooses the human's rule itself; use PlanSolver for the literal human";
            return Err(unsupported("the coordinator POMDP with the literal human", reason));
        }
        if !human.rule().is_rational() {
            let rule = crate::human::RuleId::of(human.rule().as_ref());
            let reason =
                format!("the coordinator's human is rational (β = ∞), not {rule}; use PlanSolver for other rules");
            return Err(Error::Unsupported { what: "the coordinator POMDP with a non-rational choice rule", reason });
        }
        Ok(Self { pruning: Pruning::default(), budget: super::PlanSolver::DEFAULT_BUDGET })
    }

    /// The same solver with another budget of candidate plans per `(t, s)`.
    pub fn with_budget(self, budget: u64) -> Self {
        Self { budget, ..self }
    }

    /// The same solver with another pruning rule (both are exact here).
    pub fn with_pruning(self, pruning: Pruning) -> Self {
        Self { pruning, ..self }
    }

    /// The number of coordinator actions at a state: `|A_H(s)|^|Θ|·|A_R(s)|`, as f64.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is not a state of `tables`.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::CoordinatorSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// assert_eq!(CoordinatorSolver::num_actions(t, t.initial_state())?, 4f64.powi(4) * 4.0);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn num_actions(tables: &Tables, s: StateId) -> Result<f64> {
        let si = tables.check_state(s)?;
        Ok((tables.nh(si) as f64).powf(tables.num_objectives() as f64) * tables.nr(si) as f64)
    }
}

impl Solver for CoordinatorSolver {
    type Output = PlanSolution;

    fn solve<M: Compiled + ?Sized>(&self, game: &M, mut run: Run<'_>) -> Result<PlanSolution> {
        let tables = game.tables();
        let limits = &run.limits_for(game);
        let horizon = alpha::finite_horizon(tables)?;
        let nt = tables.num_objectives();
        let gamma = tables.discount();
        let (layers, steps) = backward(tables, limits, horizon, "coordinator", run.observer(), |_, s, next| {
            let mut kept = Kept::new(self.pruning, limits);
            let (nr, nh) = (tables.nr(s), tables.nh(s));
            let all: Vec<Vec<alpha::Slot<'_>>> = (0..nr).map(|r| alpha::slots(tables, s, r, next)).collect();
            let rules = (nh as f64).powf(nt as f64);
            check_budget(
                "candidate coordinator plans at one state",
                all.iter().map(|sl| rules * combinations(sl)).sum(),
                self.budget,
                "CoordinatorSolver::with_budget",
            )?;
            let (mut a, mut q) = (vec![0.0; nt], vec![0.0; nh * nt]);
            for (r, slots) in all.iter().enumerate() {
                let reward = tables.reward_block(s, r);
                let mut idx = vec![0; slots.len()];
                loop {
                    // Q(h, θ) = r + γ·Σ T·α_σ(h, s')(θ) for this continuation; the rule picks one h per θ.
                    alpha::continuation_values(slots, &idx, nt, &mut q);
                    for (qi, rw) in q.iter_mut().zip(reward) {
                        *qi = rw + gamma * *qi;
                    }
                    let qv = crate::human::table(&q, nh);
                    let mut rule = vec![0usize; nt];
                    loop {
                        for (th, &h) in rule.iter().enumerate() {
                            a[th] = qv[(h, th)];
                        }
                        kept.offer(&a, || {
                            let policy = nalgebra::DMatrix::from_fn(nh, nt, |h, th| f64::from(u8::from(rule[th] == h)));
                            alpha::plan(r, alpha::continuation_of(slots, &idx), &a, policy.as_slice(), nt)
                        })?;
                        if !next_rule(&mut rule, nh) {
                            break;
                        }
                    }
                    if !alpha::advance(&mut idx, slots) {
                        break;
                    }
                }
            }
            Ok(kept)
        })?;
        Ok(alpha::solution(tables, layers, Some(horizon), steps, None, Termination::backward(horizon, 0, 0)))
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
