//! Dense indexed tables of a compiled game: what every solver runs on.

use std::hash::Hasher;

use nalgebra::{DMatrixView, DVector};

use super::{ActionPair, ObjectiveId, RobotActionId, StateId};
use crate::belief::Belief;
use crate::error::{Error, Result, check_id, check_len};
use crate::hash::FxHasher;
use crate::prob;

/// The game ⟨S, {A_H, A_R}, T, {Θ, r}, P0, γ⟩ and its horizon as flat arrays over dense
/// indices.
///
/// States are [`StateId`]s `0..num_states()`, objectives [`ObjectiveId`]s
/// `0..num_objectives()`; actions are local to a state, [`RobotActionId`]s
/// `0..num_robot_actions(s)` and [`HumanActionId`](super::HumanActionId)s `0..num_human_actions(s)`, in the game's
/// order. Every table was validated when it was compiled
/// ([`CompiledGame::new`](super::CompiledGame::new)); the accessors only check that the ids
/// they are given are in range, and return [`Error::IdOutOfRange`] if not.
///
/// Per-(human action, objective) tables are `|A_H(s)| × |Θ|` matrices (one row per human
/// action, one column per objective), the layout of every policy and Q table of the crate:
/// column θ is the human's policy for θ, row `a_H` the likelihood of `a_H` for every θ.
///
/// # Example
/// ```
/// use cirl::domains::ChefWorld;
/// use cirl::game::{ActionPair, CompiledGame, HumanActionId, ObjectiveId, RobotActionId};
/// let game = CompiledGame::new(&ChefWorld::paper())?;
/// let t = game.tables();
/// let s0 = t.initial_state();
/// assert_eq!((t.num_states(), t.num_objectives()), (18, 2));
/// assert_eq!((t.num_robot_actions(s0)?, t.num_human_actions(s0)?), (6, 4));
/// assert_eq!((t.prior().as_slice(), t.discount(), t.horizon()), (&[0.5, 0.5][..], 1.0, Some(4)));
/// // The robot slices the bread (3) and the human chops the tomatoes (2).
/// let a = ActionPair::new(RobotActionId::new(3), HumanActionId::new(2));
/// let (next, p) = t.transition(s0, a)?;
/// assert_eq!((next.len(), p), (1, &[1.0][..]));
/// assert_eq!(t.reward(s0, a, ObjectiveId::new(0))?, 0.0);
/// assert!(t.is_terminal(cirl::game::StateId::new(99)).is_err()); // no such state
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "TablesData"))]
pub struct Tables {
    pub(crate) num_objectives: usize,
    pub(crate) terminal: Vec<bool>,
    pub(crate) n_human: Vec<usize>,
    pub(crate) n_robot: Vec<usize>,
    /// Per state, the index of its first (a_R, a_H) pair; pair = offset + r·|A_H| + h.
    pub(crate) pair_offset: Vec<usize>,
    /// The rewards of pair block (s, r) start at `(offset(s) + r·|A_H(s)|)·|Θ|`, as an
    /// `|A_H(s)| × |Θ|` column-major matrix (entry `θ·|A_H(s)| + h`).
    pub(crate) rewards: Vec<f64>,
    /// Per pair, the range of its transition entries.
    pub(crate) trans_offset: Vec<usize>,
    pub(crate) trans_next: Vec<StateId>,
    pub(crate) trans_prob: Vec<f64>,
    pub(crate) initial: StateId,
    pub(crate) prior: Belief,
    pub(crate) discount: f64,
    pub(crate) horizon: Option<usize>,
    pub(crate) fingerprint: u64,
    /// What the solvers read of the tables' repeats, derived from them ([`derive`](Self::derive))
    /// and so not serialized.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub(crate) derived: Derived,
}

/// Derived from the tables, for the backups: which robot actions and human actions repeat
/// an earlier one's numbers bit for bit, and how many successor values a backup reads.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Derived {
    /// Per state, the index of its first robot action in `same_stage` and `successors`.
    pub(crate) robot_offset: Vec<usize>,
    /// Per (s, a_R): [`Tables::same_stage`].
    pub(crate) same_stage: Vec<u32>,
    /// Per (s, a_R): [`Tables::successors`].
    pub(crate) successors: Vec<u64>,
    /// Per pair: [`Tables::same_human`].
    pub(crate) same_human: Vec<u32>,
}

impl Tables {
    /// |S|, the number of states reachable from the initial state.
    pub fn num_states(&self) -> usize {
        self.terminal.len()
    }

