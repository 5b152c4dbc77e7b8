//! Validation and compilation of a user's [`CirlGame`] into [`Tables`], and the typed
//! views that map ids back to the user's types.

use std::fmt;
use std::sync::Arc;

use super::build::{Builder, Labels};
use super::episode::{Episode, EpisodeStep, Trajectory};
use super::model::Views;
use super::{CirlGame, Tables};
use crate::error::{Error, Result, check_param};
use crate::limits::Limits;
use crate::prob;

/// Options of [`CompiledGame::with_options`]: a state limit, and the memory and work
/// budget ([`Limits`]) that the compilation and everything run on the compiled game
/// honour.
///
/// # Example
/// ```
/// use cirl::{Error, domains::ChefWorld, game::{CompileOptions, CompiledGame}, limits::Limits};
/// let opts = CompileOptions::default().with_max_states(5);
/// assert_eq!(opts.max_states(), 5);
/// let e = CompiledGame::with_options(&ChefWorld::paper(), opts).unwrap_err();
/// assert_eq!(e, Error::TooManyStates { limit: 5 });
/// // 2 KB cannot hold the paper's ChefWorld tables.
/// let opts = CompileOptions::default().with_limits(Limits::default().with_memory(2000)?);
/// let e = CompiledGame::with_options(&ChefWorld::paper(), opts).unwrap_err();
/// assert!(matches!(e, Error::BudgetExceeded { what: "bytes of the compiled tables", .. }), "{e}");
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct CompileOptions {
    max_states: usize,
    #[cfg_attr(feature = "serde", serde(default))]
    limits: Limits,
}

impl Default for CompileOptions {
    /// At most 1 000 000 states, the default [`Limits`].
    fn default() -> Self {
        Self { max_states: 1_000_000, limits: Limits::default() }
    }
}

impl CompileOptions {
    /// The memory and work budget of the compilation (the tables' entries are counted
    /// before they are stored) and of every solver run on the compiled game.
    pub fn with_limits(self, limits: Limits) -> Self {
        Self { limits, ..self }
    }

    /// The budget.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Stop with [`Error::TooManyStates`] past `max_states` reachable states (a guard
    /// against games that are not finite).
    pub fn with_max_states(self, max_states: usize) -> Self {
        Self { max_states, ..self }
    }

    /// The state limit.
    pub fn max_states(&self) -> usize {
        self.max_states
    }
}

/// A validated game: the dense [`Tables`] the solvers run on, and the user's labels.
///
/// States are found by breadth-first search from `s0` through every transition with
/// positive probability, in the order of the actions; [`StateId`](super::StateId) 0 is `s0`. The typed
/// views ([`state`](Self::state), [`robot_action`](Self::robot_action),
/// [`episode`](Self::episode), …) map ids back to the user's types.
///
/// Cloning is cheap: the tables and the labels are shared.
///
/// # Example
/// ```
/// use cirl::domains::{CountAction, CountChefWorld, CountState};
/// use cirl::game::{CompiledGame, ObjectiveId, RobotActionId, Views};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let s0 = game.tables().initial_state();
/// assert_eq!(game.state(s0)?, &CountState::Counts(vec![0, 0, 0]));
/// assert_eq!(game.state_id(&CountState::Counts(vec![0, 0, 0])), Some(s0));
/// assert_eq!(game.objective_id(&vec![2, 0, 2]), Some(ObjectiveId::new(3)));
/// assert_eq!(game.robot_action(s0, RobotActionId::new(1))?, &CountAction::Add(0));
/// assert_eq!(game.human_actions(s0)?.len(), 4);
/// # Ok::<(), cirl::Error>(())
/// ```
pub struct CompiledGame<G: CirlGame> {
    tables: Arc<Tables>,
    labels: Arc<Labels<G>>,
    limits: Limits,
}

