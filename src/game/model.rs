//! The seam between a game and the algorithms that read it turn by turn: [`Model`], a
//! game on dense typed ids, and [`Views`], which maps those ids to the user's types.

use super::build::Labels;
use super::{ActionPair, CirlGame, HumanActionId, ObjectiveId, RobotActionId, StateId, Tables};
use crate::belief::Belief;
use crate::error::{Error, Result, check_len, unsupported};
use crate::limits::Limits;

/// A finite CIRL game on dense typed ids: what the online algorithms (POMCP, the closed
/// loop, the robots and simulated humans) read. The compiled [`Tables`] (through
/// `&Tables` or `&CompiledGame`) and the lazily read [`GenerativeGame`](super::GenerativeGame)
/// implement it; a user may implement it for a model of their own.
///
/// A state's actions are known once it is [`expand`](Self::expand)ed, and a pair's reward
/// and transition once it is [`read`](Self::read) (both no-ops on compiled tables, and
/// idempotent). Before that, [`reward`](Self::reward) and [`transition`](Self::transition)
/// are [`Error::NotRead`]. Every id is checked: an id out of range is
/// [`Error::IdOutOfRange`].
///
/// The formulas are those of [`CirlGame`]: `r(s, a_H, a_R; θ)`, `T(s' | s, a_H, a_R)`, γ
/// and the horizon. A model gives `T` as a listed distribution
/// ([`transition`](Self::transition)), as a sampler ([`sample_next`](Self::sample_next)),
/// or both; POMCP and the closed loop need only the sampler.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::game::{ActionPair, HumanActionId, Model, RobotActionId};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let mut model = &game;
/// let s0 = model.initial_state();
/// assert_eq!(model.expand(s0)?, (4, 4)); // |A_R(s0)|, |A_H(s0)|
/// let pair = ActionPair::new(RobotActionId::new(0), HumanActionId::new(1));
/// model.read(s0, pair)?;
/// let (next, p) = model.transition(s0, pair)?.expect("compiled tables list T");
/// assert_eq!((next.len(), p[0]), (1, 1.0));
/// let next = next[0];
/// assert_eq!(model.sample_next(s0, pair, &mut cirl::eval::seeded(0))?, next);
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Model {
    /// |Θ|.
    fn num_objectives(&self) -> usize;
    /// The prior `b0` over Θ.
    fn prior(&self) -> &Belief;
    /// γ ∈ [0, 1].
    fn discount(&self) -> f64;
    /// The number of turns, if the game has one.
    fn horizon(&self) -> Option<usize>;
    /// The memory and work budget of what runs on the model ([`crate::limits`]): the
    /// game's, or the default for bare tables.
    fn limits(&self) -> Limits;
    /// `s0`.
    fn initial_state(&self) -> StateId;
    /// Whether a known state is terminal.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state the model does not know.
    fn is_terminal(&self, s: StateId) -> Result<bool>;
    /// Makes `s`'s actions known and returns `(|A_R(s)|, |A_H(s)|)` (`(0, 0)` at a
    /// terminal state).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state the model does not know; a lazily read model's
    /// errors of reading the state's actions.
    fn expand(&mut self, s: StateId) -> Result<(usize, usize)>;
    /// `(|A_R(s)|, |A_H(s)|)` of an expanded state.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state the model does not know, [`Error::NotRead`]
    /// before [`expand`](Self::expand).
    fn num_actions(&self, s: StateId) -> Result<(usize, usize)>;
    /// Makes the reward and the transition of `(s, pair)` known.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state or action out of range; a lazily read model's
    /// errors of reading the rewards and the transition.
    fn read(&mut self, s: StateId, pair: ActionPair) -> Result<()>;
    /// `r(s, a_H, a_R; θ)` of a read pair.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an id out of range, [`Error::NotRead`] before
    /// [`read`](Self::read).
    fn reward(&self, s: StateId, pair: ActionPair, objective: ObjectiveId) -> Result<f64>;
    /// `T(· | s, a_H, a_R)` of a read pair as parallel slices of next states and
    /// probabilities, or `None` if the model can only sample it.
    ///
    /// # Errors
    /// As [`reward`](Self::reward).
    fn transition(&self, s: StateId, pair: ActionPair) -> Result<Option<(&[StateId], &[f64])>>;
    /// One draw `s' ~ T(· | s, a_H, a_R)` of a read pair, from `rng`. The default samples
    /// the listed [`transition`](Self::transition) with one uniform draw: `s'_k` for the
    /// first `k` with `u · Σp < Σ_{j ≤ k} p_j`.
    ///
    /// # Errors
    /// As [`reward`](Self::reward); [`Error::LengthMismatch`] or [`Error::EmptySet`] for a
    /// listed transition whose successors and probabilities differ in length or are empty;
    /// [`Error::Unsupported`] for a model with neither a listed transition nor a sampler;
    /// a sampler's errors.
    fn sample_next(&mut self, s: StateId, pair: ActionPair, rng: &mut dyn rand::Rng) -> Result<StateId> {
        match self.transition(s, pair)? {
            Some((next, p)) => Ok(next[draw_next(next, p, rng)?]),
            None => Err(unsupported("sampling a transition", "the model neither lists nor samples this transition")),
        }
    }
    /// The compiled tables, if the model is compiled (`None` by default). The algorithms
    /// that need the whole game (the literal human's table, a custom rollout) read them.
    fn tables(&self) -> Option<&Tables> {
        None
    }
    /// The part of the game reachable from `s` in the turns after `turn`, compiled, with
    /// `s` as its state 0 and turn 0; `None` if the model cannot compile one (the default).
    /// A lazily read game gives it so that what needs a table of the game below a state
    /// (the literal human's policy, POMCP's literal rollout) works on a game too large to
    /// compile whole.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range; [`Error::MissingHorizon`] for a
    /// game without a horizon; the errors of the compile.
    fn subgame(&self, s: StateId, _turn: usize) -> Result<Option<std::sync::Arc<Tables>>> {
        // The id is checked; what the model has not read yet is not this call's error.
        match self.is_terminal(s) {
            Err(e @ Error::IdOutOfRange { .. }) => Err(e),
            _ => Ok(None),
        }
    }
}