    /// |Θ|.
    pub fn num_objectives(&self) -> usize {
        self.num_objectives
    }

    /// Every state id, `0..|S|`.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// assert_eq!(t.states().filter(|&s| t.is_terminal(s) == Ok(true)).count(), 1); // ruined
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn states(&self) -> impl ExactSizeIterator<Item = StateId> + use<> {
        (0..self.num_states()).map(StateId::new)
    }

    /// Every objective id, `0..|Θ|`.
    pub fn objectives(&self) -> impl ExactSizeIterator<Item = ObjectiveId> + use<> {
        (0..self.num_objectives).map(ObjectiveId::new)
    }

    /// The start state `s0`.
    pub fn initial_state(&self) -> StateId {
        self.initial
    }

    /// The robot's prior belief `b0` over the objectives.
    pub fn prior(&self) -> &Belief {
        &self.prior
    }

    /// γ ∈ [0, 1].
    pub fn discount(&self) -> f64 {
        self.discount
    }

    /// The horizon in turns, if any (always, when γ = 1).
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// A 64-bit hash of the game's dynamics: the action sets, terminal states, T, r, γ and
    /// the start state (not the prior or the horizon, which a solution records itself and
    /// which [`with_prior`](Self::with_prior) and [`with_horizon`](Self::with_horizon)
    /// change). Every function that takes a solution and a game compares fingerprints and
    /// returns [`Error::WrongGame`] if they differ.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::{ChefWorld, CountChefWorld}, game::CompiledGame};
    /// let a = CompiledGame::new(&ChefWorld::paper())?;
    /// let b = a.with_prior(vec![0.2, 0.8])?;
    /// assert_eq!(a.tables().fingerprint(), b.tables().fingerprint());
    /// let c = CompiledGame::new(&CountChefWorld::table1())?;
    /// assert_ne!(a.tables().fingerprint(), c.tables().fingerprint());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// Whether `s` is terminal (absorbing: no actions, no rewards).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is not a state of these tables.
    pub fn is_terminal(&self, s: StateId) -> Result<bool> {
        Ok(self.terminal[self.check_state(s)?])
    }

    /// |A_H(s)| (0 at terminal states).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is not a state of these tables.
    pub fn num_human_actions(&self, s: StateId) -> Result<usize> {
        Ok(self.n_human[self.check_state(s)?])
    }

    /// |A_R(s)| (0 at terminal states).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `s` is not a state of these tables.
    pub fn num_robot_actions(&self, s: StateId) -> Result<usize> {
        Ok(self.n_robot[self.check_state(s)?])
    }

    /// `r(s, a_H, a_R; θ)`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state, action or objective out of range.
    pub fn reward(&self, s: StateId, a: ActionPair, objective: ObjectiveId) -> Result<f64> {
        self.check_pair(s, a)?;
        let th = self.check_objective(objective)?;
        Ok(self.reward_at(s.index(), a.robot.index(), a.human.index(), th))
    }

