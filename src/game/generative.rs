//! A game read on demand: each state and each (state, a_H, a_R) pair is read from the
//! user's game, checked and cached the first time a search needs it.

use std::collections::HashMap;
use std::fmt;

use nalgebra::DVector;

use super::build::{Labels, read_actions, read_reward, read_transition, state_bytes, to_u64};
use std::sync::Arc;

use super::model::{Model, Views};
use super::{ActionPair, CirlGame, CompileOptions, CompiledGame, ObjectiveId, StateId, Tables};
use crate::belief::Belief;
use crate::error::{Error, Result, check_id};
use crate::limits::{Limits, Meter, bytes};
use crate::prob;

/// A pair slot not read yet.
const UNREAD: usize = usize::MAX;

/// A [`CirlGame`] read on demand, as a [`Model`]: POMCP
/// ([`Pomcp::search`](crate::solver::Pomcp::search)) and closed loops
/// ([`closed_loop`](crate::eval::closed_loop)) on a game too large to compile, or without a
/// horizon and with an unbounded state space, or that only samples its transitions
/// ([`CirlGame::sample_transition`]). [`subgame`](Self::subgame) compiles the part below a
/// state.
///
/// Nothing is read up front but the objectives, the prior, γ and the horizon. Then:
///
/// - a state is *discovered* when it first appears as a successor, or as a search's root:
///   it gets the next [`StateId`] (from 0) and `is_terminal(s)` is asked;
/// - it is *expanded* when a search first stands on it: `A_H(s)` and `A_R(s)` are read;
/// - a pair `(s, a_H, a_R)` is *read* when a simulation first plays it: its rewards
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
/// use cirl::game::{ActionPair, CirlGame, GenerativeGame, HumanActionId, Model, RobotActionId, Views};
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
/// game.read(s0, pair)?;
/// let (next, p) = game.transition(s0, pair)?.expect("the game lists its transitions");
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
    /// The last subgame a [`Model::subgame`] compiled, with its state and turn: in a
    /// closed loop the robot's search and the literal human ask for the same one each turn.
    last_subgame: std::sync::Mutex<Option<(StateId, usize, Arc<Tables>)>>,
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

impl<G: CirlGame> super::model::sealed::Labelled for GenerativeGame<G> {
    type Game = G;
    fn labels(&self) -> &Labels<G> {
        &self.labels
    }
}

impl<G: CirlGame> Views for GenerativeGame<G> {}

