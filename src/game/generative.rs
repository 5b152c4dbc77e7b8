//! A game read on demand: each state and each (state, a_R, a_H) pair is read from the
//! user's game, checked and cached the first time a search needs it.

use std::collections::HashMap;
use std::fmt;

use nalgebra::DVector;

use super::build::{Labels, read_actions, read_reward, read_transition, state_bytes, to_u64};
use super::tables::check_point;
use super::{ActionPair, CirlGame, CompileOptions, HumanActionId, ObjectiveId, RobotActionId, StateId};
use crate::belief::Belief;
use crate::error::{Error, Result};
use crate::limits::{Limits, Meter, bytes};
use crate::prob;

/// A pair slot not read yet.
const UNREAD: usize = usize::MAX;

/// A [`CirlGame`] read on demand, for
/// [`Pomcp::search`](crate::solver::Pomcp::search): POMCP on a game
/// too large to compile, or without a horizon and with an unbounded state space, where
/// [`CompiledGame::local`](super::CompiledGame::local) cannot compile either.
///
/// Nothing is read up front but the objectives, the prior, γ and the horizon. Then:
///
/// - a state is *discovered* when it first appears as a successor, or as a search's root:
///   it gets the next [`StateId`] (from 0) and `is_terminal(s)` is asked;
/// - it is *expanded* when a search first stands on it: `A_H(s)` and `A_R(s)` are read;
/// - a pair `(s, a_R, a_H)` is *read* when a simulation first plays it: its rewards
///   `r(s, a_H, a_R; θ)` for every θ and its transition `T(· | s, a_H, a_R)`, whose
///   successors are discovered.
///
/// Each read has the checks of [`CompiledGame::new`](super::CompiledGame::new), and
/// repeated successors are merged the same way, so a search reads the same numbers as on
/// the compiled game. The cache persists across searches: a closed loop that searches from
/// each state it reaches reuses what earlier searches read.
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
/// ([`CompiledGame::new`](super::CompiledGame::new)'s errors for them). Reading a state or
/// a pair fails with the compile's errors for what it reads (empty or repeated actions, a
/// transition that is not a distribution or has an empty support, a non-finite reward),
/// [`Error::TooManyStates`] past the state limit, and [`Error::BudgetExceeded`] past the
/// memory budget of [`CompileOptions`].
///
/// # Example
/// ```
/// use cirl::domains::{CountAction, CountChefWorld, CountState};
/// use cirl::game::{ActionPair, CirlGame, GenerativeGame, HumanActionId, RobotActionId};
/// // 8 ingredients, up to 20 of each: 21^8 ≈ 3.8·10^10 states, too many to compile.
/// let big = CountChefWorld::new(8, 20, vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]], 2)?;
/// let mut game = GenerativeGame::new(&big)?;
/// assert_eq!((game.num_states(), game.num_expanded(), game.num_pairs_read()), (1, 0, 0));
/// let s0 = game.state_id(&big.initial_state()).unwrap();
/// game.expand(s0)?;
/// assert_eq!(game.robot_actions(s0)?.len(), 9); // add one of 8 ingredients, or wait
/// // One pair: the robot adds ingredient 0 and the human ingredient 2.
/// let pair = ActionPair::new(RobotActionId::new(1), HumanActionId::new(3));
/// assert_eq!(game.robot_action(s0, pair.robot)?, &CountAction::Add(0));
/// let (next, p) = game.transition(s0, pair)?;
/// assert_eq!((next.len(), p), (1, &[1.0][..]));
/// let next = next[0];
/// assert_eq!(game.state(next)?, &CountState::Counts(vec![1, 0, 1, 0, 0, 0, 0, 0]));
/// assert_eq!((game.num_states(), game.num_expanded(), game.num_pairs_read()), (2, 1, 1));
/// # Ok::<(), cirl::Error>(())
/// ```
pub struct GenerativeGame<G: CirlGame> {
    game: G,
    labels: Labels<G>,
    prior: Belief,
    discount: f64,
    horizon: Option<usize>,
    max_states: usize,
    limits: Limits,
    /// Bytes of the cache, counted before each part is stored.
    memory: Meter,
    /// Per discovered state.
    states: States,
    /// Per pair slot `pair_base(s) + r·|A_H(s)| + h`: the range of its transition in
    /// `next` and `prob`, and the start of its |Θ| rewards (`UNREAD` until it is read).
    pair_trans: Vec<(usize, usize)>,
    pair_reward: Vec<usize>,
    rewards: Vec<f64>,
    next: Vec<StateId>,
    prob: Vec<f64>,
    pairs_read: usize,
    expanded: usize,
    seen: HashMap<StateId, usize>,
}

