//! The context a solve runs in: its budgets, and the observer that watches it.

use std::time::{Duration, Instant};

use crate::error::{Error, Result};

use crate::limits::Limits;

/// What a solve runs under besides the game: the [`Limits`] it may spend and the
/// [`Observer`] that watches it (its progress, and whether to stop). Every solver takes
/// one ([`Solver::solve`](super::Solver::solve)), and so does a POMCP search
/// ([`Pomcp::search`](super::Pomcp::search)).
///
/// The limits default to those the game was compiled with
/// ([`CompileOptions::with_limits`](crate::game::CompileOptions::with_limits)); the
/// observer, to none.
///
/// # Example
/// A solve that stops itself after its first progress report, and one within a work
/// budget too small for it:
/// ```
/// use cirl::prelude::*;
/// use cirl::limits::Limits;
/// use cirl::solver::{Observer, Progress};
///
/// struct StopAtOnce;
/// impl Observer for StopAtOnce {
///     fn progress(&mut self, _: &Progress) {}
///     fn cancelled(&mut self) -> bool { true }
/// }
/// let game = CompiledGame::new(&ChefWorld::paper().with_horizon(6)?)?;
/// let solver = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?));
/// let e = solver.solve(&game, Run::default().with_observer(&mut StopAtOnce)).unwrap_err();
/// assert!(matches!(e, Error::Cancelled { solver: "exact", .. }));
/// let tight = Run::default().with_limits(Limits::default().with_work(1000)?);
/// assert!(matches!(solver.solve(&game, tight), Err(Error::BudgetExceeded { .. })));
/// assert!(solver.solve(&game, Run::default()).is_ok());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Default)]
pub struct Run<'a> {
    limits: Option<Limits>,
    observer: Option<&'a mut dyn Observer>,
    /// The observer of a run without one.
    ignore: (),
}

impl<'a> Run<'a> {
    /// A run with the game's own limits and no observer.
    pub fn new() -> Self {
        Self::default()
    }

    /// The same run within these limits instead of the game's.
    pub fn with_limits(self, limits: Limits) -> Self {
        Self { limits: Some(limits), ..self }
    }

    /// The same run watched by `observer`.
    pub fn with_observer<'b>(self, observer: &'b mut dyn Observer) -> Run<'b> {
        Run { limits: self.limits, observer: Some(observer), ignore: () }
    }

    /// The limits this run sets, if it overrides the game's.
    pub fn limits(&self) -> Option<&Limits> {
        self.limits.as_ref()
    }

    /// The limits of a solve of `game` in this run: this run's, or the game's
    /// ([`Compiled::limits`](crate::game::Compiled::limits)). A solver counts its memory and
    /// work on them before it allocates or iterates.
    pub fn limits_for<C: crate::game::Compiled + ?Sized>(&self, game: &C) -> Limits {
        self.limits.unwrap_or_else(|| game.limits())
    }

    /// Hands `progress` to the observer, then stops the solve if the observer asks to:
    /// what a solver calls as it goes on.
    ///
    /// # Errors
    /// [`Error::Cancelled`] when [`Observer::cancelled`] says so.
    ///
    /// # Example
    /// A solver of your own reports like the crate's, and is stopped like them:
    /// ```
    /// use std::time::Duration;
    /// use cirl::prelude::*;
    /// use cirl::solver::{Observer, Progress};
    /// fn count_to(n: u64, mut run: Run<'_>) -> cirl::Result<u64> {
    ///     for i in 1..=n {
    ///         run.report(&Progress::new("mine", "steps", i, Some(n), Duration::ZERO))?;
    ///     }
    ///     Ok(n)
    /// }
    /// struct StopAt3(u64);
    /// impl Observer for StopAt3 {
    ///     fn progress(&mut self, p: &Progress) { self.0 = p.done; }
    ///     fn cancelled(&mut self) -> bool { self.0 >= 3 }
    /// }
    /// assert_eq!(count_to(10, Run::default())?, 10);
    /// let e = count_to(10, Run::default().with_observer(&mut StopAt3(0))).unwrap_err();
    /// assert!(matches!(e, Error::Cancelled { solver: "mine", done: 3, .. }));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn report(&mut self, progress: &Progress) -> Result<()> {
        report(self.observer(), progress)
    }

    /// The observer: the run's, or one that ignores everything.
    pub fn observer(&mut self) -> &mut dyn Observer {
        if let Some(o) = &mut self.observer { &mut **o } else { &mut self.ignore }
    }
}

