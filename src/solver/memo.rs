//! The exact solver's memo: nodes keyed on (turn, state, belief rounded to
//! [`tol::MEMO_ROUNDING`]).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::error::{Error, Result};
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
        let belief = belief.iter().map(|&p| round(p)).collect();
        Self { turn, state, belief }
    }
}

pub(crate) type Memo = HashMap<Key, NodeId, BuildHasherDefault<FxHasher>>;

/// No entry (the end of a collision chain).
const END: u32 = u32::MAX;

/// The values of the beliefs solved so far, keyed on (turn, state, belief rounded to
/// [`tol::MEMO_ROUNDING`]) like [`Key`], in flat arrays: per entry the rounded key, the
/// first belief that reached it and its value per objective, with no allocation per
/// entry or per lookup. A map from the key's 64-bit hash to the first entry with that
/// hash, and a chain through the entries with the same hash, resolve collisions exactly.
#[derive(Debug, Clone, Default)]
pub(crate) struct ValueMemo {
    nt: usize,
    heads: HashMap<u64, u32, BuildHasherDefault<FxHasher>>,
    next: Vec<u32>,
    place: Vec<(u32, u32)>,
    keys: Vec<i64>,
    beliefs: Vec<f64>,
    values: Vec<f64>,
    by_turn: Vec<usize>,
    /// The rounded key of the last lookup.
    scratch: Vec<i64>,
    /// The bits of the hash the map uses (all of them; the tests keep two, to force
    /// collisions).
    mask: u64,
}

impl ValueMemo {
    /// An empty memo for beliefs over `nt` objectives.
    pub(crate) fn new(nt: usize) -> Self {
        Self { nt, scratch: vec![0; nt], mask: u64::MAX, ..Self::default() }
    }

    /// The bytes one entry takes, counted high: its arrays at up to twice their length
    /// (a vector grows by doubling) and its share of the hash map (16-byte slots, a control
    /// byte, and a table at most 7/8 full, doubled on growth).
    pub(crate) fn entry_bytes(nt: usize) -> u64 {
        let arrays = nt * (size_of::<i64>() + 2 * size_of::<f64>()) + 3 * size_of::<u32>();
        (2 * arrays + 40) as u64
    }

    /// Rounds `b` into the scratch key and hashes it with the turn and state.
    fn hash(&mut self, turn: usize, state: usize, b: &[f64]) -> u64 {
        let mut h = FxHasher::default();
        h.write_usize(turn);
        h.write_usize(state);
        for (k, p) in self.scratch.iter_mut().zip(b) {
            *k = round(*p);
            h.write_i64(*k);
        }
        h.finish() & self.mask
    }

    /// The entry for `(turn, state, b)`, if solved.
    pub(crate) fn find(&mut self, turn: usize, state: usize, b: &[f64]) -> Option<usize> {
        let hash = self.hash(turn, state, b);
        let mut i = *self.heads.get(&hash)?;
        let nt = self.nt;
        while i != END {
            let e = i as usize;
            if self.place[e] == (turn as u32, state as u32) && self.keys[e * nt..(e + 1) * nt] == self.scratch[..] {
                return Some(e);
            }
            i = self.next[e];
        }
        None
    }

    /// Stores the value of `(turn, state, b)` (not yet in the memo) and returns its entry.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] past 2^32 − 1 entries (the memory budget stops a solve
    /// long before).
    pub(crate) fn insert(&mut self, turn: usize, state: usize, b: &[f64], value: &[f64]) -> Result<usize> {
        let e = self.place.len();
        let (Ok(id), Ok(t), Ok(s)) = (u32::try_from(e), u32::try_from(turn), u32::try_from(state)) else {
            return Err(full(e));
        };
        if id == END {
            return Err(full(e));
        }
        let hash = self.hash(turn, state, b);
        let head = self.heads.entry(hash).or_insert(END);
        self.next.push(*head);
        *head = id;
        self.place.push((t, s));
        self.keys.extend_from_slice(&self.scratch);
        self.beliefs.extend_from_slice(b);
        self.values.extend_from_slice(value);
        if self.by_turn.len() <= turn {
            self.by_turn.resize(turn + 1, 0);
        }
        self.by_turn[turn] += 1;
        Ok(e)
    }

