//! Point-based value iteration over conditional plans (finite and discounted infinite
//! horizons).

use super::{
    Answer, Kept, Plan, PlanSolution, Pruning, Slot, StepStats, answer, backward, combinations, continuation_of,
    continuation_values, dot, reachable_by_turn, slots,
};
use crate::belief::SimplexGrid;
use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, Tables};
use crate::human::{LiteralHuman, Rationality};
use crate::solver::HumanModel;
use crate::tol;

/// What the point-based solver did.
///
/// # Example
/// See [`PointBasedSolver`].
#[derive(Debug, Clone, PartialEq)]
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

/// Point-based value iteration (Pineau et al. 2003) with the generalized Bellman update.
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
///   of a stationary set until the Bellman residual is below `tolerance`, at most
///   `max_sweeps` per round; the residual is reported, not hidden.
///
/// Every plan it keeps is a real plan, so its value is never above the exact plan value
/// ([`super::PlanSolver`] with [`Pruning::None`]).
///
/// # Errors
/// [`Error::InvalidParameter`] from the builders; from `solve`, the literal human's
/// errors ([`LiteralHuman::new`]).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{PlanSolver, PointBasedSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Rationality::rational();
/// let pb = PointBasedSolver::pedagogic(beta).with_points(16)?.solve(&game)?;
/// let exact = PlanSolver::pedagogic(beta).solve(&game)?;
/// assert!(pb.expected_value() <= exact.expected_value() + 1e-12);
/// let stats = pb.point_stats().unwrap();
/// assert!(stats.points <= 16 && stats.converged);
/// assert_eq!(pb.horizon(), Some(2));
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointBasedSolver {
    model: HumanModel,
    rationality: Rationality,
    resolution: usize,
    points: usize,
    rounds: usize,
    tolerance: f64,
    max_sweeps: usize,
    enumeration_limit: u64,
}

impl PointBasedSolver {
    /// The solver for a pedagogic human: grid resolution 2, at most 64 points, 4
    /// expansion rounds, residual tolerance 1e-9, 10 000 sweeps, enumeration limit 4096.
    ///
    /// # Example
    /// See [`PointBasedSolver`].
    pub fn pedagogic(rationality: Rationality) -> Self {
        Self::new(HumanModel::Pedagogic, rationality)
    }