/// A compiled game: what the offline solvers read, its dense [`Tables`]. A
/// [`CompiledGame`] is one, and so are bare tables (for instance re-targeted with
/// [`Tables::with_prior`]), so [`Solver::solve`](crate::solver::Solver::solve) takes
/// either.
pub trait Compiled {
    /// The tables.
    fn tables(&self) -> &Arc<Tables>;
    /// The memory and work budget a solve of it keeps to unless its
    /// [`Run`](crate::solver::Run) sets one: the game's, or the default [`Limits`] for bare
    /// tables.
    fn limits(&self) -> Limits {
        Limits::default()
    }
}

impl<G: CirlGame> Compiled for CompiledGame<G> {
    fn tables(&self) -> &Arc<Tables> {
        &self.tables
    }
    fn limits(&self) -> Limits {
        self.limits
    }
}

impl Compiled for Arc<Tables> {
    fn tables(&self) -> &Arc<Tables> {
        self
    }
}

impl<G: CirlGame> super::model::sealed::Labelled for CompiledGame<G> {
    type Game = G;
    fn labels(&self) -> &Labels<G> {
        &self.labels
    }
}

impl<G: CirlGame> Views for CompiledGame<G> {}

impl<G: CirlGame> Clone for CompiledGame<G> {
    fn clone(&self) -> Self {
        Self { tables: Arc::clone(&self.tables), labels: Arc::clone(&self.labels), limits: self.limits }
    }
}

impl<G: CirlGame> fmt::Debug for CompiledGame<G> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CompiledGame")
            .field("states", &self.tables.num_states())
            .field("objectives", &self.labels.objectives)
            .field("fingerprint", &format_args!("{:016x}", self.tables.fingerprint()))
            .finish_non_exhaustive()
    }
}

