//! Dense indexed tables of a compiled game: what every solver runs on.

use crate::error::Result;
use crate::prob;

/// A (robot action, human action) pair at a state, as local indices into
/// `A_R(s)` and `A_H(s)`.
///
/// # Example
/// ```
/// let p = cirl::game::ActionPair { robot: 1, human: 0 };
/// assert_eq!(p.robot, 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ActionPair {
    /// Index into `A_R(s)`.
    pub robot: usize,
    /// Index into `A_H(s)`.
    pub human: usize,
}

/// The game ⟨S, {A_H, A_R}, T, {Θ, r}, P0, γ⟩ and horizon as flat arrays over indices.
///
/// States are `0..num_states()`, objectives `0..num_objectives()`; actions are local to a
/// state: `0..num_robot_actions(s)` and `0..num_human_actions(s)`, in the game's order.
/// All tables were validated when compiled, so every accessor is infallible (it panics
/// only on an index out of range, which is a caller bug).
///
/// # Example
/// ```
/// use cirl::domains::ChefWorld;
/// use cirl::game::{ActionPair, CompiledGame};
/// let g = CompiledGame::new(&ChefWorld::paper()).unwrap();
/// let t = g.tables();
/// assert_eq!(t.num_objectives(), 2);
/// let s0 = t.initial_state();
/// assert_eq!((t.num_robot_actions(s0), t.num_human_actions(s0)), (6, 4));
/// assert_eq!((t.num_states(), t.is_terminal(s0)), (18, false));
/// assert_eq!((t.prior(), t.discount(), t.horizon()), (&[0.5, 0.5][..], 1.0, Some(4)));
/// // Robot slices bread (3), human chops tomatoes (2): deterministic, no reward yet.
/// let a = ActionPair { robot: 3, human: 2 };
/// let (next, p) = t.transition(s0, a);
/// assert_eq!((next.len(), p), (1, &[1.0][..]));
/// assert_eq!(t.reward(s0, a), &[0.0, 0.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Tables {
    pub(crate) num_objectives: usize,
    pub(crate) terminal: Vec<bool>,
    pub(crate) n_human: Vec<usize>,
    pub(crate) n_robot: Vec<usize>,
    /// Per state, the index of its first (a_R, a_H) pair; pair = offset + r·|A_H| + h.
    pub(crate) pair_offset: Vec<usize>,
    /// `rewards[pair · |Θ| + θ]`.
    pub(crate) rewards: Vec<f64>,
    /// Per pair, the range of its transition entries.
    pub(crate) trans_offset: Vec<usize>,
    pub(crate) trans_next: Vec<usize>,
    pub(crate) trans_prob: Vec<f64>,
    pub(crate) initial: usize,
    pub(crate) prior: Vec<f64>,
    pub(crate) discount: f64,
    pub(crate) horizon: Option<usize>,
}

