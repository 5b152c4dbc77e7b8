//! Exact finite-horizon value iteration over conditional plans (the generalized update).

use super::{Answer, Kept, Plan, PlanSolution, Pruning, answer, backward, check_budget, combinations};
use crate::error::Result;
use crate::game::{CirlGame, CompiledGame, Tables};
use crate::human::{LiteralHuman, Rationality};
use crate::solver::HumanModel;

/// Exact finite-horizon value iteration with the generalized Bellman update (see
/// [`crate::solver::plans`]): every plan `(a_R, σ)` at `(t, s)` is generated from the
/// plans kept at `t+1`, the human answers it per objective, and the dominated ones are
/// pruned.
///
/// - [`HumanModel::Pedagogic`]: the human answers with `softmax_β(Q_θ)` (eq. 1), or the
///   rational choice, uniform over ties within [`crate::tol::RATIONAL_TIE`].
/// - [`HumanModel::Literal`]: the human's policy is π_lit (the same table as the
///   belief-tree solver's literal model), whatever the plan.
///
/// # Errors
/// [`crate::Error::MissingHorizon`] for a game without a horizon (use
/// [`super::PointBasedSolver`] for discounted infinite horizons);
/// [`crate::Error::BudgetExceeded`] if one `(t, s)` would generate more than the budget of
/// candidate plans (default 10^7).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::PlanSolver;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = PlanSolver::pedagogic(Rationality::boltzmann(2.5)?).solve(&game)?;
/// assert!((sol.expected_value() - 0.7026).abs() < 5e-5); // Table 1, CIRL, β = 2.5
/// for step in sol.steps() {
///     println!("turn {}: {} plans generated, {} kept", step.turn, step.generated, step.kept);
/// }
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanSolver {
    model: HumanModel,
    rationality: Rationality,
    pruning: Pruning,
    budget: u64,
}

impl PlanSolver {
    /// The default budget of candidate plans per `(t, s)` backup.
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::solver::PlanSolver::DEFAULT_BUDGET, 10_000_000);
    /// ```
    pub const DEFAULT_BUDGET: u64 = 10_000_000;

    /// The solver for a pedagogic human of the given rationality.
    ///
    /// # Example
    /// See [`PlanSolver`].
    pub fn pedagogic(rationality: Rationality) -> Self {
        Self::new(HumanModel::Pedagogic, rationality)
    }

    /// The solver for the literal human (π_lit with the given rationality).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = PlanSolver::literal(Rationality::rational()).solve(&game)?;
    /// assert!((sol.expected_value() - 17.0 / 24.0).abs() < 1e-12); // Table 1, IRL, rational
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn literal(rationality: Rationality) -> Self {
        Self::new(HumanModel::Literal, rationality)
    }

    /// The solver for a human model and rationality, pointwise pruning, default budget.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{HumanModel, PlanSolver}};
    /// let s = PlanSolver::new(HumanModel::Pedagogic, Rationality::rational());
    /// assert_eq!(s, PlanSolver::pedagogic(Rationality::rational()));
    /// ```
    pub fn new(model: HumanModel, rationality: Rationality) -> Self {
        Self { model, rationality, pruning: Pruning::default(), budget: Self::DEFAULT_BUDGET }
    }

    /// The same solver with another pruning rule.
    ///
    /// # Example
    /// See [`Pruning`].
    pub fn with_pruning(mut self, pruning: Pruning) -> Self {
        self.pruning = pruning;
        self
    }

    /// The same solver with another budget of candidate plans per `(t, s)`.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let err = PlanSolver::pedagogic(Rationality::rational()).with_budget(10).solve(&game);
    /// assert!(matches!(err, Err(Error::BudgetExceeded { limit: 10, .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_budget(mut self, budget: u64) -> Self {
        self.budget = budget;
        self
    }

    /// Solves a compiled game. See [`PlanSolver`] for the errors.
    ///
    /// # Example
    /// See [`PlanSolver`].
    pub fn solve<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<PlanSolution> {
        self.solve_tables(game.tables())
    }

    /// Solves a game given as tables. See [`PlanSolver`] for the errors.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables().with_horizon(Some(1))?;
    /// let sol = PlanSolver::pedagogic(Rationality::rational()).solve_tables(&t)?;
    /// assert_eq!(sol.expected_value(), 0.0); // no recipe can be made in one turn
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn solve_tables(&self, tables: &Tables) -> Result<PlanSolution> {
        let horizon = super::finite_horizon(tables)?;
        let literal = match self.model {
            HumanModel::Literal => Some(LiteralHuman::new(tables, self.rationality)?),
            HumanModel::Pedagogic => None,
        };
        let nt = tables.num_objectives();
        let gamma = tables.discount();
        let (layers, steps) = backward(tables, horizon, |t, s, next| {
            let mut kept = Kept::new(self.pruning);
            let nh = tables.num_human_actions(s);
            let all: Vec<Vec<super::Slot<'_>>> =
                (0..tables.num_robot_actions(s)).map(|r| super::slots(tables, s, r, next)).collect();
            check_budget(
                "candidate conditional plans at one state",
                all.iter().map(|sl| combinations(sl)).sum(),
                self.budget,
            )?;
            let (mut cont, mut q, mut pi, mut alpha) =
                (vec![0.0; nh * nt], vec![0.0; nh * nt], vec![0.0; nh * nt], vec![0.0; nt]);
            for (r, slots) in all.iter().enumerate() {
                let how = match &literal {
                    Some(l) => Answer::Fixed(l.policy(t, s, r)),
                    None => Answer::Model(self.rationality),
                };
                let reward = tables.reward_block(s, r);
                let mut idx = vec![0; slots.len()];
                loop {
                    super::continuation_values(slots, &idx, nt, &mut cont);
                    answer(how, reward, &cont, gamma, nt, &mut q, &mut pi, &mut alpha);
                    kept.offer(&alpha, || Plan {
                        robot_action: r,
                        continuation: super::continuation_of(slots, &idx),
                        alpha: alpha.clone(),
                        policy: pi.clone(),
                    });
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
