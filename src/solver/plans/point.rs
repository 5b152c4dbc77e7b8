//! Point-based value iteration over conditional plans (finite and discounted infinite
//! horizons).

use std::time::Instant;

use super::alpha::{
    self, Answer, Kept, Slot, answer, backward, combinations, continuation_of, continuation_values, dot,
    reachable_by_turn, slots,
};
use super::{Plan, PlanSolution, Pruning, StepStats};
use crate::belief::SimplexGrid;
use crate::error::{Error, Result, check_param};
use crate::game::{Compiled, Tables};
use crate::human::{ChoiceRule, HumanKind, HumanModel, LiteralHuman};
use crate::limits::{Limits, SharedMeter};
use crate::solver::{Observer, Run, Solver, SweepOptions, Termination};
use crate::tol;

/// What the point-based solver did.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct PointStats {
    /// The belief set's final size.
    pub points: usize,
    /// How many of them are grid points (the prior and the simplex grid).
    pub grid_points: usize,
    /// Expansion rounds run (each adds beliefs reached from the set and re-solves).
    pub expansion_rounds: usize,
    /// Backups over all states: the horizon for a finite game (per round), sweeps for an
    /// infinite one (summed over rounds).
    pub sweeps: usize,
    /// The last sweep's Bellman residual `max_{s, b ∈ B} |V_k+1(s, b) − V_k(s, b)|`
    /// (infinite horizon only).
    pub residual: Option<f64>,
    /// Whether the residual fell below the tolerance (always true for a finite horizon).
    pub converged: bool,
    /// The belief set.
    pub beliefs: Vec<Vec<f64>>,
}

/// Point-based value iteration (Pineau et al. 2003) with the generalized Bellman update;
/// its solution concept is a commitment ([`Concept::Commitment`](crate::solver::Concept::Commitment)).
///
/// The value function is the same set of conditional plans as [`super::PlanSolver`]'s,
/// but each backup keeps only the best plan found at each belief of a set `B`:
///
/// - `B` starts as the prior and the grid of the simplex at `resolution` (every `b` with
///   entries in multiples of `1/resolution`), and grows by expansion, up to `points`
///   beliefs: after a solve, the posteriors `b'(θ) ∝ π_θ(a_H)·b(θ)` (eq. 2) of the best
///   plan at every `(t, s, b)` are candidates, and the farthest from `B` (L1) are added
///   first; then it solves again.
/// - A point backup at `(t, s, b)` and robot action `a_R` enumerates every continuation
///   if there are at most `enumeration_limit` of them (exact at `b`); otherwise it starts
///   from the subgame-perfect choice (each continuation best at its own posterior,
///   iterated with the human's answer to a fixed point) and improves `b·α` by coordinate
///   ascent over the continuations.
/// - Finite horizon: one backward pass over turns per round. No horizon (γ < 1): sweeps
///   of a stationary set until the Bellman residual is below the tolerance
///   ([`SweepOptions`], at most 10 000 sweeps per round by default); the residual is
///   reported, not hidden.
///
/// Every plan it keeps is a real plan, so its value is never above the exact plan value
/// ([`super::PlanSolver`] with [`Pruning::None`]).
///
/// # Errors
/// [`Error::InvalidParameter`] from the builders; from `solve`, the literal human's
/// errors ([`LiteralHuman::new`]), a choice rule whose output is not a distribution, and
/// [`Error::NotConverged`] under strict sweep options; [`Error::BudgetExceeded`] when the
/// belief points, candidate beliefs or held plans pass the game's memory budget or the
/// plans it evaluates its work budget ([`crate::limits`]); [`Error::NonFinite`] if a plan's
/// value overflows.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{PlanSolver, PointBasedSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let human = HumanModel::pedagogic(Rational);
/// let pb = PointBasedSolver::new(human.clone()).with_points(16)?.solve(&game, Run::default())?;
/// let exact = PlanSolver::new(human).solve(&game, Run::default())?;
/// assert!(pb.expected_value() <= exact.expected_value() + 1e-12);
/// let stats = pb.point_stats().unwrap();
/// assert!(stats.points <= 16 && stats.converged);
/// assert_eq!(pb.horizon(), Some(2));
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PointBasedSolver {
    human: HumanModel,
    resolution: usize,
    points: usize,
    rounds: usize,
    sweeps: SweepOptions,
    enumeration_limit: u64,
}

