//! A game whose states are discovered and cached as a search reaches them, instead of
//! compiled up front.

use std::fmt;

use nalgebra::DVector;

use super::build::Builder;
use super::{CirlGame, CompileOptions, HumanActionId, ObjectiveId, RobotActionId, StateId, Tables};
use crate::error::{Error, Result};

/// A [`CirlGame`] read on demand: states get ids as they are reached, and a state's
/// actions, rewards and transitions are read from the game, validated and cached the first
/// time a search needs them ([`Pomcp::search_generative`](crate::solver::Pomcp::search_generative)).
/// It is how POMCP runs on a game too large to compile, or without a horizon and with an
/// unbounded state space, where [`CompiledGame::local`](super::CompiledGame::local) cannot
/// compile either.
///
/// Each state is *discovered* when it first appears as a successor (it gets the next
/// [`StateId`], from 0 for the first root) and *expanded* when a search first stands on
/// it. Expanding state `s` reads `A_H(s)`, `A_R(s)`, `r(s, a_H, a_R; θ)` for every pair
/// and objective, and `T(· | s, a_H, a_R)`, with the checks and the merging of repeated
/// successors of [`CompiledGame::new`](super::CompiledGame::new). The cache persists
/// across searches, so a closed loop that searches from each state it reaches reuses what
/// earlier searches found.
///
/// It keeps the game it reads; pass `&game` to borrow one instead (a shared reference to a
/// game is a [`CirlGame`]).
///
/// The ids are those of the order of discovery, not of the breadth-first compile; a
/// search's results are the same up to that renaming (`tests/generative.rs`). The typed
/// views ([`state`](Self::state), [`robot_action`](Self::robot_action), …) map ids back
/// to the user's types.
///
/// # Errors
/// The constructor checks γ and the horizon, the objectives and the prior
/// ([`CompiledGame::new`](super::CompiledGame::new)'s errors for them). Expanding a state
/// can fail with the compile's errors for that state's actions, rewards and transitions,
/// [`Error::TooManyStates`] past the state limit, and [`Error::BudgetExceeded`] past the
/// memory budget of [`CompileOptions`].
///
/// # Example
/// ```
/// use cirl::domains::CountChefWorld;
/// use cirl::game::{CirlGame, GenerativeGame};
/// // 8 ingredients, up to 20 of each: 21^8 ≈ 3.8·10^10 states, too many to compile.
/// let big = CountChefWorld::new(8, 20, vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]], 2)?;
/// let mut game = GenerativeGame::new(&big)?;
/// assert_eq!((game.num_states(), game.num_expanded()), (1, 0)); // the initial state only
/// let s0 = game.state_id(&big.initial_state()).unwrap();
/// game.expand(s0)?;
/// // Its 9 robot and 9 human actions (add one of 8 ingredients, or wait) lead to the
/// // count vectors with at most two ingredients, s0 among them: C(2 + 8, 8) = 45.
/// assert_eq!((game.num_states(), game.num_expanded()), (45, 1));
/// assert_eq!(game.robot_actions(s0)?.len(), 9);
/// # Ok::<(), cirl::Error>(())
/// ```
pub struct GenerativeGame<G: CirlGame> {
    game: G,
    build: Builder<G>,
}

impl<G: CirlGame> fmt::Debug for GenerativeGame<G> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GenerativeGame")
            .field("discovered", &self.num_states())
            .field("expanded", &self.num_expanded())
            .field("objectives", &self.build.labels.objectives)
            .finish_non_exhaustive()
    }
}

impl<G: CirlGame> GenerativeGame<G> {
    /// The game with nothing but its initial state discovered, under the default
    /// [`CompileOptions`].
    ///
    /// # Errors
    /// [`Error::EmptySet`] for no objectives, [`Error::DuplicateLabel`] for an objective
    /// listed twice, [`Error::InvalidParameter`] or [`Error::MissingHorizon`] for γ and the
    /// horizon, and the prior's errors ([`Error::LengthMismatch`],
    /// [`Error::InvalidProbability`], [`Error::NotADistribution`]).
    pub fn new(game: G) -> Result<Self> {
        Self::with_options(game, CompileOptions::default())
    }

