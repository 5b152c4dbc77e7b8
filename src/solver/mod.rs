//! Solvers. They compose the human models ([`crate::human`]), the belief transition
//! ([`crate::belief`]), the rational robot ([`crate::robot`]) and the pedagogic backup
//! ([`crate::pedagogic`]); they do not re-implement them.
//!
//! | solver | solution | concept |
//! |---|---|---|
//! | [`ExactSolver`]: backward induction over the beliefs reachable from `(s0, b0)` | [`TreeSolution`] | [`Concept::Equilibrium`] |
//! | [`GridSolver`]: discretized belief-state value iteration (the paper's §3 method) | [`GridSolution`] | [`Concept::Equilibrium`] |
//! | [`PlanSolver`]: exact value iteration over conditional plans | [`PlanSolution`] | [`Concept::Commitment`] |
//! | [`PointBasedSolver`]: point-based value iteration over plans | [`PlanSolution`] | [`Concept::Commitment`] |
//! | [`CoordinatorSolver`]: the coordinator-POMDP baseline (rational human) | [`PlanSolution`] | [`Concept::Commitment`] |
//! | [`Pomcp`]: Monte Carlo tree search with learning simulated humans | [`Search`] | [`Concept::Sampled`] |
//!
//! Every solver takes one [`HumanModel`] and implements [`Solver`]; every solution
//! implements [`Solution`] (values, termination status, concept) and
//! [`Policy`] (the robot's decision anywhere). A solve runs in a [`Run`]: the budgets it
//! may spend and the [`Observer`] that watches it (progress, cancellation).

mod bound;
pub mod exact;
pub mod grid;
mod last;
pub mod plans;
pub mod pomcp;
mod run;

pub use exact::{Child, ExactSolver, MemoBelief, Node, NodeStorage, Stats, TreeSolution};
pub use grid::{GridSolution, GridSolver, GridStats};
pub use plans::{CoordinatorSolver, Plan, PlanSolution, PlanSolver, PointBasedSolver, PointStats, Pruning, StepStats};
pub use pomcp::{ActionValue, Budget, Pomcp, PomcpRobot, Rollout, RolloutFn, Search};
pub use run::{Observer, Progress, Run};
pub(crate) use run::{progress, report};

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::game::{Compiled, StateId, Tables};
use crate::human::{HumanKind, HumanModel, LiteralHuman};
use crate::pedagogic::{Backup, EquilibriumOptions, FixedPoint, Mode, Pool, Stage, StageRun};
use crate::robot::{self, Policy};

