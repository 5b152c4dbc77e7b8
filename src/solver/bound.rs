//! Lower bounds on a solve's work, computed before it starts, so that a hopeless request
//! is refused at once instead of after minutes of work.
//!
//! A bound counts one step per robot action at each `(t, s)` that the solve must visit.
//! The tree solvers visit every state reached with positive probability under the human's
//! policy; since that policy is not known in advance, the tree bound follows one play in
//! which the robot's action is the one with the longest future, the human's the one with
//! the shortest (she may put all her mass on it) and nature's the longest. The plan
//! solvers enumerate every human action, so their bound counts every state reachable by
//! any actions.

use crate::game::Tables;

/// At most this many transition entries are read to compute a bound; past them, the
/// bound so far is returned (it is still a lower bound, only a weaker one).
const MAX_READS: usize = 10_000_000;

/// The number of robot actions at `s`, as the number of steps a visit of `s` costs at least.
fn weight(tables: &Tables, s: usize) -> f64 {
    tables.nr(s) as f64
}

/// A lower bound on the work of a tree solve from the initial state over `horizon` turns:
/// one step per robot action at every node of one play (the robot's action with the
/// longest future, the human's with the shortest, nature's longest),
/// `f_k(s) = |A_R(s)| + max_{a_R} min_{a_H} max_{s'} f_{k−1}(s')`, `f_0 = 0`, and 0 at a
/// terminal state. Where the robot can keep the play among non-terminal states forever
/// whatever the human does (a safe set `C ∋ s0`), the bound is also
/// `horizon × min_{s ∈ C} |A_R(s)|`. The larger of the two is returned; the recursion
/// stops early once it passes `stop`.
pub(crate) fn tree_work(tables: &Tables, horizon: usize, stop: f64) -> f64 {
    let s0 = tables.initial_state().index();
    if tables.terminal_at(s0) {
        return 0.0;
    }
    let safe = safe_set(tables);
    let by_safety = if safe[s0] {
        let least =
            (0..tables.num_states()).filter(|&s| safe[s]).map(|s| weight(tables, s)).fold(f64::INFINITY, f64::min);
        horizon as f64 * least
    } else {
        0.0
    };
    if by_safety > stop {
        return by_safety;
    }
    by_safety.max(play_bound(tables, horizon, stop))
}

/// `f_horizon(s0)` of [`tree_work`]'s recursion, or `f_k(s0)` for the last `k` reached
/// within `MAX_READS` states and entries read, or before `f_k(s0)` passes `stop`.
fn play_bound(tables: &Tables, horizon: usize, stop: f64) -> f64 {
    let ns = tables.num_states();
    let s0 = tables.initial_state().index();
    let (mut f, mut next) = (vec![0.0; ns], vec![0.0; ns]);
    let mut reads = 0usize;
    for _ in 0..horizon {
        // A sweep costs its states as well as its transition entries.
        reads += ns;
        for (s, v) in next.iter_mut().enumerate() {
            *v = if tables.terminal_at(s) { 0.0 } else { weight(tables, s) + best_future(tables, s, &f, &mut reads) };
        }
        std::mem::swap(&mut f, &mut next);
        if f[s0] > stop || reads > MAX_READS {
            break;
        }
    }
    f[s0]
}

/// `max_{a_R} min_{a_H} max_{s' : T > 0} f(s')` at `s`.
fn best_future(tables: &Tables, s: usize, f: &[f64], reads: &mut usize) -> f64 {
    let mut best = 0.0f64;
    for r in 0..tables.nr(s) {
        let mut worst = f64::INFINITY;
        for h in 0..tables.nh(s) {
            let (next, p) = tables.trans(s, r, h);
            *reads += next.len();
            let longest = next.iter().zip(p).filter(|&(_, &q)| q > 0.0).map(|(n, _)| f[n.index()]).fold(0.0, f64::max);
            worst = worst.min(longest);
        }
        if worst.is_finite() {
            best = best.max(worst);
        }
    }
    best
}

/// The greatest set of non-terminal states from which the robot has an action that keeps
/// the next state in the set, whatever the human does (some outcome of nature stays: the
/// solve explores every outcome). Removes states until none fails, each pass over the
/// states that are left.
fn safe_set(tables: &Tables) -> Vec<bool> {
    let ns = tables.num_states();
    let mut safe: Vec<bool> = (0..ns).map(|s| !tables.terminal_at(s)).collect();
    let mut reads = 0usize;
    loop {
        let mut changed = false;
        reads += ns;
        for s in 0..ns {
            if reads > MAX_READS {
                // Too large to settle: claim nothing.
                return vec![false; ns];
            }
            if !safe[s] {
                continue;
            }
            let stays = (0..tables.nr(s)).any(|r| {
                (0..tables.nh(s)).all(|h| {
                    let (next, p) = tables.trans(s, r, h);
                    reads += next.len();
                    next.iter().zip(p).any(|(n, &q)| q > 0.0 && safe[n.index()])
                })
            });
            if !stays {
                safe[s] = false;
                changed = true;
            }
        }
        if !changed {
            return safe;
        }
    }
}

