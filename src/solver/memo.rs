//! The exact solver's memo: nodes keyed on (turn, state, belief rounded to
//! [`tol::MEMO_ROUNDING`]).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::tol;

/// A small deterministic multiplicative hasher (the memo's keys are short integer
/// vectors; SipHash's DoS resistance buys nothing here).
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher(u64);

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut buf = [0u8; 8];
            buf[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(buf));
        }
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
    fn write_i64(&mut self, i: i64) {
        self.write_u64(i as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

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

pub(crate) type Memo = HashMap<Key, usize, BuildHasherDefault<FxHasher>>;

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
