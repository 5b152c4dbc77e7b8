//! The exact solver's memo: nodes keyed on (turn, state, belief rounded to
//! [`tol::MEMO_ROUNDING`]).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::error::{Error, Result};
use crate::game::NodeId;
use crate::hash::FxHasher;
use crate::tol;

/// A node's key, packed as `[turn, state, rounded belief…]`; a lookup may borrow it as
/// the slice, packed into a reused buffer ([`Key::pack`]), so that it allocates nothing.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) struct Key(Box<[i64]>);

impl Key {
    pub(crate) fn new(turn: usize, state: usize, belief: &[f64]) -> Self {
        let mut key = Vec::with_capacity(2 + belief.len());
        Self::pack(turn, state, belief, &mut key);
        Self(key.into_boxed_slice())
    }

    /// Writes the key of `(turn, state, belief)` into `out`, as [`Key`] borrows it.
    pub(crate) fn pack(turn: usize, state: usize, belief: &[f64], out: &mut Vec<i64>) {
        out.clear();
        out.extend([turn as i64, state as i64]);
        out.extend(belief.iter().map(|&p| round(p)));
    }
}

impl std::borrow::Borrow<[i64]> for Key {
    fn borrow(&self) -> &[i64] {
        &self.0
    }
}

pub(crate) type Memo = HashMap<Key, NodeId, BuildHasherDefault<FxHasher>>;

/// One past the last entry a memo can hold (its index is a `u32`).
const END: u32 = u32::MAX;

/// An empty slot of [`ValueMemo`]'s index (its low half is [`END`], no entry's).
const EMPTY: u64 = u64::MAX;

/// The smallest index a memo allocates (slots).
const MIN_SLOTS: usize = 16;

/// The values of the beliefs solved so far, keyed on (turn, state, belief rounded to
/// [`tol::MEMO_ROUNDING`]) like [`Key`], in flat arrays: per entry the rounded key, the
/// first belief that reached it and its value per objective, with no allocation per
/// entry or per lookup. An open-addressed index of 8-byte slots, at most half full,
/// holds per entry the high half of its key's 64-bit hash and its number; a lookup probes
/// from the slot the hash's low bits name, compares the high halves, and the key itself
/// where they agree, so collisions are resolved exactly.
#[derive(Debug, Clone, Default)]
pub(crate) struct ValueMemo {
    nt: usize,
    /// `hash >> 32 << 32 | entry`, or [`EMPTY`]; a power of two long, or empty.
    slots: Vec<u64>,
    /// Per entry, `1 + nt` words: its turn and state ([`pack`]), then its rounded belief.
    keys: Vec<i64>,
    beliefs: Vec<f64>,
    values: Vec<f64>,
    by_turn: Vec<usize>,
    /// The key of the last lookup, laid out as in `keys`.
    scratch: Vec<i64>,
    /// The bits of the hash the index uses (all of them; the tests keep two, to force
    /// collisions).
    mask: u64,
}

impl ValueMemo {
    /// An empty memo for beliefs over `nt` objectives.
    pub(crate) fn new(nt: usize) -> Self {
        Self { nt, scratch: vec![0; nt + 1], mask: u64::MAX, ..Self::default() }
    }

    /// The bytes one entry takes, counted high: its arrays at up to twice their length
    /// (a vector grows by doubling) and its share of the index (8-byte slots, at most half
    /// full and at least a quarter after it doubles: up to 32 bytes). The count is the one
    /// of the hash map this index replaced (4 bytes more per array entry, 40 for its share),
    /// so that the memory budgets stop a solve where they did.
    pub(crate) fn entry_bytes(nt: usize) -> u64 {
        let arrays = nt * (size_of::<i64>() + 2 * size_of::<f64>()) + 3 * size_of::<u32>();
        (2 * arrays + 40) as u64
    }

    /// Writes the key of `(turn, state, b)` into the scratch key and returns its hash;
    /// `None` if the turn or the state is past what an entry can hold (then no entry has
    /// that key).
    fn hash(&mut self, turn: usize, state: usize, b: &[f64]) -> Option<u64> {
        self.scratch[0] = pack(turn, state)?;
        for (k, p) in self.scratch[1..].iter_mut().zip(b) {
            *k = round(*p);
        }
        Some(hash_key(&self.scratch) & self.mask)
    }

