//! # cirl: pragmatic-pedagogic value alignment
//!
//! Finite Cooperative Inverse Reinforcement Learning (CIRL) games
//! ⟨S, {A_H, A_R}, T, {Θ, r}, P0, γ⟩ in which only the human knows the objective θ,
//! solved as in Fisac et al., *Pragmatic-Pedagogic Value Alignment*:
//!
//! - the human is Boltzmann noisily rational, `π_H ∝ exp(β·Q)` (eq. 1, [`human`]);
//! - the robot keeps a Bayesian belief over θ, `b'(θ) ∝ π_H(a_H | θ)·b(θ)` (eq. 2,
//!   [`belief`]) and acts rationally on it (eq. 3, [`robot`]);
//! - the human is pedagogic and the robot pragmatic: each Bellman backup solves the fixed
//!   point between Q, the human's policy and the belief transition (eq. 4,
//!   [`pedagogic`]), with an explicit equilibrium selection;
//! - the literal "standard IRL" baseline ([`human::LiteralHuman`]).
//!
//! A user implements [`game::CirlGame`] with their own state, action and objective
//! types; [`game::CompiledGame`] validates it once into dense tables; every solver runs
//! on indices:
//!
//! - [`solver::ExactSolver`]: the belief-tree equilibrium (eq. 4 at every reachable belief);
//! - [`solver::PlanSolver`], [`solver::PointBasedSolver`], [`solver::CoordinatorSolver`]:
//!   conditional plans with the generalized Bellman update (exact, point-based) and the
//!   coordinator-POMDP baseline;
//! - [`solver::GridSolver`]: the paper's discretized belief-state value iteration, for
//!   finite and discounted infinite horizons;
//! - [`solver::Pomcp`]: Monte Carlo tree search for games too large to solve exactly.
//!
//! [`eval`] evaluates and simulates the results, in closed loop against simulated humans
//! too; [`pomdp`] exports games in Cassandra's `.pomdp` format and reads them back.
//! [`domains`] has the paper's ChefWorld in both encodings. `docs/theory.md` in the
//! repository maps each equation, tie-break and selection rule to the code; every
//! tolerance is named in [`tol`].
//!
//! # Quick start
//! ```
//! use cirl::prelude::*;
//!
//! // The paper's Table 1 configuration (count ChefWorld, four recipes, two turns).
//! let game = CompiledGame::new(&CountChefWorld::table1())?;
//! let beta = Rationality::boltzmann(5.0)?;
//!
//! let cirl = ExactSolver::pedagogic(beta).solve(&game)?;
//! let irl = ExactSolver::literal(beta).solve(&game)?;
//! assert!((cirl.expected_value() - 0.9727).abs() < 5e-5); // the paper's CIRL cell
//! assert!(cirl.expected_value() > irl.expected_value());
//!
//! // The exact forward evaluation of the solved policies agrees with the solver.
//! let ev = evaluate(game.tables(), &cirl)?;
//! assert!((ev.expected - cirl.expected_value()).abs() < 1e-9);
//! # Ok::<(), cirl::Error>(())
//! ```

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![deny(clippy::float_cmp)]

pub mod belief;
pub mod domains;
pub mod error;
pub mod eval;
pub mod game;
mod hash;
pub mod human;
pub mod pedagogic;
pub mod pomdp;
mod prob;
pub mod robot;
pub mod solver;
pub mod tol;

pub use error::{Error, Result};

/// The items most programs need.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let _ = ExactSolver::pedagogic(Rationality::rational());
/// ```
pub mod prelude {
    pub use crate::belief::Belief;
    pub use crate::domains::{ChefWorld, CountChefWorld, Recipe};
    pub use crate::error::{Error, Result};
    pub use crate::eval::{evaluate, most_likely_episode, rollout};
    pub use crate::game::{CirlGame, CompiledGame};
    pub use crate::human::{LiteralHuman, Rationality};
    pub use crate::pedagogic::{Selection, Start};
    pub use crate::solver::{ExactSolver, HumanModel, Solution};
}
