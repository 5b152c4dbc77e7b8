//! The memory and work budget that every solver, evaluator and reader honours.
//!
//! A [`Limits`] has two quantities:
//!
//! - **memory**, in bytes (default [`Limits::DEFAULT_MEMORY`] = 4 GiB): an estimate of
//!   what a computation will hold, made *before* it allocates: the compiled tables'
//!   entries, the literal human's tables, the exact solver's belief-tree nodes, the
//!   grid solver's points and values, the plan solvers' α-vectors, POMCP's tree nodes,
//!   the forward evaluator's stack and the `.pomdp` reader's model;
//! - **work**, in steps (default [`Limits::DEFAULT_WORK`] = 10^8): a count of the
//!   elementary steps of computations whose time is not bounded by their memory: one
//!   evaluation of `Q(π)` at one stage (the exact and grid solvers, eq. 4), one candidate
//!   conditional plan generated or checked for dominance against a kept one (the plan
//!   solvers), one plan evaluated (point-based value iteration), one step of a POMCP simulation, one turn of an episode, one decision of
//!   the forward evaluator, one belief node of [`crate::pomdp::Pomdp::value`], one entry
//!   read by the `.pomdp` reader.
//!
//! Past a limit a computation stops with [`Error::BudgetExceeded`], which names the
//! quantity counted, what it needed (at least) and how to raise the limit. The limits
//! travel with the compiled game: set them once with
//! [`CompileOptions::with_limits`](crate::game::CompileOptions::with_limits) or
//! [`CompiledGame::with_limits`](crate::game::CompiledGame::with_limits), and every
//! solver run on that game honours them.
//!
//! `docs/limits.md` in the repository lists every budget, what it counts and what the
//! crate guarantees on hostile input.
//!
//! # Example
//! ```
//! use cirl::prelude::*;
//! use cirl::limits::Limits;
//! use cirl::game::CompileOptions;
//!
//! // A tiny memory budget: the paper's kitchen at horizon 8 compiles (it is small) but
//! // its pedagogic belief tree does not fit in 64 KiB.
//! let limits = Limits::default().with_memory(64 << 10)?;
//! let opts = CompileOptions::default().with_limits(limits);
//! let game = CompiledGame::with_options(&ChefWorld::paper().with_horizon(8)?, opts)?;
//! let err = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default()).unwrap_err();
//! assert!(matches!(err, Error::BudgetExceeded { setting: "Limits::with_memory", .. }), "{err}");
//!
//! // The default budget is ample for it.
//! let game = game.with_limits(Limits::default());
//! assert!(ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default()).is_ok());
//! # Ok::<(), cirl::Error>(())
//! ```

use crate::error::{Error, Result, check_param};

/// A memory budget (bytes) and a work budget (steps); see the [module](self) docs.
///
/// # Example
/// ```
/// use cirl::limits::Limits;
/// let l = Limits::default();
/// assert_eq!((l.memory(), l.work()), (4 << 30, 100_000_000));
/// let l = l.with_memory(16 << 30)?.with_work(10_000_000_000)?;
/// assert_eq!(l.memory(), 16 << 30);
/// assert!(Limits::default().with_memory(0).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "LimitsData"))]
#[non_exhaustive]
pub struct Limits {
    memory: u64,
    work: u64,
}

impl Default for Limits {
    /// 4 GiB of memory, 10^8 steps of work.
    fn default() -> Self {
        Self { memory: Self::DEFAULT_MEMORY, work: Self::DEFAULT_WORK }
    }
}

impl Limits {
    /// The default memory budget: 4 GiB, a sixth of a 24 GiB machine, so that two
    /// solves in parallel and the process around them fit.
    pub const DEFAULT_MEMORY: u64 = 4 << 30;

    /// The default work budget: 10^8 steps, a few minutes of computation at most (one
    /// step of the exact solver, one evaluation of `Q(π)`, took about 1.5 µs on seed
    /// ChefWorld, one of the grid solver about 3 µs; see `docs/limits.md`).
    pub const DEFAULT_WORK: u64 = 100_000_000;

    /// No limits beyond what `u64` counts: for a caller who bounds the work otherwise.
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::limits::Limits::unlimited().memory(), u64::MAX);
    /// ```
    pub fn unlimited() -> Self {
        Self { memory: u64::MAX, work: u64::MAX }
    }

    /// The memory budget in bytes.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    pub fn with_memory(self, bytes: u64) -> Result<Self> {
        check_param(bytes != 0, "memory", 0.0, "a memory budget of at least 1 byte")?;
        Ok(Self { memory: bytes, ..self })
    }

    /// The work budget in steps.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    pub fn with_work(self, steps: u64) -> Result<Self> {
        check_param(steps != 0, "work", 0.0, "a work budget of at least 1 step")?;
        Ok(Self { work: steps, ..self })
    }

    /// The memory budget in bytes.
    pub fn memory(&self) -> u64 {
        self.memory
    }

    /// The work budget in steps.
    pub fn work(&self) -> u64 {
        self.work
    }

    /// Checks an allocation before it is made: `bytes` (an estimate, computed in `f64` so
    /// that it cannot overflow) against the memory budget.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] naming `what` if `bytes` is NaN or exceeds the budget.
    ///
    /// # Example
    /// ```
    /// use cirl::limits::Limits;
    /// let limits = Limits::default().with_memory(1 << 20)?;
    /// assert!(limits.check_memory("bytes of my table", 1e6).is_ok());
    /// assert!(limits.check_memory("bytes of my table", 1e7).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn check_memory(&self, what: &'static str, bytes: f64) -> Result<()> {
        check_budget(what, bytes, self.memory, MEMORY_SETTING)
    }

    /// Checks work before it is done: `steps` against the work budget.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] naming `what` if `steps` is NaN or exceeds the budget.
    pub fn check_work(&self, what: &'static str, steps: f64) -> Result<()> {
        check_budget(what, steps, self.work, WORK_SETTING)
    }

    /// A meter for memory that grows as a computation runs.
    pub(crate) fn memory_meter(&self, what: &'static str) -> Meter {
        Meter { what, used: 0, limit: self.memory, setting: MEMORY_SETTING }
    }

    /// A meter for work counted as a computation runs.
    pub(crate) fn work_meter(&self, what: &'static str) -> Meter {
        Meter { what, used: 0, limit: self.work, setting: WORK_SETTING }
    }
}