impl<G: CirlGame> Model for GenerativeGame<G> {
    fn num_objectives(&self) -> usize {
        self.labels.objectives.len()
    }
    fn prior(&self) -> &Belief {
        &self.prior
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
    fn limits(&self) -> Limits {
        self.limits
    }
    fn initial_state(&self) -> StateId {
        StateId::new(0)
    }
    #[inline]
    fn is_terminal(&self, s: StateId) -> Result<bool> {
        Ok(self.states.terminal[self.check(s)?])
    }
    /// Reads and checks `A_H(s)` and `A_R(s)` the first time.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id; [`Error::EmptySet`] or
    /// [`Error::DuplicateLabel`] for its actions; [`Error::BudgetExceeded`] past the memory
    /// budget.
    #[inline]
    fn expand(&mut self, s: StateId) -> Result<(usize, usize)> {
        let i = self.check(s)?;
        self.expand_index(i)?;
        Ok((self.states.n_robot[i], self.states.n_human[i]))
    }
    #[inline]
    fn num_actions(&self, s: StateId) -> Result<(usize, usize)> {
        let i = self.check_expanded(s)?;
        Ok((self.states.n_robot[i], self.states.n_human[i]))
    }
    /// Reads the pair's rewards (one per θ) and its transition the first time, discovering
    /// the successors; a game that only samples its transition gives an empty one.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an action `s` does not have; [`Error::NotRead`] before
    /// `s` is expanded; the errors of reading rewards and transitions (see
    /// [`GenerativeGame`]).
    #[inline]
    fn read(&mut self, s: StateId, pair: ActionPair) -> Result<()> {
        let (i, r, h) = self.check_pair(s, pair)?;
        self.read_pair(i, r, h)
    }
    #[inline]
    fn reward(&self, s: StateId, pair: ActionPair, objective: ObjectiveId) -> Result<f64> {
        let th = self.labels.objective(objective).map(|_| objective.index())?;
        let slot = self.read_slot(s, pair)?;
        Ok(self.rewards[self.pair_reward[slot] + th])
    }
    #[inline]
    fn transition(&self, s: StateId, pair: ActionPair) -> Result<Option<(&[StateId], &[f64])>> {
        let (a, b) = self.pair_trans[self.read_slot(s, pair)?];
        Ok((a < b).then(|| (&self.next[a..b], &self.prob[a..b])))
    }
    /// A draw from the listed transition, or from the game's
    /// [`sample_transition`](CirlGame::sample_transition), whose state is discovered.
    ///
    /// # Errors
    /// As [`Model::reward`]; [`Error::EmptySet`] (`"transition"`) if the game gives neither;
    /// [`Error::TooManyStates`] or [`Error::BudgetExceeded`] for a new state.
    fn sample_next(&mut self, s: StateId, pair: ActionPair, rng: &mut dyn rand::Rng) -> Result<StateId> {
        if let Some((next, p)) = self.transition(s, pair)? {
            return Ok(next[prob::sample_slice(p, rng)]);
        }
        let (i, r, h) = (s.index(), pair.robot.index(), pair.human.index());
        let labels = &self.labels;
        let (state, ah, ar) = (&labels.states[i], &labels.human_actions[i][h], &labels.robot_actions[i][r]);
        let next = self.game.sample_transition(state, ah, ar, rng).ok_or_else(|| Error::EmptySet {
            what: "transition",
            context: Some(format!(
                "state {state:?}, human {ah:?}, robot {ar:?}: `transition` is empty and `sample_transition` gives none"
            )),
        })?;
        self.discover(&next)
    }
    /// [`GenerativeGame::subgame`]'s tables; the last one is kept, so that asking again
    /// from the same state and turn does not compile it again.
    fn subgame(&self, s: StateId, turn: usize) -> Result<Option<Arc<Tables>>> {
        let mut last = self.last_subgame.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some((ls, lt, tables)) = last.as_ref()
            && (*ls, *lt) == (s, turn)
        {
            return Ok(Some(Arc::clone(tables)));
        }
        let tables = GenerativeGame::subgame(self, s, turn)?.into_tables();
        *last = Some((s, turn, Arc::clone(&tables)));
        Ok(Some(tables))
    }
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
            last_subgame: std::sync::Mutex::new(None),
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

    /// The number of (state, a_H, a_R) pairs read so far (their rewards and transition).
    pub fn num_pairs_read(&self) -> usize {
        self.pairs_read
    }

    /// The id of `state`, discovering it if it is new (so that a search can start from a
    /// state that no earlier search reached).
    ///
    /// # Errors
    /// [`Error::TooManyStates`] past the state limit; [`Error::BudgetExceeded`] past the
    /// memory budget.
    pub fn discover(&mut self, state: &G::State) -> Result<StateId> {
        if let Some(id) = self.state_id(state) {
            return Ok(id);
        }
        let at = At { game: &self.game, labels: &mut self.labels, states: &mut self.states };
        at.discover_new(state.clone(), self.max_states, &mut self.memory)
    }

    /// [`Model::expand`] for a valid index.
    fn expand_index(&mut self, i: usize) -> Result<()> {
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
    fn read_pair(&mut self, s: usize, r: usize, h: usize) -> Result<()> {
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
            true,
        )?;
        self.pair_trans[slot] = (first, self.next.len());
        self.pair_reward[slot] = start;
        self.pairs_read += 1;
        Ok(())
    }

    fn slot(&self, s: usize, r: usize, h: usize) -> usize {
        self.states.pair_base[s] + r * self.states.n_human[s] + h
    }

    /// The slot of a read pair.
    #[inline]
    fn read_slot(&self, s: StateId, pair: ActionPair) -> Result<usize> {
        let (i, r, h) = self.check_pair(s, pair)?;
        let slot = self.slot(i, r, h);
        if self.pair_reward[slot] == UNREAD {
            return Err(Error::NotRead { what: "reward and transition", state: i });
        }
        Ok(slot)
    }

    /// Checks that `s` is expanded and `pair` is one of its action pairs.
    fn check_pair(&self, s: StateId, pair: ActionPair) -> Result<(usize, usize, usize)> {
        let i = self.check_expanded(s)?;
        let r = check_id("robot action", pair.robot.index(), self.states.n_robot[i])?;
        let h = check_id("human action", pair.human.index(), self.states.n_human[i])?;
        Ok((i, r, h))
    }

    /// The index of `s`, whose actions must have been read ([`Error::NotRead`]).
    fn check_expanded(&self, s: StateId) -> Result<usize> {
        let i = self.check(s)?;
        if !self.states.expanded[i] && !self.states.terminal[i] {
            return Err(Error::NotRead { what: "actions", state: i });
        }
        Ok(i)
    }

    /// Whether state `s` is expanded.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown id.
    pub fn is_expanded(&self, s: StateId) -> Result<bool> {
        Ok(self.states.expanded[self.check(s)?])
    }

    /// The part of the game reachable from the known state `s` at turn `turn` before the
    /// horizon, compiled, with `s` as state 0 and `H − turn` turns, under this game's
    /// [`CompileOptions`]. Local turn `k` is the game's turn `turn + k`; the game's
    /// transitions and rewards do not depend on the turn, so a solve or a search from the
    /// subgame's root is the one from `(turn, s)` in the whole game, bit for bit. States
    /// first reached at the subgame's horizon are stored without actions and reported
    /// terminal.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an unknown state; [`Error::MissingHorizon`] for a game
    /// without a horizon; [`Error::InvalidParameter`] (`"turn"`) for a turn at or past the
    /// horizon; the errors of [`CompiledGame::with_options`].
    ///
    /// # Example
    /// ```
    /// use cirl::domains::CountChefWorld;
    /// use cirl::game::{GenerativeGame, Model};
    /// // 8 ingredients, up to 20 of each: 21^8 ≈ 3.8·10^10 states, too many to compile.
    /// let big = CountChefWorld::new(8, 20, vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]], 2)?;
    /// let game = GenerativeGame::new(&big)?;
    /// // From its initial state two turns reach 495 of them: the count vectors with at
    /// // most four ingredients (each agent adds at most one per turn), C(4 + 8, 8).
    /// let local = game.subgame(game.initial_state(), 0)?;
    /// assert_eq!(local.tables().num_states(), 495);
    /// assert_eq!(local.tables().horizon(), Some(2));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn subgame(&self, s: StateId, turn: usize) -> Result<CompiledGame<G>> {
        let root = self.labels.states[self.check(s)?].clone();
        let options = CompileOptions::default().with_max_states(self.max_states).with_limits(self.limits);
        CompiledGame::subgame(&self.game, root, turn, options)
    }

    fn check(&self, s: StateId) -> Result<usize> {
        check_id("state", s.index(), self.labels.len())
    }
}
