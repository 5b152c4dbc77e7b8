//! The pedagogic fixed-point backup (eq. 4) and equilibrium selection.
//!
//! At a node (turn t, state s, belief b) and for one robot action `a_R`, the human's
//! policy for every θ is a fixed point `π = rule(Q(π))` with
//!
//! `Q(π)[a_H][θ] = r(s, a_H, a_R; θ) + γ·C(a_H, f_b(b, π(a_H | ·)))[θ]`,
//!
//! where `C(a_H, b')[θ] = Σ_s' T(s' | s, a_H, a_R)·V_{t+1}(s', b')[θ]` is the continuation
//! the caller supplies (a solver recursing into the next turn, or interpolating a grid),
//! `f_b` is the belief transition of eq. 2 with the off-path rule
//! ([`crate::belief::Belief::update_or_keep`]) and `rule` the human's
//! [`ChoiceRule`] (the soft-max of eq. 1 for a Boltzmann human).
//! The iteration `π ← rule(Q(π))` stops when `max |Δπ| <` the tolerance
//! ([`tol::FIXED_POINT`] by default), after at most [`tol::FIXED_POINT_MAX_ITER`]
//! evaluations of `Q`; a run that did not converge is counted and reported, or is an error
//! under [`FixedPointOptions::strict`].
//!
//! The fixed point is not unique (paper §4). [`Selection`] chooses among the fixed points
//! reached from the literal policy and from the uniform policy.
//!
//! Every policy and Q block here is an `|A_H| × |Θ|` table in column-major order: entry
//! `θ·|A_H| + a_H`, column θ the policy of θ (see [`crate::human`]).

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, DVectorView};

use crate::belief;
use crate::error::{Error, Result, check_len, unsupported};
use crate::game::{HumanActionId, ObjectiveId, StateId};
use crate::human::rules::{self, ChoiceContext, ChoiceRule};
use crate::limits::{Work, uncounted};
use crate::{prob, tol};

mod equilibria;
mod options;

pub(crate) use equilibria::equilibria_counted;
use equilibria::start_policy_in;
pub use equilibria::{Enumeration, Equilibria, Equilibrium, MAX_STARTS, Signalling, equilibria, start_policy};
pub use options::{EquilibriumOptions, FixedPointOptions, Selection, Start};

/// The continuation of a stage: `continuation(a_H, b', out)` writes
/// `out[θ] = Σ_s' T(s' | s, a_H, a_R)·V_{t+1}(s', b')[θ]`, or fails (a deeper node's error).
pub type Continuation<'a> = dyn FnMut(HumanActionId, &[f64], &mut [f64]) -> Result<()> + 'a;

/// One stage of eq. 4: the state, the belief, the immediate rewards and the literal start.
#[derive(Debug, Clone, Copy)]
pub struct Stage<'a> {
    /// The state `s` (passed to the choice rule).
    pub state: StateId,
    /// `b(θ)`, length |Θ|.
    pub belief: &'a [f64],
    /// `r(s, a_H, a_R; θ)`, an `|A_H| × |Θ|` table in column-major order (entry
    /// `θ·|A_H| + a_H`).
    pub reward: &'a [f64],
    /// The literal human's policy, laid out as `reward`; needed unless the selection is
    /// [`Selection::UniformStart`].
    pub literal: Option<&'a [f64]>,
}

impl<'a> Stage<'a> {
    /// The literal policy, which a start from it needs ([`Error::EmptySet`] without it).
    #[inline]
    pub(crate) fn literal_policy(&self) -> Result<&'a [f64]> {
        self.literal.ok_or(Error::EmptySet { what: "literal policy", context: None })
    }
}

