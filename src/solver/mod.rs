//! Solvers. They compose the human models ([`crate::human`]), the belief transition
//! ([`crate::belief`]), the rational robot ([`crate::robot`]) and the pedagogic backup
//! ([`crate::pedagogic`]); they do not re-implement them.
//!
//! - [`exact`]: the belief-tree solver, backward induction over the beliefs reachable
//!   from `(s0, b0)` with the pedagogic fixed point at every node (subgame-perfect).
//! - [`grid`]: discretized belief-state value iteration (the paper's §3 method), with
//!   the pedagogic fixed point at every grid point; finite and discounted horizons.
//! - [`pomcp`]: Monte Carlo tree search (POMCP) with a simulated human who answers per
//!   objective, for games too large for exact methods.
//! - [`plans`]: value iteration over conditional plans with the generalized Bellman
//!   update (exact with pruning, point-based), and the coordinator-POMDP baseline.

pub mod exact;
pub mod grid;
mod memo;
pub mod plans;
pub mod pomcp;

pub use exact::{Child, ExactSolver, HumanModel, Node, NodeId, Solution, Stats};
pub use grid::{Decision, GridSolution, GridSolver, GridStats};
pub use plans::{CoordinatorSolver, Plan, PlanSolution, PlanSolver, PointBasedSolver, PointStats, Pruning, StepStats};
pub use pomcp::{ActionValue, Budget, Pomcp, Progress, Rollout, RolloutFn, Search};

use crate::error::Result;
use crate::game::Tables;
use crate::human::LiteralHuman;
use crate::pedagogic::{Backup, FixedPoint, Stage};
use crate::robot;

/// One belief-space backup at `(t, s, b)`: the robot's choice (eq. 3, first-action tie
/// rule) over the human's answer to each robot action, which is the fixed point of
/// eq. 4 (pedagogic) or π_lit evaluated as a fixed likelihood (literal).
pub(crate) struct NodeBackup {
    /// a_R*.
    pub(crate) robot_action: usize,
    /// Σ_θ b(θ) Σ_aH π·Q for every robot action.
    pub(crate) robot_values: Vec<f64>,
    /// The human's answer under a_R*.
    pub(crate) fixed_point: FixedPoint,
    /// Fixed-point runs, iterations and non-converged runs over all robot actions (zero
    /// for the literal model, which does not iterate).
    pub(crate) counts: (usize, usize, usize),
}

/// The backup shared by the belief-tree and belief-grid solvers; they differ only in the
/// continuation `continuation(a_R, a_H, b', out)`, which writes
/// `out[θ] = Σ_s' T(s' | s, a_H, a_R)·V_next(s', b')[θ]`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn node_backup(
    tables: &Tables,
    backup: &Backup,
    model: HumanModel,
    literal: Option<&LiteralHuman>,
    t: usize,
    s: usize,
    b: &[f64],
    mut continuation: impl FnMut(usize, usize, &[f64], &mut [f64]),
) -> NodeBackup {
    let nr = tables.num_robot_actions(s);
    let mut fixed_points: Vec<FixedPoint> = Vec::with_capacity(nr);
    let mut counts = (0, 0, 0);
    for r in 0..nr {
        let stage = Stage { belief: b, reward: tables.reward_block(s, r), literal: literal.map(|l| l.policy(t, s, r)) };
        let mut cont = |h: usize, post: &[f64], out: &mut [f64]| continuation(r, h, post, out);
        let fp = match model {
            HumanModel::Pedagogic => backup.run(&stage, &mut cont),
            HumanModel::Literal => {
                let pi = stage.literal.expect("the literal model has its table").to_vec();
                backup.evaluate(&stage, pi, &mut cont)
            }
        };
        if model == HumanModel::Pedagogic {
            counts = (counts.0 + fp.runs, counts.1 + fp.iterations, counts.2 + fp.nonconverged);
        }
        fixed_points.push(fp);
    }
    let robot_values: Vec<f64> = fixed_points.iter().map(|fp| fp.expected).collect();
    // eq. 3 with the first-action tie rule (robot::choose without the input checks).
    let robot_action = robot::argmax_first(&robot_values);
    let fixed_point = fixed_points.swap_remove(robot_action);
    NodeBackup { robot_action, robot_values, fixed_point, counts }
}

/// Maps `f` over `items` in order, in parallel with the `rayon` feature.
pub(crate) fn map_states<T: Send>(items: &[usize], f: impl Fn(usize) -> Result<T> + Sync + Send) -> Result<Vec<T>> {
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items.par_iter().map(|&s| f(s)).collect()
    }
    #[cfg(not(feature = "rayon"))]
    {
        items.iter().map(|&s| f(s)).collect()
    }
}