/// [`Error::BudgetExceeded`] naming `what` and `setting` if `needed` is NaN or exceeds
/// `limit`: the check of [`Limits`] and of the budgets of the enumerating solvers.
pub(crate) fn check_budget(what: &'static str, needed: f64, limit: u64, setting: &'static str) -> Result<()> {
    if needed.is_nan() || needed > limit as f64 {
        return Err(Error::BudgetExceeded { what, needed, limit, setting });
    }
    Ok(())
}

const MEMORY_SETTING: &str = "Limits::with_memory";
const WORK_SETTING: &str = "Limits::with_work";

/// A running count against one limit.
#[derive(Debug, Clone)]
pub(crate) struct Meter {
    what: &'static str,
    used: u64,
    limit: u64,
    setting: &'static str,
}

impl Meter {
    /// The total counted so far.
    pub(crate) fn used(&self) -> u64 {
        self.used
    }

    /// Adds `amount`; [`Error::BudgetExceeded`] once the total passes the limit.
    pub(crate) fn add(&mut self, amount: u64) -> Result<()> {
        self.used = self.used.saturating_add(amount);
        passed(self.what, self.used, self.limit, self.setting)
    }

    /// Gives back `amount` counted earlier (memory freed again).
    pub(crate) fn release(&mut self, amount: u64) {
        self.used = self.used.saturating_sub(amount);
    }
}

/// [`Error::BudgetExceeded`] if `used` passes `limit`.
fn passed(what: &'static str, used: u64, limit: u64, setting: &'static str) -> Result<()> {
    if used > limit {
        return Err(Error::BudgetExceeded { what, needed: used as f64, limit, setting });
    }
    Ok(())
}

/// A [`Meter`] that can be shared: by threads (the `rayon` feature runs states in
/// parallel), or by a node's fixed-point runs and the continuation they call.
#[derive(Debug)]
pub(crate) struct SharedMeter {
    what: &'static str,
    used: std::sync::atomic::AtomicU64,
    limit: u64,
    setting: &'static str,
}

impl SharedMeter {
    /// A shared meter of work.
    pub(crate) fn work(limits: &Limits, what: &'static str) -> Self {
        Self { what, used: std::sync::atomic::AtomicU64::new(0), limit: limits.work, setting: WORK_SETTING }
    }

    /// Adds `amount`; [`Error::BudgetExceeded`] once the total passes the limit.
    pub(crate) fn add(&self, amount: u64) -> Result<()> {
        use std::sync::atomic::Ordering;
        // Saturating, like `Meter`: a total that would wrap stays at `u64::MAX`.
        let before = self.used.fetch_add(amount, Ordering::Relaxed);
        let used = before.saturating_add(amount);
        if used == u64::MAX {
            self.used.store(u64::MAX, Ordering::Relaxed);
        }
        passed(self.what, used, self.limit, self.setting)
    }
}

/// Work counted as it is done, deep inside a computation that does not own the meter:
/// `work(n)` adds `n` steps and fails once the budget is passed. The fixed-point runs of
/// eq. 4 call it once per evaluation of `Q(π)`, so a solve stops within one evaluation of
/// its work budget however many iterations, starts or robot actions a node has.
pub(crate) type Work<'a> = dyn FnMut(u64) -> Result<()> + 'a;

/// A [`Work`] hook that counts nothing, for runs whose work is bounded or counted
/// otherwise (a one-stage solve of the public API, the last turn's closed form).
pub(crate) fn uncounted(_: u64) -> Result<()> {
    Ok(())
}

/// The bytes of `n` values of `T`, as `f64` (no overflow).
pub(crate) fn bytes<T>(n: f64) -> f64 {
    n * std::mem::size_of::<T>() as f64
}

/// The serialized form of [`Limits`]; deserializing validates it.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct LimitsData {
    memory: u64,
    work: u64,
}

#[cfg(feature = "serde")]
impl TryFrom<LimitsData> for Limits {
    type Error = Error;
    fn try_from(d: LimitsData) -> Result<Self> {
        Limits::default().with_memory(d.memory)?.with_work(d.work)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_the_setting_and_never_overflow() {
        let l = Limits::default().with_memory(100).unwrap().with_work(10).unwrap();
        assert!(l.check_memory("x", 100.0).is_ok());
        let e = l.check_memory("x", 101.0).unwrap_err();
        assert!(matches!(e, Error::BudgetExceeded { setting: "Limits::with_memory", limit: 100, .. }), "{e}");
        assert!(l.check_memory("x", f64::INFINITY).is_err());
        assert!(l.check_memory("x", f64::NAN).is_err());
        let mut m = l.work_meter("steps");
        m.add(10).unwrap();
        assert_eq!(m.used, 10);
        let e = m.add(1).unwrap_err();
        assert!(matches!(e, Error::BudgetExceeded { setting: "Limits::with_work", limit: 10, .. }), "{e}");
        let mut m = Limits::unlimited().memory_meter("bytes");
        m.add(u64::MAX).unwrap();
        m.add(u64::MAX).unwrap(); // saturates at the limit
    }
}
