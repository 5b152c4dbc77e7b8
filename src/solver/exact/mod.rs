//! The exact finite-horizon solver: backward induction over reachable beliefs.
//!
//! `solution` is what a solve returns.

mod memo;
mod solution;

pub use solution::{Child, Node, Stats, TreeSolution};

use std::sync::Arc;
use std::time::Instant;

use nalgebra::DVector;

use super::last::{Counts, LastTurn};
use super::{NodeBackup, NodeRun, Observer, Point, Run, Solver, Termination};
use crate::belief::{self, Belief};
use crate::error::{Error, Result, unsupported};
use crate::game::{CirlGame, Compiled, CompiledGame, HumanActionId, NodeId, RobotActionId, StateId, Tables};
use crate::human::{HumanKind, HumanModel, LiteralHuman};
use crate::limits::{Limits, Meter, SharedMeter, bytes};
use crate::pedagogic::{Backup, Enumeration, Equilibria, EquilibriumOptions, Pool};
use memo::{Key, Memo, ValueMemo};

/// Exact finite-horizon solver: backward induction over the beliefs reachable from
/// `(s0, b0)`, memoised on `(t, s, b rounded to 1e-10)`. Its solution concept is the
/// subgame-perfect equilibrium ([`super::Concept::Equilibrium`]).
///
/// The last turn is solved in closed form: there `Q(π) = r`, so each robot action's
/// fixed point does not depend on the belief, and `V(s, b) = v_{a_R*(b)}` is read from
/// |A_R| vectors per state. The memo keeps one value vector per belief; the full nodes
/// (policy, Q, children) of the reachable tree are built when solving ends
/// ([`NodeStorage`]; `docs/semantics.md`).
///
/// At every node it backs up each robot action with the human model (the pedagogic
/// fixed point of eq. 4, found and selected as [`equilibrium`](Self::equilibrium) says,
/// or the literal policy), picks `a_R*` by eq. 3 with the first-action tie rule, and records the
/// belief, the human policy, Q and the value per θ. `V_t = 0` at the horizon and in
/// terminal states.
///
/// # Errors
/// [`Error::MissingHorizon`] if the game has no horizon; the literal human's errors
/// ([`LiteralHuman::new`]); a choice rule whose output is not a distribution;
/// [`Error::NotConverged`] under strict fixed-point options; [`Error::BudgetExceeded`]
/// when the belief tree passes the game's memory budget or its evaluations of `Q(π)` pass
/// the work budget ([`crate::limits`]: one per fixed-point iteration of every memo entry,
/// robot action and start, counted as it is done, so the solve stops within one of the
/// limit); [`Error::NonFinite`] if a node's value overflows.
/// The solver does not recurse: any horizon runs on a small stack.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
/// assert!((cirl.expected_value() - 0.9727).abs() < 5e-5); // Table 1 of the paper
/// let irl = ExactSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default())?;
/// assert!((irl.expected_value() - 0.7083).abs() < 5e-5);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSolver {
    human: HumanModel,
    equilibrium: EquilibriumOptions,
    storage: NodeStorage,
    memo_belief: MemoBelief,
}

impl ExactSolver {
    /// The solver for this human, with the default [`EquilibriumOptions`].
    pub fn new(human: HumanModel) -> Self {
        let (storage, memo_belief) = (NodeStorage::Reachable, MemoBelief::First);
        Self { human, equilibrium: EquilibriumOptions::default(), storage, memo_belief }
    }

    /// The human model.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }

    super::equilibrium_builders!();
}

/// Progress is reported every this many new nodes.
const PROGRESS_NODES: usize = 4096;