impl<M: Model + ?Sized> Model for &mut M {
    forward! {
        fn num_objectives(&self) -> usize;
        fn prior(&self) -> &Belief;
        fn discount(&self) -> f64;
        fn horizon(&self) -> Option<usize>;
        fn limits(&self) -> Limits;
        fn initial_state(&self) -> StateId;
        #[inline] fn is_terminal(&self, s: StateId) -> Result<bool>;
        #[inline] fn expand(&mut self, s: StateId) -> Result<(usize, usize)>;
        #[inline] fn num_actions(&self, s: StateId) -> Result<(usize, usize)>;
        #[inline] fn read(&mut self, s: StateId, pair: ActionPair) -> Result<()>;
        #[inline] fn reward(&self, s: StateId, pair: ActionPair, objective: ObjectiveId) -> Result<f64>;
        #[inline] fn transition(&self, s: StateId, pair: ActionPair) -> Result<Option<(&[StateId], &[f64])>>;
        #[inline] fn sample_next(&mut self, s: StateId, pair: ActionPair, rng: &mut dyn rand::Rng) -> Result<StateId>;
        fn tables(&self) -> Option<&Tables>;
        fn subgame(&self, s: StateId, turn: usize) -> Result<Option<std::sync::Arc<Tables>>>;
    }
}