/// A solver of finite CIRL games: a configured algorithm that turns a compiled game into
/// a solution, in a [`Run`] that holds the budgets and the observer.
///
/// # Example
/// Any solver, through the trait:
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{GridSolver, PlanSolver};
///
/// fn value<S: Solver>(solver: &S, game: &CompiledGame<CountChefWorld>) -> cirl::Result<f64> {
///     Ok(solver.solve(game, Run::default())?.expected_value())
/// }
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let human = HumanModel::pedagogic(Boltzmann::new(5.0)?);
/// let tree = value(&ExactSolver::new(human.clone()), &game)?;
/// let plans = value(&PlanSolver::new(human.clone()), &game)?;
/// let grid = value(&GridSolver::new(human).with_resolution(4)?, &game)?;
/// assert!((tree - plans).abs() < 1e-12 && (tree - grid).abs() < 1e-12); // Table 1: 0.9727
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Solver {
    /// What the solver returns.
    type Output: Solution;

    /// Solves `game` (a [`CompiledGame`](crate::game::CompiledGame), or its tables, for
    /// instance re-targeted with [`Tables::with_prior`]) within `run`'s budgets, reporting
    /// progress to its observer.
    ///
    /// # Errors
    /// The solver's own (see each solver); [`Error::BudgetExceeded`] past `run`'s limits;
    /// [`Error::Cancelled`] when its observer asks the solve to stop.
    fn solve<M: Compiled + ?Sized>(&self, game: &M, run: Run<'_>) -> Result<Self::Output>;
}

/// What every solution reports, beside its [`Policy`]: values, termination and concept.
pub trait Solution: Policy {
    /// `V(s0, b0; θ)`, the value for each true objective.
    fn values(&self) -> &DVector<f64>;

    /// `Σ_θ b0(θ)·V(s0, b0; θ)`.
    fn expected_value(&self) -> f64 {
        self.prior().as_vector().dot(self.values())
    }

    /// How the solve ended.
    fn termination(&self) -> &Termination;

    /// The solution concept the solver computed.
    fn concept(&self) -> Concept;
}

/// The solution concept of a solver: what "the pedagogic human" and "the robot's policy"
/// mean in its result.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{Concept, PlanSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let human = HumanModel::pedagogic(Rational);
/// assert_eq!(ExactSolver::new(human.clone()).solve(&game, Run::default())?.concept(), Concept::Equilibrium);
/// assert_eq!(PlanSolver::new(human).solve(&game, Run::default())?.concept(), Concept::Commitment);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum Concept {
    /// The subgame-perfect pragmatic-pedagogic equilibrium of eq. 4: at every node the
    /// human's policy is a fixed point of her choice rule and the belief transition, and
    /// after each of her actions the robot re-optimises at the posterior.
    Equilibrium,
    /// A commitment: the robot fixes a conditional plan (its action now and its
    /// continuation after every human action and next state), and the human's policy is
    /// her best reply to that plan, per objective. Its value can exceed the equilibrium's
    /// (`docs/theory.md`).
    Commitment,
    /// An estimate by sampling: simulated humans learn their answers in a search tree.
    Sampled,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum Status {
    /// Every iteration converged: each fixed point within its tolerance, and the sweeps of
    /// an infinite-horizon solver within theirs.
    Converged,
    /// Some fixed-point runs hit their iteration cap, or the sweeps stopped above their
    /// residual tolerance; the counts say which.
    NotConverged,
    /// A search stopped at its budget (a number of simulations or a time).
    BudgetReached,
}

/// The termination status of a solution, with the counts behind it.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::Status;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(2.5)?)).solve(&game, Run::default())?;
/// let t = sol.termination();
/// assert_eq!((t.status, t.nonconverged_runs), (Status::Converged, 0));
/// assert!(t.fixed_point_runs > 0);
/// t.require_converged()?;
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Termination {
    /// The status.
    pub status: Status,
    /// Fixed-point runs of eq. 4 (one per node or grid point, robot action and start; 0
    /// for solvers without a fixed point).
    pub fixed_point_runs: usize,
    /// Of those, the runs that hit their iteration cap.
    pub nonconverged_runs: usize,
    /// Outer iterations: turns backed up for a finite horizon, sweeps for an infinite one,
    /// simulations for a search.
    pub iterations: u64,
    /// The last sweep's Bellman residual (infinite-horizon solvers), if any.
    pub residual: Option<f64>,
}

impl Termination {
    /// A converged finite backward pass of `turns` turns with these fixed-point counts.
    pub(crate) fn backward(turns: usize, runs: usize, nonconverged: usize) -> Self {
        Self { residual: None, ..Self::sweeps(turns, 0.0, true, runs, nonconverged) }
    }

    /// Sweeps that stopped with `residual`, converged or not.
    pub(crate) fn sweeps(sweeps: usize, residual: f64, converged: bool, runs: usize, nonconverged: usize) -> Self {
        let status = if converged && nonconverged == 0 { Status::Converged } else { Status::NotConverged };
        let (fixed_point_runs, nonconverged_runs, iterations) = (runs, nonconverged, sweeps as u64);
        Self { status, fixed_point_runs, nonconverged_runs, iterations, residual: Some(residual) }
    }

    /// Whether everything converged.
    pub fn is_converged(&self) -> bool {
        self.status == Status::Converged
    }

    /// `Ok` if everything converged (or a search reached its budget, which is how a search
    /// ends).
    ///
    /// # Errors
    /// [`Error::NotConverged`] with the counts otherwise.
    pub fn require_converged(&self) -> Result<()> {
        if self.status != Status::NotConverged {
            return Ok(());
        }
        let what =
            if self.nonconverged_runs > 0 { "pedagogic fixed points (eq. 4)" } else { "the value-iteration sweeps" };
        let (bad, runs, turns) = (self.nonconverged_runs, self.fixed_point_runs, self.iterations);
        let context = Some(format!("{bad} of {runs} fixed-point runs did not converge; {turns} outer iterations"));
        let (iterations, residual) = (turns as usize, self.residual.unwrap_or(f64::NAN));
        Err(Error::NotConverged { what, context, iterations, residual })
    }
}

impl std::fmt::Display for Status {
    /// `converged`, `not converged` or `budget reached`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Converged => "converged",
            Status::NotConverged => "not converged",
            Status::BudgetReached => "budget reached",
        })
    }
}