/// Which nodes a [`TreeSolution`] keeps.
///
/// The solve itself stores only a value vector per belief it visits (a compact memo
/// entry), and no entry at all at the last turn, whose values it reads in closed form
/// (`docs/performance.md`). Full nodes (belief, human policy, Q, robot values, children)
/// are built when the solve ends, from those values: the same numbers as a node solved
/// in place.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::NodeStorage;
/// let game = CompiledGame::new(&ChefWorld::paper())?;
/// let human = HumanModel::pedagogic(Boltzmann::new(5.0)?);
/// let lean = ExactSolver::new(human.clone()).solve(&game, Run::default())?;
/// let all = ExactSolver::new(human).with_storage(NodeStorage::All).solve(&game, Run::default())?;
/// assert_eq!(lean.values(), all.values());
/// assert_eq!(lean.nodes().len(), lean.reachable().len());
/// assert!(all.nodes().len() > lean.nodes().len());
/// assert_eq!(all.reachable().len(), lean.reachable().len());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum NodeStorage {
    /// The nodes reachable from the root through every human action, on or off path, and
    /// every next state ([`TreeSolution::reachable`]).
    #[default]
    Reachable,
    /// Also a node for every other belief the solve visited while it iterated fixed
    /// points, at every turn (the last turn's included), for analysis. It costs the
    /// memory the lean storage saves.
    All,
}

/// The belief at which the exact solver computes the value of a memo entry, that is, of
/// every belief of one turn and state that rounds to the same key `round(b / 1e-10)`
/// ([`crate::tol::MEMO_ROUNDING`]).
///
/// The two rules differ by less than the rounding: a value `V(s, b)` is continuous in `b`
/// for a Boltzmann human, and the cell is 1e-10 wide. On seed ChefWorld at horizon 10 the
/// root values agree to the 16 digits printed. They are not equal bit for bit in general.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::MemoBelief;
/// let game = CompiledGame::new(&ChefWorld::paper().with_horizon(6)?)?;
/// let human = HumanModel::pedagogic(Boltzmann::new(5.0)?);
/// let first = ExactSolver::new(human.clone()).solve(&game, Run::default())?;
/// let centre = ExactSolver::new(human).with_memo_belief(MemoBelief::Centre).solve(&game, Run::default())?;
/// for (a, b) in first.values().iter().zip(centre.values().iter()) {
///     assert!((a - b).abs() < 1e-9);
/// }
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum MemoBelief {
    /// The first belief that reached the key in the solve's depth-first order (the rule of
    /// 0.1 and the default). The value of a key then depends on which path reached it
    /// first.
    #[default]
    First,
    /// The centre of the key's cell: the rounded entries `k_i`, each moved by an equal share
    /// of the grid units they lack, `(1e10 − Σ k_i)`, so that they sum to one (the share goes
    /// to every entry when the rounding lost units, to the positive entries only when it
    /// gained some, so that none is negative). Each share is under half a unit, so the centre
    /// rounds to the same key. The value of a key is then a function of the key alone, not of
    /// the order in which the solve reaches it.
    Centre,
}

impl ExactSolver {
    /// The belief each memo entry's value is computed at (default [`MemoBelief::First`]):
    /// `V(t, s, b)` for every `b` of one key `round(b / 1e-10)` is the value computed at the
    /// first such `b` the solve reached, or at the key's cell centre (the formula is on
    /// [`MemoBelief::Centre`]). The values of the two differ by less than the rounding
    /// moves them (1e-9 on every test game), and the solves store somewhat different
    /// entries ([`Stats::memo_nodes_by_turn`]). The setting has no errors of its own; the solve's are those of
    /// [`solve`](crate::solver::Solver::solve).
    pub fn with_memo_belief(self, rule: MemoBelief) -> Self {
        Self { memo_belief: rule, ..self }
    }

    /// The belief each memo entry's value is computed at
    /// ([`with_memo_belief`](Self::with_memo_belief)).
    pub fn memo_belief(&self) -> MemoBelief {
        self.memo_belief
    }

    /// Which nodes the solution keeps (default [`NodeStorage::Reachable`]); values and
    /// the reachable tree do not depend on it.
    pub fn with_storage(self, storage: NodeStorage) -> Self {
        Self { storage, ..self }
    }

    /// Which nodes the solution keeps.
    pub fn storage(&self) -> NodeStorage {
        self.storage
    }
}

impl Solver for ExactSolver {
    type Output = TreeSolution;

