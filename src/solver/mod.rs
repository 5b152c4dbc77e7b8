//! Solvers. They compose the human models ([`crate::human`]), the belief transition
//! ([`crate::belief`]), the rational robot ([`crate::robot`]) and the pedagogic backup
//! ([`crate::pedagogic`]); they do not re-implement them.
//!
//! - [`exact`]: backward induction over the beliefs reachable from `(s0, b0)`.

pub mod exact;
mod memo;

pub use exact::{Child, ExactSolver, HumanModel, Node, NodeId, Solution, Stats};