impl PointBasedSolver {
    /// The solver for a human model: grid resolution 2, at most 64 points, 4 expansion
    /// rounds, residual tolerance 1e-9, 10 000 sweeps, enumeration limit 4096.
    pub fn new(human: HumanModel) -> Self {
        let sweeps = SweepOptions::default().with_max_sweeps(10_000).unwrap_or_default();
        Self { human, resolution: 2, points: 64, rounds: 4, sweeps, enumeration_limit: 4096 }
    }

    /// The grid resolution `k ≥ 1`: grid beliefs have entries in multiples of `1/k`
    /// (`C(k + |Θ| − 1, |Θ| − 1)` of them; `k = 1` gives the simplex's vertices).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `k = 0`.
    pub fn with_resolution(self, k: usize) -> Result<Self> {
        crate::prob::check_resolution(k)?;
        Ok(Self { resolution: k, ..self })
    }

    /// The belief set's size: at most `n ≥ 1` beliefs (but never fewer than the prior and
    /// the grid).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `n = 0`.
    pub fn with_points(self, n: usize) -> Result<Self> {
        check_param(n != 0, "points", 0.0, "at least 1 belief point")?;
        Ok(Self { points: n, ..self })
    }

    /// The number of expansion rounds (0: the prior and the grid only).
    pub fn with_expansion_rounds(self, rounds: usize) -> Self {
        Self { rounds, ..self }
    }

    /// The sweep settings for infinite horizons.
    pub fn with_sweeps(self, sweeps: SweepOptions) -> Self {
        Self { sweeps, ..self }
    }

    /// The largest number of continuations a point backup enumerates exhaustively.
    pub fn with_enumeration_limit(self, limit: u64) -> Self {
        Self { enumeration_limit: limit, ..self }
    }

    /// The human model.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }
}

impl Solver for PointBasedSolver {
    type Output = PlanSolution;

    /// Without a horizon, the discounted infinite-horizon game.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PointBasedSolver;
    /// let w = CountChefWorld::table1().with_discount(0.9, None)?;
    /// let game = CompiledGame::new(&w)?;
    /// let sol = PointBasedSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
    /// let stats = sol.point_stats().unwrap();
    /// assert_eq!(sol.horizon(), None);
    /// assert!(stats.converged && stats.residual.unwrap() < 1e-9);
    /// assert!((sol.expected_value() - 0.9).abs() < 1e-9); // every recipe in two turns: γ·1
    /// # Ok::<(), cirl::Error>(())
    /// ```
    fn solve<M: Compiled + ?Sized>(&self, game: &M, mut run: Run<'_>) -> Result<PlanSolution> {
        let tables = game.tables();
        let limits = &run.limits_for(game);
        let observer = run.observer();
        let literal = (self.human.kind() == HumanKind::Literal).then(|| self.human.literal_table(tables, limits));
        let literal = literal.transpose()?;
        let (literal, rule) = (literal.as_ref(), self.human.rule().as_ref());
        let work = SharedMeter::work(limits, "plan evaluations and belief distances (point-based solver)");
        let ctx = Ctx { solver: self, tables, limits, literal, rule, work };
        let mut beliefs = initial_beliefs(tables.prior().as_slice(), self.resolution, limits)?;
        let grid_points = beliefs.len();
        let target = self.points.max(grid_points);
        // The belief set, before it is grown: `target` points of |Θ| numbers.
        let nt = tables.num_objectives() as f64;
        limits.check_memory("bytes of the point-based solver's beliefs", target as f64 * (nt * 8.0 + 24.0))?;
        let horizon = tables.horizon();
        alpha::check_layers(tables, limits, horizon.map_or(2.0, |h| h as f64))?;
        let reach = match horizon {
            Some(h) => reachable_by_turn(tables, h),
            None => vec![(0..tables.num_states()).filter(|&s| !tables.terminal_at(s)).collect()],
        };
        let mut stats = PointStats { grid_points, converged: true, ..PointStats::default() };
        let mut steps = Vec::new();
        let mut layers: Vec<Vec<Vec<Plan>>> = Vec::new();
        for round in 0..=self.rounds {
            match horizon {
                Some(h) => {
                    let (l, s) = backward(tables, limits, h, "point-based", observer, |t, s, next| {
                        ctx.backup_all(&beliefs, t, s, next)
                    })?;
                    layers = l;
                    steps.extend(s);
                    stats.sweeps += h;
                }
                None => {
                    let warm = layers.pop();
                    let (layer, residual, sweeps, converged) =
                        ctx.sweeps(&beliefs, &reach[0], warm, &mut steps, observer)?;
                    layers = vec![layer];
                    stats.sweeps += sweeps;
                    stats.residual = Some(residual);
                    stats.converged = converged;
                }
            }
            if round == self.rounds || beliefs.len() >= target {
                break;
            }
            if !ctx.expand(&mut beliefs, &layers, &reach, target)? {
                break;
            }
            stats.expansion_rounds += 1;
        }
        if let Some(residual) = stats.residual {
            self.sweeps.check("the point-based value iteration", stats.sweeps, residual)?;
        }
        stats.points = beliefs.len();
        stats.beliefs = beliefs;
        let termination = match stats.residual {
            Some(r) => Termination::sweeps(stats.sweeps, r, stats.converged, 0, 0),
            None => Termination::backward(stats.sweeps, 0, 0),
        };
        Ok(alpha::solution(tables, layers, horizon, steps, Some(stats), termination))
    }
}