/// Per discovered state: terminal, expanded, its action counts (0 until expanded) and its
/// first pair slot.
#[derive(Debug, Default)]
struct States {
    terminal: Vec<bool>,
    expanded: Vec<bool>,
    n_human: Vec<usize>,
    n_robot: Vec<usize>,
    pair_base: Vec<usize>,
}

impl States {
    fn push(&mut self, terminal: bool) {
        self.terminal.push(terminal);
        self.expanded.push(false);
        self.n_human.push(0);
        self.n_robot.push(0);
        self.pair_base.push(0);
    }
}

/// The parts of a [`GenerativeGame`] a state's discovery writes (borrowed apart from the
/// pair tables that a transition's reading appends to at the same time).
struct At<'a, G: CirlGame> {
    game: &'a G,
    labels: &'a mut Labels<G>,
    states: &'a mut States,
}

impl<G: CirlGame> At<'_, G> {
    /// Gives `state`, not yet discovered, the next id: counted on `memory` first, then its
    /// label, and whether it is terminal.
    fn discover_new(self, state: G::State, max_states: usize, memory: &mut Meter) -> Result<StateId> {
        memory.add(discovered_bytes::<G>())?;
        let (id, _) = self.labels.discover(state, max_states)?;
        self.states.push(self.game.is_terminal(&self.labels.states[id.index()]));
        Ok(id)
    }
}

/// The bytes counted per discovered state: its label and its five per-state entries.
fn discovered_bytes<G: CirlGame>() -> u64 {
    to_u64(state_bytes::<G>() + bytes::<usize>(5.0))
}