/// The selected fixed point of one stage.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct FixedPoint {
    /// `π(a_H | θ)`, `|A_H| × |Θ|`.
    pub policy: DMatrix<f64>,
    /// `Q(π)(a_H; θ)`, `|A_H| × |Θ|`; consistent with `policy`.
    pub q: DMatrix<f64>,
    /// `V(θ) = Σ_aH π(a_H | θ)·Q(a_H; θ)`.
    pub value: DVector<f64>,
    /// `Σ_θ b(θ)·V(θ)`, the robot's objective of eq. 3 for this `a_R`.
    pub expected: f64,
    /// Where the selected fixed point was reached from.
    pub start: Start,
    /// Starts iterated (1, or 2 for [`Selection::PayoffDominant`] unless the literal
    /// policy is the uniform one).
    pub runs: usize,
    /// Evaluations of `Q(π)` over every start tried.
    pub iterations: usize,
    /// Starts tried that did not converge (0, 1 or 2).
    pub nonconverged: usize,
    /// The last `max |rule(Q(π)) − π|` of the selected run (below the tolerance if it
    /// converged; 0 for the literal model, which does not iterate).
    pub residual: f64,
}

/// The pedagogic backup of eq. 4 for one (node, robot action), with equilibrium selection.
///
/// # Example
/// The paper's §4 example as one stage: the human presses blue (0) or red (1); the robot
/// then fetches the object it believes she wants. The continuation is the value of that
/// fetch, `b'(θ)` for the objective θ (fetch the more likely colour, split on a tie).
/// From the literal start (the uniform policy here, since no press earns a reward),
/// the fixed point has no information; from a slightly informative start both
/// conventions are reachable, which is why selection matters.
/// ```
/// use std::sync::Arc;
/// use cirl::game::StateId;
/// use cirl::human::Boltzmann;
/// use cirl::pedagogic::{Backup, EquilibriumOptions, Stage, Start};
///
/// let backup = Backup::new(Arc::new(Boltzmann::new(5.0)?), EquilibriumOptions::default(), 1.0)?;
/// let stage = Stage { state: StateId::new(0), belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&[0.5; 4]) };
/// let mut fetch = |_h, b: &[f64], out: &mut [f64]| {
///     let pick = if b[0] > b[1] { [1.0, 0.0] } else if b[1] > b[0] { [0.0, 1.0] } else { [0.5, 0.5] };
///     out.copy_from_slice(&pick);
///     Ok(())
/// };
/// let fp = backup.solve(&stage, &mut fetch)?;
/// assert_eq!((fp.nonconverged, fp.start), (0, Start::Literal));
/// assert!((fp.expected - 0.5).abs() < 1e-12); // the babbling equilibrium
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Backup {
    rule: Arc<dyn ChoiceRule>,
    discount: f64,
    selection: Selection,
    options: FixedPointOptions,
    enumeration: Enumeration,
}

impl Backup {
    /// The backup of the pedagogic human of choice rule `rule`, found and selected as
    /// `equilibrium` says, in a game with discount γ.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `discount ∉ [0, 1]`.
    pub fn new(rule: Arc<dyn ChoiceRule>, equilibrium: EquilibriumOptions, discount: f64) -> Result<Self> {
        prob::check_discount(discount)?;
        let EquilibriumOptions { selection, fixed_point: options, enumeration } = equilibrium;
        Ok(Self { rule, discount, selection, options, enumeration })
    }

    /// The `i`-th start of this backup's selection at `stage`, or `None` past the last:
    /// see [`StageRun::resume`].
    fn start(&self, i: usize, stage: &Stage<'_>) -> Result<Option<Start>> {
        Ok(match (self.selection, i) {
            (Selection::LiteralStart | Selection::PayoffDominant | Selection::Enumerated, 0) => Some(Start::Literal),
            (Selection::UniformStart, 0) => Some(Start::Uniform),
            (selection @ (Selection::PayoffDominant | Selection::Enumerated), _) => {
                // A literal policy that is exactly uniform is the uniform start already.
                let j = i + usize::from(is_uniform(stage.literal_policy()?, stage.belief.len()));
                let nh = stage.reward.len() / stage.belief.len();
                let conventions = self.enumeration.conventions(nh, stage.belief.len());
                match j {
                    1 => Some(Start::Uniform),
                    _ if selection == Selection::PayoffDominant => None,
                    j if j - 2 < conventions => Some(Start::Convention(j - 2)),
                    j if j - 2 - conventions < self.enumeration.random_starts() => {
                        Some(Start::Random(j - 2 - conventions))
                    }
                    _ => None,
                }
            }
            _ => None,
        })
    }

