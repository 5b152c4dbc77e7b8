//! Conditional plans and α-vectors: value iteration with the generalized Bellman update of
//! Malik et al. (ICML 2018, "An Efficient, Generalized Bellman Update for Cooperative
//! Inverse Reinforcement Learning").
//!
//! A conditional plan at `(t, s)` is a robot action `a_R` and, for every human action
//! `a_H` and next state `s'`, a continuation plan σ(a_H, s') at `(t+1, s')`. The human of
//! objective θ knows θ and the plan, so she answers it with her choice rule (a best reply
//! to the robot's commitment, [`Concept::Commitment`]):
//!
//! ```text
//! Q_θ(a_H) = r(s, a_H, a_R; θ) + γ·Σ_s' T(s' | s, a_H, a_R)·α_σ(a_H, s')(θ)
//! π_θ      = rule(Q_θ)        (eq. 1 for a Boltzmann rule; the fixed π_lit for the literal human)
//! α(θ)     = Σ_aH π_θ(a_H)·Q_θ(a_H)
//! V(t, s, b) = max over plans of Σ_θ b(θ)·α(θ)
//! ```
//!
//! `V` is piecewise linear and convex in `b`, so POMDP methods apply, and the robot's
//! action set stays `A_R` instead of the coordinator's `A_H^Θ × A_R`.
//!
//! - [`PlanSolver`]: exact finite-horizon value iteration with pointwise dominance pruning.
//! - [`PointBasedSolver`]: point-based value iteration (finite and discounted infinite
//!   horizons) over grid and expanded beliefs.
//! - [`CoordinatorSolver`]: the coordinator-POMDP baseline of Hadfield-Menell et al.
//!   (2016) for the rational human, by the same value iteration.
//!
//! All three return a [`PlanSolution`]. With the `rayon` feature the backups of the
//! states of one turn run in parallel; the result is the same, bit for bit.
//!
//! # Plan value and equilibrium value
//! A plan is a *commitment*: the robot fixes every continuation before the human acts,
//! and the human answers the whole plan. The belief-tree solver
//! ([`crate::solver::ExactSolver`]) computes a *subgame-perfect* equilibrium: after every
//! human action the robot re-optimises at the posterior. For the literal human and the
//! rational human the two agree whenever the equilibrium is the best plan (Table 1). For
//! a Boltzmann human they can differ: `Σ π·Q` under a soft-max is not monotone in `Q`, so
//! a commitment to a *worse* continuation after a mistake can make the human more careful
//! and raise the plan value above any equilibrium. Pruning dominated continuations (the
//! default, [`Pruning::Pointwise`]) rules such threats out; [`Pruning::None`] keeps them.
//! `docs/theory.md` has the details and the numbers.

mod alpha;
#[cfg(test)]
pub(crate) use alpha::reachable_by_turn;
mod coordinator;
mod generalized;
mod point;

pub use coordinator::CoordinatorSolver;
pub use generalized::PlanSolver;
pub use point::{PointBasedSolver, PointStats};

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use super::{Concept, Termination};
use crate::belief::Belief;
use crate::error::{Error, Result, check_len};
use crate::game::{HumanActionId, RobotActionId, StateId, Tables};
use crate::robot::{self, Decision, Policy};

/// One conditional plan at some `(t, s)` and its α-vector.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::PlanSolver;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = PlanSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// let plan = sol.root_plan().unwrap();
/// assert_eq!(plan.alpha.len(), 4);
/// assert_eq!(plan.policy.shape(), (4, 4)); // |A_H| × |Θ|
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Plan {
    /// The robot's action `a_R`.
    pub robot_action: RobotActionId,
    /// σ: for each human action `h` (in order) and each entry of
    /// `Tables::transition(s, (a_R, h))` (in order), the index of the continuation plan in
    /// the next turn's plans at that next state, or `None` where the game ends (horizon
    /// or terminal state). See [`Plan::next`]. For a stationary (infinite-horizon)
    /// solution the indices refer to the previous sweep's plans; act on such a solution by
    /// choosing the best plan at each new belief.
    pub continuation: Vec<Option<usize>>,
    /// α(θ) = Σ_aH π_θ(a_H)·Q_θ(a_H), one entry per objective.
    pub alpha: DVector<f64>,
    /// The human's answer to the plan, `π_θ(a_H)`: an `|A_H| × |Θ|` table.
    pub policy: DMatrix<f64>,
}