struct Ctx<'a> {
    solver: &'a PointBasedSolver,
    tables: &'a Tables,
    limits: &'a Limits,
    literal: Option<&'a LiteralHuman>,
    rule: &'a dyn ChoiceRule,
    /// Candidate plans evaluated by the point backups, and the belief expansion's
    /// distance updates.
    work: SharedMeter,
}

/// Scratch buffers of one point backup.
struct Scratch {
    cont: Vec<f64>,
    q: Vec<f64>,
    pi: Vec<f64>,
    alpha: Vec<f64>,
}

impl Ctx<'_> {
    /// The best plan found at every belief of `B`, pruned pointwise.
    fn backup_all(&self, beliefs: &[Vec<f64>], t: usize, s: usize, next: Option<&[Vec<Plan>]>) -> Result<Kept> {
        let mut kept = Kept::new(Pruning::Pointwise, self.limits);
        let all: Vec<Vec<Slot<'_>>> = (0..self.tables.nr(s)).map(|r| slots(self.tables, s, r, next)).collect();
        for b in beliefs {
            let plan = self.backup(t, s, b, &all)?;
            let a = plan.alpha.clone();
            kept.offer(a.as_slice(), || plan)?;
        }
        self.work.add(kept.steps())?;
        Ok(kept)
    }

    fn answer_for(&self, t: usize, s: usize, r: usize) -> Answer<'_> {
        if let Some(l) = self.literal { Answer::Fixed(l.policy_block(t, s, r)) } else { Answer::Rule(self.rule) }
    }

    /// The best plan found at `(t, s, b)` (see [`PointBasedSolver`]).
    fn backup(&self, t: usize, s: usize, b: &[f64], all: &[Vec<Slot<'_>>]) -> Result<Plan> {
        let tables = self.tables;
        let nt = tables.num_objectives();
        let nh = tables.nh(s);
        let mut w =
            Scratch { cont: vec![0.0; nh * nt], q: vec![0.0; nh * nt], pi: vec![0.0; nh * nt], alpha: vec![0.0; nt] };
        let mut best: Option<(f64, Plan)> = None;
        for (r, sl) in all.iter().enumerate() {
            let (how, reward, gamma) = (self.answer_for(t, s, r), tables.reward_block(s, r), tables.discount());
            let mut pb = PointBackup { sl, b, s, how, reward, gamma, nt, w: &mut w, work: &self.work };
            let idx =
                if combinations(sl) <= self.solver.enumeration_limit as f64 { pb.enumerate()? } else { pb.improve()? };
            let v = pb.evaluate(&idx)?;
            if best.as_ref().is_none_or(|(bv, _)| v > bv + tol::ROBOT_TIE) {
                best = Some((v, alpha::plan(r, continuation_of(sl, &idx), &w.alpha, &w.pi, nt)));
            }
        }
        best.map(|(_, p)| p).ok_or(Error::EmptySet { what: "robot actions", context: Some(format!("state {s}")) })
    }

    /// Sweeps of the stationary set until the residual is below the tolerance.
    fn sweeps(
        &self,
        beliefs: &[Vec<f64>],
        states: &[usize],
        warm: Option<Vec<Vec<Plan>>>,
        steps: &mut Vec<StepStats>,
        observer: &mut dyn Observer,
    ) -> Result<(Vec<Vec<Plan>>, f64, usize, bool)> {
        let start = Instant::now();
        let ns = self.tables.num_states();
        let (tolerance, max_sweeps) = (self.solver.sweeps.tolerance(), self.solver.sweeps.max_sweeps());
        let mut layer = warm;
        let mut residual = f64::INFINITY;
        let mut sweeps = 0;
        while sweeps < max_sweeps {
            let prev = layer.as_deref();
            let kept = crate::solver::map_states(states, |s| self.backup_all(beliefs, 0, s, prev))?;
            let mut next = vec![Vec::new(); ns];
            let mut step = StepStats { turn: steps.len(), states: states.len(), ..StepStats::default() };
            residual = 0.0;
            for (&s, k) in states.iter().zip(kept) {
                step.generated += k.generated;
                step.kept += k.plans.len();
                for b in beliefs {
                    let old = prev.map_or(0.0, |l| best_value(&l[s], b));
                    residual = f64::max(residual, (best_value(&k.plans, b) - old).abs());
                }
                alpha::check_alphas(&k.plans, || format!("sweep {}, state {s}", sweeps + 1))?;
                next[s] = k.plans;
            }
            steps.push(step);
            // This sweep's plans and the previous sweep's are held together.
            let held: u64 = next.iter().chain(prev.into_iter().flatten()).map(|p| alpha::plans_bytes(p)).sum();
            self.limits.check_memory("bytes of the conditional plans", held as f64)?;
            layer = Some(next);
            sweeps += 1;
            let p = crate::solver::progress("point-based", "sweeps", sweeps as u64, Some(max_sweeps as u64), start);
            crate::solver::report(observer, &p)?;
            if residual < tolerance {
                break;
            }
        }
        let converged = residual < tolerance;
        Ok((layer.unwrap_or_else(|| vec![Vec::new(); ns]), residual, sweeps, converged))
    }

    /// Adds the posteriors of the best plans, farthest first, up to `target` beliefs.
    /// Returns whether any was added.
    fn expand(
        &self,
        beliefs: &mut Vec<Vec<f64>>,
        layers: &[Vec<Vec<Plan>>],
        reach: &[Vec<usize>],
        target: usize,
    ) -> Result<bool> {
        let tables = self.tables;
        let nt = tables.num_objectives();
        // The candidates, before they are collected: one per (turn, state, belief, human
        // action).
        let count: f64 = layers
            .iter()
            .zip(reach)
            .map(|(_, states)| states.iter().map(|&s| tables.nh(s) as f64).sum::<f64>())
            .sum::<f64>()
            * beliefs.len() as f64;
        self.limits
            .check_memory("bytes of the point-based solver's candidate beliefs", count * (nt as f64 * 8.0 + 32.0))?;
        let mut candidates: Vec<Vec<f64>> = Vec::new();
        let mut post = vec![0.0; nt];
        for (layer, states) in layers.iter().zip(reach) {
            for &s in states {
                let plans = &layer[s];
                if plans.is_empty() {
                    continue;
                }
                for b in beliefs.iter() {
                    let values: Vec<f64> = plans.iter().map(|p| dot(b, &p.alpha)).collect();
                    let plan = &plans[crate::robot::argmax_first(&values)];
                    for h in 0..tables.nh(s) {
                        if crate::belief::posterior_into(b, |k| plan.policy[(h, k)], &mut post).is_some() {
                            candidates.push(post.clone());
                        }
                    }
                }
            }
        }
        let before = beliefs.len();
        let mut dist: Vec<f64> = candidates.iter().map(|c| min_distance(c, beliefs)).collect();
        while beliefs.len() < target {
            let Some((i, &d)) = dist.iter().enumerate().fold(None, |acc: Option<(usize, &f64)>, (i, d)| match acc {
                Some((_, bd)) if bd >= d => acc,
                _ => Some((i, d)),
            }) else {
                break;
            };
            if d <= 1e-9 {
                break;
            }
            let c = candidates[i].clone();
            self.work.add(candidates.len() as u64)?;
            for (dj, cj) in dist.iter_mut().zip(&candidates) {
                *dj = dj.min(l1(cj, &c));
            }
            beliefs.push(c);
        }
        Ok(beliefs.len() > before)
    }
}