    /// `r(s, ·, a_R; ·)` as an `|A_H(s)| × |Θ|` matrix view (row `a_H`, column θ).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state or robot action out of range.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::{CompiledGame, RobotActionId}};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let r = t.rewards(t.initial_state(), RobotActionId::new(0))?;
    /// assert_eq!(r.shape(), (4, 4)); // 4 human actions × 4 recipes
    /// assert_eq!(r.sum(), 0.0); // nothing is cooked in one turn from empty
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn rewards(&self, s: StateId, robot: RobotActionId) -> Result<DMatrixView<'_, f64>> {
        let si = self.check_state(s)?;
        check_id("robot action", robot.index(), self.n_robot[si])?;
        Ok(DMatrixView::from_slice(self.reward_block(si, robot.index()), self.n_human[si], self.num_objectives))
    }

    /// `T(· | s, a_H, a_R)` as parallel slices of next states and probabilities (positive,
    /// summing to 1 within [`crate::tol::DISTRIBUTION_SUM`], each next state once).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state or action out of range.
    pub fn transition(&self, s: StateId, a: ActionPair) -> Result<(&[StateId], &[f64])> {
        self.check_pair(s, a)?;
        Ok(self.trans(s.index(), a.robot.index(), a.human.index()))
    }

    /// The same tables with another prior `b0`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if `prior.len() != |Θ|`, and the errors of a distribution
    /// check ([`Error::InvalidProbability`], [`Error::NotADistribution`], [`Error::EmptySet`]).
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables().with_prior(vec![1.0, 0.0, 0.0, 0.0])?;
    /// assert_eq!(t.prior()[0], 1.0);
    /// assert!(game.tables().with_prior(vec![1.0]).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_prior(&self, prior: Vec<f64>) -> Result<Self> {
        let mut out = self.clone();
        out.set_prior(prior)?;
        Ok(out)
    }

    /// The same tables with another horizon.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a horizon of 0; [`Error::MissingHorizon`] for `None`
    /// when γ = 1.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// assert_eq!(game.tables().with_horizon(Some(1))?.horizon(), Some(1));
    /// assert!(game.tables().with_horizon(None).is_err()); // γ = 1 needs a horizon
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_horizon(&self, horizon: Option<usize>) -> Result<Self> {
        let mut out = self.clone();
        out.set_horizon(horizon)?;
        Ok(out)
    }

    /// Checks that `other` has the same dynamics as these tables (equal fingerprints).
    ///
    /// # Errors
    /// [`Error::WrongGame`] naming `what` if they differ.
    pub fn check_same_game(&self, what: &'static str, other: &Tables) -> Result<()> {
        if self.fingerprint == other.fingerprint && self.num_states() == other.num_states() {
            return Ok(());
        }
        Err(Error::WrongGame { what, expected: self.fingerprint, found: other.fingerprint })
    }

    // ---- validated ids -------------------------------------------------------------------

    /// The index of `s`, or [`Error::IdOutOfRange`].
    pub(crate) fn check_state(&self, s: StateId) -> Result<usize> {
        check_id("state", s.index(), self.num_states())
    }

    /// The index of `objective`, or [`Error::IdOutOfRange`].
    pub(crate) fn check_objective(&self, objective: ObjectiveId) -> Result<usize> {
        check_id("objective", objective.index(), self.num_objectives)
    }

    /// Checks that both actions of `a` exist at `s`.
    pub(crate) fn check_pair(&self, s: StateId, a: ActionPair) -> Result<()> {
        let si = self.check_state(s)?;
        check_id("robot action", a.robot.index(), self.n_robot[si])?;
        check_id("human action", a.human.index(), self.n_human[si])?;
        Ok(())
    }

    /// Checks a point `(t, s, b)` a solver is asked to act at: `b` a distribution over Θ,
    /// `s` a non-terminal state of these tables and `t` before `horizon`.
    pub(crate) fn check_point(
        &self,
        what: &'static str,
        t: usize,
        s: StateId,
        b: &[f64],
        horizon: Option<usize>,
    ) -> Result<()> {
        check_point(what, (t, s, b), self.num_objectives, horizon, |s| Ok(self.terminal[self.check_state(s)?]))
    }

    // ---- unchecked raw accessors for the solvers' hot paths ------------------------------

    /// |A_H(s)| for a valid index.
    pub(crate) fn nh(&self, s: usize) -> usize {
        self.n_human[s]
    }

    /// |A_R(s)| for a valid index.
    pub(crate) fn nr(&self, s: usize) -> usize {
        self.n_robot[s]
    }

    /// Whether the state with a valid index is terminal.
    pub(crate) fn terminal_at(&self, s: usize) -> bool {
        self.terminal[s]
    }

    fn pair(&self, s: usize, r: usize, h: usize) -> usize {
        self.pair_offset[s] + r * self.n_human[s] + h
    }

    /// `r(s, ·, a_R = r; ·)` as one `|A_H(s)| × |Θ|` column-major block (entry `θ·|A_H| + h`),
    /// the layout of a [`crate::pedagogic::Stage`].
    pub(crate) fn reward_block(&self, s: usize, r: usize) -> &[f64] {
        let (nh, nt) = (self.n_human[s], self.num_objectives);
        let base = (self.pair_offset[s] + r * nh) * nt;
        &self.rewards[base..base + nh * nt]
    }

    /// `r(s, h, r; θ)` for valid indices.
    #[inline]
    pub(crate) fn reward_at(&self, s: usize, r: usize, h: usize, th: usize) -> f64 {
        self.reward_block(s, r)[th * self.n_human[s] + h]
    }

    /// `T(· | s, h, r)` for valid indices.
    #[inline]
    pub(crate) fn trans(&self, s: usize, r: usize, h: usize) -> (&[StateId], &[f64]) {
        let p = self.pair(s, r, h);
        let range = self.trans_offset[p]..self.trans_offset[p + 1];
        (&self.trans_next[range.clone()], &self.trans_prob[range])
    }

    /// The first robot action of `s` whose stage is that of `r` bit for bit: the same
    /// reward block and, under every human action, the same successors with the same
    /// probabilities (`r` itself if none before it is). The human's answer to both is the
    /// same fixed point of eq. 4, so a backup computes it once.
    #[inline]
    pub(crate) fn same_stage(&self, s: usize, r: usize) -> usize {
        self.derived.same_stage[self.derived.robot_offset[s] + r] as usize
    }

    /// The successor values one evaluation of `Q` at `(s, r)` reads: the non-terminal
    /// entries of `T(· | s, a_H, r)` over every human action.
    #[inline]
    pub(crate) fn successors(&self, s: usize, r: usize) -> u64 {
        self.derived.successors[self.derived.robot_offset[s] + r]
    }

    /// Per human action of `(s, r)`, the first one whose reward row (every θ) and
    /// transitions are its own bit for bit. Under the same likelihoods for every θ, the
    /// two have the same posterior, continuation and `Q` row.
    #[inline]
    pub(crate) fn same_human(&self, s: usize, r: usize) -> &[u32] {
        let p = self.pair(s, r, 0);
        &self.derived.same_human[p..p + self.n_human[s]]
    }

    /// Computes [`Derived`] from the tables, every state's pairs being in place. Action
    /// indices fit in `u32`: a state's actions are stored in the tables, whose memory the
    /// compile meters, and 2^32 of them would take at least 32 GiB of rewards.
    pub(crate) fn derive(&mut self) {
        let mut d = Derived { robot_offset: vec![0], ..Derived::default() };
        let nt = self.num_objectives;
        for s in 0..self.terminal.len() {
            let (nh, nr) = (self.n_human[s], self.n_robot[s]);
            let trans_hash = |h: &mut FxHasher, r: usize, a: usize| {
                let (next, prob) = self.trans(s, r, a);
                h.write_usize(next.len());
                for (n, p) in next.iter().zip(prob) {
                    h.write_usize(n.index());
                    h.write_u64(p.to_bits());
                }
            };
            let same_trans = |r: usize, a: usize, q: usize, b: usize| {
                let ((na, pa), (nb, pb)) = (self.trans(s, r, a), self.trans(s, q, b));
                na == nb && prob::same_bits(pa, pb)
            };
            let stage_hash = |r: usize| {
                let mut h = FxHasher::default();
                for x in self.reward_block(s, r) {
                    h.write_u64(x.to_bits());
                }
                (0..nh).for_each(|a| trans_hash(&mut h, r, a));
                h.finish()
            };
            let same_stage = |a: usize, b: usize| {
                prob::same_bits(self.reward_block(s, a), self.reward_block(s, b))
                    && (0..nh).all(|h| same_trans(a, h, b, h))
            };
            d.same_stage.extend(first_equal(nr, stage_hash, same_stage));
            for r in 0..nr {
                let reads = (0..nh).map(|h| self.trans(s, r, h).0.iter().filter(|n| !self.terminal[n.index()]).count());
                d.successors.push(reads.sum::<usize>() as u64);
                let block = self.reward_block(s, r);
                let row = |h: usize| (0..nt).map(move |th| block[th * nh + h].to_bits());
                let human_hash = |h: usize| {
                    let mut x = FxHasher::default();
                    row(h).for_each(|b| x.write_u64(b));
                    trans_hash(&mut x, r, h);
                    x.finish()
                };
                let same_human = |a: usize, b: usize| row(a).eq(row(b)) && same_trans(r, a, r, b);
                d.same_human.extend(first_equal(nh, human_hash, same_human));
            }
            d.robot_offset.push(d.same_stage.len());
        }
        self.derived = d;
    }

    /// The number of (a_R, a_H) pairs over all states.
    pub(crate) fn num_pairs(&self) -> usize {
        *self.pair_offset.last().unwrap_or(&0)
    }

    pub(crate) fn set_prior(&mut self, prior: Vec<f64>) -> Result<()> {
        prob::check_prior(&prior, self.num_objectives)?;
        self.prior = Belief::trusted(DVector::from_vec(prior));
        Ok(())
    }

    pub(crate) fn set_horizon(&mut self, horizon: Option<usize>) -> Result<()> {
        prob::check_discount_horizon(self.discount, horizon)?;
        self.horizon = horizon;
        Ok(())
    }

    /// The hash of [`fingerprint`](Self::fingerprint), from the tables' contents.
    pub(crate) fn compute_fingerprint(&self) -> u64 {
        let mut h = FxHasher::default();
        h.write_usize(self.num_objectives);
        h.write_usize(self.terminal.len());
        for ((&t, &nh), &nr) in self.terminal.iter().zip(&self.n_human).zip(&self.n_robot) {
            h.write_usize(usize::from(t));
            h.write_usize(nh);
            h.write_usize(nr);
        }
        for &r in &self.rewards {
            h.write_u64(r.to_bits());
        }
        for &o in &self.trans_offset {
            h.write_usize(o);
        }
        for (&n, &p) in self.trans_next.iter().zip(&self.trans_prob) {
            h.write_usize(n.index());
            h.write_u64(p.to_bits());
        }
        h.write_usize(self.initial.index());
        h.write_u64(self.discount.to_bits());
        h.finish()
    }
}

