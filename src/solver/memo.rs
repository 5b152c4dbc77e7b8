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
    /// Another memo whose entries this one lacks count as its own ([`ValueMemo::attach`]).
    #[cfg(feature = "rayon")]
    spare: Option<Box<ValueMemo>>,
    /// The entries of `spare` this memo lacks and has not copied yet.
    #[cfg(feature = "rayon")]
    spare_left: usize,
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

    /// The entry for `(turn, state, b)`, if solved (copied in from the attached memo if
    /// only that has it).
    pub(crate) fn find(&mut self, turn: usize, state: usize, b: &[f64]) -> Option<usize> {
        let found = self.find_here(turn, state, b);
        #[cfg(feature = "rayon")]
        if found.is_none() && self.spare.is_some() {
            return self.copy_spare(turn, state, b);
        }
        found
    }

    /// The entry for `(turn, state, b)` in this memo's own arrays.
    fn find_here(&mut self, turn: usize, state: usize, b: &[f64]) -> Option<usize> {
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

    /// The entries of `other` this memo lacks.
    #[cfg(feature = "rayon")]
    pub(crate) fn lacks(&mut self, other: &ValueMemo) -> Vec<usize> {
        (0..other.len())
            .filter(|&e| {
                let (t, s) = other.place(e);
                self.find(t, s, other.belief(e)).is_none()
            })
            .collect()
    }

    /// Makes the entries `lacking` of `spare` (those this memo lacks,
    /// [`lacks`](Self::lacks)) count as this memo's, without copying them: [`len`](Self::len)
    /// and [`by_turn`](Self::by_turn) count them, and [`find`](Self::find) copies one in
    /// when it is first asked for. (The parallel exact solve joins its second worker's memo
    /// so, in a few hundredths of the time a copy of every entry takes.)
    #[cfg(feature = "rayon")]
    pub(crate) fn attach(&mut self, spare: ValueMemo, lacking: &[usize]) {
        debug_assert!(self.spare.is_none(), "one memo attached at most");
        for &e in lacking {
            let (t, _) = spare.place(e);
            if self.by_turn.len() <= t {
                self.by_turn.resize(t + 1, 0);
            }
            self.by_turn[t] += 1;
        }
        self.spare_left += lacking.len();
        self.spare = Some(Box::new(spare));
    }

    /// Copies the entry of `(turn, state, b)` in from the attached memo, if it has one
    /// (counted already, by [`attach`](Self::attach)).
    #[cfg(feature = "rayon")]
    fn copy_spare(&mut self, turn: usize, state: usize, b: &[f64]) -> Option<usize> {
        let mut spare = self.spare.take()?;
        let copied = spare
            .find_here(turn, state, b)
            .and_then(|e| self.insert(turn, state, spare.belief(e), spare.value(e)).ok());
        if copied.is_some() {
            self.by_turn[turn] -= 1;
            self.spare_left -= 1;
        }
        self.spare = Some(spare);
        copied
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

    /// Entries stored (with those of an attached memo this one lacks).
    pub(crate) fn len(&self) -> usize {
        #[cfg(feature = "rayon")]
        return self.place.len() + self.spare_left;
        #[cfg(not(feature = "rayon"))]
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

/// Moves `b`, a distribution, to the centre of its memo cell: the rounded entries `k_i`,
/// moved by an equal share of the grid units `D = 1/`[`tol::MEMO_ROUNDING`]` − Σ k_i` they
/// lack so that they sum to one (over every entry when `D ≥ 0`, over the positive ones when
/// `D < 0`, so that none is negative). Each share is less than half a unit when `b` sums to
/// one, so the centre rounds to `b`'s key. A function of the key alone: the value
/// [`MemoBelief::Centre`](crate::solver::MemoBelief::Centre) stores for a key does not
/// depend on which belief reached it first. No allocation (the solver centres every node's
/// belief). `false`, and `b` unchanged, if the centre does not round to the key (a `b` that
/// is not a distribution within rounding).
pub(crate) fn centre(b: &mut [f64]) -> bool {
    let units = (1.0 / tol::MEMO_ROUNDING).round();
    let (mut sum, mut positive) = (0i64, 0usize);
    for &p in b.iter() {
        let k = round(p);
        sum += k;
        positive += usize::from(k > 0);
    }
    let lack = units as i64 - sum;
    let (share, to_zero) =
        if lack >= 0 { (lack as f64 / b.len() as f64, true) } else { (lack as f64 / positive.max(1) as f64, false) };
    let at = |p: f64| {
        let k = round(p);
        if k > 0 || to_zero { (k as f64 + share) / units } else { 0.0 }
    };
    if !b.iter().all(|&p| {
        let c = at(p);
        c >= 0.0 && round(c) == round(p)
    }) {
        return false;
    }
    for p in b.iter_mut() {
        *p = at(*p);
    }
    true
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

    #[cfg(feature = "rayon")]
    #[test]
    fn an_attached_memo_counts_what_this_one_lacks_and_copies_it_in_when_asked() {
        let mut m = ValueMemo::new(2);
        m.insert(1, 0, &[0.3, 0.7], &[1.0, 2.0]).unwrap();
        let mut other = ValueMemo::new(2);
        other.insert(1, 0, &[0.3 + 1e-12, 0.7 - 1e-12], &[9.0, 9.0]).unwrap();
        other.insert(2, 5, &[0.6, 0.4], &[3.0, 4.0]).unwrap();
        let lacking = m.lacks(&other);
        assert_eq!(lacking, vec![1]);
        m.attach(other, &lacking);
        assert_eq!((m.len(), m.by_turn()), (2, &[0, 1, 1][..]));
        // The entry both had keeps this memo's value; the other's is copied in once.
        let e = m.find(1, 0, &[0.3, 0.7]).unwrap();
        assert_eq!(m.value(e), &[1.0, 2.0]);
        let f = m.find(2, 5, &[0.6 + 1e-12, 0.4 - 1e-12]).unwrap();
        assert_eq!((m.value(f), m.belief(f), m.place(f)), (&[3.0, 4.0][..], &[0.6, 0.4][..], (2, 5)));
        assert_eq!(m.find(2, 5, &[0.6, 0.4]), Some(f));
        assert_eq!((m.len(), m.by_turn()), (2, &[0, 1, 1][..]));
        assert_eq!(m.find(2, 5, &[0.5, 0.5]), None);
    }

    /// The centre of `b`'s cell, if it has one.
    fn centre_of(b: &[f64]) -> Option<Vec<f64>> {
        let mut c = b.to_vec();
        centre(&mut c).then_some(c)
    }

    #[test]
    fn a_centre_is_a_distribution_in_its_cell_and_depends_on_the_key_alone() {
        let cases: [&[f64]; 6] = [
            &[0.5, 0.5],
            &[0.3, 0.7],
            &[1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
            // Rounded down three times: D = 1, spread over all three.
            &[0.123_456_789_04, 0.234_567_890_14, 0.641_975_320_82],
            // Rounded up three times: D = −1, spread over the positive entries only (the
            // zero stays zero).
            &[0.1e-10, 0.2 + 0.6e-10, 0.3 + 0.6e-10, 0.5 - 1.3e-10],
            &[0.0, 1.0],
        ];
        for b in cases {
            let c = centre_of(b).unwrap();
            let sum: f64 = c.iter().sum();
            assert!((sum - 1.0).abs() < 1e-15, "{b:?} → {c:?}");
            assert!(c.iter().all(|&p| p >= 0.0));
            assert_eq!(Key::new(0, 0, &c), Key::new(0, 0, b));
            // Another belief of the same cell has the same centre, bit for bit.
            let moved: Vec<f64> = b.iter().enumerate().map(|(i, p)| if i == 0 { p + 1e-12 } else { *p }).collect();
            let other = centre_of(&moved).unwrap();
            assert_eq!(
                other.iter().map(|p| p.to_bits()).collect::<Vec<_>>(),
                c.iter().map(|p| p.to_bits()).collect::<Vec<_>>()
            );
        }
        assert_eq!(centre_of(cases[4]).unwrap()[0].to_bits(), 0.0f64.to_bits());
        // Far from summing to one: no centre in the cell.
        assert_eq!(centre_of(&[0.2, 0.2]), None);
        let mut far = [0.2, 0.2];
        assert!(!centre(&mut far));
        assert_eq!(far.map(f64::to_bits), [0.2f64.to_bits(); 2], "left unchanged");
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

    proptest::proptest! {
        /// The laws of the centre on random distributions, some with zero entries: it is a
        /// distribution, in the cell of `b`, and the same bits for every point of the cell.
        #[test]
        fn the_centre_is_a_distribution_in_the_cell_and_a_function_of_the_key(
            raw in proptest::collection::vec((0.0f64..1.0, proptest::bool::weighted(0.2)), 1..8),
            lean in proptest::collection::vec(-0.49f64..0.49, 8),
        ) {
            let weights: Vec<f64> = raw.iter().map(|&(w, zero)| if zero { 0.0 } else { w }).collect();
            let total: f64 = weights.iter().sum();
            proptest::prop_assume!(total > 0.0);
            let b: Vec<f64> = weights.iter().map(|w| w / total).collect();
            let c = centre_of(&b).expect("a distribution has a centre");
            proptest::prop_assert!((c.iter().sum::<f64>() - 1.0).abs() <= 1e-15 * b.len() as f64);
            proptest::prop_assert!(c.iter().all(|&p| p >= 0.0));
            proptest::prop_assert_eq!(Key::new(3, 1, &c), Key::new(3, 1, &b));
            // Another point of the cell: each rounded entry moved by under half a unit.
            let units = 1.0 / tol::MEMO_ROUNDING;
            let other: Vec<f64> =
                b.iter().zip(&lean).map(|(&p, &u)| if round(p) > 0 { (round(p) as f64 + u) / units } else { p }).collect();
            proptest::prop_assert_eq!(Key::new(3, 1, &other), Key::new(3, 1, &b));
            let bits = |v: &[f64]| v.iter().map(|p| p.to_bits()).collect::<Vec<_>>();
            proptest::prop_assert_eq!(bits(&centre_of(&other).unwrap()), bits(&c));
            proptest::prop_assert_eq!(bits(&centre_of(&c).unwrap()), bits(&c));
        }
    }
}