    /// The solver for the literal human (π_lit).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PointBasedSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = PointBasedSolver::literal(Rationality::rational()).solve(&game)?;
    /// assert!((sol.expected_value() - 17.0 / 24.0).abs() < 1e-12);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn literal(rationality: Rationality) -> Self {
        Self::new(HumanModel::Literal, rationality)
    }

    /// The solver for a human model, with the defaults of [`PointBasedSolver::pedagogic`].
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{HumanModel, PointBasedSolver}};
    /// let s = PointBasedSolver::new(HumanModel::Literal, Rationality::rational());
    /// assert_eq!(s, PointBasedSolver::literal(Rationality::rational()));
    /// ```
    pub fn new(model: HumanModel, rationality: Rationality) -> Self {
        Self {
            model,
            rationality,
            resolution: 2,
            points: 64,
            rounds: 4,
            tolerance: 1e-9,
            max_sweeps: 10_000,
            enumeration_limit: 4096,
        }
    }

    /// The grid resolution `k ≥ 1`: grid beliefs have entries in multiples of `1/k`
    /// (`C(k + |Θ| − 1, |Θ| − 1)` of them; `k = 1` gives the simplex's vertices).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `k = 0`.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::PointBasedSolver};
    /// assert!(PointBasedSolver::pedagogic(Rationality::rational()).with_resolution(0).is_err());
    /// ```
    pub fn with_resolution(mut self, k: usize) -> Result<Self> {
        crate::prob::check_resolution(k)?;
        self.resolution = k;
        Ok(self)
    }

    /// The belief set's size: at most `n ≥ 1` beliefs (but never fewer than the prior and
    /// the grid).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `n = 0`.
    ///
    /// # Example
    /// See [`PointBasedSolver`].
    pub fn with_points(mut self, n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::InvalidParameter { name: "points", value: 0.0, expected: "at least 1 belief point" });
        }
        self.points = n;
        Ok(self)
    }

    /// The number of expansion rounds (0: the prior and the grid only).
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::PointBasedSolver};
    /// let _ = PointBasedSolver::pedagogic(Rationality::rational()).with_expansion_rounds(0);
    /// ```
    pub fn with_expansion_rounds(mut self, rounds: usize) -> Self {
        self.rounds = rounds;
        self
    }

    /// The Bellman-residual tolerance and the sweep limit for infinite horizons.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `tolerance` is finite and > 0 and
    /// `max_sweeps ≥ 1`.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::PointBasedSolver};
    /// let s = PointBasedSolver::pedagogic(Rationality::rational());
    /// assert!(s.with_tolerance(1e-6, 100).is_ok());
    /// assert!(s.with_tolerance(f64::NAN, 100).is_err());
    /// assert!(s.with_tolerance(1e-6, 0).is_err());
    /// ```
    pub fn with_tolerance(mut self, tolerance: f64, max_sweeps: usize) -> Result<Self> {
        crate::prob::check_sweeps(tolerance, max_sweeps)?;
        self.tolerance = tolerance;
        self.max_sweeps = max_sweeps;
        Ok(self)
    }

    /// The largest number of continuations a point backup enumerates exhaustively.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::PointBasedSolver};
    /// let _ = PointBasedSolver::pedagogic(Rationality::rational()).with_enumeration_limit(1);
    /// ```
    pub fn with_enumeration_limit(mut self, limit: u64) -> Self {
        self.enumeration_limit = limit;
        self
    }

    /// Solves a compiled game. See [`PointBasedSolver`] for the errors.
    ///
    /// # Example
    /// See [`PointBasedSolver`].
    pub fn solve<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<PlanSolution> {
        self.solve_tables(game.tables())
    }

    /// Solves a game given as tables; without a horizon, the discounted infinite-horizon
    /// game. See [`PointBasedSolver`] for the errors.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::PointBasedSolver;
    /// let w = CountChefWorld::table1().with_discount(0.9, None)?;
    /// let game = CompiledGame::new(&w)?;
    /// let sol = PointBasedSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// let stats = sol.point_stats().unwrap();
    /// assert_eq!(sol.horizon(), None);
    /// assert!(stats.converged && stats.residual.unwrap() < 1e-9);
    /// assert!((sol.expected_value() - 0.9).abs() < 1e-9); // every recipe in two turns: γ·1
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn solve_tables(&self, tables: &Tables) -> Result<PlanSolution> {
        let literal = match self.model {
            HumanModel::Literal => Some(LiteralHuman::new(tables, self.rationality)?),
            HumanModel::Pedagogic => None,
        };
        let ctx = Ctx { solver: self, tables, literal: literal.as_ref() };
        let mut beliefs = initial_beliefs(tables.prior(), self.resolution)?;
        let grid_points = beliefs.len();
        let target = self.points.max(grid_points);
        let horizon = tables.horizon();
        let reach = match horizon {
            Some(h) => reachable_by_turn(tables, h),
            None => vec![(0..tables.num_states()).filter(|&s| !tables.is_terminal(s)).collect()],
        };
        let mut stats = PointStats {
            points: 0,
            grid_points,
            expansion_rounds: 0,
            sweeps: 0,
            residual: None,
            converged: true,
            beliefs: Vec::new(),
        };
        let mut steps = Vec::new();
        let mut layers: Vec<Vec<Vec<Plan>>> = Vec::new();
        for round in 0..=self.rounds {
            match horizon {
                Some(h) => {
                    let (l, s) = backward(tables, h, |t, s, next| Ok(ctx.backup_all(&beliefs, t, s, next)))?;
                    layers = l;
                    steps.extend(s);
                    stats.sweeps += h;
                }
                None => {
                    let warm = layers.pop();
                    let (layer, residual, sweeps, converged) = ctx.sweeps(&beliefs, &reach[0], warm, &mut steps)?;
                    layers = vec![layer];
                    stats.sweeps += sweeps;
                    stats.residual = Some(residual);
                    stats.converged = converged;
                }
            }
            if round == self.rounds || beliefs.len() >= target {
                break;
            }
            if !ctx.expand(&mut beliefs, &layers, &reach, target) {
                break;
            }
            stats.expansion_rounds += 1;
        }
        stats.points = beliefs.len();
        stats.beliefs = beliefs;
        Ok(super::solution(tables, layers, horizon, steps, Some(stats)))
    }
}