impl<G: CirlGame> fmt::Debug for GenerativeGame<G> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GenerativeGame")
            .field("discovered", &self.num_states())
            .field("expanded", &self.expanded)
            .field("pairs_read", &self.pairs_read)
            .field("objectives", &self.labels.objectives)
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
        let limits = *options.limits();
        let mut memory = limits.memory_meter("bytes of the compiled tables");
        // Each of the game's settings is read once: what is stored is what was checked.
        let (discount, horizon) = (game.discount(), game.horizon());
        let labels = Labels::new(&game, discount, horizon, &mut memory)?;
        let prior = game.prior();
        prob::check_prior(&prior, labels.objectives.len())?;
        let mut this = Self {
            discount,
            horizon,
            game,
            labels,
            prior: Belief::trusted(DVector::from_vec(prior)),
            max_states: options.max_states(),
            limits,
            memory,
            states: States::default(),
            pair_trans: Vec::new(),
            pair_reward: Vec::new(),
            rewards: Vec::new(),
            next: Vec::new(),
            prob: Vec::new(),
            pairs_read: 0,
            expanded: 0,
            seen: HashMap::new(),
        };
        let s0 = this.game.initial_state();
        this.discover(&s0)?;
        Ok(this)
    }

    /// The user's game.
    pub fn game(&self) -> &G {
        &self.game
    }

    /// The number of states discovered so far.
    pub fn num_states(&self) -> usize {
        self.labels.len()
    }

    /// The number of states expanded so far (their actions read).
    pub fn num_expanded(&self) -> usize {
        self.expanded
    }

    /// The number of (state, a_R, a_H) pairs read so far (their rewards and transition).
    pub fn num_pairs_read(&self) -> usize {
        self.pairs_read
    }

    /// The id of `state` if it has been discovered.
    pub fn state_id(&self, state: &G::State) -> Option<StateId> {
        self.labels.index.get(state).copied()
    }

    /// The id of `state`, discovering it if it is new (so that a search can start from a
    /// state that no earlier search reached).
    ///
    /// # Errors
    /// [`Error::TooManyStates`] past the state limit; [`Error::BudgetExceeded`] past the
    /// memory budget.
    pub fn discover(&mut self, state: &G::State) -> Result<StateId> {
        match self.state_id(state) {
            Some(id) => Ok(id),
            None => {
                let at = At { game: &self.game, labels: &mut self.labels, states: &mut self.states };
                at.discover_new(state.clone(), self.max_states, &mut self.memory)
            }
        }
    }

    /// Expands state `s`: reads and checks `A_H(s)` and `A_R(s)`. A no-op if it is
    /// expanded already, or terminal (no actions).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id; [`Error::EmptySet`] or
    /// [`Error::DuplicateLabel`] for its actions; [`Error::BudgetExceeded`] past the memory
    /// budget.
    pub fn expand(&mut self, s: StateId) -> Result<()> {
        let i = self.check(s)?;
        self.expand_index(i)
    }

    /// [`expand`](Self::expand) for a valid index.
    pub(crate) fn expand_index(&mut self, i: usize) -> Result<()> {
        if self.states.expanded[i] || self.states.terminal[i] {
            return Ok(());
        }
        let (hs, rs) = read_actions(&self.game, &self.labels.states[i])?;
        // Counted in floating point first: the product of two lengths can pass usize.
        let (nh_f, nr_f) = (hs.len() as f64, rs.len() as f64);
        self.memory.add(to_u64(
            bytes::<G::HumanAction>(nh_f) + bytes::<G::RobotAction>(nr_f) + bytes::<usize>(3.0 * nh_f * nr_f),
        ))?;
        let pairs = hs.len() * rs.len();
        let st = &mut self.states;
        (st.n_human[i], st.n_robot[i], st.pair_base[i]) = (hs.len(), rs.len(), self.pair_trans.len());
        st.expanded[i] = true;
        self.pair_trans.resize(self.pair_trans.len() + pairs, (0, 0));
        self.pair_reward.resize(self.pair_reward.len() + pairs, UNREAD);
        self.labels.human_actions[i] = hs;
        self.labels.robot_actions[i] = rs;
        self.expanded += 1;
        Ok(())
    }

    /// Reads pair `(s, r, h)` of an expanded state if it is not read yet: its rewards for
    /// every θ and its transition, discovering its successors.
    pub(crate) fn read_pair(&mut self, s: usize, r: usize, h: usize) -> Result<()> {
        let slot = self.slot(s, r, h);
        if self.pair_reward[slot] != UNREAD {
            return Ok(());
        }
        let game = &self.game;
        let (state, labels) = (self.labels.states[s].clone(), &mut self.labels);
        let (ah, ar) = (labels.human_actions[s][h].clone(), labels.robot_actions[s][r].clone());
        let nt = labels.objectives.len();
        self.memory.add(to_u64(bytes::<f64>(nt as f64)))?;
        let start = self.rewards.len();
        for theta in &labels.objectives {
            self.rewards.push(read_reward(game, &state, &ah, &ar, theta)?);
        }
        let (states, max_states) = (&mut self.states, self.max_states);
        let mut discover = |x: G::State, memory: &mut Meter| match labels.index.get(&x) {
            Some(&id) => Ok(id),
            None => At { game, labels: &mut *labels, states: &mut *states }.discover_new(x, max_states, memory),
        };
        let first = self.next.len();
        read_transition(
            game,
            &state,
            &ah,
            &ar,
            &mut discover,
            &mut self.next,
            &mut self.prob,
            &mut self.seen,
            &mut self.memory,
        )?;
        self.pair_trans[slot] = (first, self.next.len());
        self.pair_reward[slot] = start;
        self.pairs_read += 1;
        Ok(())
    }

    fn slot(&self, s: usize, r: usize, h: usize) -> usize {
        self.states.pair_base[s] + r * self.states.n_human[s] + h
    }

    /// `T(· | s, a_H, a_R)` as parallel slices of successors and probabilities, read from
    /// the game the first time (and `s` expanded if it was not).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown state or an action it does not have (a
    /// terminal state has none); the errors of reading the state and the pair (see
    /// [`GenerativeGame`]).
    pub fn transition(&mut self, s: StateId, pair: ActionPair) -> Result<(&[StateId], &[f64])> {
        let (i, r, h) = self.check_pair(s, pair)?;
        self.read_pair(i, r, h)?;
        Ok(self.trans(i, r, h))
    }

    /// `r(s, a_H, a_R; θ)`, read from the game the first time (with the pair's transition).
    ///
    /// # Errors
    /// As [`transition`](Self::transition); [`Error::IdOutOfRange`] for an unknown
    /// objective.
    pub fn reward(&mut self, s: StateId, pair: ActionPair, objective: ObjectiveId) -> Result<f64> {
        let (i, r, h) = self.check_pair(s, pair)?;
        self.labels.objective(objective)?;
        self.read_pair(i, r, h)?;
        Ok(self.reward_at(i, r, h, objective.index()))
    }

    /// Expands `s` and checks that `pair` is one of its action pairs.
    fn check_pair(&mut self, s: StateId, pair: ActionPair) -> Result<(usize, usize, usize)> {
        let i = self.check(s)?;
        self.expand_index(i)?;
        let (nr, nh) = (self.states.n_robot[i], self.states.n_human[i]);
        let (r, h) = (pair.robot.index(), pair.human.index());
        if r >= nr {
            return Err(Error::IdOutOfRange { what: "robot action", index: r, len: nr });
        }
        if h >= nh {
            return Err(Error::IdOutOfRange { what: "human action", index: h, len: nh });
        }
        Ok((i, r, h))
    }

    /// Whether `s` is terminal (asked when it was discovered).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn is_terminal(&self, s: StateId) -> Result<bool> {
        Ok(self.states.terminal[self.check(s)?])
    }

    /// Whether state `s` is expanded.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn is_expanded(&self, s: StateId) -> Result<bool> {
        Ok(self.states.expanded[self.check(s)?])
    }

    /// The state with id `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn state(&self, s: StateId) -> Result<&G::State> {
        Ok(&self.labels.states[self.check(s)?])
    }

    /// The objectives Θ, in id order.
    pub fn objectives(&self) -> &[G::Objective] {
        &self.labels.objectives
    }

    /// The objective with id `objective`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if it is not an objective of this game.
    pub fn objective(&self, objective: ObjectiveId) -> Result<&G::Objective> {
        self.labels.objective(objective)
    }

    /// The id of `objective`, if it is in Θ.
    pub fn objective_id(&self, objective: &G::Objective) -> Option<ObjectiveId> {
        self.labels.objective_id(objective)
    }

    /// The id of `objective`, or [`Error::Unknown`].
    pub(crate) fn require_objective(&self, objective: &G::Objective) -> Result<ObjectiveId> {
        self.labels.require_objective(objective)
    }

    /// A belief over Θ as `(objective, probability)` pairs, in objective order.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if `belief` does not have one entry per objective.
    ///
    /// # Example
    /// ```
    /// use cirl::domains::{ChefWorld, Recipe};
    /// use cirl::game::GenerativeGame;
    /// let game = GenerativeGame::new(ChefWorld::paper())?;
    /// assert_eq!(game.belief(game.prior())?, vec![(Recipe::soup(), 0.5), (Recipe::salad(), 0.5)]);
    /// assert!(game.belief(&cirl::belief::Belief::new(vec![1.0])?).is_err()); // one objective, not two
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn belief(&self, belief: &Belief) -> Result<Vec<(G::Objective, f64)>> {
        self.labels.belief(belief)
    }

    /// The prior `b0` over Θ.
    pub fn prior(&self) -> &Belief {
        &self.prior
    }

    /// γ.
    pub fn discount(&self) -> f64 {
        self.discount
    }

    /// The horizon, if the game has one.
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// The memory and work budget: the cache counts on the first, the searches on both.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// `A_H(s)` in id order: empty at terminal states and before `s` is expanded.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn human_actions(&self, s: StateId) -> Result<&[G::HumanAction]> {
        Ok(&self.labels.human_actions[self.check(s)?])
    }

    /// `A_R(s)` in id order: empty at terminal states and before `s` is expanded.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn robot_actions(&self, s: StateId) -> Result<&[G::RobotAction]> {
        Ok(&self.labels.robot_actions[self.check(s)?])
    }

    /// The human action `h` of state `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is unknown or `h` is not one of its actions (none
    /// before `s` is expanded).
    pub fn human_action(&self, s: StateId, h: HumanActionId) -> Result<&G::HumanAction> {
        self.labels.human_action(self.check(s)?, h)
    }

    /// The robot action `r` of state `s`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is unknown or `r` is not one of its actions (none
    /// before `s` is expanded).
    pub fn robot_action(&self, s: StateId, r: RobotActionId) -> Result<&G::RobotAction> {
        self.labels.robot_action(self.check(s)?, r)
    }

    /// Checks a search's root `(t, s, b)`: `b` a distribution over Θ, `s` known and not
    /// terminal, `t` before the horizon (the compiled tables' check).
    pub(crate) fn check_point(&self, t: usize, s: StateId, b: &[f64]) -> Result<()> {
        check_point("search root", (t, s, b), self.labels.objectives.len(), self.horizon, |s| self.is_terminal(s))
    }

    // ---- unchecked accessors for the search, at expanded states and read pairs --------

    pub(crate) fn num_objectives(&self) -> usize {
        self.labels.objectives.len()
    }
    pub(crate) fn terminal_at(&self, s: usize) -> bool {
        self.states.terminal[s]
    }
    pub(crate) fn nh(&self, s: usize) -> usize {
        self.states.n_human[s]
    }
    pub(crate) fn nr(&self, s: usize) -> usize {
        self.states.n_robot[s]
    }
    pub(crate) fn trans(&self, s: usize, r: usize, h: usize) -> (&[StateId], &[f64]) {
        let (a, b) = self.pair_trans[self.slot(s, r, h)];
        (&self.next[a..b], &self.prob[a..b])
    }
    pub(crate) fn reward_at(&self, s: usize, r: usize, h: usize, th: usize) -> f64 {
        self.rewards[self.pair_reward[self.slot(s, r, h)] + th]
    }

    fn check(&self, s: StateId) -> Result<usize> {
        let len = self.labels.len();
        if s.index() < len { Ok(s.index()) } else { Err(Error::IdOutOfRange { what: "state", index: s.index(), len }) }
    }
}