    fn solve<M: Compiled + ?Sized>(&self, game: &M, mut run: Run<'_>) -> Result<TreeSolution> {
        let (tables, limits) = (game.tables(), run.limits_for(game));
        // A request past the work budget even on the fewest nodes it must visit is refused
        // before the first node.
        if let Some(horizon) = tables.horizon() {
            let bound = crate::solver::bound::tree_work(tables, horizon, limits.work() as f64);
            limits.check_work("evaluations of Q(π) (exact solver), at least (a bound from the horizon)", bound)?;
        }
        self.with_ctx(tables, &limits, run.observer(), |ctx| ctx.solve(tables, self.storage == NodeStorage::All))
    }
}

impl ExactSolver {
    /// Runs `f` on a fresh solve context for `tables`.
    fn with_ctx<R>(
        &self,
        tables: &Arc<Tables>,
        limits: &Limits,
        observer: &mut dyn Observer,
        f: impl FnOnce(&mut Ctx<'_>) -> Result<R>,
    ) -> Result<R> {
        let horizon = tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })?;
        let literal = super::literal_for(tables, &self.human, &self.equilibrium, limits)?;
        let backup = Backup::new(Arc::clone(self.human.rule()), self.equilibrium, tables.discount())?;
        let env = Env { tables, literal: literal.as_ref(), backup: &backup, kind: self.human.kind(), horizon };
        let mut ctx = Ctx::new(env, limits, self.storage == NodeStorage::All, observer);
        ctx.centre = self.memo_belief == MemoBelief::Centre;
        f(&mut ctx)
    }

    /// The equilibria of eq. 4 at the node `(turn, state, belief)`, one [`Equilibria`] per
    /// robot action in the game's order ([`crate::pedagogic::equilibria`] with this solver's rule
    /// and fixed-point options).
    ///
    /// The continuation is this solver's: the values of the next turn's nodes, solved
    /// with the model's own selection ([`Selection`](crate::pedagogic::Selection)), so
    /// the enumeration varies the human's policy at this node only (what a one-shot
    /// deviation of the convention at this node is worth). The root is
    /// `(0, initial state, prior)`: [`root_equilibria`](Self::root_equilibria).
    ///
    /// # Errors
    /// [`Error::Unsupported`] for the literal human (no fixed point);
    /// [`Error::MissingHorizon`]; [`Error::LengthMismatch`] or a distribution error for the
    /// belief; [`Error::IdOutOfRange`] for the state; [`Error::Unsupported`] at a terminal
    /// state or a turn at or past the horizon; the solve's errors and budgets
    /// ([`ExactSolver`]), with every start's evaluations of `Q(π)` counted on the work
    /// budget as they are done.
    ///
    /// # Example
    /// The paper's §4 button game ([`Buttons`](crate::domains::Buttons)): the babbling
    /// equilibrium, then the two separating conventions.
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::domains::Buttons;
    /// use cirl::pedagogic::{Enumeration, Signalling};
    /// let game = CompiledGame::new(&Buttons::new(0.0)?)?;
    /// let solver = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?));
    /// let root = solver.root_equilibria(&game, &Enumeration::default())?;
    /// let kinds: Vec<_> = root[0].equilibria.iter().map(|e| e.signalling).collect();
    /// assert_eq!(kinds, [Signalling::Pooling, Signalling::Separating, Signalling::Separating]);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn equilibria_at<G: CirlGame>(
        &self,
        game: &CompiledGame<G>,
        turn: usize,
        state: StateId,
        belief: &Belief,
        enumeration: &Enumeration,
    ) -> Result<Vec<Equilibria>> {
        if self.human.kind() == HumanKind::Literal {
            let reason = "her policy is fixed (π_lit), not a fixed point of eq. 4";
            return Err(unsupported("equilibria of the literal human", reason));
        }
        let tables = game.tables();
        tables.check_point("equilibria node", turn, state, belief.as_slice(), tables.horizon())?;
        let limits = game.limits();
        self.with_ctx(tables, limits, &mut (), |ctx| {
            ctx.equilibria(turn, state.index(), belief.as_slice(), enumeration)
        })
    }

    /// [`equilibria_at`](Self::equilibria_at) the root: turn 0, the initial state, the
    /// prior.
    ///
    /// # Errors
    /// As [`equilibria_at`](Self::equilibria_at).
    pub fn root_equilibria<G: CirlGame>(
        &self,
        game: &CompiledGame<G>,
        enumeration: &Enumeration,
    ) -> Result<Vec<Equilibria>> {
        let t = game.tables();
        self.equilibria_at(game, 0, t.initial_state(), t.prior(), enumeration)
    }
}

