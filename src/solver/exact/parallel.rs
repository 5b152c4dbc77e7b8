//! The parallel exact solve (the `rayon` feature, [`ExactSolver::with_parallel`](super::ExactSolver::with_parallel)):
//! a helper thread solves ahead nodes of turn `H − 3` the serial solve will reach, and the
//! serial solve takes a solution only where its own memo confirms it bit for bit.
//!
//! The solve stays serial, on the calling thread, exactly as without the feature. It posts on
//! a [`Board`] each node of turn `H − 5` and `H − 4` it starts, and sends the entries it
//! stores at turns `H − 3` and `H − 2`. The helper keeps a memo of its own, fed with those
//! entries, so that its first beliefs are the serial ones. It lists the nodes of turn `H − 3`
//! that the first evaluation of `Q` of every start of every robot action reads below the
//! posted nodes (those evaluations depend on no value), leaving out those its memo has, and
//! solves them: the current node's from the last (the serial solve reaches them from the
//! first), then the next nodes' in order. Each [`Solution`] records the entries the helper
//! stored (the beliefs of turn `H − 2` it solved, then the node) and every entry of its own
//! from earlier work that it read ([`Journal`]).
//!
//! About to solve a node of turn `H − 3`, the serial solve looks for the helper's solution of
//! those bits. It takes it if its memo confirms it ([`Solution::check`]): every entry the
//! solution read from the helper's earlier work is in the memo with the same first belief
//! and value, and every entry it stored is either not in the memo or in it the same. Entries
//! the helper had from the serial solve are the memo's own. The serial solve then stores the
//! entries it lacks, in the solution's order, and the node, and adds what solving them would
//! have added: the counts, the closed-form reads, the work, and the last-turn stages the
//! beliefs read. By induction over the reads, the node's backup is the one the serial solve
//! would have computed, so the memo's order, its first beliefs, the values and the
//! statistics are the serial solve's bit for bit. A refuted solution is dropped.
//!
//! A belief of turn `H − 2` reads only the closed-form last turn ([`super::LastTurn`]), never
//! the memo, so its value is a function of its state and the bits of its belief alone: the
//! helper also shares those it solves in a [`Leaves`] table, and the serial solve takes one
//! wherever it is about to solve the same bits.
//!
//! The helper sleeps when it has nothing to do (spinning or yielding slowed the serial
//! thread's core by half on a VM), and each thread frees the memory it allocated (a free
//! from the other thread takes the allocator's lock of this one). Its errors and panics stop
//! it quietly; the serial solve meets its own. Its memo and the table count on memory
//! budgets of their own with the game's limit; past them the helper stops, or the table
//! stops taking entries, and the solve goes on alone.

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use super::{Ctx, Env, ValueMemo};
use crate::belief;
use crate::hash::FxHasher;
use crate::pedagogic::for_each_start;
use crate::prob::same_bits;
use crate::solver::last::Counts;

/// Whether a solve at this horizon runs the helper: a horizon of 4 turns or more (below
/// that no node is at turn `H − 4`), more than one thread in rayon's pool, and not on one
/// of its threads (a solve inside a parallel sweep leaves the other cores to the sweep).
pub(super) fn worthwhile(horizon: usize) -> bool {
    horizon >= 4 && rayon::current_num_threads() > 1 && rayon::current_thread_index().is_none()
}

/// A node's state and belief (its turn is known from the context).
type Place = (usize, Vec<f64>);

/// The most nodes the helper lists ahead at a time (a wide game's lists would be long).
const MAX_LISTED: usize = 1 << 14;

/// The most entries the serial solve keeps for the helper between two posts.
const MAX_UNSENT: usize = 1 << 16;

/// Shards of the table of beliefs (a lock each).
const SHARDS: usize = 64;

/// A belief of turn `H − 2` solved by the helper.
pub(super) struct Leaf {
    state: u32,
    belief: Box<[f64]>,
    pub(super) value: Box<[f64]>,
    pub(super) counts: Counts,
    pub(super) evaluations: u64,
}