impl std::fmt::Display for Termination {
    /// How the solve ended, for people: the status, then the fixed-point runs (all
    /// converged, or how many of them hit their cap), the simulations of a search and the
    /// last residual, where they apply. Only a solve that did not converge says "not
    /// converged".
    ///
    /// ```
    /// use cirl::prelude::*;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default())?;
    /// assert_eq!(sol.termination().to_string(), "converged; all 75 fixed-point runs converged");
    /// # Ok::<(), cirl::Error>(())
    /// ```
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.status)?;
        let runs = self.fixed_point_runs;
        match self.status {
            _ if runs == 0 => {}
            Status::NotConverged if self.nonconverged_runs > 0 => {
                write!(f, "; {} of {runs} fixed-point runs hit their iteration cap", self.nonconverged_runs)?;
            }
            _ => write!(f, "; all {runs} fixed-point runs converged")?,
        }
        if self.status == Status::BudgetReached {
            write!(f, "; {} simulations", self.iterations)?;
        }
        if let Some(r) = self.residual {
            write!(f, "; residual {r:.3e}")?;
        }
        Ok(())
    }
}

/// One belief-space backup at `(t, s, b)`: the robot's choice (eq. 3, first-action tie
/// rule) over the human's answer to each robot action, which is the fixed point of
/// eq. 4 (pedagogic) or π_lit evaluated as a fixed likelihood (literal).
pub(crate) struct NodeBackup {
    /// a_R*.
    pub(crate) robot_action: usize,
    /// Σ_θ b(θ) Σ_aH π·Q for every robot action.
    pub(crate) robot_values: DVector<f64>,
    /// The human's answer under a_R*.
    pub(crate) fixed_point: FixedPoint,
    /// Fixed-point runs, iterations and non-converged runs over all robot actions (zero
    /// for the literal model, which does not iterate).
    pub(crate) counts: (usize, usize, usize),
    /// The successor values (`Σ_s'` terms of the continuation, terminal states left out)
    /// that the evaluations of `Q` of every robot action read, or would have read had
    /// repeated stages and rows been run rather than copied: `Σ_aR evaluations(a_R) ·`
    /// [`Tables::successors`]`(s, a_R)`.
    pub(crate) successor_reads: u64,
}

/// The backup shared by the belief-tree and belief-grid solvers; they differ only in the
/// continuation `continuation(a_R, a_H, b', out)`, which writes
/// `out[θ] = Σ_s' T(s' | s, a_H, a_R)·V_next(s', b')[θ]`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn node_backup(
    tables: &Tables,
    backup: &Backup,
    kind: HumanKind,
    literal: Option<&LiteralHuman>,
    t: usize,
    s: usize,
    b: &[f64],
    mut continuation: impl FnMut(usize, usize, &[f64], &mut [f64]) -> Result<()>,
    work: &mut crate::limits::Work<'_>,
) -> Result<NodeBackup> {
    let mut run = NodeRun::new(tables.nr(s));
    let point = Point { tables, backup, kind, literal, t, s, b };
    let mut ready = |r, h, post: &[f64], out: &mut [f64]| continuation(r, h, post, out).map(|()| true);
    run.resume(&point, &mut Pool::default(), &mut ready, work)?.ok_or_else(crate::pedagogic::stalled)
}

/// A node's continuation `(a_R, a_H, b', out)`: writes
/// `out[θ] = Σ_s' T(s' | s, a_H, a_R)·V_{t+1}(s', b')[θ]`, or reports `Ok(false)` if a value
/// it needs is not solved yet.
pub(crate) type NodeContinuation<'a> = dyn FnMut(usize, usize, &[f64], &mut [f64]) -> Result<bool> + 'a;