impl Plan {
    /// The continuation σ(h, s') of this plan at state `state` (the plan's own state):
    /// the index of the next turn's plan after human action `human_action` leads to
    /// `next_state`, or `None` if the game ends there or `next_state` cannot follow.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `state` or the plan's robot action is not in `tables`.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::game::{ActionPair, HumanActionId};
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let sol = PlanSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
    /// let (s0, plan) = (t.initial_state(), sol.root_plan().unwrap());
    /// let h = HumanActionId::new(0);
    /// let s1 = t.transition(s0, ActionPair::new(plan.robot_action, h))?.0[0];
    /// let next = plan.next(t, s0, h, s1)?.unwrap();
    /// assert!(next < sol.plans(1, s1)?.len());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn next(
        &self,
        tables: &Tables,
        state: StateId,
        human_action: HumanActionId,
        next_state: StateId,
    ) -> Result<Option<usize>> {
        let s = tables.check_state(state)?;
        crate::error::check_id("robot action", self.robot_action.index(), tables.nr(s))?;
        let mut offset = 0;
        for h in 0..tables.nh(s) {
            let (next, _) = tables.trans(s, self.robot_action.index(), h);
            if h == human_action.index() {
                let Some(k) = next.iter().position(|&n| n == next_state) else { return Ok(None) };
                return Ok(self.continuation.get(offset + k).copied().flatten());
            }
            offset += next.len();
        }
        Ok(None)
    }
}

/// Which α-vectors a backup keeps.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{PlanSolver, Pruning};
/// let _ = PlanSolver::new(HumanModel::pedagogic(Rational)).with_pruning(Pruning::None);
/// assert_eq!(Pruning::default(), Pruning::Pointwise);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum Pruning {
    /// Drop a plan whose α is pointwise dominated by a kept one: `u(θ) ≥ v(θ) − tol::PRUNE`
    /// for all θ (the earlier of two equal plans is kept). Exact for the rational and the
    /// literal human, whose α is monotone in the continuations.
    #[default]
    Pointwise,
    /// Keep every plan. Exact for every human model, and exponential.
    None,
}

/// What one turn of value iteration did.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::PlanSolver;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = PlanSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// let last = &sol.steps()[0]; // steps run backwards: the last turn first
/// assert_eq!(last.turn, 1);
/// assert!(last.kept <= last.generated);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct StepStats {
    /// The turn `t` backed up (for a stationary solution, the sweep number).
    pub turn: usize,
    /// Non-terminal states backed up.
    pub states: usize,
    /// Candidate plans generated (α-vectors computed).
    pub generated: usize,
    /// Plans kept after pruning, summed over the states.
    pub kept: usize,
}

/// The result of conditional-plan value iteration: the plans at every `(t, s)`.
///
/// `V(t, s, b) = max_plans b·α`, ties to the first plan (which, for the last turn, is the
/// first robot action, as eq. 3's tie rule). As a [`Policy`] it decides by the best plan
/// at the belief.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::PlanSolver;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = PlanSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default())?;
/// assert!((sol.expected_value() - 0.9727).abs() < 5e-5); // Table 1, CIRL, β = 5
/// let s0 = game.tables().initial_state();
/// assert_eq!(sol.value(0, s0, &Belief::uniform(4)?)?, sol.expected_value());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlanSolution {
    tables: Arc<Tables>,
    /// `layers[t][s]`; one layer for a stationary solution.
    layers: Vec<Vec<Vec<Plan>>>,
    horizon: Option<usize>,
    steps: Vec<StepStats>,
    points: Option<PointStats>,
    values: DVector<f64>,
    termination: Termination,
}

impl PlanSolution {
    fn layer(&self, t: usize) -> Option<&Vec<Vec<Plan>>> {
        match self.horizon {
            Some(h) if t >= h => None,
            Some(_) => self.layers.get(t),
            None => self.layers.first(),
        }
    }

    /// A turn up to the horizon (at the horizon there are no plans and the value is 0),
    /// any turn for a stationary solution.
    fn check_turn(&self, t: usize) -> Result<()> {
        self.horizon.map_or(Ok(t), |h| crate::error::check_id("turn", t, h + 1)).map(|_| ())
    }

    /// The plans kept at `(t, s)` (empty at terminal or unreachable states and at the
    /// horizon). A stationary solution has the same plans at every `t`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is not a state of the solution's game, or for a turn
    /// past the horizon.
    pub fn plans(&self, t: usize, s: StateId) -> Result<&[Plan]> {
        self.check_turn(t)?;
        let si = self.tables.check_state(s)?;
        Ok(self.layer(t).and_then(|l| l.get(si)).map_or(&[], Vec::as_slice))
    }