/// Checks a point `(t, s, b)` of a game with `nt` objectives: `b` a distribution over Θ,
/// then `s` known and not terminal (`terminal` says, or gives the unknown id's error) and
/// `t` before `horizon`.
pub(crate) fn check_point(
    what: &'static str,
    (t, s, b): (usize, StateId, &[f64]),
    nt: usize,
    horizon: Option<usize>,
    terminal: impl FnOnce(StateId) -> Result<bool>,
) -> Result<()> {
    check_len("belief", nt, b.len())?;
    prob::check_distribution("belief", None, b)?;
    if terminal(s)? || horizon.is_some_and(|h| t >= h) {
        return Err(outside_point(what, t, s));
    }
    Ok(())
}

/// The error for a decision point outside the game: a terminal or unknown state, or a turn
/// at or past the horizon.
pub(crate) fn outside_point(what: &'static str, t: usize, s: StateId) -> Error {
    let detail = "a non-terminal state of this game before the horizon".to_string();
    Error::OutsideStateSpace { what, label: format!("turn {t}, {s}"), detail }
}

/// The serialized form of [`Tables`]; deserializing checks every invariant the solvers
/// rely on, so a hostile file is an error, not a panic later.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
pub(crate) struct TablesData {
    num_objectives: usize,
    terminal: Vec<bool>,
    n_human: Vec<usize>,
    n_robot: Vec<usize>,
    pair_offset: Vec<usize>,
    rewards: Vec<f64>,
    trans_offset: Vec<usize>,
    trans_next: Vec<StateId>,
    trans_prob: Vec<f64>,
    initial: StateId,
    prior: Vec<f64>,
    discount: f64,
    horizon: Option<usize>,
    fingerprint: u64,
}