impl Tables {
    /// |S|, the number of states reachable from the initial state.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn num_states(&self) -> usize {
        self.terminal.len()
    }
    /// |Θ|.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn num_objectives(&self) -> usize {
        self.num_objectives
    }
    /// Whether `s` is terminal.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn is_terminal(&self, s: usize) -> bool {
        self.terminal[s]
    }
    /// |A_H(s)| (0 at terminal states).
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn num_human_actions(&self, s: usize) -> usize {
        self.n_human[s]
    }
    /// |A_R(s)| (0 at terminal states).
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn num_robot_actions(&self, s: usize) -> usize {
        self.n_robot[s]
    }
    fn pair(&self, s: usize, a: ActionPair) -> usize {
        assert!(a.robot < self.n_robot[s] && a.human < self.n_human[s], "action out of range");
        self.pair_offset[s] + a.robot * self.n_human[s] + a.human
    }
    /// `r(s, a_H, a_R; ·)`, one entry per objective.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn reward(&self, s: usize, a: ActionPair) -> &[f64] {
        let p = self.pair(s, a);
        &self.rewards[p * self.num_objectives..(p + 1) * self.num_objectives]
    }
    /// `r(s, ·, a_R = r; ·)` as one action-major `|A_H(s)| × |Θ|` block (entry `h·|Θ| + θ`),
    /// the layout of a [`crate::pedagogic::Stage`].
    pub(crate) fn reward_block(&self, s: usize, r: usize) -> &[f64] {
        let (nh, nt) = (self.n_human[s], self.num_objectives);
        let base = (self.pair_offset[s] + r * nh) * nt;
        &self.rewards[base..base + nh * nt]
    }

    /// `T(· | s, a_H, a_R)` as parallel slices of next states and probabilities
    /// (positive, summing to 1 within [`crate::tol::DISTRIBUTION_SUM`]).
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn transition(&self, s: usize, a: ActionPair) -> (&[usize], &[f64]) {
        let p = self.pair(s, a);
        let range = self.trans_offset[p]..self.trans_offset[p + 1];
        (&self.trans_next[range.clone()], &self.trans_prob[range])
    }
    /// The start state `s0`.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn initial_state(&self) -> usize {
        self.initial
    }
    /// The prior `b0` over objectives.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn prior(&self) -> &[f64] {
        &self.prior
    }
    /// γ.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn discount(&self) -> f64 {
        self.discount
    }
    /// The horizon in turns, if any.
    ///
    /// # Example
    /// See [`Tables`], whose example uses it.
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// The same tables with another prior `b0`.
    ///
    /// # Errors
    /// [`crate::Error::LengthMismatch`] if `prior.len() != |Θ|`, and the errors of a distribution
    /// check ([`crate::Error::InvalidProbability`], [`crate::Error::NotADistribution`],
    /// [`crate::Error::EmptySet`]).
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame};
    /// let t = CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone();
    /// assert_eq!(t.with_prior(vec![1.0, 0.0, 0.0, 0.0]).unwrap().prior()[0], 1.0);
    /// assert!(t.with_prior(vec![1.0]).is_err());
    /// ```
    pub fn with_prior(&self, prior: Vec<f64>) -> Result<Self> {
        let mut out = self.clone();
        out.set_prior(prior)?;
        Ok(out)
    }

    /// The same tables with another horizon.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for a horizon of 0; [`crate::Error::MissingHorizon`] for `None`
    /// when γ = 1.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame};
    /// let t = CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone();
    /// assert_eq!(t.with_horizon(Some(1)).unwrap().horizon(), Some(1));
    /// assert!(t.with_horizon(None).is_err()); // γ = 1
    /// ```
    pub fn with_horizon(&self, horizon: Option<usize>) -> Result<Self> {
        let mut out = self.clone();
        out.set_horizon(horizon)?;
        Ok(out)
    }

    /// Checks a point `(t, s, b)` a solver is asked to act at: `b` a distribution over Θ,
    /// `s` a non-terminal state of these tables and `t` before `horizon`.
    pub(crate) fn check_point(
        &self,
        what: &'static str,
        t: usize,
        s: usize,
        b: &[f64],
        horizon: Option<usize>,
    ) -> Result<()> {
        let nt = self.num_objectives;
        if b.len() != nt {
            return Err(crate::Error::LengthMismatch { what: "belief", expected: nt, found: b.len() });
        }
        prob::check_distribution("belief", None, b)?;
        if s >= self.num_states() || self.is_terminal(s) || horizon.is_some_and(|h| t >= h) {
            return Err(outside(what, t, s));
        }
        Ok(())
    }

    pub(crate) fn set_prior(&mut self, prior: Vec<f64>) -> Result<()> {
        prob::check_prior(&prior, self.num_objectives)?;
        self.prior = prior;
        Ok(())
    }

    pub(crate) fn set_horizon(&mut self, horizon: Option<usize>) -> Result<()> {
        prob::check_discount_horizon(self.discount, horizon)?;
        self.horizon = horizon;
        Ok(())
    }
}

/// The error for a decision point outside the game: a terminal or unknown state, or a turn
/// at or past the horizon.
pub(crate) fn outside(what: &'static str, t: usize, s: usize) -> crate::Error {
    crate::Error::OutsideStateSpace {
        what,
        label: format!("turn {t}, state {s}"),
        detail: "a non-terminal state of this game before the horizon".to_string(),
    }
}