    /// The selection rule.
    pub fn selection(&self) -> Selection {
        self.selection
    }

    /// The fixed-point options.
    pub fn options(&self) -> &FixedPointOptions {
        &self.options
    }

    /// Solves the stage's fixed point under the selection rule.
    ///
    /// `continuation(a_H, b', out)` must write `out[θ] = Σ_s' T(s' | s, a_H, a_R)·V_{t+1}(s', b')[θ]`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if `reward` (or `literal`) is not `|A_H| × |Θ|` or empty;
    /// [`Error::EmptySet`] if no literal policy is given and the selection needs one;
    /// the belief's and the literal policy's distribution errors; [`Error::NonFiniteValue`]
    /// for a non-finite reward; the continuation's errors; a choice rule whose output is not
    /// a distribution; [`Error::NotConverged`] under [`FixedPointOptions::strict`].
    ///
    /// # Example
    /// ```
    /// use std::sync::Arc;
    /// use cirl::game::StateId;
    /// use cirl::human::Boltzmann;
    /// use cirl::pedagogic::{Backup, EquilibriumOptions, Stage};
    /// // One objective, two actions, no future: the fixed point is softmax(r) at once.
    /// let b = Backup::new(Arc::new(Boltzmann::new(1.0)?), EquilibriumOptions::default(), 1.0)?;
    /// let stage = Stage { state: StateId::new(0), belief: &[1.0], reward: &[0.0, 2f64.ln()], literal: Some(&[0.5, 0.5]) };
    /// let fp = b.solve(&stage, &mut |_, _, out: &mut [f64]| { out.fill(0.0); Ok(()) })?;
    /// assert!((fp.policy[(1, 0)] - 2.0 / 3.0).abs() < 1e-12);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn solve(&self, stage: &Stage<'_>, continuation: &mut Continuation<'_>) -> Result<FixedPoint> {
        self.check_stage(stage)?;
        let fp = self.run(stage, continuation)?;
        self.check_strict(&fp, || stage.state.to_string())?;
        Ok(fp)
    }

    /// The input checks of [`solve`](Self::solve).
    fn check_stage(&self, stage: &Stage<'_>) -> Result<()> {
        let nt = stage.belief.len();
        prob::check_distribution("belief", None, stage.belief)?;
        if stage.reward.is_empty() || !stage.reward.len().is_multiple_of(nt) {
            let (expected, found) = (nt * (stage.reward.len() / nt).max(1), stage.reward.len());
            return Err(Error::LengthMismatch { what: "reward", expected, found });
        }
        prob::check_finite("reward", stage.reward)?;
        let nh = stage.reward.len() / nt;
        match (stage.literal, self.selection) {
            (None, Selection::UniformStart) => Ok(()),
            (None, _) => Err(Error::EmptySet { what: "literal policy", context: None }),
            (Some(lit), _) => {
                check_len("literal policy", stage.reward.len(), lit.len())?;
                for col in lit.chunks(nh) {
                    prob::check_distribution("literal policy", None, col)?;
                }
                Ok(())
            }
        }
    }

    /// [`Error::NotConverged`] for a fixed point with a non-converged run under strict
    /// options; `context` says where.
    pub(crate) fn check_strict(&self, fp: &FixedPoint, context: impl FnOnce() -> String) -> Result<()> {
        self.check_runs(fp.nonconverged, fp.residual, context)
    }

    /// [`check_strict`](Self::check_strict) from the counts: `nonconverged` runs, the last
    /// `residual`.
    pub(crate) fn check_runs(
        &self,
        nonconverged: usize,
        residual: f64,
        context: impl FnOnce() -> String,
    ) -> Result<()> {
        if self.options.strict && nonconverged > 0 {
            let (what, iterations) = ("the pedagogic fixed point (eq. 4)", self.options.max_iterations);
            return Err(Error::NotConverged { what, context: Some(context()), iterations, residual });
        }
        Ok(())
    }

    /// The core of [`solve`](Self::solve) for validated input, with a continuation that
    /// is always ready.
    pub(crate) fn run(&self, stage: &Stage<'_>, continuation: &mut Continuation<'_>) -> Result<FixedPoint> {
        let mut run = StageRun::new(Mode::Select);
        let mut ready = |h: HumanActionId, b: &[f64], out: &mut [f64]| continuation(h, b, out).map(|()| true);
        run.resume(self, stage, &[], &mut Pool::default(), &mut ready, &mut uncounted)?.ok_or_else(stalled)
    }

    /// The rule applied to every column of `q`, written into `out`.
    fn apply_rule(&self, stage: &Stage<'_>, q: &[f64], out: &mut [f64]) -> Result<()> {
        let nh = q.len() / stage.belief.len();
        for (th, (qc, nc)) in q.chunks(nh).zip(out.chunks_mut(nh)).enumerate() {
            rules::apply(&*self.rule, &ChoiceContext::new(ObjectiveId::new(th), stage.state), qc, nc)?;
        }
        Ok(())
    }
}

