//! The α-vector core shared by the plan solvers: the human's answer to a plan, pruning,
//! continuation slots, and the backward driver.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use super::{Plan, PlanSolution, Pruning, StepStats};
use crate::error::{Error, Result, check_finite};
use crate::game::{ObjectiveId, RobotActionId, StateId, Tables};
use crate::human::rules::{self, ChoiceContext, ChoiceRule};
use crate::human::{table, table_mut};
use crate::limits::{Limits, Meter};
use crate::solver::{Observer, Termination};
use crate::tol;

/// The plans of one turn, per state.
pub(crate) type Layer = Vec<Vec<Plan>>;

/// How the human answers a plan: her choice rule over Q (pedagogic: a best reply to the
/// commitment), or a fixed likelihood table (the literal human's π_lit for this
/// `(t, s, a_R)`).
#[derive(Clone, Copy)]
pub(crate) enum Answer<'a> {
    Rule(&'a dyn ChoiceRule),
    Fixed(&'a [f64]),
}

/// The human's answer to one plan at state `s`: from the continuation values
/// `cont[θ·|A_H| + h] = Σ_s' T·α_σ(h, s')(θ)`, writes `q = r + γ·cont`, `pi` and `alpha`
/// (every table `|A_H| × |Θ|`, column-major).
#[allow(clippy::too_many_arguments)]
pub(crate) fn answer(
    how: Answer<'_>,
    s: usize,
    reward: &[f64],
    cont: &[f64],
    gamma: f64,
    nt: usize,
    q: &mut [f64],
    pi: &mut [f64],
    alpha: &mut [f64],
) -> Result<()> {
    for ((qi, r), c) in q.iter_mut().zip(reward).zip(cont) {
        *qi = r + gamma * c;
    }
    check_finite("a conditional plan's Q value", q.iter().copied(), || format!("state {s}"))?;
    let nh = reward.len() / nt;
    match how {
        Answer::Rule(rule) => {
            for (th, (qc, pc)) in q.chunks(nh).zip(pi.chunks_mut(nh)).enumerate() {
                rules::apply(rule, &ChoiceContext::new(ObjectiveId::new(th), StateId::new(s)), qc, pc)?;
            }
        }
        Answer::Fixed(p) => pi.copy_from_slice(p),
    }
    let (pv, qv) = (table(pi, nh), table(q, nh));
    for (th, a) in alpha.iter_mut().enumerate() {
        *a = pv.column(th).dot(&qv.column(th));
    }
    check_finite("a conditional plan's value α", alpha.iter().copied(), || format!("state {s}"))?;
    Ok(())
}

/// `b · α`.
pub(crate) fn dot(b: &[f64], a: &DVector<f64>) -> f64 {
    b.iter().zip(a.iter()).map(|(x, y)| x * y).sum()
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
    /// One step per candidate and one per dominance check against a kept plan: the cost
    /// of pruning grows with the kept set, not with the candidates alone.
    work: Meter,
}

/// What the plan solvers' work meter counts.
pub(crate) const PLAN_WORK: &str = "candidate conditional plans and their dominance checks (plan solvers)";

impl Kept {
    /// An empty set whose offers count against `limits`' work budget.
    pub(crate) fn new(pruning: Pruning, limits: &Limits) -> Self {
        Self { pruning, plans: Vec::new(), generated: 0, work: limits.work_meter(PLAN_WORK) }
    }

    /// Offers a candidate with α `alpha`; `make` builds the plan only if it is kept.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] once the candidates and their dominance checks pass the
    /// work budget.
    pub(crate) fn offer(&mut self, alpha: &[f64], make: impl FnOnce() -> Plan) -> Result<()> {
        self.generated += 1;
        let checks = if self.pruning == Pruning::Pointwise { self.plans.len() as u64 } else { 0 };
        self.work.add(1 + checks)?;
        if self.pruning == Pruning::Pointwise {
            if self.plans.iter().any(|u| dominates(u.alpha.as_slice(), alpha)) {
                return Ok(());
            }
            self.plans.retain(|u| !dominates(alpha, u.alpha.as_slice()));
        }
        self.plans.push(make());
        Ok(())
    }

    /// The steps counted so far.
    pub(crate) fn steps(&self) -> u64 {
        self.work.used()
    }
}

/// A kept plan from scratch buffers.
pub(crate) fn plan(r: usize, continuation: Vec<Option<usize>>, alpha: &[f64], pi: &[f64], nt: usize) -> Plan {
    Plan {
        robot_action: RobotActionId::new(r),
        continuation,
        alpha: DVector::from_column_slice(alpha),
        policy: DMatrix::from_column_slice(pi.len() / nt, nt, pi),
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
    for h in 0..tables.nh(s) {
        let (states, probs) = tables.trans(s, r, h);
        for (&sn, &p) in states.iter().zip(probs) {
            let choices = next.filter(|_| !tables.terminal_at(sn.index())).map(|layer| layer[sn.index()].as_slice());
            out.push(Slot { human: h, prob: p, choices });
        }
    }
    out
}

/// `cont[θ·|A_H| + h] = Σ_slots of h  prob·α_choice(θ)` for the choice `idx[j]` of each slot.
pub(crate) fn continuation_values(slots: &[Slot<'_>], idx: &[usize], nt: usize, cont: &mut [f64]) {
    cont.fill(0.0);
    let mut c = table_mut(cont, cont.len() / nt);
    for (sl, &i) in slots.iter().zip(idx) {
        if let Some(choices) = sl.choices {
            for (x, v) in c.row_mut(sl.human).iter_mut().zip(choices[i].alpha.iter()) {
                *x += sl.prob * v;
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
    let s0 = tables.initial_state().index();
    now[s0] = !tables.terminal_at(s0);
    for _ in 0..horizon {
        let states: Vec<usize> = (0..ns).filter(|&s| now[s]).collect();
        let mut next = vec![false; ns];
        for &s in &states {
            for r in 0..tables.nr(s) {
                for h in 0..tables.nh(s) {
                    for &sn in tables.trans(s, r, h).0 {
                        next[sn.index()] = !tables.terminal_at(sn.index());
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
/// (`None` at the last turn). Reports each turn to `observer` as `solver`.
pub(crate) fn backward(
    tables: &Tables,
    limits: &Limits,
    horizon: usize,
    solver: &'static str,
    observer: &mut dyn Observer,
    backup: impl Fn(usize, usize, Option<&[Vec<Plan>]>) -> Result<Kept> + Sync + Send,
) -> Result<(Vec<Layer>, Vec<StepStats>)> {
    let start = Instant::now();
    let ns = tables.num_states();
    check_layers(tables, limits, horizon as f64)?;
    let mut memory = limits.memory_meter("bytes of the conditional plans");
    let mut work = limits.work_meter(PLAN_WORK);
    let reach = reachable_by_turn(tables, horizon);
    // At least one candidate per robot action at every reachable (t, s): past the budget,
    // the solve is refused before its first backup.
    limits.check_work(
        "candidate conditional plans (plan solvers), at least (a bound from the reachable states)",
        crate::solver::bound::plan_work(tables, &reach),
    )?;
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
            memory.add(plans_bytes(&k.plans))?;
            work.add(k.steps())?;
            check_alphas(&k.plans, || format!("turn {t}, state {s}"))?;
            layer[s] = k.plans;
        }
        layers[t] = layer;
        steps.push(step);
        let p = crate::solver::progress(solver, "turns", (horizon - t) as u64, Some(horizon as u64), start);
        crate::solver::report(observer, &p)?;
    }
    Ok((layers, steps))
}

/// [`Error::BudgetExceeded`] unless `layers` layers of per-state plan lists and reachable
/// sets fit in the memory budget (checked before they are allocated).
pub(crate) fn check_layers(tables: &Tables, limits: &Limits, layers: f64) -> Result<()> {
    let per_layer = crate::limits::bytes::<Vec<Plan>>(tables.num_states() as f64)
        + crate::limits::bytes::<usize>(tables.num_states() as f64)
        + 64.0;
    limits.check_memory("bytes of the plan solver's turn layers", layers * per_layer)
}

/// [`Error::NonFinite`] if a plan's α has a NaN or an infinity (sums that overflow).
pub(crate) fn check_alphas(plans: &[Plan], context: impl FnOnce() -> String) -> Result<()> {
    check_finite("a conditional plan's value α", plans.iter().flat_map(|p| p.alpha.iter().copied()), context)
}

/// The estimated bytes of a list of plans.
pub(crate) fn plans_bytes(plans: &[Plan]) -> u64 {
    plans
        .iter()
        .map(|p| {
            std::mem::size_of::<Plan>()
                + p.continuation.len() * std::mem::size_of::<Option<usize>>()
                + (p.alpha.len() + p.policy.len()) * 8
        })
        .sum::<usize>() as u64
}

/// The solution of a plan solver.
pub(crate) fn solution(
    tables: &std::sync::Arc<Tables>,
    layers: Vec<Vec<Vec<Plan>>>,
    horizon: Option<usize>,
    steps: Vec<StepStats>,
    points: Option<super::PointStats>,
    termination: Termination,
) -> PlanSolution {
    let (tables, values) = (std::sync::Arc::clone(tables), DVector::zeros(tables.num_objectives()));
    let mut sol = PlanSolution { tables, layers, horizon, steps, points, values, termination };
    if let Some(p) = sol.root_plan() {
        sol.values = p.alpha.clone();
    }
    sol
}

/// The horizon every finite-horizon plan solver needs.
pub(crate) fn finite_horizon(tables: &Tables) -> Result<usize> {
    tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact small integers and dyadic values
mod tests {
    use super::*;
    use crate::human::Rational;

    fn plan_with(alpha: Vec<f64>) -> Plan {
        Plan {
            robot_action: RobotActionId::new(0),
            continuation: vec![],
            alpha: DVector::from_vec(alpha),
            policy: DMatrix::zeros(0, 0),
        }
    }

    #[test]
    fn pointwise_pruning_keeps_the_first_of_equals_and_drops_dominated() {
        let mut k = Kept::new(Pruning::Pointwise, &Limits::default());
        for a in [vec![1.0, 0.0], vec![0.0, 1.0], vec![1.0, 0.0], vec![0.5, 0.4], vec![2.0, 0.0]] {
            let aa = a.clone();
            k.offer(&a, || plan_with(aa)).unwrap();
        }
        let kept: Vec<&[f64]> = k.plans.iter().map(|p| p.alpha.as_slice()).collect();
        assert_eq!(kept, vec![&[0.0, 1.0][..], &[0.5, 0.4][..], &[2.0, 0.0][..]]);
        assert_eq!(k.generated, 5);
        // 5 candidates; checks against 0, 1, 2, 2 and 3 kept plans.
        assert_eq!(k.steps(), 5 + 8);
        let mut none = Kept::new(Pruning::None, &Limits::default());
        none.offer(&[1.0], || plan_with(vec![1.0])).unwrap();
        none.offer(&[1.0], || plan_with(vec![1.0])).unwrap();
        assert_eq!(none.plans.len(), 2);
        // A budget of 3 steps: the first two offers cost 1 and 1 + 1 (one check), the third
        // 1 + 2 passes it.
        let mut small = Kept::new(Pruning::Pointwise, &Limits::default().with_work(3).unwrap());
        small.offer(&[1.0, 0.0], || plan_with(vec![1.0, 0.0])).unwrap();
        small.offer(&[0.0, 1.0], || plan_with(vec![0.0, 1.0])).unwrap();
        assert!(matches!(small.offer(&[0.5, 0.6], || plan_with(vec![0.5, 0.6])), Err(Error::BudgetExceeded { .. })));
    }

    #[test]
    fn the_rational_answer_takes_the_best_action_and_alpha_is_its_q() {
        let (mut q, mut pi, mut alpha) = (vec![0.0; 4], vec![0.0; 4], vec![0.0; 2]);
        // two human actions × two objectives, column-major (θ·|A_H| + h)
        let reward = [1.0, 0.0, 0.0, 1.0];
        let cont = [0.0, 0.0, 0.0, 3.0];
        answer(Answer::Rule(&Rational), 0, &reward, &cont, 0.5, 2, &mut q, &mut pi, &mut alpha).unwrap();
        assert_eq!(q, vec![1.0, 0.0, 0.0, 2.5]);
        assert_eq!(pi, vec![1.0, 0.0, 0.0, 1.0]);
        assert_eq!(alpha, vec![1.0, 2.5]);
    }

    #[test]
    fn the_mixed_radix_counter_visits_every_combination_once() {
        let plans = vec![plan_with(vec![0.0]); 3];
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
