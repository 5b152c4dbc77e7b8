//! Conditional plans and α-vectors: value iteration with the generalized Bellman update of
//! Malik et al. (ICML 2018, "An Efficient, Generalized Bellman Update for Cooperative
//! Inverse Reinforcement Learning").
//!
//! A conditional plan at `(t, s)` is a robot action `a_R` and, for every human action
//! `a_H` and next state `s'`, a continuation plan σ(a_H, s') at `(t+1, s')`. The human of
//! objective θ knows θ and the plan, so she answers it with her own model:
//!
//! ```text
//! Q_θ(a_H) = r(s, a_H, a_R; θ) + γ·Σ_s' T(s' | s, a_H, a_R)·α_σ(a_H, s')(θ)
//! π_θ      = softmax_β(Q_θ)          (eq. 1; rational for β = ∞; fixed π_lit for the literal human)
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

mod coordinator;
mod generalized;
mod point;

pub use coordinator::CoordinatorSolver;
pub use generalized::PlanSolver;
pub use point::{PointBasedSolver, PointStats};

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::game::{ActionPair, Tables};
use crate::human::Rationality;
use crate::{robot, tol};

/// One conditional plan at some `(t, s)` and its α-vector.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::PlanSolver;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = PlanSolver::pedagogic(Rationality::rational()).solve(&game)?;
/// let plan = sol.root_plan().unwrap();
/// assert_eq!(plan.alpha.len(), 4);
/// assert!(plan.robot_action < 4);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Plan {
    /// The robot's action `a_R`, a local index into `A_R(s)`.
    pub robot_action: usize,
    /// σ: for each human action `h` (in order) and each entry of
    /// `Tables::transition(s, (a_R, h))` (in order), the index of the continuation plan in
    /// the next turn's plans at that next state, or `None` where the game ends (horizon
    /// or terminal state). See [`Plan::next`]. For a stationary (infinite-horizon)
    /// solution the indices refer to the previous sweep's plans; act on such a solution by
    /// choosing the best plan at each new belief.
    pub continuation: Vec<Option<usize>>,
    /// α(θ) = Σ_aH π_θ(a_H)·Q_θ(a_H), one entry per objective.
    pub alpha: Vec<f64>,
    /// The human's answer to the plan, π_θ(a_H), laid out `h·|Θ| + θ`.
    pub policy: Vec<f64>,
}

impl Plan {
    /// The continuation σ(h, s') of this plan at state `state` (the plan's own state):
    /// the index of the next turn's plan after human action `human_action` leads to
    /// `next_state`, or `None` if the game ends there or `next_state` cannot follow.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let sol = PlanSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// let (s0, plan) = (t.initial_state(), sol.root_plan().unwrap());
    /// let a = cirl::game::ActionPair { robot: plan.robot_action, human: 0 };
    /// let s1 = t.transition(s0, a).0[0];
    /// let next = plan.next(t, s0, 0, s1).unwrap();
    /// assert!(next < sol.plans(1, s1).len());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn next(&self, tables: &Tables, state: usize, human_action: usize, next_state: usize) -> Option<usize> {
        let mut offset = 0;
        for h in 0..tables.num_human_actions(state) {
            let (next, _) = tables.transition(state, ActionPair { robot: self.robot_action, human: h });
            if h == human_action {
                let k = next.iter().position(|&n| n == next_state)?;
                return self.continuation.get(offset + k).copied().flatten();
            }
            offset += next.len();
        }
        None
    }
}