    /// The words of entry `e` in `keys`.
    fn key(&self, e: usize) -> &[i64] {
        let w = self.nt + 1;
        &self.keys[e * w..(e + 1) * w]
    }

    /// The slot where a probe for `hash` starts.
    fn home(&self, hash: u64) -> usize {
        // The index's length is a power of two; the low bits pick the slot.
        (hash as usize) & (self.slots.len() - 1)
    }

    /// Doubles the index (or allocates its first slots) and puts every entry back.
    fn grow(&mut self) {
        let len = (2 * self.slots.len()).max(MIN_SLOTS);
        self.slots = vec![EMPTY; len];
        for e in 0..self.len() {
            let hash = hash_key(self.key(e)) & self.mask;
            self.put(hash, e as u32);
        }
    }

    /// Writes entry `e` of hash `hash` into the first empty slot of its probe.
    fn put(&mut self, hash: u64, e: u32) {
        let mask = self.slots.len() - 1;
        let mut i = self.home(hash);
        while self.slots[i] != EMPTY {
            i = (i + 1) & mask;
        }
        self.slots[i] = (hash >> 32 << 32) | u64::from(e);
    }

    /// The entry for `(turn, state, b)`, if solved.
    pub(crate) fn find(&mut self, turn: usize, state: usize, b: &[f64]) -> Option<usize> {
        if self.slots.is_empty() {
            return None;
        }
        let hash = self.hash(turn, state, b)?;
        let (mask, high) = (self.slots.len() - 1, hash >> 32);
        let mut i = self.home(hash);
        loop {
            let slot = self.slots[i];
            if slot == EMPTY {
                return None;
            }
            let e = (slot & u64::from(END)) as usize;
            if slot >> 32 == high && self.key(e) == &self.scratch[..] {
                return Some(e);
            }
            i = (i + 1) & mask;
        }
    }

    /// Stores the value of `(turn, state, b)` (not yet in the memo) and returns its entry.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] past 2^32 − 1 entries (the memory budget stops a solve
    /// long before).
    pub(crate) fn insert(&mut self, turn: usize, state: usize, b: &[f64], value: &[f64]) -> Result<usize> {
        let e = self.len();
        let Ok(id) = u32::try_from(e) else { return Err(full(e)) };
        if id == END {
            return Err(full(e));
        }
        // The scratch key first (a turn or state past 32 bits fails here); growing the
        // index leaves it as it is.
        let hash = self.hash(turn, state, b).ok_or_else(|| full(e))?;
        if 2 * (e + 1) > self.slots.len() {
            self.grow();
        }
        self.put(hash, id);
        self.keys.extend_from_slice(&self.scratch);
        self.beliefs.extend_from_slice(b);
        self.values.extend_from_slice(value);
        if self.by_turn.len() <= turn {
            self.by_turn.resize(turn + 1, 0);
        }
        self.by_turn[turn] += 1;
        Ok(e)
    }

    /// Entries stored.
    pub(crate) fn len(&self) -> usize {
        self.keys.len() / (self.nt + 1)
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
        let packed = self.key(e)[0] as u64;
        ((packed >> 32) as usize, (packed & u64::from(u32::MAX)) as usize)
    }

    /// Entries per turn.
    pub(crate) fn by_turn(&self) -> &[usize] {
        &self.by_turn
    }
}