type Shard = HashMap<u64, Vec<Arc<Leaf>>, BuildHasherDefault<FxHasher>>;

/// The beliefs of turn `H − 2` the helper solved, keyed on (state, belief bits). The
/// helper allocates and the table frees them (when the solve is over).
pub(super) struct Leaves {
    shards: Vec<Mutex<Shard>>,
    bytes: AtomicU64,
    limit: u64,
}

impl Leaves {
    fn new(limit: u64) -> Self {
        Self { shards: (0..SHARDS).map(|_| Mutex::default()).collect(), bytes: AtomicU64::new(0), limit }
    }

    fn shard(&self, hash: u64) -> MutexGuard<'_, Shard> {
        // A thread that panicked while holding the lock left only plain data behind.
        self.shards[(hash >> 58) as usize % SHARDS].lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The result for `(s, b)`, if the helper solved these bits.
    pub(super) fn get(&self, s: usize, b: &[f64]) -> Option<Arc<Leaf>> {
        let hash = exact_hash(s, b);
        let shard = self.shard(hash);
        shard.get(&hash)?.iter().find(|l| l.state as usize == s && same_bits(&l.belief, b)).cloned()
    }

    /// Adds the result for `(s, b)`, unless the table has it or is full.
    pub(super) fn put(&self, s: usize, b: &[f64], value: &[f64], counts: Counts, evaluations: u64) {
        let Ok(state) = u32::try_from(s) else { return };
        let size = (2 * b.len() * size_of::<f64>() + size_of::<Leaf>() + 64) as u64;
        if self.bytes.fetch_add(size, Ordering::Relaxed).saturating_add(size) > self.limit {
            return;
        }
        let hash = exact_hash(s, b);
        let mut shard = self.shard(hash);
        let list = shard.entry(hash).or_default();
        if list.iter().any(|l| l.state == state && same_bits(&l.belief, b)) {
            return;
        }
        list.push(Arc::new(Leaf { state, belief: b.into(), value: value.into(), counts, evaluations }));
    }
}

/// The hash of `(s, b)` on the bits of `b`.
fn exact_hash(s: usize, b: &[f64]) -> u64 {
    let mut h = FxHasher::default();
    h.write_usize(s);
    for p in b {
        h.write_u64(p.to_bits());
    }
    h.finish()
}

/// What the serial solve has sent since the helper last read it, in flat vectors: the
/// helper copies them out and clears them, so that memory is freed by the thread that
/// allocated it (a free from the other thread takes the allocator's lock of this one, and
/// would stall it).
#[derive(Default)]
struct Posted {
    /// The last node of turn `H − 4` started: its state and belief.
    node: Option<usize>,
    node_belief: Vec<f64>,
    /// The last node of turn `H − 5` started.
    upper: Option<usize>,
    upper_belief: Vec<f64>,
    /// The helper thread, to wake when the solve ends.
    thread: Option<std::thread::Thread>,
    /// The entries stored at turns `H − 3` and `H − 2`: (turn, state), and the beliefs and
    /// values flat.
    places: Vec<(usize, usize)>,
    beliefs: Vec<f64>,
    values: Vec<f64>,
}

/// An entry the helper stored while solving a node: its place, first belief, value, counts
/// and closed-form reads.
pub(super) struct Made {
    pub(super) turn: usize,
    pub(super) state: usize,
    pub(super) belief: Vec<f64>,
    pub(super) value: Vec<f64>,
    pub(super) counts: Counts,
    pub(super) evaluations: u64,
}

/// The helper's solution of a node of turn `H − 3`: the entries it stored, in order (the
/// beliefs of turn `H − 2` it solved, then the node), and the entries of its own from
/// earlier nodes that the solution read.
pub(super) struct Solution {
    state: usize,
    belief: Vec<f64>,
    pub(super) entries: Vec<Made>,
    read: Vec<Made>,
}