/// Which α-vectors a backup keeps.
///
/// # Example
/// ```
/// use cirl::solver::{PlanSolver, Pruning};
/// use cirl::human::Rationality;
/// let _ = PlanSolver::pedagogic(Rationality::rational()).with_pruning(Pruning::None);
/// assert_eq!(Pruning::default(), Pruning::Pointwise);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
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
/// let sol = PlanSolver::pedagogic(Rationality::rational()).solve(&game)?;
/// let last = &sol.steps()[0]; // steps run backwards: the last turn first
/// assert_eq!(last.turn, 1);
/// assert!(last.kept <= last.generated);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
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
/// first robot action, as eq. 3's tie rule).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::PlanSolver;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = PlanSolver::pedagogic(Rationality::boltzmann(5.0)?).solve(&game)?;
/// assert!((sol.expected_value() - 0.9727).abs() < 5e-5); // Table 1, CIRL, β = 5
/// let s0 = game.tables().initial_state();
/// assert_eq!(sol.value(0, s0, &[0.25; 4]), sol.expected_value());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSolution {
    /// `layers[t][s]`; one layer for a stationary solution.
    layers: Vec<Vec<Vec<Plan>>>,
    horizon: Option<usize>,
    initial_state: usize,
    prior: DVector<f64>,
    steps: Vec<StepStats>,
    points: Option<PointStats>,
}

impl PlanSolution {
    fn layer(&self, t: usize) -> Option<&Vec<Vec<Plan>>> {
        match self.horizon {
            Some(h) if t >= h => None,
            Some(_) => self.layers.get(t),
            None => self.layers.first(),
        }
    }

    /// The plans kept at `(t, s)` (empty at terminal or unreachable states and from the
    /// horizon on). A stationary solution has the same plans at every `t`.
    ///
    /// # Example
    /// See [`Plan::next`].
    pub fn plans(&self, t: usize, s: usize) -> &[Plan] {
        self.layer(t).and_then(|l| l.get(s)).map_or(&[], Vec::as_slice)
    }

    /// The index of the best plan at `(t, s, b)`: `argmax b·α`, the first on ties within
    /// [`tol::ROBOT_TIE`]; `None` if there are no plans there.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = PlanSolver::literal(Rationality::rational()).solve(&game)?;
    /// let s0 = game.tables().initial_state();
    /// assert!(sol.best(0, s0, &[1.0, 0.0, 0.0, 0.0]).is_some());
    /// assert!(sol.best(2, s0, &[0.25; 4]).is_none()); // the horizon
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn best(&self, t: usize, s: usize, belief: &[f64]) -> Option<usize> {
        let plans = self.plans(t, s);
        if plans.is_empty() {
            return None;
        }
        let values: Vec<f64> = plans.iter().map(|p| dot(belief, &p.alpha)).collect();
        Some(robot::argmax_first(&values))
    }

    /// `V(t, s, b) = max_plans Σ_θ b(θ)·α(θ)`, 0 where there are no plans.
    ///
    /// # Example
    /// See [`PlanSolution`].
    pub fn value(&self, t: usize, s: usize, belief: &[f64]) -> f64 {
        self.best(t, s, belief).map_or(0.0, |i| dot(belief, &self.plans(t, s)[i].alpha))
    }

    /// The best plan at the root `(0, s0, b0)`, if `s0` is not terminal.
    ///
    /// # Example
    /// See [`Plan`].
    pub fn root_plan(&self) -> Option<&Plan> {
        let b0 = self.prior.as_slice();
        self.best(0, self.initial_state, b0).map(|i| &self.plans(0, self.initial_state)[i])
    }

    /// α of the root plan: the value for each true objective (zeros if `s0` is terminal).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = PlanSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// assert!(sol.values().iter().all(|&v| (v - 1.0).abs() < 1e-12)); // every recipe is made
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn values(&self) -> DVector<f64> {
        self.root_plan().map_or_else(|| DVector::zeros(self.prior.len()), |p| DVector::from_column_slice(&p.alpha))
    }

    /// `V(0, s0, b0)`.
    ///
    /// # Example
    /// See [`PlanSolution`].
    pub fn expected_value(&self) -> f64 {
        self.value(0, self.initial_state, self.prior.as_slice())
    }