/// Where a node backup runs: the game, the human model and the decision point `(t, s, b)`.
pub(crate) struct Point<'a> {
    pub(crate) tables: &'a Tables,
    pub(crate) backup: &'a Backup,
    pub(crate) kind: HumanKind,
    pub(crate) literal: Option<&'a LiteralHuman>,
    pub(crate) t: usize,
    pub(crate) s: usize,
    pub(crate) b: &'a [f64],
}

impl Point<'_> {
    /// The stage of robot action `r` at this point's turn and state, at belief `b`.
    pub(crate) fn stage<'b>(&'b self, r: usize, b: &'b [f64]) -> Stage<'b> {
        let (t, s) = (self.t, self.s);
        Stage {
            state: StateId::new(s),
            belief: b,
            reward: self.tables.reward_block(s, r),
            literal: self.literal.map(|l| l.policy_block(t, s, r)),
        }
    }

    /// What a stage computes for this human: the fixed points of eq. 4, or `Q(π_lit)`.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for the literal model without its table.
    pub(crate) fn mode(&self, stage: &Stage<'_>) -> Result<Mode> {
        Ok(match self.kind {
            HumanKind::Literal => Mode::Evaluate(stage.literal_policy()?.to_vec()),
            _ => Mode::Select,
        })
    }
}

/// A [`node_backup`] in progress, resumable whenever its continuation
/// `(a_R, a_H, b', out)` reports that a value it needs is not solved yet (`Ok(false)`);
/// the exact solver keeps one per pending node instead of recursing.
#[derive(Debug, Clone)]
pub(crate) struct NodeRun {
    nr: usize,
    /// Per robot action, its fixed point once run (or shared).
    fixed_points: Vec<Option<FixedPoint>>,
    /// Robot actions done, in the run's order.
    done: usize,
    counts: (usize, usize, usize),
    current: Option<StageRun>,
}

impl NodeRun {
    pub(crate) fn new(nr: usize) -> Self {
        let fixed_points = std::iter::repeat_with(|| None).take(nr).collect();
        Self { nr, fixed_points, done: 0, counts: (0, 0, 0), current: None }
    }

    /// Backs up every robot action in order;
    /// `None` while the continuation is pending.
    /// A robot action whose stage is an earlier one's ([`Tables::same_stage`]) takes that
    /// one's fixed point instead of running it again: the continuations of the exact and
    /// grid solvers depend on the robot action only through its transitions, so the run
    /// would compute the same numbers.
    /// The fixed points' vectors come from `pool`, and those of the robot actions not
    /// chosen go back to it.
    /// Each evaluation of `Q(π)` is counted on `work` as it is done, and a shared robot
    /// action's as if it had run: a node's total is its count's `iterations`, or one per
    /// robot action for the literal model.
    pub(crate) fn resume(
        &mut self,
        p: &Point<'_>,
        pool: &mut Pool,
        continuation: &mut NodeContinuation<'_>,
        work: &mut crate::limits::Work<'_>,
    ) -> Result<Option<NodeBackup>> {
        let (t, s) = (p.t, p.s);
        while self.done < self.nr {
            let r = self.done;
            let stage = p.stage(r, p.b);
            // The same stage as an earlier robot action's: the same runs, on the same
            // posteriors and the same values, would give the same fixed point.
            let shared = if self.current.is_none() { self.shared(p, r, &stage) } else { None };
            let fp = match shared {
                Some(fp) => {
                    work(fp.iterations as u64)?;
                    fp
                }
                None => {
                    let run = match &mut self.current {
                        Some(run) => run,
                        None => self.current.insert(StageRun::new(p.mode(&stage)?)),
                    };
                    let mut cont = |h: crate::game::HumanActionId, post: &[f64], out: &mut [f64]| {
                        continuation(r, h.index(), post, out)
                    };
                    let repeats = p.tables.same_human(s, r);
                    let Some(fp) = run.resume(p.backup, &stage, repeats, pool, &mut cont, work)? else {
                        return Ok(None);
                    };
                    self.current = None;
                    fp
                }
            };
            if p.kind != HumanKind::Literal {
                p.backup.check_strict(&fp, || format!("turn {t}, state {s}, robot action {r}"))?;
                self.counts = (self.counts.0 + fp.runs, self.counts.1 + fp.iterations, self.counts.2 + fp.nonconverged);
            }
            self.fixed_points[r] = Some(fp);
            self.done += 1;
        }
        let mut robot_values = DVector::from_vec(pool.filled(self.nr, 0.0));
        let mut successor_reads = 0;
        for (r, (v, fp)) in robot_values.iter_mut().zip(&self.fixed_points).enumerate() {
            let fp = fp.as_ref().ok_or_else(crate::pedagogic::stalled)?;
            *v = fp.expected;
            successor_reads += fp.iterations as u64 * p.tables.successors(s, r);
        }
        // eq. 3 with the first-action tie rule (robot::choose without the input checks).
        let robot_action = robot::argmax_first(robot_values.as_slice());
        // A shared robot action's value ties its representative's, which comes first, so
        // it is not chosen; were it, the representative's fixed point is its own.
        let rep = p.tables.same_stage(s, robot_action);
        let chosen =
            self.fixed_points.get_mut(robot_action).and_then(Option::take).ok_or_else(crate::pedagogic::stalled)?;
        let fixed_point = if chosen.policy.is_empty() && rep < robot_action {
            let fp = self.fixed_points.get(rep).and_then(Option::as_ref).ok_or_else(crate::pedagogic::stalled)?;
            pool.copy_fixed_point(fp)
        } else {
            chosen
        };
        for fp in self.fixed_points.drain(..).flatten() {
            pool.give_fixed_point(fp);
        }
        Ok(Some(NodeBackup { robot_action, robot_values, fixed_point, counts: self.counts, successor_reads }))
    }