#[cfg(feature = "serde")]
impl TryFrom<TablesData> for Tables {
    type Error = Error;
    fn try_from(d: TablesData) -> Result<Self> {
        let ns = d.terminal.len();
        if ns == 0 {
            return Err(Error::EmptySet { what: "states", context: None });
        }
        if d.num_objectives == 0 {
            return Err(Error::EmptySet { what: "objectives", context: None });
        }
        check_len("human action counts", ns, d.n_human.len())?;
        check_len("robot action counts", ns, d.n_robot.len())?;
        check_len("pair offsets", ns + 1, d.pair_offset.len())?;
        check_len("first pair offset", 0, d.pair_offset[0])?;
        for s in 0..ns {
            let (nh, nr) = (d.n_human[s], d.n_robot[s]);
            if d.terminal[s] != (nh == 0 && nr == 0) || (nh == 0) != (nr == 0) {
                let what = "actions of a non-terminal state";
                return Err(Error::EmptySet { what, context: Some(format!("state {s}")) });
            }
            let pairs = nh.checked_mul(nr).and_then(|p| p.checked_add(d.pair_offset[s]));
            check_len("pair offsets", pairs.unwrap_or(usize::MAX), d.pair_offset[s + 1])?;
        }
        let pairs = d.pair_offset[ns];
        check_len("rewards", pairs.saturating_mul(d.num_objectives), d.rewards.len())?;
        prob::check_finite("rewards", &d.rewards)?;
        check_len("transition offsets", pairs.saturating_add(1), d.trans_offset.len())?;
        check_len("transition probabilities", d.trans_next.len(), d.trans_prob.len())?;
        if d.trans_offset[0] != 0 || d.trans_offset[pairs] != d.trans_next.len() {
            let (expected, found) = (d.trans_next.len(), d.trans_offset[pairs]);
            return Err(Error::LengthMismatch { what: "transition entries", expected, found });
        }
        for w in d.trans_offset.windows(2) {
            if w[1] <= w[0] {
                return Err(Error::EmptySet { what: "transition", context: None });
            }
            // Increasing offsets that end at the length stay in range, but a hostile one may
            // jump past it and come back: every window is checked before it is sliced.
            let probs = d.trans_prob.get(w[0]..w[1]).ok_or(Error::IdOutOfRange {
                what: "transition offset",
                index: w[1],
                len: d.trans_prob.len(),
            })?;
            prob::check_distribution("transition", None, probs)?;
        }
        if let Some(n) = d.trans_next.iter().find(|n| n.index() >= ns) {
            return Err(Error::IdOutOfRange { what: "next state", index: n.index(), len: ns });
        }
        check_id("initial state", d.initial.index(), ns)?;
        prob::check_discount_horizon(d.discount, d.horizon)?;
        let mut t = Tables {
            num_objectives: d.num_objectives,
            terminal: d.terminal,
            n_human: d.n_human,
            n_robot: d.n_robot,
            pair_offset: d.pair_offset,
            rewards: d.rewards,
            trans_offset: d.trans_offset,
            trans_next: d.trans_next,
            trans_prob: d.trans_prob,
            initial: d.initial,
            prior: Belief::trusted(DVector::zeros(0)),
            discount: d.discount,
            horizon: d.horizon,
            fingerprint: 0,
            derived: Derived::default(),
        };
        t.derive();
        t.set_prior(d.prior)?;
        t.fingerprint = t.compute_fingerprint();
        crate::error::check_fingerprint("deserialized tables", t.fingerprint, d.fingerprint)?;
        Ok(t)
    }
}