    /// The index of the best plan at `(t, s, b)`: `argmax b·α`, the first on ties within
    /// [`crate::tol::ROBOT_TIE`]; `None` if there are no plans there.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range or a turn past the horizon;
    /// [`Error::LengthMismatch`] for a belief over another number of objectives.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = PlanSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default())?;
    /// let s0 = game.tables().initial_state();
    /// assert!(sol.best(0, s0, &Belief::new(vec![1.0, 0.0, 0.0, 0.0])?)?.is_some());
    /// assert!(sol.best(2, s0, &Belief::uniform(4)?)?.is_none()); // the horizon
    /// assert!(sol.best(3, s0, &Belief::uniform(4)?).is_err()); // past it
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn best(&self, t: usize, s: StateId, belief: &Belief) -> Result<Option<usize>> {
        let nt = self.tables.num_objectives();
        check_len("belief", nt, belief.len())?;
        self.check_turn(t)?;
        self.tables.check_state(s)?;
        Ok(self.best_unchecked(t, s.index(), belief.as_slice()))
    }

    /// [`best`](Self::best) for a valid state index and belief.
    pub(crate) fn best_unchecked(&self, t: usize, s: usize, belief: &[f64]) -> Option<usize> {
        let plans = self.layer(t).and_then(|l| l.get(s))?;
        if plans.is_empty() {
            return None;
        }
        let values: Vec<f64> = plans.iter().map(|p| alpha::dot(belief, &p.alpha)).collect();
        Some(robot::argmax_first(&values))
    }

    /// The best plan at `(t, s, b)` for a valid state index and belief.
    fn best_plan(&self, t: usize, s: usize, belief: &[f64]) -> Option<&Plan> {
        let i = self.best_unchecked(t, s, belief)?;
        self.layer(t)?.get(s)?.get(i)
    }

    /// `V(t, s, b) = max_plans Σ_θ b(θ)·α(θ)`, 0 where there are no plans.
    ///
    /// # Errors
    /// As [`best`](Self::best).
    pub fn value(&self, t: usize, s: StateId, belief: &Belief) -> Result<f64> {
        let best = self.best(t, s, belief)?.and_then(|i| self.layer(t)?.get(s.index())?.get(i));
        Ok(best.map_or(0.0, |p| alpha::dot(belief.as_slice(), &p.alpha)))
    }

    /// The best plan at the root `(0, s0, b0)`, if `s0` is not terminal.
    pub fn root_plan(&self) -> Option<&Plan> {
        self.best_plan(0, self.tables.initial_state().index(), self.tables.prior().as_slice())
    }

    /// Per backup step, the plans generated and kept, in the order they ran (backwards in
    /// time for finite horizons; by sweep for infinite ones).
    pub fn steps(&self) -> &[StepStats] {
        &self.steps
    }

    /// The total number of plans kept over all `(t, s)`.
    pub fn num_plans(&self) -> usize {
        self.layers.iter().flatten().map(Vec::len).sum()
    }

    /// The point-based solver's statistics (belief set, sweeps, Bellman residual), if this
    /// solution came from [`PointBasedSolver`].
    pub fn point_stats(&self) -> Option<&PointStats> {
        self.points.as_ref()
    }
}

impl Policy for PlanSolution {
    fn tables(&self) -> &Arc<Tables> {
        &self.tables
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
    /// The best plan at `(t, s, b)`: its robot action, the human's answer to it, its α.
    /// `robot_values` is the best kept plan's `b·α` per robot action, `None` for an action
    /// all of whose plans were pruned.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a belief of another length; [`Error::OutsideStateSpace`] for a
    /// terminal or unknown state, a turn at or past the horizon, or a state no plan covers.
    fn decide(&self, t: usize, s: StateId, b: &Belief) -> Result<Decision> {
        self.tables.check_point("plan lookup", t, s, b.as_slice(), self.horizon)?;
        let plans = self.layer(t).map_or(&[][..], |l| l[s.index()].as_slice());
        let plan = self.best_plan(t, s.index(), b.as_slice()).ok_or_else(|| Error::OutsideStateSpace {
            what: "plan lookup",
            label: format!("turn {t}, {s}"),
            detail: "the solution has no plan there".to_string(),
        })?;
        let mut robot_values = vec![None::<f64>; self.tables.nr(s.index())];
        for p in plans {
            let v = alpha::dot(b.as_slice(), &p.alpha);
            let slot = &mut robot_values[p.robot_action.index()];
            *slot = Some(slot.map_or(v, |u| u.max(v)));
        }
        Ok(Decision {
            belief: b.clone(),
            robot_action: plan.robot_action,
            robot_values,
            human_policy: plan.policy.clone(),
            values: plan.alpha.clone(),
            expected: alpha::dot(b.as_slice(), &plan.alpha),
        })
    }
}

crate::solver::solution_fields!(PlanSolution, Concept::Commitment);