impl<G: CirlGame> CompiledGame<G> {
    /// Validates and compiles `game` with the default [`CompileOptions`].
    ///
    /// # Errors
    /// - [`Error::EmptySet`]: no objectives; a non-terminal state with no human or no
    ///   robot action; a transition with an empty support.
    /// - [`Error::InvalidProbability`], [`Error::NotADistribution`]: a transition or the
    ///   prior is not a distribution (negative, NaN, or not summing to 1 within
    ///   [`crate::tol::DISTRIBUTION_SUM`]).
    /// - [`Error::LengthMismatch`]: the prior's length is not |Θ|.
    /// - [`Error::NonFiniteReward`]: a NaN or infinite reward.
    /// - [`Error::InvalidParameter`]: γ ∉ [0, 1] or a horizon of 0.
    /// - [`Error::MissingHorizon`]: γ = 1 without a horizon.
    /// - [`Error::DuplicateLabel`]: an objective or an action listed twice.
    /// - [`Error::TooManyStates`]: more than [`CompileOptions::max_states`] states.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame};
    /// assert_eq!(CompiledGame::new(&ChefWorld::paper())?.tables().num_states(), 18);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn new(game: &G) -> Result<Self> {
        Self::with_options(game, CompileOptions::default())
    }

    /// As [`new`](Self::new), with explicit options.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_options(game: &G, options: CompileOptions) -> Result<Self> {
        Self::compile(game, game.initial_state(), game.horizon(), None, options)
    }

    /// The breadth-first compilation from `s0` with horizon `horizon`. With `cut`, states
    /// first reached at depth `cut` from `s0` are stored without actions and reported
    /// terminal (the local game's horizon; the whole game cuts nothing).
    /// The part of `game` reachable from `root` at turn `turn` before the horizon, with
    /// `root` as state 0 and `H − turn` turns ([`GenerativeGame::subgame`](super::GenerativeGame::subgame)).
    pub(super) fn subgame(game: &G, root: G::State, turn: usize, options: CompileOptions) -> Result<Self> {
        prob::check_discount_horizon(game.discount(), game.horizon())?;
        let horizon = game.horizon().ok_or(Error::MissingHorizon { discount: game.discount() })?;
        let expected = "a turn before the game's horizon (the subgame needs a turn left)";
        check_param(turn < horizon, "turn", turn as f64, expected)?;
        Self::compile(game, root, Some(horizon - turn), Some(horizon - turn), options)
    }

    fn compile(
        game: &G,
        s0: G::State,
        horizon: Option<usize>,
        cut: Option<usize>,
        options: CompileOptions,
    ) -> Result<Self> {
        let mut build = Builder::new(game, s0, horizon, options.max_states, options.limits)?;
        let mut i = 0;
        while i < build.len() {
            let at_cut = cut.is_some_and(|d| build.depth[i] >= d);
            build.expand(game, i, at_cut)?;
            i += 1;
        }
        let (tables, labels) = build.finish(game)?;
        Ok(Self { tables: Arc::new(tables), labels: Arc::new(labels), limits: options.limits })
    }

    /// The tables, without the labels.
    pub(crate) fn into_tables(self) -> Arc<Tables> {
        self.tables
    }

    /// The dense tables, shared: solutions keep a clone of this `Arc`.
    pub fn tables(&self) -> &Arc<Tables> {
        &self.tables
    }

    /// The same game with another prior `b0` (the labels are shared, the tables copied).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`], [`Error::InvalidProbability`], [`Error::NotADistribution`]
    /// or [`Error::EmptySet`] if `prior` is not a distribution over Θ.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame};
    /// let g = CompiledGame::new(&ChefWorld::paper())?.with_prior(vec![0.2, 0.8])?;
    /// assert_eq!(g.tables().prior().as_slice(), &[0.2, 0.8]);
    /// assert!(g.with_prior(vec![0.5, 0.6]).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_prior(&self, prior: Vec<f64>) -> Result<Self> {
        Ok(Self { tables: Arc::new(self.tables.with_prior(prior)?), ..self.clone() })
    }

    /// The same game with another horizon.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a horizon of 0; [`Error::MissingHorizon`] for `None`
    /// when γ = 1.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame};
    /// let g = CompiledGame::new(&ChefWorld::paper())?.with_horizon(Some(3))?;
    /// assert_eq!(g.tables().horizon(), Some(3));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_horizon(&self, horizon: Option<usize>) -> Result<Self> {
        Ok(Self { tables: Arc::new(self.tables.with_horizon(horizon)?), ..self.clone() })
    }

    /// The same game with another memory and work budget ([`crate::limits`]), which every
    /// solve, search and evaluation of it keeps to unless its [`Run`](crate::solver::Run)
    /// sets one. The tables are shared, not copied.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame, limits::Limits};
    /// let g = CompiledGame::new(&ChefWorld::paper())?.with_limits(Limits::default().with_memory(1 << 30)?);
    /// assert_eq!(g.limits().memory(), 1 << 30);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_limits(self, limits: Limits) -> Self {
        Self { limits, ..self }
    }

    /// The game's memory and work budget: the compile's ([`CompileOptions::with_limits`]),
    /// or the one set by [`with_limits`](Self::with_limits).
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Checks that `tables` (of a solution, a policy or a robot) belong to this game.
    ///
    /// # Errors
    /// [`Error::WrongGame`] naming `what` if the fingerprints differ.
    pub fn check(&self, what: &'static str, tables: &Tables) -> Result<()> {
        self.tables.check_same_game(what, tables)
    }

    /// The typed episode of a trajectory: the user's states, actions and objectives, and the
    /// robot's belief as `(objective, probability)` pairs.
    ///
    /// # Errors
    /// [`Error::WrongGame`] if the trajectory was played on another game;
    /// [`Error::IdOutOfRange`] for an id that does not fit this game.
    pub fn episode(&self, trajectory: &Trajectory) -> Result<Episode<G>> {
        crate::error::check_fingerprint("trajectory", self.tables.fingerprint(), trajectory.fingerprint)?;
        let mut steps = Vec::with_capacity(trajectory.steps.len());
        for st in &trajectory.steps {
            steps.push(EpisodeStep {
                turn: st.turn,
                state: self.state(st.state)?.clone(),
                belief: self.belief(&st.belief)?,
                robot_action: self.robot_action(st.state, st.robot_action)?.clone(),
                human_action: self.human_action(st.state, st.human_action)?.clone(),
                reward: st.reward,
                next_state: self.state(st.next_state)?.clone(),
            });
        }
        Ok(Episode {
            objective: self.objective(trajectory.objective)?.clone(),
            steps,
            final_state: self.state(trajectory.final_state)?.clone(),
            final_belief: self.belief(&trajectory.final_belief)?,
            discounted_return: trajectory.discounted_return,
            probability: Some(trajectory.probability),
        })
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact dyadic values
mod tests {
    use super::*;
    use crate::game::{ActionPair, HumanActionId, ObjectiveId, RobotActionId, StateId};

    /// A coin: from 0 the pair leads to 1 or 2; listed with a zero-probability entry and
    /// a repeated successor.
    struct Coin;
    impl CirlGame for Coin {
        type State = u8;
        type HumanAction = ();
        type RobotAction = ();
        type Objective = ();
        type Reward = f64;
        fn initial_state(&self) -> u8 {
            0
        }
        fn objectives(&self) -> Vec<()> {
            vec![()]
        }
        fn prior(&self) -> Vec<f64> {
            vec![1.0]
        }
        fn human_actions(&self, _: &u8) -> Vec<()> {
            vec![()]
        }
        fn robot_actions(&self, _: &u8) -> Vec<()> {
            vec![()]
        }
        fn transition(&self, s: &u8, _: &(), _: &()) -> Vec<(u8, f64)> {
            match s {
                0 => vec![(2, 0.25), (9, 0.0), (1, 0.5), (2, 0.25)],
                _ => vec![(*s, 1.0)],
            }
        }
        fn reward(&self, s: &u8, _: &(), _: &(), _: &()) -> f64 {
            f64::from(*s)
        }
        fn is_terminal(&self, s: &u8) -> bool {
            *s == 2
        }
        fn discount(&self) -> f64 {
            0.9
        }
        fn horizon(&self) -> Option<usize> {
            None
        }
    }

    #[test]
    fn compiles_in_breadth_first_order() {
        let g = CompiledGame::new(&Coin).unwrap();
        let t = g.tables();
        let [s0, s1, s2] = [0, 1, 2].map(StateId::new);
        // s0 first, then successors in order of first appearance; 9 has probability 0.
        assert_eq!((g.state(s0).unwrap(), g.state(s1).unwrap(), g.state(s2).unwrap()), (&0, &2, &1));
        assert_eq!(t.num_states(), 3);
        assert_eq!(g.state_id(&9), None);
        let a = ActionPair::new(RobotActionId::new(0), HumanActionId::new(0));
        let (next, p) = t.transition(s0, a).unwrap();
        assert_eq!(next, &[s1, s2]);
        assert!((p[0] - 0.5).abs() < 1e-15 && (p[1] - 0.5).abs() < 1e-15);
        assert!(t.is_terminal(s1).unwrap());
        assert_eq!((t.num_human_actions(s1).unwrap(), t.num_robot_actions(s1).unwrap()), (0, 0));
        assert_eq!(t.reward(s2, a, ObjectiveId::new(0)).unwrap(), 1.0);
        assert_eq!(t.horizon(), None);
        // Ids out of range are errors, not panics.
        assert!(matches!(g.state(StateId::new(3)), Err(Error::IdOutOfRange { what: "state", index: 3, len: 3 })));
        assert!(matches!(t.transition(s1, a), Err(Error::IdOutOfRange { what: "robot action", .. })));
        assert!(matches!(g.objective(ObjectiveId::new(1)), Err(Error::IdOutOfRange { .. })));
    }
}
