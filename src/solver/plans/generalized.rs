//! Exact finite-horizon value iteration over conditional plans (the generalized update).

use super::alpha::{self, Answer, Kept, answer, backward, combinations};
use super::{PlanSolution, Pruning};
use crate::error::Result;
use crate::game::{Compiled, Tables};
use crate::human::{HumanKind, HumanModel, LiteralHuman};
use crate::limits::check_budget;
use crate::solver::{Run, Solver, Termination};

/// Exact finite-horizon value iteration with the generalized Bellman update (see
/// [`crate::solver::plans`]): every plan `(a_R, σ)` at `(t, s)` is generated from the
/// plans kept at `t+1`, the human answers it per objective, and the dominated ones are
/// pruned. Its solution concept is a commitment
/// ([`Concept::Commitment`](crate::solver::Concept::Commitment)).
///
/// - [`HumanKind::Pedagogic`]: the human answers the plan with her choice rule over the
///   plan's Q (`softmax_β(Q_θ)` for a Boltzmann rule, uniform over the ties within
///   [`crate::tol::RATIONAL_TIE`] for the rational one); the selection and fixed-point
///   options of the human model are not used.
/// - [`HumanKind::Literal`]: the human's policy is π_lit (the same table as the
///   belief-tree solver's literal model), whatever the plan.
///
/// # Errors
/// [`crate::Error::MissingHorizon`] for a game without a horizon (use
/// [`super::PointBasedSolver`] for discounted infinite horizons);
/// [`crate::Error::BudgetExceeded`] if one `(t, s)` would generate more than the budget of
/// candidate plans (default 10^7), or the plans pass the game's memory or work budget
/// ([`crate::limits`]); [`crate::Error::NonFinite`] if a plan's value overflows; a choice
/// rule whose output is not a distribution.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::PlanSolver;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = PlanSolver::new(HumanModel::pedagogic(Boltzmann::new(2.5)?)).solve(&game, Run::default())?;
/// assert!((sol.expected_value() - 0.7026).abs() < 5e-5); // Table 1, CIRL, β = 2.5
/// for step in sol.steps() {
///     println!("turn {}: {} plans generated, {} kept", step.turn, step.generated, step.kept);
/// }
/// let lit = PlanSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default())?;
/// assert!((lit.expected_value() - 17.0 / 24.0).abs() < 1e-12); // Table 1, IRL, rational
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSolver {
    human: HumanModel,
    pruning: Pruning,
    budget: u64,
}

impl PlanSolver {
    /// The default budget of candidate plans per `(t, s)` backup: 10^7.
    pub const DEFAULT_BUDGET: u64 = 10_000_000;

    /// The solver for a human model: pointwise pruning, the default budget.
    pub fn new(human: HumanModel) -> Self {
        Self { human, pruning: Pruning::default(), budget: Self::DEFAULT_BUDGET }
    }

    /// The same solver with another pruning rule.
    pub fn with_pruning(self, pruning: Pruning) -> Self {
        Self { pruning, ..self }
    }

    /// The same solver with another budget of candidate plans per `(t, s)`.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let err = PlanSolver::new(HumanModel::pedagogic(Rational)).with_budget(10).solve(&game, Run::default());
    /// assert!(matches!(err, Err(Error::BudgetExceeded { limit: 10, .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_budget(self, budget: u64) -> Self {
        Self { budget, ..self }
    }

    /// The human model.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }
}

impl Solver for PlanSolver {
    type Output = PlanSolution;

    fn solve<M: Compiled + ?Sized>(&self, game: &M, mut run: Run<'_>) -> Result<PlanSolution> {
        let tables = game.tables();
        let limits = &run.limits_for(game);
        let horizon = alpha::finite_horizon(tables)?;
        let literal = (self.human.kind() == HumanKind::Literal).then(|| self.human.literal_table(tables, limits));
        let literal = literal.transpose()?;
        let rule = self.human.rule().as_ref();
        let (layers, steps) = backward(tables, limits, horizon, "plans", run.observer(), |t, s, next| {
            let kept = Kept::new(self.pruning, limits);
            backup(tables, kept, self.budget, literal.as_ref(), rule, t, s, next)
        })?;
        Ok(alpha::solution(tables, layers, Some(horizon), steps, None, Termination::backward(horizon, 0, 0)))
    }
}

/// Every plan at `(t, s)` from the kept plans of `next`, pruned.
#[allow(clippy::too_many_arguments)]
fn backup(
    tables: &Tables,
    mut kept: Kept,
    budget: u64,
    literal: Option<&LiteralHuman>,
    rule: &dyn crate::human::ChoiceRule,
    t: usize,
    s: usize,
    next: Option<&[Vec<super::Plan>]>,
) -> Result<Kept> {
    let nt = tables.num_objectives();
    let nh = tables.nh(s);
    let all: Vec<Vec<alpha::Slot<'_>>> = (0..tables.nr(s)).map(|r| alpha::slots(tables, s, r, next)).collect();
    check_budget(
        "candidate conditional plans at one state",
        all.iter().map(|sl| combinations(sl)).sum(),
        budget,
        "PlanSolver::with_budget",
    )?;
    let (mut cont, mut q, mut pi, mut a) = (vec![0.0; nh * nt], vec![0.0; nh * nt], vec![0.0; nh * nt], vec![0.0; nt]);
    for (r, slots) in all.iter().enumerate() {
        let how = if let Some(l) = literal { Answer::Fixed(l.policy_block(t, s, r)) } else { Answer::Rule(rule) };
        let reward = tables.reward_block(s, r);
        let mut idx = vec![0; slots.len()];
        loop {
            alpha::continuation_values(slots, &idx, nt, &mut cont);
            answer(how, s, reward, &cont, tables.discount(), nt, &mut q, &mut pi, &mut a)?;
            kept.offer(&a, || alpha::plan(r, alpha::continuation_of(slots, &idx), &a, &pi, nt))?;
            if !alpha::advance(&mut idx, slots) {
                break;
            }
        }
    }
    Ok(kept)
}