impl Solution {
    /// The bytes it takes, counted high (on the helper's memory budget: the helper does not
    /// give them back when it drops solutions).
    fn bytes(&self) -> u64 {
        let made = self.entries.len() + self.read.len();
        let floats = self.belief.len() + made * 2 * self.belief.len();
        (size_of::<Self>() + made * size_of::<Made>() + floats * size_of::<f64>() + 64) as u64
    }

    /// Whether the serial solve, with `memo`, would compute exactly this solution, and if
    /// so which of the beliefs of turn `H − 2` before the node it would store: those the
    /// memo does not have. The solution holds if every entry it read from the helper's
    /// earlier work is in the memo with the same first belief and value, bit for bit, and
    /// every entry it stored is either not in the memo or in it the same (then the serial
    /// solve reads it instead of solving it, to the same numbers; the beliefs of turn
    /// `H − 2` have no entries below them). Entries the helper had from the serial solve
    /// are the memo's own and need no check.
    pub(super) fn check(&self, memo: &mut ValueMemo) -> Option<Vec<bool>> {
        let same = |memo: &mut ValueMemo, m: &Made| {
            memo.find(m.turn, m.state, &m.belief)
                .map(|e| same_bits(memo.belief(e), &m.belief) && same_bits(memo.value(e), &m.value))
        };
        if self.read.iter().any(|m| same(memo, m) != Some(true)) {
            return None;
        }
        let (_, leaves) = self.entries.split_last()?;
        let mut new = Vec::with_capacity(leaves.len());
        for m in leaves {
            match same(memo, m) {
                None => new.push(true),
                Some(true) => new.push(false),
                Some(false) => return None,
            }
        }
        Some(new)
    }
}

/// The helper's solutions of nodes of turn `H − 3` below the last posted node of turn
/// `H − 5`, and the nodes the serial solve started itself (the helper skips them). The
/// helper clears both when the next node of turn `H − 5` is posted (the serial solve has
/// then solved every node below the last one).
#[derive(Default)]
pub(super) struct Solved {
    solutions: HashMap<u64, Vec<Solution>, BuildHasherDefault<FxHasher>>,
    claimed: HashSet<u64, BuildHasherDefault<FxHasher>>,
}

impl Solved {
    /// The helper's solution of `(s, b)`, if it has one for these bits.
    pub(super) fn find(&self, s: usize, b: &[f64]) -> Option<&Solution> {
        self.solutions.get(&exact_hash(s, b))?.iter().find(|x| x.state == s && same_bits(&x.belief, b))
    }

    /// Notes that the serial solve solves `(s, b)` itself.
    pub(super) fn claim(&mut self, s: usize, b: &[f64]) {
        self.claimed.insert(exact_hash(s, b));
    }
}

/// The state the two threads share.
pub(super) struct Board {
    solved: Mutex<Solved>,
    posted: Mutex<Posted>,
    /// How many nodes were posted (read without the lock).
    posts: AtomicU64,
    stop: AtomicBool,
    pub(super) leaves: Leaves,
}

impl Board {
    /// A board whose table takes up to `limit` bytes.
    pub(super) fn new(limit: u64) -> Self {
        Self {
            solved: Mutex::default(),
            posted: Mutex::default(),
            posts: AtomicU64::new(0),
            stop: AtomicBool::new(false),
            leaves: Leaves::new(limit),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Posted> {
        self.posted.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The helper's solutions, locked.
    pub(super) fn solved(&self) -> MutexGuard<'_, Solved> {
        self.solved.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The helper thread, woken when the solve ends.
    pub(super) fn set_helper(&self, thread: Option<std::thread::Thread>) {
        self.lock().thread = thread;
    }

    /// Tells the helper to stop, and wakes it.
    fn stop(&self) {
        self.stop.store(true, Ordering::Release);
        if let Some(thread) = self.lock().thread.take() {
            thread.unpark();
        }
    }
}

/// Stops the helper when dropped: when the serial solve ends, or the helper does, however
/// either ends.
pub(super) struct StopOnDrop<'a>(pub(super) &'a Board);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.stop();
    }
}

