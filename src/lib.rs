//! # cirl: pragmatic-pedagogic value alignment
//!
//! Finite Cooperative Inverse Reinforcement Learning (CIRL) games
//! ⟨S, {A_H, A_R}, T, {Θ, r}, P0, γ⟩ in which only the human knows the objective θ,
//! solved as in Fisac et al., *Pragmatic-Pedagogic Value Alignment*:
//!
//! - the human is noisily rational, `π_H ∝ exp(β·Q)` (eq. 1), or follows any other
//!   [`ChoiceRule`](human::ChoiceRule) a user writes ([`human`]);
//! - the robot keeps a Bayesian belief over θ, `b'(θ) ∝ π_H(a_H | θ)·b(θ)` (eq. 2,
//!   [`belief`]) and acts rationally on it (eq. 3, [`robot`]);
//! - the human is pedagogic and the robot pragmatic: each Bellman backup solves the fixed
//!   point between Q, the human's policy and the belief transition (eq. 4,
//!   [`pedagogic`]), with an explicit equilibrium selection;
//! - the literal "standard IRL" baseline ([`human::LiteralHuman`]).
//!
//! A user implements [`game::CirlGame`] with their own state, action and objective
//! types; [`game::CompiledGame`] validates it once into dense [`game::Tables`]; every
//! solver runs on typed indices ([`game::StateId`], …) and hands results back in the
//! user's types ([`game::Episode`]). Every solver takes one [`human::HumanModel`] and
//! implements [`solver::Solver`]; every solution is a [`robot::Policy`] and reports its
//! values, its [`solver::Termination`] and its [`solver::Concept`]:
//!
//! - [`solver::ExactSolver`]: the belief-tree equilibrium (eq. 4 at every reachable belief);
//! - [`solver::GridSolver`]: the paper's discretized belief-state value iteration;
//! - [`solver::PlanSolver`], [`solver::PointBasedSolver`], [`solver::CoordinatorSolver`]:
//!   conditional plans with the generalized Bellman update (exact, point-based) and the
//!   coordinator-POMDP baseline;
//! - [`solver::Pomcp`]: Monte Carlo tree search for games too large to solve exactly,
//!   also on a [`game::GenerativeGame`], which reads the user's game only as far as the
//!   search reaches, for games too large to compile.
//!
//! [`eval`] evaluates policies exactly, simulates them, and plays closed-loop episodes
//! of an online robot against a simulated human; [`pomdp`] exports games in Cassandra's
//! `.pomdp` format and reads them back; [`domains`] has the paper's ChefWorld in both
//! encodings; the `testing` module (feature `proptest`) gives users proptest strategies
//! and law checkers. `docs/semantics.md` in the repository states every rule the solvers
//! follow; `docs/theory.md` maps each equation to the code; every tolerance is in [`tol`].
//!
//! Dependencies that appear in the public API are re-exported: [`nalgebra`] (vectors and
//! matrices), [`rand`] (random number generators), [`approx`] (approximate comparison of
//! beliefs), and with the `proptest` feature `proptest`.
//!
//! # Quick start
//! ```
//! use cirl::prelude::*;
//!
//! // The paper's Table 1 configuration (count ChefWorld, four recipes, two turns).
//! let game = CompiledGame::new(&CountChefWorld::table1())?;
//! let beta = Boltzmann::new(5.0)?;
//!
//! let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
//! let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
//! assert!((cirl.expected_value() - 0.9727).abs() < 5e-5); // the paper's CIRL cell
//! assert!(cirl.expected_value() > irl.expected_value());
//! assert!(cirl.termination().is_converged());
//!
//! // The exact forward evaluation of the solved policy agrees with the solver.
//! let ev = evaluate(&game, &cirl)?;
//! assert!((ev.expected - cirl.expected_value()).abs() < 1e-9);
//!
//! // The most likely episode when the human wants recipe (2,0,2), in the game's own types.
//! let ep = most_likely_episode(&game, &cirl, &vec![2, 0, 2])?;
//! assert_eq!(ep.steps[0].robot_action, CountAction::Add(2));
//! assert_eq!(ep.final_state, CountState::Counts(vec![2, 0, 2]));
//! # Ok::<(), cirl::Error>(())
//! ```

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![deny(clippy::float_cmp)]
#![cfg_attr(docsrs, feature(doc_cfg))]