    /// The fixed point of the earlier robot action whose stage is `r`'s
    /// ([`Tables::same_stage`], and the same literal policy), without its policy and Q
    /// (empty: `resume` copies them should `r` be chosen); `None` if there is none. A run
    /// for `r` would read what the earlier one's read (the memo keeps every entry it has),
    /// so it would compute that fixed point, bit for bit, with its counts.
    fn shared(&self, p: &Point<'_>, r: usize, stage: &Stage<'_>) -> Option<FixedPoint> {
        let rep = p.tables.same_stage(p.s, r);
        if rep >= r {
            return None;
        }
        if let Some(literal) = stage.literal
            && !crate::prob::same_bits(literal, p.stage(rep, p.b).literal.unwrap_or(&[]))
        {
            return None;
        }
        let fp = self.fixed_points.get(rep)?.as_ref()?;
        Some(FixedPoint {
            policy: nalgebra::DMatrix::zeros(0, 0),
            q: nalgebra::DMatrix::zeros(0, 0),
            value: DVector::zeros(0),
            ..*fp
        })
    }
}

/// The literal human's table when an equilibrium solve needs it (the literal model, or a
/// selection that starts from π_lit).
pub(crate) fn literal_for(
    tables: &Tables,
    human: &HumanModel,
    equilibrium: &EquilibriumOptions,
    limits: &crate::limits::Limits,
) -> Result<Option<LiteralHuman>> {
    if equilibrium.needs_literal(human.kind()) { Ok(Some(human.literal_table(tables, limits)?)) } else { Ok(None) }
}

/// The `with_selection`, `with_fixed_point` and `with_enumeration` builders of a solver
/// that computes the pedagogic equilibrium (a `human` and an `equilibrium` field).
macro_rules! equilibrium_builders {
    () => {
        /// The equilibrium selection among the fixed points of eq. 4 (default
        /// [`Selection::PayoffDominant`](crate::pedagogic::Selection::PayoffDominant)).
        ///
        /// # Errors
        /// [`Error::Unsupported`](crate::Error::Unsupported) for the literal human, whose
        /// policy is not a fixed point.
        pub fn with_selection(self, selection: crate::pedagogic::Selection) -> crate::Result<Self> {
            Ok(Self { equilibrium: self.equilibrium.select_for(self.human.kind(), selection)?, ..self })
        }

        /// The options of each fixed-point run of eq. 4 (validated when they were built).
        pub fn with_fixed_point(self, options: crate::pedagogic::FixedPointOptions) -> Self {
            Self { equilibrium: self.equilibrium.with_fixed_point(options), ..self }
        }

        /// The start set of
        /// [`Selection::Enumerated`](crate::pedagogic::Selection::Enumerated) (validated
        /// when it was built; other selections do not use it).
        pub fn with_enumeration(self, enumeration: crate::pedagogic::Enumeration) -> Self {
            Self { equilibrium: self.equilibrium.with_enumeration(enumeration), ..self }
        }

        /// How the equilibrium is found and selected.
        pub fn equilibrium(&self) -> &crate::pedagogic::EquilibriumOptions {
            &self.equilibrium
        }
    };
}
pub(crate) use equilibrium_builders;

