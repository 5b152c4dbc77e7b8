//! Solvers. They compose the human models ([`crate::human`]), the belief transition
//! ([`crate::belief`]), the rational robot ([`crate::robot`]) and the pedagogic backup
//! ([`crate::pedagogic`]); they do not re-implement them.
//!
//! - [`exact`]: the belief-tree solver, backward induction over the beliefs reachable
//!   from `(s0, b0)` with the pedagogic fixed point at every node (subgame-perfect).
//! - [`plans`]: value iteration over conditional plans with the generalized Bellman
//!   update (exact with pruning, point-based), and the coordinator-POMDP baseline.

pub mod exact;
mod memo;
pub mod plans;

pub use exact::{Child, ExactSolver, HumanModel, Node, NodeId, Solution, Stats};
pub use plans::{CoordinatorSolver, Plan, PlanSolution, PlanSolver, PointBasedSolver, PointStats, Pruning, StepStats};