/// The error of a resumable run that reports pending under a continuation that is always
/// ready. It cannot happen; this is the typed answer if it ever did.
pub(crate) fn stalled() -> Error {
    unsupported("a pedagogic backup", "its continuation stalled; this is a bug of the crate, please report it")
}

/// A continuation that may not be able to answer yet: `Ok(false)` means that the value
/// it needs (a deeper node) is not solved; the run stops there and is resumed later.
pub(crate) type Resumable<'a> = dyn FnMut(HumanActionId, &[f64], &mut [f64]) -> Result<bool> + 'a;

/// What a [`StageRun`] computes.
#[derive(Debug, Clone)]
pub(crate) enum Mode {
    /// The fixed points of eq. 4 with the backup's selection rule.
    Select,
    /// `Q(π)` for a fixed policy (the literal model).
    Evaluate(Vec<f64>),
}

/// Spare vectors for fixed-point runs, so that a solver running many stages reuses their
/// allocations: a run takes its work vectors here, and they come back when the run ends,
/// when its fixed point loses the selection, and when the solver is done with a fixed
/// point ([`give_fixed_point`](Self::give_fixed_point)). Every number is computed as
/// without it. It keeps at most [`POOL_MAX`] vectors of at most [`POOL_VECTOR_MAX`]
/// numbers each (2 MiB), so what it holds beyond the solver's counted memory stays small;
/// a larger stage allocates as it would without a pool.
#[derive(Debug, Default)]
pub(crate) struct Pool {
    spare: Vec<Vec<f64>>,
}

/// The most vectors a [`Pool`] keeps.
const POOL_MAX: usize = 64;

/// The largest capacity, in numbers, of a vector a [`Pool`] keeps (32 KiB).
const POOL_VECTOR_MAX: usize = 4096;

impl Pool {
    /// `len` copies of `fill`.
    pub(crate) fn filled(&mut self, len: usize, fill: f64) -> Vec<f64> {
        let mut v = self.spare.pop().unwrap_or_default();
        v.clear();
        v.resize(len, fill);
        v
    }

    /// A copy of `from`.
    pub(crate) fn copy(&mut self, from: &[f64]) -> Vec<f64> {
        let mut v = self.spare.pop().unwrap_or_default();
        v.clear();
        v.extend_from_slice(from);
        v
    }

    /// Keeps `v` for a later run, unless it holds no allocation, is larger than
    /// [`POOL_VECTOR_MAX`], or the pool is full.
    pub(crate) fn give(&mut self, v: Vec<f64>) {
        if (1..=POOL_VECTOR_MAX).contains(&v.capacity()) && self.spare.len() < POOL_MAX {
            self.spare.push(v);
        }
    }