impl Ctx<'_> {
    /// The whole solve: the values from the root, then the nodes.
    fn solve(&mut self, shared: &Arc<Tables>, keep_all: bool) -> Result<TreeSolution> {
        let (tables, horizon) = (self.env.tables, self.env.horizon);
        let nt = tables.num_objectives();
        let ctx = self;
        let s0 = tables.initial_state();
        let (nodes, memo, root) = if tables.terminal_at(s0.index()) {
            (Vec::new(), Memo::default(), None)
        } else {
            let b0 = tables.prior().as_slice();
            ctx.solve_values(0, s0.index(), b0)?;
            let (nodes, memo) = ctx.build(s0.index(), b0, keep_all)?;
            (nodes, memo, Some(NodeId::new(0)))
        };
        let values = root.map_or_else(|| DVector::zeros(nt), |r| nodes[r.index()].value.clone());
        ctx.add_counts(ctx.last.counts);
        let stats = &mut ctx.stats;
        stats.nodes = nodes.len();
        stats.nonconverged_nodes = nodes.iter().filter(|n| n.nonconverged > 0).count();
        stats.closed_form_evaluations = ctx.last.evaluations;
        let mut by_turn = ctx.values.by_turn().to_vec();
        by_turn.resize(horizon, 0);
        if let Some(seen) = &ctx.seen_last {
            by_turn[horizon - 1] += seen.len();
        }
        stats.memo_nodes_by_turn = by_turn;
        let done = nodes.len() as u64;
        super::report(ctx.observer, &super::progress("exact", "nodes", done, Some(done), ctx.start))?;
        let stats = std::mem::take(&mut ctx.stats);
        let termination = Termination::backward(horizon, stats.fixed_point_runs, stats.nonconverged_runs);
        Ok(TreeSolution { tables: Arc::clone(shared), nodes, memo, root, values, horizon, stats, termination })
    }

    /// The enumeration at `(t, s, b)` for every robot action, with the solver's values as
    /// the continuation (solved on demand).
    fn equilibria(&mut self, t: usize, s: usize, b: &[f64], enumeration: &Enumeration) -> Result<Vec<Equilibria>> {
        let env = self.env;
        let mut out = Vec::with_capacity(env.tables.nr(s));
        for r in 0..env.tables.nr(s) {
            let point = env.point(t, s, b);
            let stage = point.stage(r, b);
            // The enumeration's evaluations of Q(π), counted as they run and added to the
            // solver's meter at the next call of the continuation (every evaluation makes
            // one) and at the end: the budget holds to within one evaluation.
            let pending = std::cell::Cell::new(0u64);
            let mut count = |n: u64| -> Result<()> {
                pending.set(pending.get().saturating_add(n));
                Ok(())
            };
            let mut cont = |h: HumanActionId, post: &[f64], out: &mut [f64]| -> Result<()> {
                self.work.add(pending.take())?;
                loop {
                    let mut missing = None;
                    let Self { values, last, seen_last, work, .. } = &mut *self;
                    let key = (t, s, r, h.index());
                    let done = continuation(&env, values, last, seen_last, work, &mut missing, key, post, out)?;
                    if done {
                        return Ok(());
                    }
                    let m = missing.ok_or_else(crate::pedagogic::stalled)?;
                    self.solve_values(m.t, m.s, &m.b)?;
                }
            };
            let found = crate::pedagogic::equilibria_counted(env.backup, &stage, &mut cont, enumeration, &mut count)?;
            self.work.add(pending.take())?;
            out.push(found);
        }
        Ok(out)
    }
}