/// For items `0..n`, the first item equal to each (itself if none before it is), where
/// `same` is the equality and `hash` agrees with it: sorted by hash then index, each
/// group's members are compared with the group's distinct members so far (one, unless
/// two hashes collide), so the work is about `n` comparisons.
fn first_equal(n: usize, hash: impl Fn(usize) -> u64, same: impl Fn(usize, usize) -> bool) -> Vec<u32> {
    let mut order: Vec<(u64, usize)> = (0..n).map(|i| (hash(i), i)).collect();
    order.sort_unstable();
    let mut first: Vec<u32> = (0..n).map(|i| i as u32).collect();
    let mut reps: Vec<usize> = Vec::new();
    for group in order.chunk_by(|a, b| a.0 == b.0) {
        reps.clear();
        for &(_, i) in group {
            if let Some(&rep) = reps.iter().find(|&&rep| same(rep, i)) { first[i] = rep as u32 } else { reps.push(i) }
        }
    }
    first
}

#[cfg(test)]
mod tests {
    use crate::domains::{ChefRobotAction, ChefWorld, Kitchen, Spinach};
    use crate::game::{CompiledGame, Views};

    /// The robot actions of each state that repeat an earlier one's stage, as compiled.
    #[test]
    fn actions_that_do_not_apply_share_the_numbers_of_waiting() {
        let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
        let t = game.tables();
        let s0 = t.initial_state().index();
        // In the empty kitchen purée and toast do not apply: they are waiting.
        let classes: Vec<usize> = (0..t.nr(s0)).map(|r| t.same_stage(s0, r)).collect();
        assert_eq!(ChefRobotAction::ALL[4], ChefRobotAction::PureeTomatoes);
        assert_eq!(classes, vec![0, 1, 2, 3, 0, 0]);
        // With the spinach chopped, chopping it is waiting too.
        let chopped = Kitchen { spinach: Spinach::Chopped, ..Kitchen::EMPTY };
        let s = game.state_id(&chopped).unwrap().index();
        assert_eq!((0..t.nr(s)).map(|r| t.same_stage(s, r)).collect::<Vec<_>>(), vec![0, 0, 2, 3, 0, 0]);
        // Every class is its own first member.
        for s in 0..t.num_states() {
            for r in 0..t.nr(s) {
                let c = t.same_stage(s, r);
                assert!(c <= r && t.same_stage(s, c) == c);
                for (h, &f) in t.same_human(s, r).iter().enumerate() {
                    assert!(f as usize <= h && t.same_human(s, r)[f as usize] == f);
                }
            }
        }
        // Once the robot chops the spinach, the human chopping it too is her waiting; while
        // the robot waits, each of her actions is her own.
        assert_eq!(t.same_human(s0, 0), &[0, 1, 2, 3]);
        assert_eq!(t.same_human(s0, 1), &[0, 0, 2, 3]);
        // Every successor of the empty kitchen is a kitchen in progress: one per human action.
        assert!((0..t.nr(s0)).all(|r| t.successors(s0, r) == 4));
    }
}