    /// A copy of `fp` in vectors from the pool.
    pub(crate) fn copy_fixed_point(&mut self, fp: &FixedPoint) -> FixedPoint {
        let (nh, nt) = fp.policy.shape();
        FixedPoint {
            policy: DMatrix::from_vec(nh, nt, self.copy(fp.policy.as_slice())),
            q: DMatrix::from_vec(nh, nt, self.copy(fp.q.as_slice())),
            value: DVector::from_vec(self.copy(fp.value.as_slice())),
            ..*fp
        }
    }

    /// Keeps the vectors of a fixed point the caller is done with.
    pub(crate) fn give_fixed_point(&mut self, fp: FixedPoint) {
        self.give(fp.policy.data.into());
        self.give(fp.q.data.into());
        self.give(fp.value.data.into());
    }
}

/// The fixed point of one stage in progress, resumable at every call of its
/// continuation: the same iterations as a direct solve, in the same order, so the result
/// is bit for bit the same. The exact solver keeps one per pending node on an explicit
/// stack instead of recursing into the next turn.
#[derive(Debug, Clone)]
pub(crate) struct StageRun {
    mode: Mode,
    /// The selected fixed point of the starts run so far.
    best: Option<FixedPoint>,
    /// The index of the next start ([`Backup::start`]).
    next: usize,
    iter: Option<Iteration>,
}

/// One start's iteration `π ← rule(Q(π))` in progress.
#[derive(Debug, Clone)]
struct Iteration {
    start: Start,
    policy: Vec<f64>,
    q: Vec<f64>,
    next: Vec<f64>,
    /// The posterior `f_b(b, π(h | ·))` and the continuation at it, |Θ| numbers each (one
    /// allocation).
    scratch: Vec<f64>,
    /// The evaluation of `Q` in progress (1-based); `max_iterations + 1` is the final
    /// evaluation of a run that did not converge.
    k: usize,
    /// The next human action whose `Q` row is to be computed.
    h: usize,
    delta: f64,
}

impl Iteration {
    /// A run from `policy`, its work vectors taken from `pool`.
    fn new(policy: Vec<f64>, start: Start, nt: usize, pool: &mut Pool) -> Self {
        let n = policy.len();
        let (q, next, scratch) = (pool.filled(n, 0.0), pool.filled(n, 0.0), pool.filled(2 * nt, 0.0));
        Self { start, policy, q, next, scratch, k: 1, h: 0, delta: f64::INFINITY }
    }

    /// Gives the run's vectors back to `pool` (a finished run's policy and Q moved on into
    /// its fixed point).
    #[inline]
    fn recycle(self, pool: &mut Pool) {
        for v in [self.policy, self.q, self.next, self.scratch] {
            pool.give(v);
        }
    }

    /// Computes the rows `h..` of `Q(π)[h][θ] = r[h][θ] + γ·C(h, f_b(b, π(h | ·)))[θ]`;
    /// false if the continuation is pending (the rows before stay computed). A human action
    /// that `repeats` names an earlier one of, with the same likelihood `π(h | θ)` for every
    /// θ bit for bit, takes that one's row: the same posterior, continuation and reward.
    fn q_rows(
        &mut self,
        backup: &Backup,
        stage: &Stage<'_>,
        repeats: &[u32],
        continuation: &mut Resumable<'_>,
    ) -> Result<bool> {
        // Column-major |A_H| × |Θ| blocks: entry θ·|A_H| + a_H (crate::human::table).
        let nt = stage.belief.len();
        let nh = self.policy.len() / nt;
        let (pi, r) = (&self.policy, stage.reward);
        while self.h < nh {
            let h = self.h;
            let first = repeats.get(h).map_or(h, |&f| f as usize);
            if first < h && (0..nt).all(|k| pi[k * nh + h].to_bits() == pi[k * nh + first].to_bits()) {
                for th in 0..nt {
                    self.q[th * nh + h] = self.q[th * nh + first];
                }
                self.h += 1;
                continue;
            }
            let (posterior, cont) = self.scratch.split_at_mut(nt);
            belief::transition_into(stage.belief, |k| pi[k * nh + h], posterior);
            if !continuation(HumanActionId::new(h), posterior, cont)? {
                return Ok(false);
            }
            for (th, c) in cont.iter().enumerate() {
                self.q[th * nh + h] = r[th * nh + h] + backup.discount * c;
            }
            self.h += 1;
        }
        self.h = 0;
        Ok(true)
    }

