//! The game model: the [`CirlGame`] trait a user implements, its compilation into dense
//! indexed [`Tables`] that every solver runs on, typed ids, and episodes.
//!
//! A finite CIRL game is ⟨S, {A_H, A_R}, T, {Θ, r}, P0, γ⟩ plus a horizon (paper §2.1).
//! Each turn the robot acts first; the human observes `a_R` and then acts.

mod build;
mod compiled;
mod episode;
mod generative;
mod ids;
mod model;
mod tables;
mod tabular;

pub use compiled::{CompileOptions, Compiled, CompiledGame};
pub use episode::{Episode, EpisodeStep, Step, Trajectory};
pub use generative::GenerativeGame;
pub use ids::{ActionPair, HumanActionId, NodeId, ObjectiveId, RobotActionId, StateId};
pub use model::{Model, TypedModel, Views};
pub(crate) use model::{draw_next, require_objective, require_tables};
pub use tables::Tables;
pub(crate) use tables::check_point;
#[cfg(feature = "serde")]
pub(crate) use tables::outside_point;
#[cfg(any(feature = "spec", feature = "proptest"))]
pub(crate) use tabular::transpose;
pub use tabular::{Label, TabularGame, TabularState};

use std::fmt::Debug;
use std::hash::Hash;

/// A finite CIRL game, written by the user with their own types.
///
/// Only the human knows the objective θ. The robot starts at
/// [`initial_state`](CirlGame::initial_state) with the belief [`prior`](CirlGame::prior)
/// over [`objectives`](CirlGame::objectives). States are discovered by search from the
/// initial state, so the user never enumerates them.
///
/// Formulas:
/// - `T(s' | s, a_H, a_R)` = [`transition`](CirlGame::transition), a finite distribution;
/// - `r(s, a_H, a_R; θ)` = [`reward`](CirlGame::reward), the reward of that turn, in the
///   game's own [`Reward`](CirlGame::Reward) type (`f64`, `f32` from a learned model,
///   integer points, …), converted once to `f64` when the game is compiled;
/// - the return is `Σ_t γ^t r_t` over at most `horizon` turns, ending early at a terminal
///   state (absorbing, no action, no reward).
///
/// Nothing here is validated by the trait itself: [`CompiledGame::new`] checks every
/// table and returns a typed [`Error`](crate::Error) for empty sets, transitions that are
/// not distributions, rewards that do not convert to a finite `f64`, γ ∉ [0, 1], a missing horizon with γ = 1 and a
/// prior that is not a distribution.
///
/// # Example
/// A one-turn game: the robot guesses which of two objectives the human has.
/// ```
/// use cirl::game::{CirlGame, CompiledGame};
///
/// struct Guess;
/// impl CirlGame for Guess {
///     type State = bool; // false: not yet guessed
///     type HumanAction = ();
///     type RobotAction = u8;
///     type Objective = u8;
///     type Reward = u8; // points: any type `ToPrimitive` converts to f64
///     fn initial_state(&self) -> bool { false }
///     fn objectives(&self) -> Vec<u8> { vec![0, 1] }
///     fn prior(&self) -> Vec<f64> { vec![0.3, 0.7] }
///     fn human_actions(&self, _: &bool) -> Vec<()> { vec![()] }
///     fn robot_actions(&self, _: &bool) -> Vec<u8> { vec![0, 1] }
///     fn transition(&self, _: &bool, _: &(), _: &u8) -> Vec<(bool, f64)> { vec![(true, 1.0)] }
///     fn reward(&self, _: &bool, _: &(), a: &u8, theta: &u8) -> u8 { u8::from(a == theta) }
///     fn is_terminal(&self, s: &bool) -> bool { *s }
///     fn discount(&self) -> f64 { 1.0 }
///     fn horizon(&self) -> Option<usize> { Some(1) }
/// }
/// let game = CompiledGame::new(&Guess)?;
/// assert_eq!(game.tables().num_states(), 2);
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait CirlGame {
    /// A state of the world, `s ∈ S`.
    type State: Clone + Eq + Hash + Debug;
    /// A human action, `a_H ∈ A_H(s)`.
    type HumanAction: Clone + Eq + Debug;
    /// A robot action, `a_R ∈ A_R(s)`.
    type RobotAction: Clone + Eq + Debug;
    /// An objective, `θ ∈ Θ`; only the human knows it.
    type Objective: Clone + Eq + Debug;
    /// A reward's type: any number [`ToPrimitive`](num_traits::ToPrimitive) converts to
    /// `f64`. Compilation converts each reward once ([`ToPrimitive::to_f64`](num_traits::ToPrimitive::to_f64));
    /// a value that does not convert is [`Error::RewardNotConvertible`](crate::Error::RewardNotConvertible),
    /// a NaN or infinite one [`Error::NonFiniteReward`](crate::Error::NonFiniteReward).
    /// Every solver then runs on `f64`.
    type Reward: num_traits::ToPrimitive + Debug;

    /// The start state `s0` of `P0`.
    fn initial_state(&self) -> Self::State;
    /// The objectives Θ, in the order of every per-θ vector of the crate.
    fn objectives(&self) -> Vec<Self::Objective>;
    /// The robot's prior belief `b0(θ)`, in the order of [`objectives`](Self::objectives).
    fn prior(&self) -> Vec<f64>;
    /// `A_H(s)`, in the order used for indexing.
    fn human_actions(&self, state: &Self::State) -> Vec<Self::HumanAction>;
    /// `A_R(s)`, in the order used for tie-breaking (eq. 3: the first best action wins).
    fn robot_actions(&self, state: &Self::State) -> Vec<Self::RobotAction>;
    /// `T(· | s, a_H, a_R)` as `(s', probability)` pairs; repeated `s'` are summed.
    ///
    /// A game whose simulator can only sample gives [`sample_transition`](Self::sample_transition)
    /// instead and keeps this default, an empty list: a [`GenerativeGame`] then samples, and
    /// POMCP and the closed loop plan on it, but [`CompiledGame::new`] refuses the game
    /// ([`Error::EmptySet`](crate::Error::EmptySet), `"transition"`).
    fn transition(
        &self,
        _state: &Self::State,
        _human: &Self::HumanAction,
        _robot: &Self::RobotAction,
    ) -> Vec<(Self::State, f64)> {
        Vec::new()
    }
    /// One draw `s' ~ T(· | s, a_H, a_R)` from `rng`, for a game that samples its next state
    /// rather than listing [`transition`](Self::transition). `None`, the default, means that
    /// the game lists it. A [`GenerativeGame`] asks this only where `transition` is empty.
    fn sample_transition(
        &self,
        _state: &Self::State,
        _human: &Self::HumanAction,
        _robot: &Self::RobotAction,
        _rng: &mut dyn rand::Rng,
    ) -> Option<Self::State> {
        None
    }
    /// `r(s, a_H, a_R; θ)`.
    fn reward(
        &self,
        state: &Self::State,
        human: &Self::HumanAction,
        robot: &Self::RobotAction,
        objective: &Self::Objective,
    ) -> Self::Reward;
    /// Whether `s` is terminal (absorbing, no action, no reward). Default: never.
    fn is_terminal(&self, _state: &Self::State) -> bool {
        false
    }
    /// γ ∈ [0, 1].
    fn discount(&self) -> f64;
    /// The number of turns; required when γ = 1 and by the finite-horizon solvers.
    fn horizon(&self) -> Option<usize>;
    /// Whether the game's objectives and each state's action lists are known to hold no
    /// label twice, so that compiling need not compare their labels pair by pair (the
    /// labels are only `Eq`, so that check is quadratic in a list's length). Only the
    /// crate's own games can say so, [`TabularGame`] among them, which checks its names
    /// with a hash set when it is built: the argument's type cannot be named outside the
    /// crate. Every other game's labels are checked.
    #[doc(hidden)]
    fn labels_known_distinct(&self, _: sealed::Token) -> bool {
        false
    }
}