    /// As [`new`](Self::new), with a state limit and the memory budget of the cache, and
    /// the work budget of the searches run on it.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_options(game: G, options: CompileOptions) -> Result<Self> {
        let mut build =
            Builder::new(&game, game.initial_state(), game.horizon(), options.max_states(), *options.limits())?;
        build.finish_prior(&game)?;
        Ok(Self { game, build })
    }

    /// The user's game.
    pub fn game(&self) -> &G {
        &self.game
    }

    /// The number of states discovered so far.
    pub fn num_states(&self) -> usize {
        self.build.len()
    }

    /// The number of states expanded so far (their actions, rewards and transitions read).
    pub fn num_expanded(&self) -> usize {
        self.build.expanded.iter().filter(|&&e| e).count()
    }

    /// The id of `state` if it has been discovered.
    pub fn state_id(&self, state: &G::State) -> Option<StateId> {
        self.build.labels.index.get(state).copied()
    }

    /// The id of `state`, discovering it if it is new (so that a search can start from a
    /// state that no earlier search reached).
    ///
    /// # Errors
    /// [`Error::TooManyStates`] past the state limit.
    pub fn discover(&mut self, state: &G::State) -> Result<StateId> {
        match self.state_id(state) {
            Some(id) => Ok(id),
            None => self.build.discover(&self.game, state.clone(), 0),
        }
    }

    /// Expands state `s`: reads and checks its actions, rewards and transitions, and
    /// discovers its successors. A no-op if it is expanded already.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id; the errors of expansion (see
    /// [`GenerativeGame`]).
    pub fn expand(&mut self, s: StateId) -> Result<()> {
        let i = self.check(s)?;
        self.expand_index(i)
    }

    pub(crate) fn expand_index(&mut self, i: usize) -> Result<()> {
        self.build.expand(&self.game, i, false)
    }

    /// Whether state `s` is expanded.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn is_expanded(&self, s: StateId) -> Result<bool> {
        Ok(self.build.expanded[self.check(s)?])
    }

    /// The state with id `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn state(&self, s: StateId) -> Result<&G::State> {
        Ok(&self.build.labels.states[self.check(s)?])
    }

    /// The objectives Θ, in id order.
    pub fn objectives(&self) -> &[G::Objective] {
        &self.build.labels.objectives
    }

    /// The objective with id `objective`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if it is not an objective of this game.
    pub fn objective(&self, objective: ObjectiveId) -> Result<&G::Objective> {
        Ok(&self.build.labels.objectives[self.build.tables.check_objective(objective)?])
    }

    /// The prior `b0` over Θ.
    pub fn prior(&self) -> &DVector<f64> {
        self.build.tables.prior()
    }

    /// `A_H(s)` in id order: empty at terminal states and before `s` is expanded.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn human_actions(&self, s: StateId) -> Result<&[G::HumanAction]> {
        Ok(&self.build.labels.human_actions[self.check(s)?])
    }

    /// `A_R(s)` in id order: empty at terminal states and before `s` is expanded.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn robot_actions(&self, s: StateId) -> Result<&[G::RobotAction]> {
        Ok(&self.build.labels.robot_actions[self.check(s)?])
    }

    /// The human action `h` of state `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is unknown or `h` is not one of its actions (none
    /// before `s` is expanded).
    pub fn human_action(&self, s: StateId, h: HumanActionId) -> Result<&G::HumanAction> {
        let all = self.human_actions(s)?;
        all.get(h.index()).ok_or(Error::IdOutOfRange { what: "human action", index: h.index(), len: all.len() })
    }

    /// The robot action `r` of state `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is unknown or `r` is not one of its actions (none
    /// before `s` is expanded).
    pub fn robot_action(&self, s: StateId, r: RobotActionId) -> Result<&G::RobotAction> {
        let all = self.robot_actions(s)?;
        all.get(r.index()).ok_or(Error::IdOutOfRange { what: "robot action", index: r.index(), len: all.len() })
    }

    /// The tables discovered so far: every discovered state, with zero actions until it
    /// is expanded. A custom rollout reads them (the state it is asked about is expanded).
    /// They are not a whole game: a solver needs [`CompiledGame`](super::CompiledGame).
    pub fn tables(&self) -> &Tables {
        &self.build.tables
    }

    fn check(&self, s: StateId) -> Result<usize> {
        let len = self.build.len();
        if s.index() < len { Ok(s.index()) } else { Err(Error::IdOutOfRange { what: "state", index: s.index(), len }) }
    }
}