impl std::fmt::Debug for Run<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run").field("limits", &self.limits).field("observed", &self.observer.is_some()).finish()
    }
}

/// What an [`Observer`] sees of a long solve.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Progress {
    /// The solver (`"exact"`, `"grid"`, `"plans"`, `"point-based"`, `"coordinator"`,
    /// `"pomcp"`).
    pub solver: &'static str,
    /// What `done` counts (`"nodes"`, `"turns"`, `"sweeps"`, `"simulations"`).
    pub unit: &'static str,
    /// Units done so far.
    pub done: u64,
    /// Units in all, when known in advance.
    pub total: Option<u64>,
    /// Wall-clock time since the solve started.
    pub elapsed: Duration,
    /// The current estimate of the root value, when the solver has one (POMCP).
    pub value: Option<f64>,
}

impl Progress {
    /// A report of `solver`'s progress: `done` of `total` (if known) `unit`s, `elapsed`
    /// since it started, with no value estimate.
    pub fn new(solver: &'static str, unit: &'static str, done: u64, total: Option<u64>, elapsed: Duration) -> Self {
        Self { solver, unit, done, total, elapsed, value: None }
    }

    /// The same report with an estimate of the root value.
    pub fn with_value(self, value: f64) -> Self {
        Self { value: Some(value), ..self }
    }
}

/// Watches a long solve: every solver reports its progress through this trait, so one
/// observer (a progress bar, a log) serves them all, and after each report asks whether
/// to stop ([`cancelled`](Self::cancelled)). A closure `FnMut(&Progress)` is an observer
/// that never cancels, and `()` is the observer that ignores everything.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{GridSolver, Progress};
/// let game = CompiledGame::new(&ChefWorld::paper())?;
/// let solver = GridSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?));
/// let mut seen = Vec::new();
/// let mut watch = |p: &Progress| seen.push((p.unit, p.done, p.total));
/// solver.solve(&game, Run::default().with_observer(&mut watch))?;
/// assert_eq!(seen.last(), Some(&("turns", 4, Some(4))));
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Observer {
    /// Called as the solve goes on.
    fn progress(&mut self, progress: &Progress);

    /// Whether the solve should stop, asked after each report; the solve then returns
    /// [`Error::Cancelled`]. Default: never.
    fn cancelled(&mut self) -> bool {
        false
    }
}

impl Observer for () {
    fn progress(&mut self, _: &Progress) {}
}

impl<F: FnMut(&Progress)> Observer for F {
    fn progress(&mut self, progress: &Progress) {
        self(progress)
    }
}

/// A report of `solver`'s progress: `done` of `total` units, since `start`.
pub(crate) fn progress(
    solver: &'static str,
    unit: &'static str,
    done: u64,
    total: Option<u64>,
    start: Instant,
) -> Progress {
    Progress::new(solver, unit, done, total, start.elapsed())
}

/// Hands `p` to `observer`, then stops the solve if the observer asks to.
///
/// # Errors
/// [`Error::Cancelled`] when [`Observer::cancelled`] says so.
pub(crate) fn report(observer: &mut dyn Observer, p: &Progress) -> Result<()> {
    observer.progress(p);
    if observer.cancelled() {
        return Err(Error::Cancelled { solver: p.solver, done: p.done, unit: p.unit });
    }
    Ok(())
}