    /// The prior `b0` the solution was computed for.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = PlanSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// assert_eq!(sol.prior().len(), 4);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn prior(&self) -> &DVector<f64> {
        &self.prior
    }

    /// The horizon, or `None` for a stationary (discounted, infinite-horizon) solution.
    ///
    /// # Example
    /// See [`PointBasedSolver`].
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// Per backup step, the plans generated and kept, in the order they ran (backwards in
    /// time for finite horizons; by sweep for infinite ones).
    ///
    /// # Example
    /// See [`StepStats`].
    pub fn steps(&self) -> &[StepStats] {
        &self.steps
    }

    /// The total number of plans kept over all `(t, s)`.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PlanSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = PlanSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// assert_eq!(sol.num_plans(), sol.steps().iter().map(|s| s.kept).sum::<usize>());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn num_plans(&self) -> usize {
        self.layers.iter().flatten().map(Vec::len).sum()
    }

    /// The point-based solver's statistics (belief set, sweeps, Bellman residual), if this
    /// solution came from [`PointBasedSolver`].
    ///
    /// # Example
    /// See [`PointBasedSolver`].
    pub fn point_stats(&self) -> Option<&PointStats> {
        self.points.as_ref()
    }
}

/// The plans of one turn, per state.
pub(crate) type Layer = Vec<Vec<Plan>>;

pub(crate) fn dot(b: &[f64], a: &[f64]) -> f64 {
    b.iter().zip(a).map(|(x, y)| x * y).sum()
}

/// How the human answers a plan: her own model over Q (pedagogic), or a fixed likelihood
/// table (the literal human's π_lit for this `(t, s, a_R)`).
#[derive(Clone, Copy)]
pub(crate) enum Answer<'a> {
    Model(Rationality),
    Fixed(&'a [f64]),
}

/// The human's answer to one plan (module docs): from the continuation values
/// `cont[h·|Θ| + θ] = Σ_s' T·α_σ(h, s')(θ)`, writes `q = r + γ·cont`, `pi` and `alpha`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn answer(
    how: Answer<'_>,
    reward: &[f64],
    cont: &[f64],
    gamma: f64,
    nt: usize,
    q: &mut [f64],
    pi: &mut [f64],
    alpha: &mut [f64],
) {
    for ((qi, r), c) in q.iter_mut().zip(reward).zip(cont) {
        *qi = r + gamma * c;
    }
    let nh = reward.len() / nt;
    match how {
        Answer::Model(rationality) => {
            for th in 0..nt {
                rationality.policy_strided(nh, |h| q[h * nt + th], |h, p| pi[h * nt + th] = p);
            }
        }
        Answer::Fixed(p) => pi.copy_from_slice(p),
    }
    alpha.fill(0.0);
    for (i, (p, qv)) in pi.iter().zip(q.iter()).enumerate() {
        alpha[i % nt] += p * qv;
    }
}

/// `u` dominates `v` pointwise within [`tol::PRUNE`].
fn dominates(u: &[f64], v: &[f64]) -> bool {
    u.iter().zip(v).all(|(a, b)| *a >= b - tol::PRUNE)
}

/// The plans kept at one `(t, s)`, pruned as they arrive.
pub(crate) struct Kept {
    pruning: Pruning,
    pub(crate) plans: Vec<Plan>,
    pub(crate) generated: usize,
}

impl Kept {
    pub(crate) fn new(pruning: Pruning) -> Self {
        Self { pruning, plans: Vec::new(), generated: 0 }
    }

    /// Offers a candidate with α `alpha`; `make` builds the plan only if it is kept.
    pub(crate) fn offer(&mut self, alpha: &[f64], make: impl FnOnce() -> Plan) {
        self.generated += 1;
        if self.pruning == Pruning::Pointwise {
            if self.plans.iter().any(|u| dominates(&u.alpha, alpha)) {
                return;
            }
            self.plans.retain(|u| !dominates(alpha, &u.alpha));
        }
        self.plans.push(make());
    }
}

/// One continuation slot of a plan at `(t, s, a_R)`: human action `h`, next state with
/// probability `prob`, and the plans it may continue with (`None` where the game ends).
pub(crate) struct Slot<'a> {
    pub(crate) human: usize,
    pub(crate) prob: f64,
    pub(crate) choices: Option<&'a [Plan]>,
}

impl Slot<'_> {
    pub(crate) fn radix(&self) -> usize {
        self.choices.map_or(1, <[Plan]>::len)
    }
}