/// [`Solution`] for a solution type whose fields `values` and `termination` are what it
/// reports, of the concept `$concept`.
macro_rules! solution_fields {
    ($t:ty, $concept:expr) => {
        impl $crate::solver::Solution for $t {
            fn values(&self) -> &nalgebra::DVector<f64> {
                &self.values
            }
            fn termination(&self) -> &$crate::solver::Termination {
                &self.termination
            }
            fn concept(&self) -> $crate::solver::Concept {
                $concept
            }
        }
    };
}
pub(crate) use solution_fields;

/// Maps `f` over `items` in order, in parallel with the `rayon` feature.
pub(crate) fn map_states<T: Send>(items: &[usize], f: impl Fn(usize) -> Result<T> + Sync + Send) -> Result<Vec<T>> {
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items.par_iter().map(|&s| f(s)).collect()
    }
    #[cfg(not(feature = "rayon"))]
    {
        items.iter().map(|&s| f(s)).collect()
    }
}

/// Settings of the sweeps of the infinite-horizon solvers (grid and point-based value
/// iteration without a horizon), validated when set: stop when the Bellman residual
/// `max |V_k+1 − V_k|` is below the tolerance, or after `max_sweeps`; under `strict`,
/// stopping above the tolerance is [`Error::NotConverged`] instead of a reported
/// [`Status::NotConverged`].
///
/// # Example
/// ```
/// use cirl::solver::SweepOptions;
/// let o = SweepOptions::default();
/// assert_eq!((o.tolerance(), o.max_sweeps(), o.is_strict()), (1e-9, 100_000, false));
/// assert!(o.with_tolerance(0.0).is_err());
/// assert!(o.with_max_sweeps(0).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "SweepData"))]
#[non_exhaustive]
pub struct SweepOptions {
    tolerance: f64,
    max_sweeps: usize,
    strict: bool,
}

impl Default for SweepOptions {
    /// Tolerance 1e-9, at most 100 000 sweeps, not strict.
    fn default() -> Self {
        Self { tolerance: 1e-9, max_sweeps: 100_000, strict: false }
    }
}

impl SweepOptions {
    /// The residual tolerance.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless it is finite and > 0.
    pub fn with_tolerance(self, tolerance: f64) -> Result<Self> {
        crate::prob::check_sweeps(tolerance, self.max_sweeps)?;
        Ok(Self { tolerance, ..self })
    }

    /// The sweep limit.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    pub fn with_max_sweeps(self, max_sweeps: usize) -> Result<Self> {
        crate::prob::check_sweeps(self.tolerance, max_sweeps)?;
        Ok(Self { max_sweeps, ..self })
    }

    /// Whether stopping above the tolerance is an error.
    pub fn strict(self, strict: bool) -> Self {
        Self { strict, ..self }
    }

    /// The residual tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The sweep limit.
    pub fn max_sweeps(&self) -> usize {
        self.max_sweeps
    }

    /// Whether stopping above the tolerance is an error.
    pub fn is_strict(&self) -> bool {
        self.strict
    }

    /// [`Error::NotConverged`] under `strict` when the sweeps stopped above the tolerance.
    pub(crate) fn check(&self, what: &'static str, sweeps: usize, residual: f64) -> Result<()> {
        if self.strict && residual >= self.tolerance {
            return Err(Error::NotConverged { what, context: None, iterations: sweeps, residual });
        }
        Ok(())
    }
}

/// The serialized form of [`SweepOptions`]; deserializing validates it.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct SweepData {
    tolerance: f64,
    max_sweeps: usize,
    strict: bool,
}

#[cfg(feature = "serde")]
impl TryFrom<SweepData> for SweepOptions {
    type Error = Error;
    fn try_from(d: SweepData) -> Result<Self> {
        crate::prob::check_sweeps(d.tolerance, d.max_sweeps)?;
        Ok(Self { tolerance: d.tolerance, max_sweeps: d.max_sweeps, strict: d.strict })
    }
}
