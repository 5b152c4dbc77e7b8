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