/// What keeps [`CirlGame::labels_known_distinct`] to the crate: a type no one outside it
/// can name, so no one outside it can implement the method.
pub(crate) mod sealed {
    /// The argument of [`CirlGame::labels_known_distinct`](super::CirlGame::labels_known_distinct).
    #[derive(Debug, Clone, Copy)]
    pub struct Token;
}

/// A shared reference to a game is the game: a [`GenerativeGame`] (which keeps its game)
/// can borrow one, `GenerativeGame::new(&game)`.
impl<G: CirlGame + ?Sized> CirlGame for &G {
    type State = G::State;
    type HumanAction = G::HumanAction;
    type RobotAction = G::RobotAction;
    type Objective = G::Objective;
    type Reward = G::Reward;

    forward! {
        fn initial_state(&self) -> G::State;
        fn objectives(&self) -> Vec<G::Objective>;
        fn prior(&self) -> Vec<f64>;
        fn human_actions(&self, state: &G::State) -> Vec<G::HumanAction>;
        fn robot_actions(&self, state: &G::State) -> Vec<G::RobotAction>;
        fn transition(&self, state: &G::State, human: &G::HumanAction, robot: &G::RobotAction) -> Vec<(G::State, f64)>;
        fn sample_transition(&self, state: &G::State, human: &G::HumanAction, robot: &G::RobotAction,
            rng: &mut dyn rand::Rng) -> Option<G::State>;
        fn reward(&self, s: &G::State, h: &G::HumanAction, r: &G::RobotAction, objective: &G::Objective) -> G::Reward;
        fn is_terminal(&self, state: &G::State) -> bool;
        fn discount(&self) -> f64;
        fn horizon(&self) -> Option<usize>;
        fn labels_known_distinct(&self, token: sealed::Token) -> bool;
    }
}