    /// Runs the iteration on: `Some` fixed point when it has converged or hit the cap,
    /// `None` if the continuation is pending.
    fn resume(
        &mut self,
        backup: &Backup,
        stage: &Stage<'_>,
        repeats: &[u32],
        pool: &mut Pool,
        continuation: &mut Resumable<'_>,
        work: &mut Work<'_>,
    ) -> Result<Option<FixedPoint>> {
        let max = backup.options.max_iterations;
        let damping = backup.options.damping;
        loop {
            if !self.q_rows(backup, stage, repeats, continuation)? {
                return Ok(None);
            }
            // One evaluation of Q(π) done: the run's `iterations` are these.
            work(1)?;
            if self.k > max {
                let (policy, q) = (std::mem::take(&mut self.policy), std::mem::take(&mut self.q));
                return Ok(Some(finish(stage, policy, q, self.start, max + 1, 1, self.delta, pool)));
            }
            backup.apply_rule(stage, &self.q, &mut self.next)?;
            self.delta = self.policy.iter().zip(&self.next).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if self.delta < backup.options.tolerance {
                // (policy, q) is a consistent pair, with rule(q) within tolerance of policy.
                let (policy, q) = (std::mem::take(&mut self.policy), std::mem::take(&mut self.q));
                return Ok(Some(finish(stage, policy, q, self.start, self.k, 0, self.delta, pool)));
            }
            if damping < 1.0 {
                for (p, n) in self.policy.iter_mut().zip(&self.next) {
                    *p = (1.0 - damping) * *p + damping * n;
                }
            } else {
                std::mem::swap(&mut self.policy, &mut self.next);
            }
            self.k += 1;
        }
    }
}

impl StageRun {
    pub(crate) fn new(mode: Mode) -> Self {
        Self { mode, best: None, next: 0, iter: None }
    }

    /// Runs on until the stage's fixed point is selected (`Some`) or the continuation is
    /// pending (`None`; call again with the same stage once the value it needs exists).
    ///
    /// The starts, in order ([`start_policy`]): the literal or the uniform policy alone;
    /// for [`Selection::PayoffDominant`] the literal then the uniform one (one run when
    /// they coincide); for [`Selection::Enumerated`] those two, then the conventions and
    /// the random starts of the backup's [`Enumeration`].
    ///
    /// Work vectors come from `pool`, and go back to it when a run ends or a fixed point
    /// loses the selection. Each evaluation of `Q(π)` is counted on `work` as it is done
    /// (the fixed point's `iterations` in all).
    ///
    /// `repeats` names, per human action, the first one whose reward row and transitions
    /// are its own ([`Tables::same_human`](crate::game::Tables)), or is empty. A caller
    /// gives it only if its continuation depends on the human action through the
    /// transitions alone (the exact and grid solvers'), so a repeated row is the row the
    /// continuation would give.
    pub(crate) fn resume(
        &mut self,
        backup: &Backup,
        stage: &Stage<'_>,
        repeats: &[u32],
        pool: &mut Pool,
        continuation: &mut Resumable<'_>,
        work: &mut Work<'_>,
    ) -> Result<Option<FixedPoint>> {
        let nt = stage.belief.len();
        loop {
            if self.iter.is_none() {
                let (policy, start) = match &self.mode {
                    Mode::Evaluate(pi) => (pool.copy(pi), Start::Literal),
                    Mode::Select => {
                        let Some(start) = backup.start(self.next, stage)? else {
                            return self.best.take().map(Some).ok_or_else(stalled);
                        };
                        (start_policy_in(pool, start, stage, &backup.enumeration)?, start)
                    }
                };
                self.iter = Some(Iteration::new(policy, start, nt, pool));
            }
            let Some(iter) = self.iter.as_mut() else { return Err(stalled()) };
            if let Mode::Evaluate(_) = self.mode {
                // Q(π) for the fixed policy: one evaluation, no iteration.
                if !iter.q_rows(backup, stage, repeats, continuation)? {
                    return Ok(None);
                }
                work(1)?;
                let (policy, q) = (std::mem::take(&mut iter.policy), std::mem::take(&mut iter.q));
                let fp = finish(stage, policy, q, Start::Literal, 1, 0, 0.0, pool);
                if let Some(iter) = self.iter.take() {
                    iter.recycle(pool);
                }
                return Ok(Some(fp));
            }
            let Some(fp) = iter.resume(backup, stage, repeats, pool, continuation, work)? else { return Ok(None) };
            if let Some(iter) = self.iter.take() {
                iter.recycle(pool);
            }
            self.next += 1;
            self.best = Some(match self.best.take() {
                None => fp,
                Some(best) => {
                    let (kept, lost) =
                        if fp.start == Start::Uniform { payoff_dominant(best, fp) } else { enumerated(best, fp) };
                    pool.give_fixed_point(lost);
                    kept
                }
            });
        }
    }
}

