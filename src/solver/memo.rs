//! The exact solver's memo: nodes keyed on (turn, state, belief rounded to
//! [`tol::MEMO_ROUNDING`]).

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use crate::game::NodeId;
use crate::hash::FxHasher;

use crate::tol;

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) struct Key {
    turn: usize,
    state: usize,
    belief: Box<[i64]>,
}

impl Key {
    pub(crate) fn new(turn: usize, state: usize, belief: &[f64]) -> Self {
        let belief = belief.iter().map(|p| (p / tol::MEMO_ROUNDING).round() as i64).collect();
        Self { turn, state, belief }
    }
}

pub(crate) type Memo = HashMap<Key, NodeId, BuildHasherDefault<FxHasher>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beliefs_within_rounding_share_a_key() {
        let a = Key::new(1, 2, &[0.3, 0.7]);
        assert_eq!(a, Key::new(1, 2, &[0.3 + 1e-12, 0.7 - 1e-12]));
        assert_ne!(a, Key::new(1, 2, &[0.3 + 1e-9, 0.7 - 1e-9]));
        assert_ne!(a, Key::new(0, 2, &[0.3, 0.7]));
    }
}