struct Ctx<'a> {
    solver: &'a PointBasedSolver,
    tables: &'a Tables,
    literal: Option<&'a LiteralHuman>,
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
    fn backup_all(&self, beliefs: &[Vec<f64>], t: usize, s: usize, next: Option<&[Vec<Plan>]>) -> Kept {
        let mut kept = Kept::new(Pruning::Pointwise);
        let all: Vec<Vec<Slot<'_>>> =
            (0..self.tables.num_robot_actions(s)).map(|r| slots(self.tables, s, r, next)).collect();
        for b in beliefs {
            let plan = self.backup(t, s, b, &all);
            let alpha = plan.alpha.clone();
            kept.offer(&alpha, || plan);
        }
        kept
    }

    fn answer_for(&self, t: usize, s: usize, r: usize) -> Answer<'_> {
        match self.literal {
            Some(l) => Answer::Fixed(l.policy(t, s, r)),
            None => Answer::Model(self.solver.rationality),
        }
    }

    /// The best plan found at `(t, s, b)` (see [`PointBasedSolver`]).
    fn backup(&self, t: usize, s: usize, b: &[f64], all: &[Vec<Slot<'_>>]) -> Plan {
        let tables = self.tables;
        let nt = tables.num_objectives();
        let nh = tables.num_human_actions(s);
        let mut w =
            Scratch { cont: vec![0.0; nh * nt], q: vec![0.0; nh * nt], pi: vec![0.0; nh * nt], alpha: vec![0.0; nt] };
        let mut best: Option<(f64, Plan)> = None;
        for (r, sl) in all.iter().enumerate() {
            let mut pb = PointBackup {
                sl,
                b,
                how: self.answer_for(t, s, r),
                reward: tables.reward_block(s, r),
                gamma: tables.discount(),
                nt,
                w: &mut w,
            };
            let idx =
                if combinations(sl) <= self.solver.enumeration_limit as f64 { pb.enumerate() } else { pb.improve() };
            let v = pb.evaluate(&idx);
            if best.as_ref().is_none_or(|(bv, _)| v > bv + tol::ROBOT_TIE) {
                let plan = Plan {
                    robot_action: r,
                    continuation: continuation_of(sl, &idx),
                    alpha: w.alpha.clone(),
                    policy: w.pi.clone(),
                };
                best = Some((v, plan));
            }
        }
        best.expect("a non-terminal state has a robot action").1
    }

    /// Sweeps of the stationary set until the residual is below the tolerance.
    fn sweeps(
        &self,
        beliefs: &[Vec<f64>],
        states: &[usize],
        warm: Option<Vec<Vec<Plan>>>,
        steps: &mut Vec<StepStats>,
    ) -> Result<(Vec<Vec<Plan>>, f64, usize, bool)> {
        let ns = self.tables.num_states();
        let mut layer = warm;
        let mut residual = f64::INFINITY;
        let mut sweeps = 0;
        while sweeps < self.solver.max_sweeps {
            let prev = layer.as_deref();
            let kept = crate::solver::map_states(states, |s| Ok(self.backup_all(beliefs, 0, s, prev)))?;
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
                next[s] = k.plans;
            }
            steps.push(step);
            layer = Some(next);
            sweeps += 1;
            if residual < self.solver.tolerance {
                break;
            }
        }
        let converged = residual < self.solver.tolerance;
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
    ) -> bool {
        let tables = self.tables;
        let nt = tables.num_objectives();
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
                    for h in 0..tables.num_human_actions(s) {
                        let lik = &plan.policy[h * nt..(h + 1) * nt];
                        if crate::belief::posterior_into(b, |k| lik[k], &mut post).is_some() {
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
            for (dj, cj) in dist.iter_mut().zip(&candidates) {
                *dj = dj.min(l1(cj, &c));
            }
            beliefs.push(c);
        }
        beliefs.len() > before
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
fn initial_beliefs(prior: &[f64], k: usize) -> Result<Vec<Vec<f64>>> {
    let grid = SimplexGrid::new(prior.len(), k)?;
    let mut out = vec![prior.to_vec()];
    out.extend(grid.points().iter().filter(|g| l1(g, prior) > 1e-12).cloned());
    Ok(out)
}

/// One point backup's fixed inputs: the slots of `(t, s, a_R)`, the belief, the human's
/// answer, the rewards and γ, with the scratch buffers.
struct PointBackup<'p, 'a> {
    sl: &'p [Slot<'a>],
    b: &'p [f64],
    how: Answer<'p>,
    reward: &'p [f64],
    gamma: f64,
    nt: usize,
    w: &'p mut Scratch,
}

impl PointBackup<'_, '_> {
    /// `b·α` of the plan with continuation choices `idx`; leaves `w.alpha` and `w.pi` set.
    fn evaluate(&mut self, idx: &[usize]) -> f64 {
        let w = &mut *self.w;
        continuation_values(self.sl, idx, self.nt, &mut w.cont);
        answer(self.how, self.reward, &w.cont, self.gamma, self.nt, &mut w.q, &mut w.pi, &mut w.alpha);
        dot(self.b, &w.alpha)
    }

    /// The best continuation at `b` by enumeration (the first on ties).
    fn enumerate(&mut self) -> Vec<usize> {
        let mut idx = vec![0; self.sl.len()];
        let mut best = (f64::NEG_INFINITY, idx.clone());
        loop {
            let v = self.evaluate(&idx);
            if v > best.0 + tol::ROBOT_TIE {
                best = (v, idx.clone());
            }
            if !super::advance(&mut idx, self.sl) {
                break;
            }
        }
        best.1
    }

    /// The subgame-perfect start and coordinate ascent (see [`PointBasedSolver`]).
    fn improve(&mut self) -> Vec<usize> {
        const START_ITER: usize = 50;
        const ASCENT_ROUNDS: usize = 20;
        let (b, nt) = (self.b, self.nt);
        let mut idx = vec![0; self.sl.len()];
        for _ in 0..START_ITER {
            self.evaluate(&idx);
            // Each continuation best at its own posterior b'(θ) ∝ π_θ(h)·b(θ) (or at b if no
            // objective in the support takes h).
            let pi = &self.w.pi;
            let next: Vec<usize> = self
                .sl
                .iter()
                .map(|slot| {
                    let Some(choices) = slot.choices else { return 0 };
                    let lik = &pi[slot.human * nt..(slot.human + 1) * nt];
                    let evidence: f64 = b.iter().zip(lik).map(|(x, l)| x * l).sum();
                    let values: Vec<f64> = choices
                        .iter()
                        .map(|p| {
                            if evidence > 0.0 {
                                p.alpha.iter().zip(b).zip(lik).map(|((a, x), l)| a * x * l).sum::<f64>() / evidence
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
        let mut current = self.evaluate(&idx);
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
                    let v = self.evaluate(&idx);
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
        idx
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_covers_the_simplex() {
        let b = initial_beliefs(&[0.5, 0.5], 2).unwrap();
        assert_eq!(b, vec![vec![0.5, 0.5], vec![1.0, 0.0], vec![0.0, 1.0]]);
        // C(2 + 3 − 1, 2) = 6 grid points for three objectives, plus a prior off the grid.
        let b = initial_beliefs(&[0.2, 0.3, 0.5], 2).unwrap();
        assert_eq!(b.len(), 7);
        assert!(b.iter().all(|p| (p.iter().sum::<f64>() - 1.0).abs() < 1e-15));
    }
}