/// The serial solve's end of the board, and the helper's.
pub(super) struct Link {
    pub(super) board: Arc<Board>,
    /// The helper thread, woken at each post (the serial solve's end).
    pub(super) thread: Option<std::thread::Thread>,
    /// Entries not sent yet (the serial solve's end).
    posted: Posted,
    /// `Some` at the helper's end.
    helping: Option<u64>,
}

impl Link {
    pub(super) fn new(board: Arc<Board>) -> Self {
        Self { board, thread: None, posted: Posted::default(), helping: None }
    }

    /// Posts `(s, b)`, a node of turn `H − 4` (or `H − 5`, `upper`) the solve starts, with
    /// the entries stored since the last post.
    pub(super) fn post(&mut self, s: usize, b: &[f64], upper: bool) {
        // The helper has stopped (it ran out of a budget, or failed): nothing to send.
        if self.board.stop.load(Ordering::Relaxed) {
            return;
        }
        let mut posted = self.board.lock();
        let p = &mut *posted;
        let (node, belief) =
            if upper { (&mut p.upper, &mut p.upper_belief) } else { (&mut p.node, &mut p.node_belief) };
        *node = Some(s);
        belief.clear();
        belief.extend_from_slice(b);
        posted.places.extend_from_slice(&self.posted.places);
        posted.beliefs.extend_from_slice(&self.posted.beliefs);
        posted.values.extend_from_slice(&self.posted.values);
        drop(posted);
        self.posted.places.clear();
        self.posted.beliefs.clear();
        self.posted.values.clear();
        self.board.posts.fetch_add(1, Ordering::Release);
        if let Some(thread) = &self.thread {
            thread.unpark();
        }
    }

    /// Notes an entry this thread stored at turn `H − 3` or `H − 2`. Past [`MAX_UNSENT`]
    /// entries without a post the notes are dropped (the helper then misses them, and
    /// more of its solutions are refuted).
    pub(super) fn report(&mut self, t: usize, s: usize, b: &[f64], value: &[f64]) {
        if self.posted.places.len() >= MAX_UNSENT {
            self.posted.places.clear();
            self.posted.beliefs.clear();
            self.posted.values.clear();
        }
        self.posted.places.push((t, s));
        self.posted.beliefs.extend_from_slice(b);
        self.posted.values.extend_from_slice(value);
    }

    /// Whether this is the serial solve's end.
    pub(super) fn is_serial(&self) -> bool {
        self.helping.is_none()
    }

    /// Whether this is the helper's end and the serial solve has ended.
    pub(super) fn stale(&self) -> bool {
        self.helping.is_some() && self.board.stop.load(Ordering::Relaxed)
    }
}

