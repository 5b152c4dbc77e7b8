//! Dense, typed indices into a compiled game.
//!
//! A [`CompiledGame`](super::CompiledGame) numbers its states `0..|S|` (in breadth-first
//! order from `s0`), its objectives `0..|Θ|` (in the order of
//! [`CirlGame::objectives`](super::CirlGame::objectives)) and, per state, its actions
//! `0..|A_H(s)|` and `0..|A_R(s)|` (in the game's order). Each kind of index has its own
//! type, so that a state id cannot be passed where an objective id is expected. Action ids
//! are local to their state.
//!
//! Ids do not know their game: a solution checks that it is used with the game it was
//! solved for through the tables' fingerprint ([`Tables::fingerprint`](super::Tables::fingerprint)),
//! and every public accessor checks that an id is in range.

use std::fmt;

macro_rules! id {
    ($(#[$meta:meta])* $name:ident, $what:literal) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(transparent))]
        pub struct $name(usize);

        impl $name {
            #[doc = concat!("The ", $what, " with dense index `index`.")]
            pub const fn new(index: usize) -> Self {
                Self(index)
            }

            #[doc = concat!("The dense index of this ", $what, ", for indexing vectors and matrices.")]
            pub const fn index(self) -> usize {
                self.0
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($what, " {}"), self.0)
            }
        }
    };
}

id!(
    /// A state `s ∈ S` of a compiled game, `0..|S|`; [`StateId::new(0)`](StateId::new) is
    /// the start state `s0`.
    ///
    /// # Example
    /// ```
    /// use cirl::game::StateId;
    /// let s = StateId::new(3);
    /// assert_eq!(s.index(), 3);
    /// assert_eq!(s.to_string(), "state 3");
    /// ```
    StateId,
    "state"
);

id!(
    /// An objective `θ ∈ Θ`, `0..|Θ|`: the index of every per-objective vector (beliefs,
    /// values) and of every policy column.
    ObjectiveId,
    "objective"
);

id!(
    /// A human action `a_H ∈ A_H(s)`, local to its state: `0..|A_H(s)|`, the row of a
    /// human-policy table.
    HumanActionId,
    "human action"
);

id!(
    /// A robot action `a_R ∈ A_R(s)`, local to its state: `0..|A_R(s)|`. Its order is the
    /// order of eq. 3's tie rule (the first best action wins).
    RobotActionId,
    "robot action"
);

id!(
    /// A node of a [`TreeSolution`](crate::solver::TreeSolution): a solved
    /// `(turn, state, belief)`.
    NodeId,
    "node"
);

/// A (robot action, human action) pair at one state: the joint action of one turn.
///
/// # Example
/// ```
/// use cirl::game::{ActionPair, HumanActionId, RobotActionId};
/// let a = ActionPair::new(RobotActionId::new(1), HumanActionId::new(0));
/// assert_eq!((a.robot.index(), a.human.index()), (1, 0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ActionPair {
    /// The robot's action, which the human observes before she acts.
    pub robot: RobotActionId,
    /// The human's action.
    pub human: HumanActionId,
}

impl ActionPair {
    /// The pair `(a_R, a_H)`.
    pub const fn new(robot: RobotActionId, human: HumanActionId) -> Self {
        Self { robot, human }
    }
}