/// The payoff-dominant choice between the literal-start and the uniform-start fixed
/// points: the uniform one only if better by more than [`tol::SELECTION`], with the
/// counts of both runs; and the other one.
fn payoff_dominant(lit: FixedPoint, uni: FixedPoint) -> (FixedPoint, FixedPoint) {
    let (kept, lost) = if prefers_uniform(lit.expected, uni.expected) { (uni, lit) } else { (lit, uni) };
    counted(kept, lost, 2)
}

/// The enumerated selection's choice between the best fixed point so far and one from a
/// convention or random start: the new one only if it converged and is better by more
/// than [`tol::SELECTION`] (a run stopped at the cap is not an equilibrium), with the
/// counts of every run.
fn enumerated(best: FixedPoint, other: FixedPoint) -> (FixedPoint, FixedPoint) {
    let runs = best.runs + other.runs;
    let better = other.nonconverged == 0 && other.expected > best.expected + tol::SELECTION;
    let (kept, lost) = if better { (other, best) } else { (best, other) };
    counted(kept, lost, runs)
}

/// The fixed point kept, with `runs` runs and the iterations and non-converged runs of
/// both, and the one lost.
fn counted(mut kept: FixedPoint, lost: FixedPoint, runs: usize) -> (FixedPoint, FixedPoint) {
    kept.runs = runs;
    kept.iterations += lost.iterations;
    kept.nonconverged += lost.nonconverged;
    (kept, lost)
}

/// Whether an `|A_H| × |Θ|` policy block is the uniform policy bit for bit, so that the
/// literal and the uniform start coincide (one run is made).
fn is_uniform(policy: &[f64], nt: usize) -> bool {
    let u = 1.0 / (policy.len() / nt) as f64;
    policy.iter().all(|a| a.to_bits() == u.to_bits())
}

/// Whether the payoff-dominant selection keeps the uniform start's fixed point.
pub(crate) fn prefers_uniform(literal_expected: f64, uniform_expected: f64) -> bool {
    uniform_expected > literal_expected + tol::SELECTION
}

/// The fixed points of a stage whose continuation is zero, as at the last turn, where
/// `Q(π) = r` whatever `π`: each start's run gives the same fixed point at every belief,
/// and only the selection among them depends on the belief ([`LastStage::fixed_point`]). It is
/// what [`StageRun`] computes at every belief, run once.
#[derive(Debug, Clone)]
pub(crate) struct LastStage {
    /// The literal-start (or only) fixed point, and the uniform-start one when the
    /// payoff-dominant selection compares two.
    candidates: Vec<FixedPoint>,
}