/// The [`Model`] of compiled tables: `{ let $s = self; $tables }` is the `&Tables`.
macro_rules! compiled_model {
    ($(#[$doc:meta])* impl<$($g:ident: $bound:path),*> for $ty:ty, |$s:ident| $tables:expr, $limits:expr) => {
        $(#[$doc])*
        impl<$($g: $bound),*> Model for $ty {
            fn num_objectives(&self) -> usize {
                { let $s = self; $tables }.num_objectives()
            }
            fn prior(&self) -> &Belief {
                { let $s = self; $tables }.prior()
            }
            fn discount(&self) -> f64 {
                { let $s = self; $tables }.discount()
            }
            fn horizon(&self) -> Option<usize> {
                { let $s = self; $tables }.horizon()
            }
            fn limits(&self) -> Limits {
                #[allow(unused_variables)]
                let $s = self;
                $limits
            }
            fn initial_state(&self) -> StateId {
                { let $s = self; $tables }.initial_state()
            }
            #[inline]
            fn is_terminal(&self, s: StateId) -> Result<bool> {
                { let $s = self; $tables }.is_terminal(s)
            }
            #[inline]
            fn expand(&mut self, s: StateId) -> Result<(usize, usize)> {
                self.num_actions(s)
            }
            #[inline]
            fn num_actions(&self, s: StateId) -> Result<(usize, usize)> {
                let t: &Tables = { let $s = self; $tables };
                let i = t.check_state(s)?;
                Ok((t.nr(i), t.nh(i)))
            }
            #[inline]
            fn read(&mut self, s: StateId, pair: ActionPair) -> Result<()> {
                { let $s = self; $tables }.check_pair(s, pair)
            }
            #[inline]
            fn reward(&self, s: StateId, pair: ActionPair, objective: ObjectiveId) -> Result<f64> {
                { let $s = self; $tables }.reward(s, pair, objective)
            }
            #[inline]
            fn transition(&self, s: StateId, pair: ActionPair) -> Result<Option<(&[StateId], &[f64])>> {
                { let $s = self; $tables }.transition(s, pair).map(Some)
            }
            fn tables(&self) -> Option<&Tables> {
                Some({ let $s = self; $tables })
            }
        }
    };
}

compiled_model!(impl<> for &Tables, |t| *t, Limits::default());
compiled_model!(
    /// An owned compiled game (a clone shares its tables) is a [`Model`] too, for what
    /// holds its game, such as an [`Env`](crate::env::Env).
    impl<G: CirlGame> for super::CompiledGame<G>, |g| &**super::CompiledGame::tables(g), *super::CompiledGame::limits(g)
);
compiled_model!(
    /// A compiled game is its [`Tables`] as a [`Model`]. (A `&Arc<Tables>` is not one: its
    /// methods would shadow those of [`Tables`]; pass `&**tables`.)
    impl<G: CirlGame> for &super::CompiledGame<G>, |g| &**super::CompiledGame::tables(g), *super::CompiledGame::limits(g)
);

/// The typed views of a game: its ids mapped to the user's states, actions and objectives,
/// and the other way. [`CompiledGame`](super::CompiledGame) and
/// [`GenerativeGame`](super::GenerativeGame) share this one implementation. The actions of
/// a state a [`GenerativeGame`](super::GenerativeGame) has not expanded are empty.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::game::{ObjectiveId, Views};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let s0 = game.tables().initial_state();
/// assert_eq!(game.state_id(game.state(s0)?), Some(s0));
/// let theta = game.objective(ObjectiveId::new(2))?.clone();
/// assert_eq!(game.objective_id(&theta), Some(ObjectiveId::new(2)));
/// assert_eq!(game.robot_actions(s0)?.len(), 4);
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Views: sealed::Labelled {
    /// The user's state of `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range.
    fn state(&self, s: StateId) -> Result<&<Self::Game as CirlGame>::State> {
        let labels = self.labels();
        Ok(&labels.states[check_state(labels, s)?])
    }
    /// The id of a known state, if it is one.
    fn state_id(&self, state: &<Self::Game as CirlGame>::State) -> Option<StateId> {
        self.labels().index.get(state).copied()
    }
    /// Θ, in id order.
    fn objectives(&self) -> &[<Self::Game as CirlGame>::Objective] {
        &self.labels().objectives
    }
    /// The user's objective of an id.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an objective out of range.
    fn objective(&self, objective: ObjectiveId) -> Result<&<Self::Game as CirlGame>::Objective> {
        self.labels().objective(objective)
    }
    /// The id of an objective, if it is one.
    fn objective_id(&self, objective: &<Self::Game as CirlGame>::Objective) -> Option<ObjectiveId> {
        self.labels().objective_id(objective)
    }
    /// `A_H(s)` in id order.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range.
    fn human_actions(&self, s: StateId) -> Result<&[<Self::Game as CirlGame>::HumanAction]> {
        let labels = self.labels();
        Ok(&labels.human_actions[check_state(labels, s)?])
    }
    /// `A_R(s)` in id order.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range.
    fn robot_actions(&self, s: StateId) -> Result<&[<Self::Game as CirlGame>::RobotAction]> {
        let labels = self.labels();
        Ok(&labels.robot_actions[check_state(labels, s)?])
    }
    /// The user's human action `h` at `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state or action out of range.
    fn human_action(&self, s: StateId, h: HumanActionId) -> Result<&<Self::Game as CirlGame>::HumanAction> {
        let labels = self.labels();
        labels.human_action(check_state(labels, s)?, h)
    }
    /// The user's robot action `r` at `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state or action out of range.
    fn robot_action(&self, s: StateId, r: RobotActionId) -> Result<&<Self::Game as CirlGame>::RobotAction> {
        let labels = self.labels();
        labels.robot_action(check_state(labels, s)?, r)
    }
    /// The id of a human action at `s`, if it is one of `A_H(s)`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range.
    fn human_action_id(
        &self,
        s: StateId,
        action: &<Self::Game as CirlGame>::HumanAction,
    ) -> Result<Option<HumanActionId>> {
        Ok(self.human_actions(s)?.iter().position(|a| a == action).map(HumanActionId::new))
    }
    /// The id of a robot action at `s`, if it is one of `A_R(s)`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range.
    fn robot_action_id(
        &self,
        s: StateId,
        action: &<Self::Game as CirlGame>::RobotAction,
    ) -> Result<Option<RobotActionId>> {
        Ok(self.robot_actions(s)?.iter().position(|a| a == action).map(RobotActionId::new))
    }
    /// A belief as `(θ, b(θ))` pairs in the user's objectives.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a belief of another |Θ|.
    fn belief(&self, belief: &Belief) -> Result<Vec<(<Self::Game as CirlGame>::Objective, f64)>> {
        self.labels().belief(belief)
    }
}

/// The index in a listed transition of one draw from `rng`: one uniform draw against the
/// cumulative probabilities. A model of the user's that lists successors and probabilities
/// of different lengths, or none, is an error here rather than an index out of range.
pub(crate) fn draw_next<R: rand::Rng + ?Sized>(next: &[StateId], p: &[f64], rng: &mut R) -> Result<usize> {
    check_len("transition probabilities", next.len(), p.len())?;
    if p.is_empty() {
        return Err(Error::EmptySet { what: "transition", context: None });
    }
    Ok(crate::prob::sample_slice(p, rng))
}

/// The compiled tables of `model`, for what reads them; else [`Error::Unsupported`] naming
/// `what`, with `reason`.
pub(crate) fn require_tables<'a>(model: &'a dyn Model, what: &'static str, reason: &str) -> Result<&'a Tables> {
    model.tables().ok_or_else(|| Error::Unsupported { what, reason: reason.to_string() })
}

/// The id of `objective`, or [`Error::Unknown`].
pub(crate) fn require_objective<V: Views + ?Sized>(
    views: &V,
    objective: &<V::Game as CirlGame>::Objective,
) -> Result<ObjectiveId> {
    views.labels().require_objective(objective)
}

fn check_state<G: CirlGame>(labels: &Labels<G>, s: StateId) -> Result<usize> {
    crate::error::check_id("state", s.index(), labels.len())
}

impl<V: Views + ?Sized> Views for &V {}
impl<V: Views + ?Sized> Views for &mut V {}

/// A [`Model`] with [`Views`]: what the closed loop and a simulated human read.
/// Implemented for every type that is both.
pub trait TypedModel<G: CirlGame>: Model + Views<Game = G> {}
impl<G: CirlGame, M: Model + Views<Game = G> + ?Sized> TypedModel<G> for M {}

pub(super) mod sealed {
    use super::{CirlGame, Labels};

    /// The labels behind [`Views`](super::Views): sealed, so that the one implementation
    /// of the views is the crate's.
    pub trait Labelled {
        /// The user's game.
        type Game: CirlGame;
        #[doc(hidden)]
        fn labels(&self) -> &Labels<Self::Game>;
    }
    impl<V: Labelled + ?Sized> Labelled for &V {
        type Game = V::Game;
        forward! { fn labels(&self) -> &Labels<V::Game>; }
    }
    impl<V: Labelled + ?Sized> Labelled for &mut V {
        type Game = V::Game;
        forward! { fn labels(&self) -> &Labels<V::Game>; }
    }
}