/// What every backup of a solve shares.
#[derive(Clone, Copy)]
struct Env<'a> {
    tables: &'a Tables,
    literal: Option<&'a LiteralHuman>,
    backup: &'a Backup,
    kind: HumanKind,
    horizon: usize,
}

impl<'a> Env<'a> {
    fn point<'b>(&self, t: usize, s: usize, b: &'b [f64]) -> Point<'b>
    where
        'a: 'b,
    {
        Point { tables: self.tables, backup: self.backup, kind: self.kind, literal: self.literal, t, s, b }
    }
}

impl<'a> Ctx<'a> {
    /// A fresh context: an empty memo, no last-turn stage run yet.
    fn new(env: Env<'a>, limits: &Limits, keep_all: bool, observer: &'a mut dyn Observer) -> Self {
        let tables = env.tables;
        let (ns, nt) = (tables.num_states(), tables.num_objectives());
        Ctx {
            env,
            values: ValueMemo::new(nt),
            last: LastTurn::new(ns),
            seen_last: keep_all.then(|| ValueMemo::new(nt)),
            stats: Stats::default(),
            memory: limits.memory_meter("bytes of the belief tree (exact solver nodes)"),
            work: SharedMeter::work(limits, "evaluations of Q(π) (exact solver)"),
            observer,
            start: Instant::now(),
            pool: Pool::default(),
            centre: false,
        }
    }
}

struct Ctx<'a> {
    env: Env<'a>,
    /// The value of every belief solved before the last turn.
    values: ValueMemo,
    /// The last turn in closed form.
    last: LastTurn,
    /// Under [`NodeStorage::All`], the last-turn beliefs visited (with their values).
    seen_last: Option<ValueMemo>,
    stats: Stats,
    memory: Meter,
    /// The work meter, shared by a node's run and the continuation it calls.
    work: SharedMeter,
    observer: &'a mut dyn Observer,
    start: Instant,
    /// Spare vectors of the fixed-point runs.
    pool: Pool,
    /// Whether values are computed at the centre of their memo cell
    /// ([`MemoBelief::Centre`]).
    centre: bool,
}

/// A node `(t, s, b)` whose backup is in progress: it waits for the value of a node of
/// the next turn, which is on the stack above it.
struct Frame {
    t: usize,
    s: usize,
    b: Vec<f64>,
    run: NodeRun,
    /// The bytes of the frame's own work, given back when it is done.
    bytes: u64,
}

/// A node of the next turn whose value a backup needs and the memo does not have.
struct Missing {
    t: usize,
    s: usize,
    b: Vec<f64>,
}

/// Writes `out[θ] = Σ_s' T(s' | s, a_H, a_R)·V_{t+1}(s', b')[θ]` for the backup at
/// `(t, s)`: zero at the horizon and at terminal states, in closed form at the last
/// turn, from the memo before it. `Ok(false)` (with `missing` set) if a value is not
/// solved yet.
#[allow(clippy::too_many_arguments)]
fn continuation(
    env: &Env<'_>,
    values: &mut ValueMemo,
    last: &mut LastTurn,
    seen_last: &mut Option<ValueMemo>,
    work: &SharedMeter,
    missing: &mut Option<Missing>,
    (t, s, r, h): (usize, usize, usize, usize),
    post: &[f64],
    out: &mut [f64],
) -> Result<bool> {
    out.fill(0.0);
    let tables = env.tables;
    if t + 1 >= env.horizon {
        return Ok(true);
    }
    let (next, prob) = tables.trans(s, r, h);
    for (&sn, &p) in next.iter().zip(prob) {
        let sn = sn.index();
        if tables.terminal_at(sn) {
            continue;
        }
        let v: &[f64] = if t + 2 == env.horizon {
            let v = last.value(&env.point(t + 1, sn, post), work)?;
            if let Some(seen) = seen_last.as_mut()
                && seen.find(t + 1, sn, post).is_none()
            {
                seen.insert(t + 1, sn, post, v)?;
            }
            v
        } else {
            match values.find(t + 1, sn, post) {
                Some(e) => values.value(e),
                None => {
                    *missing = Some(Missing { t: t + 1, s: sn, b: post.to_vec() });
                    return Ok(false);
                }
            }
        };
        for (o, v) in out.iter_mut().zip(v) {
            *o += p * v;
        }
    }
    Ok(true)
}