impl LastStage {
    /// Runs the stage's starts with a zero continuation; `stage.belief` only needs to be
    /// a distribution of the right length (the fixed points do not depend on it).
    pub(crate) fn new(backup: &Backup, stage: &Stage<'_>, mode: Mode) -> Result<Self> {
        let mut zero = |_: HumanActionId, _: &[f64], out: &mut [f64]| {
            out.fill(0.0);
            Ok(true)
        };
        let mut run = |selection: Selection, mode: Mode| -> Result<FixedPoint> {
            let single = Backup { selection, ..backup.clone() };
            StageRun::new(mode)
                .resume(&single, stage, &[], &mut Pool::default(), &mut zero, &mut uncounted)?
                .ok_or_else(stalled)
        };
        let candidates = match (&mode, backup.selection) {
            // Every start reaches rule(r) here (Q = r whatever π), so the enumerated
            // selection runs the payoff-dominant pair only.
            (Mode::Select, Selection::PayoffDominant | Selection::Enumerated) => {
                let lit = run(Selection::LiteralStart, Mode::Select)?;
                if is_uniform(stage.literal_policy()?, stage.belief.len()) {
                    vec![lit]
                } else {
                    vec![lit, run(Selection::UniformStart, Mode::Select)?]
                }
            }
            (_, selection) => vec![run(selection, mode)?],
        };
        Ok(Self { candidates })
    }

    /// The number of candidates (1, or 2 when the payoff-dominant selection compares the
    /// literal and the uniform start).
    pub(crate) fn candidates(&self) -> usize {
        self.candidates.len()
    }

    /// The value per objective of candidate `i`.
    pub(crate) fn value(&self, i: usize) -> &DVector<f64> {
        &self.candidates[i].value
    }

    /// Every candidate's value, for checks.
    pub(crate) fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.candidates.iter().flat_map(|fp| fp.value.iter().copied())
    }

    /// The selected fixed point at `b`, with the counts a [`StageRun`] reports.
    pub(crate) fn fixed_point(&self, b: &[f64]) -> FixedPoint {
        let with_expected = |fp: &FixedPoint| {
            let mut fp = fp.clone();
            fp.expected = DVectorView::from_slice(b, b.len()).dot(&fp.value);
            fp
        };
        match self.candidates.as_slice() {
            [lit, uni] => payoff_dominant(with_expected(lit), with_expected(uni)).0,
            _ => with_expected(&self.candidates[0]),
        }
    }

    /// `(runs, iterations, non-converged runs)` of the selected fixed point (the same at
    /// every belief).
    pub(crate) fn counts(&self) -> (usize, usize, usize) {
        match self.candidates.as_slice() {
            [lit, uni] => (2, lit.iterations + uni.iterations, lit.nonconverged + uni.nonconverged),
            _ => {
                let fp = &self.candidates[0];
                (fp.runs, fp.iterations, fp.nonconverged)
            }
        }
    }

    /// The largest residual of the runs (for a strict-options error).
    pub(crate) fn residual(&self) -> f64 {
        self.candidates.iter().map(|fp| fp.residual).fold(0.0, f64::max)
    }
}

/// The fixed point of a run that ended at `(policy, q)`; its value vector from `pool`.
#[allow(clippy::too_many_arguments)]
fn finish(
    stage: &Stage<'_>,
    policy: Vec<f64>,
    q: Vec<f64>,
    start: Start,
    iterations: usize,
    nonconverged: usize,
    residual: f64,
    pool: &mut Pool,
) -> FixedPoint {
    let nt = stage.belief.len();
    let nh = policy.len() / nt;
    let policy = DMatrix::from_vec(nh, nt, policy);
    let q = DMatrix::from_vec(nh, nt, q);
    // robot::column_values, into a vector from the pool.
    let mut value = DVector::from_vec(pool.filled(nt, 0.0));
    for (v, (p, q)) in value.iter_mut().zip(policy.column_iter().zip(q.column_iter())) {
        *v = p.dot(&q);
    }
    let expected = DVectorView::from_slice(stage.belief, nt).dot(&value);
    FixedPoint { policy, q, value, expected, start, runs: 1, iterations, nonconverged, residual }
}

#[cfg(test)]
mod tests;