/// The helper thread: until the board says stop, solves the nodes of turn `H − 3` that the
/// serial solve will reach soon (module docs). Its errors stop it quietly.
pub(super) fn help(env: Env<'_>, board: &Arc<Board>) {
    let mut quiet = ();
    let mut ctx = Ctx::new(env, false, false, &mut quiet);
    ctx.journal = Some(Journal::default());
    let mut link = Link::new(Arc::clone(board));
    link.helping = Some(0);
    ctx.helper = Some(link);
    let h = env.horizon;
    let mut seen = 0u64;
    let mut sent = Posted::default();
    // The nodes of turn H − 3 below the nodes of turn H − 4 that the last node of turn H − 5
    // reads first, in the serial solve's order; and those the last node of turn H − 4 reads
    // first, to solve from the last.
    let (mut ahead, mut current): (Vec<Place>, Vec<Place>) = (Vec::new(), Vec::new());
    let mut next_ahead = 0;
    while !board.stop.load(Ordering::Acquire) {
        let posts = board.posts.load(Ordering::Acquire);
        if posts != seen {
            seen = posts;
            if receive(&mut ctx, board, &mut sent).is_none() {
                return;
            }
            if let Some(s) = sent.upper.take() {
                // A new node of turn H − 5: the last one is solved, and so are its nodes.
                {
                    let mut solved = board.solved();
                    solved.solutions.clear();
                    solved.claimed.clear();
                }
                ahead.clear();
                next_ahead = 0;
                for (g, gb) in missing(&env, &mut ctx, h - 5, s, &sent.upper_belief, MAX_LISTED) {
                    let room = MAX_LISTED - ahead.len();
                    ahead.extend(missing(&env, &mut ctx, h - 4, g, &gb, room));
                }
            }
            if let Some(s) = sent.node.take() {
                current = missing(&env, &mut ctx, h - 4, s, &sent.node_belief, MAX_LISTED);
            }
        }
        // The current node's list from its end, then the nodes ahead in order.
        let job = current.pop().or_else(|| {
            let job = ahead.get(next_ahead).cloned();
            next_ahead += 1;
            job
        });
        let Some((sn, post)) = job else {
            // Sleep until the serial solve posts (it wakes this thread): spinning or
            // yielding here was measured to slow the serial solve's core by half on a VM.
            std::thread::park_timeout(std::time::Duration::from_millis(5));
            continue;
        };
        let hash = exact_hash(sn, &post);
        if board.solved().claimed.contains(&hash) || ctx.values.find(h - 3, sn, &post).is_some() {
            continue;
        }
        let start = ctx.values.len();
        if let Some(journal) = ctx.journal.as_mut() {
            journal.start = start;
            journal.read.clear();
        }
        if ctx.solve_values(h - 3, sn, &post).is_err() {
            return;
        }
        let Some(journal) = ctx.journal.as_ref() else { return };
        let entries: Vec<Made> = (start..ctx.values.len()).map(|e| made(&ctx, journal, e)).collect();
        let mut read: Vec<u32> = journal.read.clone();
        read.sort_unstable();
        read.dedup();
        let read = read.into_iter().map(|e| made(&ctx, journal, e as usize)).collect();
        if entries.last().is_none_or(|m| m.turn != h - 3 || m.state != sn) {
            continue;
        }
        let solution = Solution { state: sn, belief: post, entries, read };
        if ctx.memory.add(solution.bytes()).is_err() {
            return;
        }
        board.solved().solutions.entry(hash).or_default().push(solution);
    }
}

/// Copies what the serial solve sent into `sent` and takes its entries into the helper's
/// memo: where the helper's own entry has the key, the serial solve's first belief and
/// value replace it. `None` past the helper's memory budget.
fn receive(ctx: &mut Ctx<'_>, board: &Board, sent: &mut Posted) -> Option<()> {
    let nt = ctx.env.tables.num_objectives();
    {
        let mut posted = board.lock();
        let p = &mut *posted;
        for (from, to, node_from, node_to) in [
            (&mut p.node_belief, &mut sent.node_belief, &mut p.node, &mut sent.node),
            (&mut p.upper_belief, &mut sent.upper_belief, &mut p.upper, &mut sent.upper),
        ] {
            if let Some(s) = node_from.take() {
                *node_to = Some(s);
                to.clear();
                to.extend_from_slice(from);
            }
        }
        for (from, to) in [(&mut p.beliefs, &mut sent.beliefs), (&mut p.values, &mut sent.values)] {
            to.clear();
            to.extend_from_slice(from);
            from.clear();
        }
        sent.places.clear();
        sent.places.extend_from_slice(&p.places);
        p.places.clear();
    }
    let mut journal = ctx.journal.take()?;
    for (i, &(t, s)) in sent.places.iter().enumerate() {
        let (b, v) = (&sent.beliefs[i * nt..(i + 1) * nt], &sent.values[i * nt..(i + 1) * nt]);
        match ctx.values.find(t, s, b) {
            Some(e) => {
                if journal.own[e] {
                    ctx.values.overwrite(e, b, v);
                    journal.own[e] = false;
                }
            }
            None => {
                ctx.memory.add(ValueMemo::entry_bytes(nt)).ok()?;
                ctx.values.insert(t, s, b, v).ok()?;
                journal.given();
            }
        }
    }
    ctx.journal = Some(journal);
    Some(())
}