/// The error of a memo with `e` entries that cannot take one more.
fn full(e: usize) -> Error {
    let (what, setting) = ("entries of the exact solver's value memo", "Limits::with_memory");
    Error::BudgetExceeded { what, needed: e as f64 + 1.0, limit: u64::from(END), setting }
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

/// The 64-bit hash of a key as laid out in [`ValueMemo`]'s `keys`: the words through
/// [`FxHasher`], then a finalizer that spreads every bit over the low ones the index's
/// home slot reads. Without it the low bits hardly depend on the turn, which sits in the
/// high half of the first word (an Fx product's low bits depend only on its operands' low
/// bits): the entries of one (state, belief) at different turns, a chain's whole memo,
/// crowd into a few slots, and a solve of n turns probes O(n²) slots.
fn hash_key(key: &[i64]) -> u64 {
    let mut h = FxHasher::default();
    for &k in key {
        h.write_i64(k);
    }
    mix(h.finish())
}

/// MurmurHash3's 64-bit finalizer (`fmix64`): a bijection whose every output bit depends
/// on every input bit.
fn mix(mut h: u64) -> u64 {
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^ (h >> 33)
}

/// A turn and a state in one word (the turn in the high half), if both fit in 32 bits.
fn pack(turn: usize, state: usize) -> Option<i64> {
    let (t, s) = (u32::try_from(turn).ok()?, u32::try_from(state).ok()?);
    Some(((u64::from(t) << 32) | u64::from(s)) as i64)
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
        // Every key had one of four hashes.
        let mut hashes: Vec<u64> = beliefs.iter().enumerate().map(|(i, b)| m.hash(i % 3, 0, b).unwrap()).collect();
        hashes.sort_unstable();
        hashes.dedup();
        assert!(hashes.len() <= 4);
    }

    #[test]
    fn the_index_finds_every_entry_through_its_growth() {
        // 5,000 keys over many turns and states: the index doubles from 16 slots to 16,384
        // and each key is still found, within rounding, as its own entry.
        let mut m = ValueMemo::new(2);
        let key = |i: usize| (i % 7, (i / 7) % 11, f64::from(i as u32) / 5000.0);
        for i in 0..5000 {
            let (t, s, p) = key(i);
            assert_eq!(m.find(t, s, &[p, 1.0 - p]), None);
            assert_eq!(m.insert(t, s, &[p, 1.0 - p], &[p, -p]).unwrap(), i);
        }
        assert_eq!(m.slots.len(), 16_384);
        for i in 0..5000 {
            let (t, s, p) = key(i);
            let e = m.find(t, s, &[p + 1e-12, 1.0 - p - 1e-12]).unwrap();
            assert_eq!((e, m.place(e), m.value(e)), (i, (t, s), &[p, -p][..]));
            assert_eq!(m.find(t + 7, s, &[p, 1.0 - p]), None);
        }
        // A turn or state past 32 bits has no entry, and cannot get one.
        if let Ok(big) = usize::try_from(1u64 << 33) {
            assert_eq!(m.find(big, 0, &[0.5, 0.5]), None);
            assert_eq!(m.find(big + 1, 0, &[1.0 / 5000.0, 1.0 - 1.0 / 5000.0]), None, "not turn 1's entry");
            assert!(m.insert(0, big, &[0.5, 0.5], &[0.0, 0.0]).is_err());
        }
    }

    /// The slots a lookup of every entry probes in all, past its home slot.
    fn displacement(m: &ValueMemo) -> usize {
        let len = m.slots.len();
        (0..len)
            .filter(|&i| m.slots[i] != EMPTY)
            .map(|i| {
                let e = (m.slots[i] & u64::from(END)) as usize;
                let home = m.home(hash_key(m.key(e)) & m.mask);
                (i + len - home) & (len - 1)
            })
            .sum()
    }

    #[test]
    fn the_entries_of_a_chain_spread_over_the_index() {
        // A one-state chain: one (state, belief) at every turn, the turn the only word
        // that differs. Each entry is found within a few probes of its home slot, so a
        // solve of n turns does O(n) work in its memo, not O(n²).
        for nt in [1, 2, 3] {
            let b = vec![1.0 / nt as f64; nt];
            let mut m = ValueMemo::new(nt);
            let n = 100_000;
            for t in 0..n {
                assert_eq!(m.find(t, 0, &b), None);
                m.insert(t, 0, &b, &b).unwrap();
            }
            let d = displacement(&m);
            assert!(d < 2 * n, "{nt} objectives: {d} probes past the home slots for {n} entries");
            assert_eq!(m.find(n / 2, 0, &b), Some(n / 2));
        }
    }

    #[cfg(feature = "proptest")]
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