    /// Replaces an entry's first belief and value (the exact solver's helper thread takes
    /// the serial solve's where its own differ).
    #[cfg(feature = "rayon")]
    pub(crate) fn overwrite(&mut self, e: usize, b: &[f64], value: &[f64]) {
        let nt = self.nt;
        self.beliefs[e * nt..(e + 1) * nt].copy_from_slice(b);
        self.values[e * nt..(e + 1) * nt].copy_from_slice(value);
    }

    /// Entries stored.
    pub(crate) fn len(&self) -> usize {
        self.place.len()
    }

    /// The value per objective of an entry.
    pub(crate) fn value(&self, e: usize) -> &[f64] {
        &self.values[e * self.nt..(e + 1) * self.nt]
    }

    /// The first belief that reached an entry (the one its value was computed at).
    pub(crate) fn belief(&self, e: usize) -> &[f64] {
        &self.beliefs[e * self.nt..(e + 1) * self.nt]
    }

    /// The turn and state of an entry.
    pub(crate) fn place(&self, e: usize) -> (usize, usize) {
        let (t, s) = self.place[e];
        (t as usize, s as usize)
    }

    /// Entries per turn.
    pub(crate) fn by_turn(&self) -> &[usize] {
        &self.by_turn
    }
}

/// The error of a memo with `e` entries that cannot take one more.
fn full(e: usize) -> Error {
    Error::BudgetExceeded {
        what: "entries of the exact solver's value memo",
        needed: e as f64 + 1.0,
        limit: u64::from(END),
        setting: "Limits::with_memory",
    }
}

/// A belief entry rounded to the memo's grid.
fn round(p: f64) -> i64 {
    (p / tol::MEMO_ROUNDING).round() as i64
}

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

    #[test]
    fn the_value_memo_finds_what_it_stored_and_keeps_the_first_belief() {
        let mut m = ValueMemo::new(2);
        assert_eq!(m.find(1, 2, &[0.3, 0.7]), None);
        let e = m.insert(1, 2, &[0.3, 0.7], &[1.0, 2.0]).unwrap();
        let f = m.insert(0, 2, &[0.3, 0.7], &[3.0, 4.0]).unwrap();
        assert_eq!(m.find(1, 2, &[0.3 + 1e-12, 0.7 - 1e-12]), Some(e));
        assert_eq!(m.find(0, 2, &[0.3, 0.7]), Some(f));
        assert_eq!(m.find(1, 2, &[0.3 + 1e-9, 0.7 - 1e-9]), None);
        assert_eq!(m.find(1, 3, &[0.3, 0.7]), None);
        assert_eq!((m.value(e), m.belief(e), m.place(e)), (&[1.0, 2.0][..], &[0.3, 0.7][..], (1, 2)));
        assert_eq!((m.len(), m.by_turn()), (2, &[1, 1][..]));
    }

    #[test]
    fn colliding_hashes_are_told_apart_by_their_keys() {
        // Four hash buckets for 2000 keys: long chains, and every key is found, only
        // under its own turn.
        let mut m = ValueMemo::new(3);
        m.mask = 3;
        let beliefs: Vec<[f64; 3]> = (0..2000)
            .map(|i| {
                let a = f64::from(i) / 4000.0;
                [a, 0.5 - a / 2.0, 0.5 - a / 2.0]
            })
            .collect();
        for (i, b) in beliefs.iter().enumerate() {
            assert_eq!(m.insert(i % 3, 0, b, &[i as f64; 3]).unwrap(), i);
        }
        for (i, b) in beliefs.iter().enumerate() {
            assert_eq!(m.find(i % 3, 0, b), Some(i));
            assert_eq!(m.find(i % 3 + 3, 0, b), None);
        }
        assert_eq!(m.heads.len(), 4);
    }
}
