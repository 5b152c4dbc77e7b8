//! The parallel exact solve under [`MemoBelief::Centre`](super::MemoBelief::Centre) (the
//! `rayon` feature, [`ExactSolver::with_parallel`](super::ExactSolver::with_parallel)): two
//! workers, one memo.
//!
//! Under the centre rule a memo entry's value is computed at the centre of its cell, so it
//! is a function of its key `(t, s, cell)` alone, and the order in which the entries are
//! solved cannot change any of them. The solve runs depth first on the calling thread, as
//! without the feature. A second worker solves the same tree depth first with every node's
//! robot actions in reverse, and in each stage the payoff-dominant selection's uniform
//! start before its literal one
//! ([`NodeRun::reversed`](crate::solver::NodeRun::reversed)), so that it starts on the
//! work the first one reaches last. Both publish the entries of the
//! turns before `H − 3` in a memo shared under locks ([`SharedMemo`]) and read it where
//! their own memo misses; a node found there spares its whole subtree. The beliefs of turns
//! `H − 3` and `H − 2` are many (91 % of the entries of seed ChefWorld at horizon 10) and
//! cheap, and each worker keeps its own: sharing every turn (a prototype) measured
//! 1.30–1.35× where this gave about 1.65× at the time (the locks and copies cost more than
//! the duplicated work they save), and sharing turn `H − 3` too the same as this within the
//! noise (`docs/performance.md`).
//!
//! When the calling thread's solve ends, the worker stops, and the entries it solved that
//! the calling thread's memo lacks join it, with their counts ([`Second`];
//! `ValueMemo::attach`, which copies an entry in only when the node build reads it).
//! Every entry either worker solved is one the serial solve reaches (the same values give
//! the same posteriors), and every entry the serial solve reaches was solved by one of
//! them (by induction from the root: a node's reads were made by whichever worker solved
//! it), so the memo then holds exactly the serial solve's entries, and the values, the
//! nodes built from them and the [`Stats`](super::Stats) are the serial solve's bit for
//! bit.

use std::hash::Hasher;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use super::parallel::Journal;
use super::{Ctx, Env};
use crate::hash::FxHasher;
use crate::solver::last::Counts;
use crate::solver::memo::ValueMemo;

/// Shards of the shared memo (a lock each).
const SHARDS: usize = 64;

/// What solving an entry counted: its fixed-point `(runs, iterations, non-converged
/// runs)` and its closed-form reads, as the memo's store takes them.
pub(super) type Made = (Counts, u64);

struct Shard {
    memo: ValueMemo,
    made: Vec<Made>,
}

/// The entries of the turns before `H − 3` either worker solved, keyed as the memo is.
pub(super) struct SharedMemo {
    shards: Vec<Mutex<Shard>>,
    stop: AtomicBool,
    bytes: AtomicU64,
    limit: u64,
    nt: usize,
}

/// Whether entries of turn `t` are shared: before `H − 3`.
pub(super) fn shared_turn(t: usize, horizon: usize) -> bool {
    t + 4 <= horizon
}

impl SharedMemo {
    /// An empty memo for beliefs over `nt` objectives that takes up to `limit` bytes.
    pub(super) fn new(nt: usize, limit: u64) -> Self {
        let shard = || Mutex::new(Shard { memo: ValueMemo::new(nt), made: Vec::new() });
        Self {
            shards: (0..SHARDS).map(|_| shard()).collect(),
            stop: AtomicBool::new(false),
            bytes: AtomicU64::new(0),
            limit,
            nt,
        }
    }

    fn shard(&self, t: usize, s: usize) -> MutexGuard<'_, Shard> {
        let mut h = FxHasher::default();
        h.write_usize(t);
        h.write_usize(s);
        // A worker that panicked while holding the lock left only plain data behind.
        self.shards[(h.finish() >> 40) as usize % SHARDS].lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The entry of `(t, s, b)`, if solved: its belief then its value, into `out`.
    pub(super) fn get(&self, t: usize, s: usize, b: &[f64], out: &mut Vec<f64>) -> Option<Made> {
        let mut shard = self.shard(t, s);
        let e = shard.memo.find(t, s, b)?;
        out.clear();
        out.extend_from_slice(shard.memo.belief(e));
        out.extend_from_slice(shard.memo.value(e));
        Some(shard.made[e])
    }

    /// Publishes the entry of `(t, s, b)`, unless the memo is full. Both workers may
    /// publish one key; the values are the same, and the first is kept.
    pub(super) fn put(&self, t: usize, s: usize, b: &[f64], value: &[f64], made: Made) {
        let size = ValueMemo::entry_bytes(self.nt) + size_of::<Made>() as u64;
        if self.bytes.fetch_add(size, Ordering::Relaxed).saturating_add(size) > self.limit {
            return;
        }
        let mut shard = self.shard(t, s);
        if shard.memo.find(t, s, b).is_none() && shard.memo.insert(t, s, b, value).is_ok() {
            shard.made.push(made);
        }
    }

    /// Tells the second worker to stop.
    pub(super) fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Whether the second worker should stop.
    pub(super) fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// A worker's link to the shared memo.
pub(super) struct Worker {
    pub(super) shared: Arc<SharedMemo>,
    /// Whether this is the second worker (robot actions in reverse; its errors stop it).
    pub(super) second: bool,
    /// The entries read from the shared memo: their state and what solving them counted.
    pub(super) taken: Vec<(usize, Made)>,
    /// A belief and value read from the shared memo.
    pub(super) buf: Vec<f64>,
}

impl Worker {
    pub(super) fn new(shared: Arc<SharedMemo>, second: bool) -> Self {
        Self { shared, second, taken: Vec::new(), buf: Vec::new() }
    }
}

/// What the second worker leaves: its memo, the journal of what each entry it solved
/// counted (`parallel::Journal`, as the helper keeps it), and the states whose last turn
/// it ran.
pub(super) struct Second {
    pub(super) values: ValueMemo,
    pub(super) journal: Journal,
    pub(super) touched: Vec<usize>,
}

/// The second worker: the solve from the root with every node's robot actions in reverse,
/// until it ends or the first worker stops it (its errors stop it too: the first worker
/// meets its own).
pub(super) fn second(env: Env<'_>, shared: Arc<SharedMemo>, s0: usize, b0: &[f64]) -> Second {
    let mut quiet = ();
    let mut ctx = Ctx::new(env, false, false, &mut quiet);
    ctx.centre = true;
    ctx.worker = Some(Worker::new(shared, true));
    ctx.journal = Some(Journal::default());
    let _ = ctx.solve_values(0, s0, b0);
    let journal = ctx.journal.take().unwrap_or_default();
    Second { values: std::mem::take(&mut ctx.values), journal, touched: ctx.last.touched() }
}