fn l1(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

fn min_distance(c: &[f64], set: &[Vec<f64>]) -> f64 {
    set.iter().map(|b| l1(c, b)).fold(f64::INFINITY, f64::min)
}

/// `max_plans b·α`, 0 with no plans (the value of a game that has ended).
fn best_value(plans: &[Plan], b: &[f64]) -> f64 {
    if plans.is_empty() { 0.0 } else { plans.iter().map(|p| dot(b, &p.alpha)).fold(f64::NEG_INFINITY, f64::max) }
}

/// The prior followed by the points of [`SimplexGrid`] at resolution `k`, the prior's
/// duplicate left out.
fn initial_beliefs(prior: &[f64], k: usize, limits: &crate::limits::Limits) -> Result<Vec<Vec<f64>>> {
    let grid = SimplexGrid::with_limits(prior.len(), k, limits)?;
    let mut out = vec![prior.to_vec()];
    out.extend(grid.points().iter().filter(|g| l1(g, prior) > 1e-12).cloned());
    Ok(out)
}

/// One point backup's fixed inputs: the slots of `(t, s, a_R)`, the belief, the human's
/// answer, the rewards and γ, with the scratch buffers.
struct PointBackup<'p, 'a> {
    sl: &'p [Slot<'a>],
    b: &'p [f64],
    s: usize,
    how: Answer<'p>,
    reward: &'p [f64],
    gamma: f64,
    nt: usize,
    w: &'p mut Scratch,
    /// One step per evaluated plan: a backup may evaluate thousands.
    work: &'p SharedMeter,
}