/// The slots of plans at `(t, s, a_R)` whose continuations are taken from `next`
/// (`None` at the last turn).
pub(crate) fn slots<'a>(tables: &Tables, s: usize, r: usize, next: Option<&'a [Vec<Plan>]>) -> Vec<Slot<'a>> {
    let mut out = Vec::new();
    for h in 0..tables.num_human_actions(s) {
        let (states, probs) = tables.transition(s, ActionPair { robot: r, human: h });
        for (&sn, &p) in states.iter().zip(probs) {
            let choices = next.filter(|_| !tables.is_terminal(sn)).map(|layer| layer[sn].as_slice());
            out.push(Slot { human: h, prob: p, choices });
        }
    }
    out
}

/// `cont[h·|Θ| + θ] = Σ_slots of h  prob·α_choice(θ)` for the choice `idx[j]` of each slot.
pub(crate) fn continuation_values(slots: &[Slot<'_>], idx: &[usize], nt: usize, cont: &mut [f64]) {
    cont.fill(0.0);
    for (sl, &i) in slots.iter().zip(idx) {
        if let Some(choices) = sl.choices {
            let a = &choices[i].alpha;
            for (c, v) in cont[sl.human * nt..(sl.human + 1) * nt].iter_mut().zip(a) {
                *c += sl.prob * v;
            }
        }
    }
}

/// The continuation vector of a plan from its slot choices.
pub(crate) fn continuation_of(slots: &[Slot<'_>], idx: &[usize]) -> Vec<Option<usize>> {
    slots.iter().zip(idx).map(|(sl, &i)| sl.choices.map(|_| i)).collect()
}

/// The number of combinations of the slots' choices, as f64 (it may not fit an integer).
pub(crate) fn combinations(slots: &[Slot<'_>]) -> f64 {
    slots.iter().map(|s| s.radix() as f64).product()
}

/// Advances a mixed-radix counter; false when it wraps around.
pub(crate) fn advance(idx: &mut [usize], slots: &[Slot<'_>]) -> bool {
    for (i, sl) in idx.iter_mut().zip(slots) {
        *i += 1;
        if *i < sl.radix() {
            return true;
        }
        *i = 0;
    }
    false
}

/// The states reachable at each turn `0..horizon` from `s0` (any actions), non-terminal
/// only, in index order.
pub(crate) fn reachable_by_turn(tables: &Tables, horizon: usize) -> Vec<Vec<usize>> {
    let ns = tables.num_states();
    let mut out = Vec::with_capacity(horizon);
    let mut now = vec![false; ns];
    let s0 = tables.initial_state();
    now[s0] = !tables.is_terminal(s0);
    for _ in 0..horizon {
        let states: Vec<usize> = (0..ns).filter(|&s| now[s]).collect();
        let mut next = vec![false; ns];
        for &s in &states {
            for r in 0..tables.num_robot_actions(s) {
                for h in 0..tables.num_human_actions(s) {
                    for &sn in tables.transition(s, ActionPair { robot: r, human: h }).0 {
                        next[sn] = !tables.is_terminal(sn);
                    }
                }
            }
        }
        out.push(states);
        now = next;
    }
    out
}

/// Exact finite-horizon value iteration: for `t = H−1, …, 0` and every state reachable at
/// `t`, `backup(t, s, next)` returns the kept plans, where `next` is turn `t+1`'s layer
/// (`None` at the last turn).
pub(crate) fn backward(
    tables: &Tables,
    horizon: usize,
    backup: impl Fn(usize, usize, Option<&[Vec<Plan>]>) -> Result<Kept> + Sync + Send,
) -> Result<(Vec<Layer>, Vec<StepStats>)> {
    let reach = reachable_by_turn(tables, horizon);
    let ns = tables.num_states();
    let mut layers: Vec<Vec<Vec<Plan>>> = vec![Vec::new(); horizon];
    let mut steps = Vec::with_capacity(horizon);
    for t in (0..horizon).rev() {
        let next = layers.get(t + 1).map(Vec::as_slice);
        let kept = crate::solver::map_states(&reach[t], |s| backup(t, s, next))?;
        let mut layer = vec![Vec::new(); ns];
        let mut step = StepStats { turn: t, states: reach[t].len(), ..StepStats::default() };
        for (&s, k) in reach[t].iter().zip(kept) {
            step.generated += k.generated;
            step.kept += k.plans.len();
            layer[s] = k.plans;
        }
        layers[t] = layer;
        steps.push(step);
    }
    Ok((layers, steps))
}

/// The budget check shared by the enumerating solvers.
pub(crate) fn check_budget(what: &'static str, needed: f64, limit: u64) -> Result<()> {
    if needed > limit as f64 { Err(Error::BudgetExceeded { what, needed, limit }) } else { Ok(()) }
}

pub(crate) fn solution(
    tables: &Tables,
    layers: Vec<Vec<Vec<Plan>>>,
    horizon: Option<usize>,
    steps: Vec<StepStats>,
    points: Option<PointStats>,
) -> PlanSolution {
    PlanSolution {
        layers,
        horizon,
        initial_state: tables.initial_state(),
        prior: DVector::from_column_slice(tables.prior()),
        steps,
        points,
    }
}

/// The horizon every finite-horizon plan solver needs.
pub(crate) fn finite_horizon(tables: &Tables) -> Result<usize> {
    tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact small integers and dyadic values
mod tests {
    use super::*;

    fn plan(alpha: Vec<f64>) -> Plan {
        Plan { robot_action: 0, continuation: vec![], alpha, policy: vec![] }
    }

    #[test]
    fn pointwise_pruning_keeps_the_first_of_equals_and_drops_dominated() {
        let mut k = Kept::new(Pruning::Pointwise);
        for a in [vec![1.0, 0.0], vec![0.0, 1.0], vec![1.0, 0.0], vec![0.5, 0.4], vec![2.0, 0.0]] {
            let aa = a.clone();
            k.offer(&a, || plan(aa));
        }
        let kept: Vec<&[f64]> = k.plans.iter().map(|p| p.alpha.as_slice()).collect();
        assert_eq!(kept, vec![&[0.0, 1.0][..], &[0.5, 0.4][..], &[2.0, 0.0][..]]);
        assert_eq!(k.generated, 5);
        let mut none = Kept::new(Pruning::None);
        none.offer(&[1.0], || plan(vec![1.0]));
        none.offer(&[1.0], || plan(vec![1.0]));
        assert_eq!(none.plans.len(), 2);
    }

    #[test]
    fn the_rational_answer_takes_the_best_action_and_alpha_is_its_q() {
        let (mut q, mut pi, mut alpha) = (vec![0.0; 4], vec![0.0; 4], vec![0.0; 2]);
        // two human actions × two objectives, layout h·|Θ| + θ
        let reward = [1.0, 0.0, 0.0, 1.0];
        let cont = [0.0, 0.0, 0.0, 3.0];
        answer(Answer::Model(Rationality::rational()), &reward, &cont, 0.5, 2, &mut q, &mut pi, &mut alpha);
        assert_eq!(q, vec![1.0, 0.0, 0.0, 2.5]);
        assert_eq!(pi, vec![1.0, 0.0, 0.0, 1.0]);
        assert_eq!(alpha, vec![1.0, 2.5]);
    }

    #[test]
    fn the_mixed_radix_counter_visits_every_combination_once() {
        let plans = vec![plan(vec![0.0]); 3];
        let slots = vec![
            Slot { human: 0, prob: 1.0, choices: Some(&plans[..2]) },
            Slot { human: 1, prob: 1.0, choices: None },
            Slot { human: 2, prob: 1.0, choices: Some(&plans[..3]) },
        ];
        let mut idx = vec![0; 3];
        let mut seen = vec![idx.clone()];
        while advance(&mut idx, &slots) {
            seen.push(idx.clone());
        }
        assert_eq!(seen.len(), 6);
        assert_eq!(combinations(&slots), 6.0);
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), 6);
    }
}