/// Trait methods that forward to `(**self)`: an implementation for a reference or a box,
/// one `fn name(&self, args) -> R;` (or `&mut self`) a method, attributes kept.
macro_rules! forward {
    () => {};
    ($(#[$a:meta])* fn $name:ident(&self $(, $arg:ident: $t:ty)*) $(-> $r:ty)?; $($rest:tt)*) => {
        $(#[$a])* fn $name(&self $(, $arg: $t)*) $(-> $r)? { (**self).$name($($arg),*) }
        forward!($($rest)*);
    };
    ($(#[$a:meta])* fn $name:ident(&mut self $(, $arg:ident: $t:ty)*) $(-> $r:ty)?; $($rest:tt)*) => {
        $(#[$a])* fn $name(&mut self $(, $arg: $t)*) $(-> $r)? { (**self).$name($($arg),*) }
        forward!($($rest)*);
    };
}

pub mod belief;
pub mod domains;
pub mod env;
pub mod error;
pub mod eval;
pub mod game;
mod hash;
pub mod human;
pub mod limits;
pub mod pedagogic;
pub mod pomdp;
mod prob;
pub mod robot;
pub mod solver;
#[cfg(feature = "spec")]
#[cfg_attr(docsrs, doc(cfg(feature = "spec")))]
pub mod spec;
#[cfg(feature = "proptest")]
#[cfg_attr(docsrs, doc(cfg(feature = "proptest")))]
pub mod testing;
pub mod tol;

pub use error::{Error, Result};

/// The version of `approx` whose traits [`belief::Belief`] implements (0.5, the one
/// nalgebra 0.35 implements).
pub use approx;
/// The version of `nalgebra` of the public API's vectors and matrices (0.35).
pub use nalgebra;
/// The version of `num-traits` whose [`ToPrimitive`](num_traits::ToPrimitive) bounds a
/// game's [`Reward`](game::CirlGame::Reward) type (0.2).
pub use num_traits;
/// The version of `proptest` whose strategies [`testing`] returns (1.x).
#[cfg(feature = "proptest")]
#[cfg_attr(docsrs, doc(cfg(feature = "proptest")))]
pub use proptest;
/// The version of `rand` whose [`Rng`](rand::Rng) the simulations take (0.10).
pub use rand;

/// The items the README and the examples use: the game model, the human models, every
/// solver and its settings, the robots, evaluation and simulation (with the simulated
/// humans of [`eval::humans`]), the limits, and the ChefWorld domains.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let game = CompiledGame::new(&ChefWorld::paper())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// assert!((sol.expected_value() - 1.0).abs() < 1e-12); // soup and salad, rational team
/// assert_eq!(game.tables().prior().to_vec(), vec![0.5, 0.5]);
/// // The literal human of a choice rule, simulated against the solution's robot, in one call.
/// let mut human = humans::Literal::rule(Boltzmann::new(5.0)?);
/// let ep = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut human, &Recipe::soup(), None, &mut seeded(0))?;
/// assert_eq!(ep.steps.len(), 4);
/// // A POMCP search from the root, on a budget of simulations.
/// let search = Pomcp::new(HumanModel::literal(Rational)).with_budget(Budget::Simulations(2_000))?;
/// # let _ = search;
/// # Ok::<(), cirl::Error>(())
/// ```
pub mod prelude {
    pub use crate::belief::Belief;
    pub use crate::domains::{Buttons, ChefWorld, Colour, CountAction, CountChefWorld, CountState, Recipe};
    pub use crate::error::{Error, Result};
    pub use crate::eval::{
        Evaluation, closed_loop, estimate, evaluate, evaluate_against, evaluate_best_response, evaluate_robot, humans,
        most_likely_episode, rollout, seeded,
    };
    pub use crate::game::{
        CirlGame, CompileOptions, CompiledGame, Episode, GenerativeGame, Model, ObjectiveId, StateId, Tables, Views,
    };
    pub use crate::human::{
        Boltzmann, ChoiceContext, ChoiceRule, EpsilonGreedy, HumanKind, HumanModel, LiteralHuman, LiteralModel,
        Rational, RuleSpec, softmax,
    };
    pub use crate::limits::Limits;
    pub use crate::pedagogic::{Enumeration, FixedPointOptions, Selection, Start};
    pub use crate::robot::{BeliefRobot, Policy, Robot};
    pub use crate::solver::{
        Budget, CoordinatorSolver, ExactSolver, GridSolver, MemoBelief, PlanSolution, PlanSolver, PointBasedSolver,
        Pomcp, PomcpRobot, Rollout, Run, Solution, Solver, TreeSolution,
    };
}