impl PointBackup<'_, '_> {
    /// `b·α` of the plan with continuation choices `idx`; leaves `w.alpha` and `w.pi` set.
    fn evaluate(&mut self, idx: &[usize]) -> Result<f64> {
        self.work.add(1)?;
        let w = &mut *self.w;
        continuation_values(self.sl, idx, self.nt, &mut w.cont);
        answer(self.how, self.s, self.reward, &w.cont, self.gamma, self.nt, &mut w.q, &mut w.pi, &mut w.alpha)?;
        Ok(self.b.iter().zip(&w.alpha).map(|(x, y)| x * y).sum())
    }

    /// The best continuation at `b` by enumeration (the first on ties).
    fn enumerate(&mut self) -> Result<Vec<usize>> {
        let mut idx = vec![0; self.sl.len()];
        let mut best = (f64::NEG_INFINITY, idx.clone());
        loop {
            let v = self.evaluate(&idx)?;
            if v > best.0 + tol::ROBOT_TIE {
                best = (v, idx.clone());
            }
            if !alpha::advance(&mut idx, self.sl) {
                break;
            }
        }
        Ok(best.1)
    }

    /// The subgame-perfect start and coordinate ascent (see [`PointBasedSolver`]).
    fn improve(&mut self) -> Result<Vec<usize>> {
        const START_ITER: usize = 50;
        const ASCENT_ROUNDS: usize = 20;
        let (b, nt) = (self.b, self.nt);
        let nh = self.reward.len() / nt;
        let mut idx = vec![0; self.sl.len()];
        for _ in 0..START_ITER {
            self.evaluate(&idx)?;
            // Each continuation best at its own posterior b'(θ) ∝ π_θ(h)·b(θ) (or at b if no
            // objective in the support takes h).
            let pi = &self.w.pi;
            let next: Vec<usize> = self
                .sl
                .iter()
                .map(|slot| {
                    let Some(choices) = slot.choices else { return 0 };
                    let pv = crate::human::table(pi, nh);
                    let lik = |k: usize| pv[(slot.human, k)];
                    let evidence: f64 = b.iter().enumerate().map(|(k, x)| x * lik(k)).sum();
                    let values: Vec<f64> = choices
                        .iter()
                        .map(|p| {
                            if evidence > 0.0 {
                                p.alpha.iter().zip(b).enumerate().map(|(k, (a, x))| a * x * lik(k)).sum::<f64>()
                                    / evidence
                            } else {
                                dot(b, &p.alpha)
                            }
                        })
                        .collect();
                    crate::robot::argmax_first(&values)
                })
                .collect();
            if next == idx {
                break;
            }
            idx = next;
        }
        let mut current = self.evaluate(&idx)?;
        for _ in 0..ASCENT_ROUNDS {
            let mut improved = false;
            for j in 0..self.sl.len() {
                let keep = idx[j];
                let mut best_c = keep;
                for c in 0..self.sl[j].radix() {
                    if c == keep {
                        continue;
                    }
                    idx[j] = c;
                    let v = self.evaluate(&idx)?;
                    if v > current + tol::ROBOT_TIE {
                        current = v;
                        best_c = c;
                        improved = true;
                    }
                }
                idx[j] = best_c;
            }
            if !improved {
                break;
            }
        }
        Ok(idx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_covers_the_simplex() {
        let b = initial_beliefs(&[0.5, 0.5], 2, &Default::default()).unwrap();
        assert_eq!(b, vec![vec![0.5, 0.5], vec![1.0, 0.0], vec![0.0, 1.0]]);
        // C(2 + 3 − 1, 2) = 6 grid points for three objectives, plus a prior off the grid.
        let b = initial_beliefs(&[0.2, 0.3, 0.5], 2, &Default::default()).unwrap();
        assert_eq!(b.len(), 7);
        assert!(b.iter().all(|p| (p.iter().sum::<f64>() - 1.0).abs() < 1e-15));
    }
}