/// The nodes of turn `t + 1` that the first evaluation of `Q` of every start of every
/// robot action at `(t, s, b)` reads, once per key (the first belief of each), in the
/// serial solve's order, without those in the helper's memo; at most `room` of them.
fn missing(env: &Env<'_>, ctx: &mut Ctx<'_>, t: usize, s: usize, b: &[f64], room: usize) -> Vec<Place> {
    let mut nodes: Vec<Place> = Vec::new();
    // The keys listed so far, in a memo of their own (no values).
    let mut listed = ValueMemo::new(b.len());
    let none = vec![0.0; b.len()];
    first_reads(env, t, s, b, |sn, post| {
        if nodes.len() < room
            && ctx.values.find(t + 1, sn, post).is_none()
            && listed.find(t + 1, sn, post).is_none()
            && listed.insert(t + 1, sn, post, &none).is_ok()
        {
            nodes.push((sn, post.to_vec()));
        }
    });
    nodes
}

/// The helper's record of its memo: per entry, whether it made it itself (or had it from
/// the serial solve) and its counts and closed-form reads; and, for the node being solved,
/// the entries of its own from before that the node read.
#[derive(Default)]
pub(super) struct Journal {
    own: Vec<bool>,
    counts: Vec<(Counts, u64)>,
    /// The first entry of the node being solved.
    start: usize,
    read: Vec<u32>,
}

impl Journal {
    /// Notes a read of entry `e`.
    pub(super) fn read(&mut self, e: usize) {
        if e < self.start && self.own[e] {
            self.read.push(e as u32);
        }
    }

    /// Notes an entry the helper stored.
    pub(super) fn made(&mut self, counts: (Counts, u64)) {
        self.own.push(true);
        self.counts.push(counts);
    }

    /// Notes an entry the helper had from the serial solve (or, in the centre rule's second
    /// worker, from the shared memo).
    pub(super) fn given(&mut self) {
        self.own.push(false);
        self.counts.push(((0, 0, 0), 0));
    }

    /// What solving entry `e` counted, if this memo's owner solved it (not if it had it
    /// from elsewhere).
    pub(super) fn own(&self, e: usize) -> Option<(Counts, u64)> {
        self.own.get(e).copied().unwrap_or(false).then(|| self.counts[e])
    }
}

/// Entry `e` of the helper's memo, as made.
fn made(ctx: &Ctx<'_>, journal: &Journal, e: usize) -> Made {
    let (turn, state) = ctx.values.place(e);
    let (counts, evaluations) = journal.counts[e];
    Made {
        turn,
        state,
        belief: ctx.values.belief(e).to_vec(),
        value: ctx.values.value(e).to_vec(),
        counts,
        evaluations,
    }
}

/// Calls `f(s', b')` for the beliefs of turn `t + 1` that the first evaluation of `Q` of
/// every start of every robot action at `(t, s, b)` reads, in the serial solve's order
/// (the posterior of each human action under the start's policy, as `StageRun` computes
/// it, at each next state that is not terminal). Starts that fail are the serial solve's
/// to report: the calls stop there.
fn first_reads(env: &Env<'_>, t: usize, s: usize, b: &[f64], mut f: impl FnMut(usize, &[f64])) {
    let tables = env.tables;
    let nh = tables.nh(s);
    let point = env.point(t, s, b);
    let literal_model = env.kind == crate::human::HumanKind::Literal;
    let (mut post, mut pool) = (vec![0.0; b.len()], crate::pedagogic::Pool::default());
    for r in 0..tables.nr(s) {
        let stage = point.stage(r, b);
        let visit = |pi: &[f64]| {
            for h in 0..nh {
                belief::transition_into(b, |k| pi[k * nh + h], &mut post);
                for &sn in tables.trans(s, r, h).0 {
                    if !tables.terminal_at(sn.index()) {
                        f(sn.index(), &post);
                    }
                }
            }
        };
        if for_each_start(env.backup, &stage, literal_model, &mut pool, visit).is_err() {
            return;
        }
    }
}