/// A lower bound on the work of a plan solve over `horizon` turns: one candidate plan per
/// robot action at every non-terminal state reachable at each turn by any actions,
/// `Σ_t Σ_{s ∈ R_t} |A_R(s)|` (the layers `reach` that the plan solvers compute).
pub(crate) fn plan_work(tables: &Tables, reach: &[Vec<usize>]) -> f64 {
    reach.iter().flatten().map(|&s| weight(tables, s)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domains::{Buttons, ChefWorld, CountChefWorld};
    use std::sync::Arc;

    use crate::game::{Compiled, CompiledGame};
    use crate::limits::Limits;
    use crate::prelude::*;
    use crate::solver::{Observer, Progress};

    /// The least work limit under which `solver` solves `game`, by bisection.
    fn least_work<M: Compiled + ?Sized, S: Solver>(game: &M, solver: &S) -> u64 {
        let fits =
            |w: u64| solver.solve(game, Run::default().with_limits(Limits::default().with_work(w).unwrap())).is_ok();
        let (mut lo, mut hi) = (1u64, 1u64 << 27);
        assert!(fits(hi));
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if fits(mid) { hi = mid } else { lo = mid + 1 }
        }
        lo
    }

    #[test]
    fn the_bounds_never_pass_the_work_a_solve_needs() {
        let beta = || Boltzmann::new(5.0).unwrap();
        let games: [Arc<Tables>; 4] = [
            CompiledGame::new(&ChefWorld::paper().with_horizon(2).unwrap()).unwrap().tables().clone(),
            CompiledGame::new(&ChefWorld::paper().with_horizon(5).unwrap()).unwrap().tables().clone(),
            CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone(),
            CompiledGame::new(&Buttons::new(0.1).unwrap()).unwrap().tables().clone(),
        ];
        for game in &games {
            let t: &Tables = game;
            let h = t.horizon().unwrap();
            let tree = tree_work(t, h, f64::INFINITY);
            assert!(tree >= h as f64, "at least one robot action per turn: {tree}");
            for human in [HumanModel::pedagogic(beta()), HumanModel::literal(beta()), HumanModel::pedagogic(Rational)] {
                let need = least_work(game, &ExactSolver::new(human));
                assert!(tree <= need as f64, "tree bound {tree} > {need} needed (horizon {h})");
            }
            if h <= 2 {
                let reach = crate::solver::plans::reachable_by_turn(t, h);
                let plans = plan_work(t, &reach);
                let need = least_work(game, &PlanSolver::new(HumanModel::pedagogic(Rational)));
                assert!(plans > 0.0 && plans <= need as f64, "plan bound {plans} > {need} needed");
            }
        }
    }

    #[test]
    fn a_hopeless_horizon_is_refused_before_the_first_node() {
        // 0.2 ran seed ChefWorld at horizon 10000 for 71 s before its budget said no. Every
        // state of seed ChefWorld is safe, so 10^9 turns need at least one evaluation per
        // robot action per turn: past the default work budget of 10^8.
        struct Reports(usize);
        impl Observer for Reports {
            fn progress(&mut self, _: &Progress) {
                self.0 += 1;
            }
        }
        let game = CompiledGame::new(&ChefWorld::paper().with_horizon(1_000_000_000).unwrap()).unwrap();
        let mut seen = Reports(0);
        let run = Run::default().with_observer(&mut seen);
        let e = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap())).solve(&game, run).unwrap_err();
        let Error::BudgetExceeded { what, needed, limit, .. } = e else { panic!("{e}") };
        assert!(what.contains("at least") && needed >= 1e9 && limit == Limits::DEFAULT_WORK, "{what} {needed}");
        assert_eq!(seen.0, 0, "no node was expanded");
        // Horizons that fit are not refused: the bound at horizon 13 is a few dozen steps.
        let h13 = CompiledGame::new(&ChefWorld::paper().with_horizon(13).unwrap()).unwrap();
        assert!(tree_work(h13.tables(), 13, f64::INFINITY) < 1e3);
    }

    #[test]
    fn the_bound_reads_a_bounded_amount_of_a_huge_game() {
        // Count ChefWorld with a huge horizon and no safe set (the human can ruin the dish):
        // the recursion stops after MAX_READS states and entries, whatever the horizon.
        let t = CompiledGame::new(&CountChefWorld::table1()).unwrap();
        let tables = t.tables();
        let b = tree_work(tables, usize::MAX, f64::INFINITY);
        assert!(b.is_finite() && b > 0.0 && b <= 1e7, "{b}");
    }
}