impl Ctx<'_> {
    /// Solves the value of `(t, s, b)` and of every belief its fixed points visit, depth
    /// first with an explicit stack (no recursion: any horizon fits), in the order a
    /// recursion would solve them, so the memo's first beliefs and the values do not
    /// depend on the traversal. Nothing to do at the last turn (closed form) or if the
    /// value is in the memo.
    fn solve_values(&mut self, t: usize, s: usize, b: &[f64]) -> Result<()> {
        if t + 1 >= self.env.horizon || self.values.find(t, s, b).is_some() {
            return Ok(());
        }
        let mut stack = vec![self.frame(t, s, b.to_vec())?];
        while let Some(frame) = stack.last_mut() {
            if let Some(missing) = self.advance(frame)? {
                let child = self.frame(missing.t, missing.s, missing.b)?;
                stack.push(child);
            } else if let Some(done) = stack.pop() {
                self.memory.release(done.bytes);
            }
        }
        Ok(())
    }

    /// A new frame for `(t, s, b)`, counted against the memory budget: its memo entry
    /// for good, its working memory (a fixed point per robot action and the iteration in
    /// progress) until it is done.
    fn frame(&mut self, t: usize, s: usize, mut b: Vec<f64>) -> Result<Frame> {
        let tables = self.env.tables;
        // Under MemoBelief::Centre the value is computed at the centre of b's cell (b itself
        // should b not be a distribution within rounding; the solver's beliefs all are).
        if self.centre {
            memo::centre(&mut b);
        }
        let nt = tables.num_objectives();
        let floats = (tables.nr(s) + 4) * (2 * tables.nh(s) * nt + nt) + 4 * nt;
        let bytes = bytes::<f64>(floats as f64) as u64 + 256;
        self.memory.add(ValueMemo::entry_bytes(nt) + bytes)?;
        Ok(Frame { t, s, b, run: NodeRun::new(tables.nr(s)), bytes })
    }

    /// Runs a frame on: `None` once its value is in the memo, or the next-turn belief it
    /// is waiting for.
    fn advance(&mut self, frame: &mut Frame) -> Result<Option<Missing>> {
        let (t, s) = (frame.t, frame.s);
        let nb = match self.resume(&mut frame.run, t, s, &frame.b)? {
            Ok(nb) => nb,
            Err(missing) => return Ok(Some(missing)),
        };
        self.add_counts(nb.counts);
        check_node(&nb, t, s)?;
        self.store(t, s, &frame.b, nb.fixed_point.value.as_slice())?;
        self.pool.give_fixed_point(nb.fixed_point);
        self.pool.give(nb.robot_values.data.into());
        Ok(None)
    }

    /// Stores a solved value in the memo, with a progress report every
    /// [`PROGRESS_NODES`] entries.
    fn store(&mut self, t: usize, s: usize, b: &[f64], value: &[f64]) -> Result<()> {
        self.values.insert(t, s, b, value)?;
        if self.values.len().is_multiple_of(PROGRESS_NODES) {
            let p = super::progress("exact", "nodes", self.values.len() as u64, None, self.start);
            super::report(self.observer, &p)?;
        }
        Ok(())
    }

    /// Adds a backup's `(runs, iterations, non-converged runs)` to the statistics.
    fn add_counts(&mut self, (runs, iterations, nonconverged): Counts) {
        self.stats.fixed_point_runs += runs;
        self.stats.fixed_point_iterations += iterations;
        self.stats.nonconverged_runs += nonconverged;
    }

    /// The backup at `(t, s, b)` for a full node, solving any value it needs that the
    /// memo does not have (there is none when the solve has run first).
    fn node_backup(&mut self, t: usize, s: usize, b: &[f64]) -> Result<NodeBackup> {
        if t + 1 == self.env.horizon {
            let point = self.env.point(t, s, b);
            return self.last.backup(&point, &self.work);
        }
        let mut run = NodeRun::new(self.env.tables.nr(s));
        loop {
            match self.resume(&mut run, t, s, b)? {
                Ok(nb) => return Ok(nb),
                Err(m) => self.solve_values(m.t, m.s, &m.b)?,
            }
        }
    }

    /// Resumes `run`, the backup at `(t, s, b)`, against the memo and the closed-form last
    /// turn: its backup once every robot action is done (its `Q` evaluations counted on
    /// the work budget as they are done: the fixed-point iterations, or one per robot
    /// action for the literal model), or the next-turn belief it waits for.
    fn resume(
        &mut self,
        run: &mut NodeRun,
        t: usize,
        s: usize,
        b: &[f64],
    ) -> Result<std::result::Result<NodeBackup, Missing>> {
        let seen_before = self.seen_last.as_ref().map_or(0, ValueMemo::len);
        let reads_before = self.last.evaluations;
        let Self { env, values, last, seen_last, work, pool, .. } = self;
        let mut missing = None;
        let point = env.point(t, s, b);
        let mut cont = |r: usize, h: usize, post: &[f64], out: &mut [f64]| {
            continuation(env, values, last, seen_last, work, &mut missing, (t, s, r, h), post, out)
        };
        let done = run.resume(&point, pool, &mut cont, &mut |n| work.add(n))?;
        // Last-turn beliefs recorded under NodeStorage::All count on the memory budget.
        let recorded = self.seen_last.as_ref().map_or(0, ValueMemo::len) - seen_before;
        self.memory.add(recorded as u64 * ValueMemo::entry_bytes(self.env.tables.num_objectives()))?;
        match done {
            Some(nb) => {
                if t + 2 == self.env.horizon {
                    // Before the last turn every read is in closed form, and the backup ran
                    // in this one call (nothing is pending there): its count is the reads
                    // made, with those that repeated stages and rows skipped.
                    self.last.evaluations = reads_before + nb.successor_reads;
                }
                Ok(Ok(nb))
            }
            None => missing.map(Err).ok_or_else(crate::pedagogic::stalled),
        }
    }

    /// The belief a node of `(t, s)` reached by `b` is built at: the memo's first belief
    /// of its key (the one its value was computed at), or `b` itself at the last turn.
    fn node_belief(&mut self, t: usize, s: usize, b: &[f64]) -> Result<Vec<f64>> {
        if t + 1 >= self.env.horizon {
            if let Some(seen) = self.seen_last.as_mut() {
                // Under NodeStorage::All every kept last-turn node is a recorded belief
                // (the root of a one-turn game is the one no backup visits).
                if let Some(e) = seen.find(t, s, b) {
                    return Ok(seen.belief(e).to_vec());
                }
                let value = self.last.value(&self.env.point(t, s, b), &self.work)?;
                seen.insert(t, s, b, value)?;
            }
            return Ok(b.to_vec());
        }
        self.solve_values(t, s, b)?;
        let e = self.values.find(t, s, b).ok_or_else(crate::pedagogic::stalled)?;
        Ok(self.values.belief(e).to_vec())
    }

    /// Builds the full nodes from the solved values: breadth first from the root
    /// `(0, s0, b0)`, which is node 0, through every human action and next state, and
    /// under [`NodeStorage::All`] then every other belief the solve visited.
    fn build(&mut self, s0: usize, b0: &[f64], keep_all: bool) -> Result<(Vec<Node>, Memo)> {
        let tables = self.env.tables;
        let mut memo = Memo::default();
        let mut pending: Vec<(usize, usize, Vec<f64>)> = vec![(0, s0, self.node_belief(0, s0, b0)?)];
        memo.insert(Key::new(0, s0, &pending[0].2), NodeId::new(0));
        let mut nodes = Vec::new();
        // Under NodeStorage::All: the memo entries, then the last-turn beliefs, not yet built.
        let (mut extra_values, mut extra_last) = (0, 0);
        loop {
            if nodes.len() == pending.len() {
                if !keep_all {
                    break;
                }
                let next = if extra_values < self.values.len() {
                    extra_values += 1;
                    let e = extra_values - 1;
                    let (t, s) = self.values.place(e);
                    Some((t, s, self.values.belief(e).to_vec()))
                } else if let Some(seen) = self.seen_last.as_ref().filter(|seen| extra_last < seen.len()) {
                    extra_last += 1;
                    let e = extra_last - 1;
                    let (t, s) = seen.place(e);
                    Some((t, s, seen.belief(e).to_vec()))
                } else {
                    None
                };
                let Some((t, s, b)) = next else { break };
                if let std::collections::hash_map::Entry::Vacant(v) = memo.entry(Key::new(t, s, &b)) {
                    v.insert(NodeId::new(pending.len()));
                    pending.push((t, s, b));
                }
                continue;
            }
            // Each pending node is built once: its belief moves into the node.
            let (t, s, b) = {
                let p = &mut pending[nodes.len()];
                (p.0, p.1, std::mem::take(&mut p.2))
            };
            self.memory.add(node_bytes(tables, s))?;
            let nb = self.node_backup(t, s, &b)?;
            let pi = crate::human::table(nb.fixed_point.policy.as_slice(), tables.nh(s));
            let mut post = vec![0.0; tables.num_objectives()];
            // One child per (human action, next state), allocated once at its size.
            let mut children =
                Vec::with_capacity((0..tables.nh(s)).map(|h| tables.trans(s, nb.robot_action, h).0.len()).sum());
            for h in 0..tables.nh(s) {
                let on_path = belief::transition_into(&b, |k| pi[(h, k)], &mut post);
                let (next, prob) = tables.trans(s, nb.robot_action, h);
                for (&sn, &p) in next.iter().zip(prob) {
                    let node = if t + 1 < self.env.horizon && !tables.terminal_at(sn.index()) {
                        let key = Key::new(t + 1, sn.index(), &post);
                        Some(match memo.get(&key) {
                            Some(&id) => id,
                            None => {
                                let id = NodeId::new(pending.len());
                                memo.insert(key, id);
                                let belief = self.node_belief(t + 1, sn.index(), &post)?;
                                pending.push((t + 1, sn.index(), belief));
                                id
                            }
                        })
                    } else {
                        None
                    };
                    children.push(Child {
                        human_action: HumanActionId::new(h),
                        on_path,
                        next_state: sn,
                        probability: p,
                        node,
                    });
                }
            }
            check_node(&nb, t, s)?;
            let fp = nb.fixed_point;
            nodes.push(Node {
                turn: t,
                state: StateId::new(s),
                belief: Belief::trusted(DVector::from_vec(b)),
                robot_action: RobotActionId::new(nb.robot_action),
                robot_values: nb.robot_values,
                human_policy: fp.policy,
                q: fp.q,
                value: fp.value,
                start: (self.env.kind == HumanKind::Pedagogic).then_some(fp.start),
                nonconverged: nb.counts.2,
                children,
            });
        }
        Ok((nodes, memo))
    }
}

/// [`Error::NonFinite`] unless a node's values and its robot actions' values are finite.
fn check_node(nb: &NodeBackup, t: usize, s: usize) -> Result<()> {
    let values = nb.fixed_point.value.iter().chain(nb.robot_values.iter()).copied();
    crate::error::check_finite("a node value of the exact solver", values, || format!("turn {t}, state {s}"))
}

/// The estimated bytes of one node at state `s`: its belief, policy, Q and values, its
/// children, its memo entry, and the frame while it is solved.
fn node_bytes(tables: &Tables, s: usize) -> u64 {
    let (nh, nr, nt) = (tables.nh(s) as f64, tables.nr(s) as f64, tables.num_objectives() as f64);
    let children: f64 = (0..tables.nr(s))
        .map(|r| (0..tables.nh(s)).map(|h| tables.trans(s, r, h).0.len()).sum::<usize>() as f64)
        .fold(0.0, f64::max);
    let floats = nt * 3.0 + 2.0 * nh * nt + nr + 6.0 * nh * nt;
    let total = bytes::<Node>(1.0) + bytes::<f64>(floats) + bytes::<Child>(children) + bytes::<i64>(nt) + 96.0;
    total as u64
}

#[cfg(test)]
mod tests;
