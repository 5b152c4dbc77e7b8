//! The search tree: belief nodes (robot choices) and action nodes (human choices), with
//! UCB1 and the root statistics.

use crate::robot;

/// A history node where the robot acts: state and turn, the particle belief, and the
/// statistics of each robot action.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(super) struct BeliefNode {
    pub(super) turn: usize,
    pub(super) state: usize,
    /// Simulations per objective that passed through (the particle belief).
    pub(super) particles: Vec<u64>,
    pub(super) visits: u64,
    /// Per robot action: the action node, visits, Σ return, Σ return².
    pub(super) action: Vec<Option<usize>>,
    pub(super) n: Vec<u64>,
    pub(super) sum: Vec<f64>,
    pub(super) sumsq: Vec<f64>,
    /// Per robot action: the literal prior mean (see `Pomcp::with_literal_prior`).
    pub(super) prior: Vec<f64>,
    /// The root's returns in the second half of the budget: count, Σ, Σ².
    pub(super) late: Vec<(u64, f64, f64)>,
    /// The same per (robot action, objective), `a·|Θ| + θ`: count, Σ.
    pub(super) late_theta: Vec<(u64, f64)>,
}

/// A node where the human of the sampled θ answers a robot action.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(super) struct ActionNode {
    /// `[θ·|A_H| + h]`: visits and mean return of the human of θ taking h (the layout of
    /// a column-major `|A_H| × |Θ|` table).
    pub(super) n: Vec<u64>,
    pub(super) q: Vec<f64>,
    /// Per θ: visits.
    pub(super) n_theta: Vec<u64>,
    /// `(h, s', belief node)`.
    pub(super) children: Vec<(usize, usize, usize)>,
}

impl ActionNode {
    pub(super) fn new(nh: usize, nt: usize) -> Self {
        Self { n: vec![0; nt * nh], q: vec![0.0; nt * nh], n_theta: vec![0; nt], children: Vec::new() }
    }
}

/// A root robot action's statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct ActionValue {
    /// Simulations that started with this action.
    pub visits: u64,
    /// Those of them in the second half of the budget, which the mean is taken over.
    pub window: u64,
    /// The mean discounted return over the window (over all visits if the window has
    /// fewer than 2): the first half is the search's warm-up, whose returns are lower
    /// while the tree grows, and would bias the mean down. `None` for an action never
    /// tried.
    pub mean: Option<f64>,
    /// The standard error of that mean, `sd / √n`; `None` below 2 returns, or if the
    /// sum of squared returns overflows.
    pub std_error: Option<f64>,
}

pub(super) fn action_value(node: &BeliefNode, a: usize) -> ActionValue {
    let (window, late_sum, late_sumsq) = node.late[a];
    let (n, sum, sumsq) =
        if window >= 2 { (window, late_sum, late_sumsq) } else { (node.n[a], node.sum[a], node.sumsq[a]) };
    if n == 0 {
        return ActionValue { visits: 0, window, mean: None, std_error: None };
    }
    let mean = sum / n as f64;
    let std_error = (n >= 2)
        .then(|| {
            let var = ((sumsq - n as f64 * mean * mean) / (n - 1) as f64).max(0.0);
            (var / n as f64).sqrt()
        })
        .filter(|e| e.is_finite());
    ActionValue { visits: node.n[a], window, mean: Some(mean), std_error }
}

/// The visited robot action with the highest mean, the first on ties (`robot::argmax_first`
/// over the means, without collecting them: the progress reports call it during a search).
pub(super) fn best_action(node: &BeliefNode) -> usize {
    let mean = |a| action_value(node, a).mean.unwrap_or(f64::NEG_INFINITY);
    let (mut best, mut best_mean) = (0, f64::NEG_INFINITY);
    for a in 0..node.n.len() {
        let m = mean(a);
        if a == 0 || robot::beats(m, best_mean) {
            (best, best_mean) = (a, m);
        }
    }
    best
}

/// UCB1 over arms with `visits` (virtual ones included) and `mean` returns: the first
/// untried arm (visits ≤ 0), else the largest `mean + c·√(ln / n)`, the first on ties,
/// where `ln = ln max(N, 1)` for the total visits `N`. The scores go to `scores` first, in a
/// loop without branches that the compiler vectorises (packed division and square root
/// are correctly rounded, so the bits are those of one arm at a time). `tried` says that the
/// caller knows every arm has visits (the prior's `n0 > 0` virtual ones), which skips the
/// scan for an untried arm.
pub(super) fn ucb(visits: &[f64], mean: &[f64], ln: f64, c: f64, tried: bool, scores: &mut Vec<f64>) -> usize {
    if !tried && let Some(i) = visits.iter().position(|&n| n <= 0.0) {
        return i;
    }
    scores.clear();
    scores.extend(visits.iter().zip(mean).map(|(&n, &m)| m + c * (ln / n).sqrt()));
    robot::argmax_first(scores)
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// UCB1 as 0.2.0 computed it, one arm at a time with closures: the reference.
    fn ucb_reference(n: impl Fn(usize) -> f64, mean: impl Fn(usize) -> f64, k: usize, total: f64, c: f64) -> usize {
        if let Some(i) = (0..k).find(|&i| n(i) <= 0.0) {
            return i;
        }
        let ln = total.max(1.0).ln();
        let mut best = 0;
        let mut best_score = f64::NEG_INFINITY;
        for i in 0..k {
            let score = mean(i) + c * (ln / n(i)).sqrt();
            if i == 0 || score > best_score + crate::tol::ROBOT_TIE {
                best = i;
                best_score = score;
            }
        }
        best
    }

    /// The vectorised selection picks the reference's arm on random arms with untried
    /// ones, virtual visits, exact ties and ties within the tolerance.
    #[test]
    fn ucb_selects_the_reference_arm() {
        let mut rng = Pcg64::seed_from_u64(17);
        let mut scores = Vec::new();
        for case in 0..20_000 {
            let k = rng.random_range(1..9);
            let virtual_visits = [0.0, 1.0, 0.5][case % 3];
            let mut visits: Vec<f64> = (0..k).map(|_| rng.random_range(0..6u64) as f64 + virtual_visits).collect();
            let mut mean: Vec<f64> = (0..k).map(|_| rng.random_range(0..4u64) as f64 / 4.0).collect();
            if case % 5 == 0 {
                // Identical arms tie exactly; a 1e-13 difference ties within the tolerance.
                visits.fill(3.0);
                mean.fill(0.5);
                mean[k - 1] += 1e-13;
            }
            let total = visits.iter().sum::<f64>();
            let c = [0.0, 1.0, 2.5][case % 3];
            let ln = total.max(1.0).ln();
            let want = ucb_reference(|i| visits[i], |i| mean[i], k, total, c);
            assert_eq!(super::ucb(&visits, &mean, ln, c, false, &mut scores), want, "{visits:?} {mean:?} c = {c}");
            if visits.iter().all(|&n| n > 0.0) {
                assert_eq!(super::ucb(&visits, &mean, ln, c, true, &mut scores), want, "{visits:?} {mean:?} c = {c}");
            }
        }
    }
}
