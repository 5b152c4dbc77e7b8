//! Evaluation and simulation of policies, in the user's types.
//!
//! - [`evaluate`]: the exact expected value of any [`Policy`](crate::robot::Policy)'s episodes, by enumerating
//!   every human and nature branch and re-deriving the robot's belief with eq. 2;
//! - [`evaluate_against`] and [`evaluate_best_response`]: the same exact enumeration with
//!   a human who really acts otherwise than the robot assumes (misspecification), or who
//!   best-responds to the deployed robot's strategy;
//! - [`rollout`]: a seeded Monte Carlo episode for a given true objective;
//! - [`most_likely_episode`]: the single most probable episode for a true objective;
//! - [`closed_loop`]: an episode of an online [`Robot`](crate::robot::Robot) against a
//!   [`SimulatedHuman`](humans::SimulatedHuman) who may follow another model than the
//!   robot assumes ([`humans`]);
//! - [`evaluate_robot`] and [`estimate`]: an online robot's value against a simulated
//!   human, exactly by enumeration or from closed-loop episodes with a standard error.
//!
//! Every function takes the [`CompiledGame`](crate::game::CompiledGame) and the true objective in the user's types,
//! checks that the policy or robot belongs to that game ([`crate::Error::WrongGame`]), and
//! returns typed [`Episode`](crate::game::Episode)s. Simulations draw from any [`rand::Rng`] of the re-exported
//! version ([`crate::rand`]); [`seeded`] makes the crate's portable, value-stable generator
//! ([`SimRng`], PCG-128), so the same seed gives the same episode on every platform and
//! release of `rand_pcg` 0.10.

mod closed_loop;
mod estimate;
mod forward;
pub mod humans;
mod simulate;

pub use closed_loop::closed_loop;
pub use estimate::{Estimate, estimate, estimate_observed};
pub use forward::{Evaluation, evaluate, evaluate_against, evaluate_best_response, evaluate_robot};
pub use simulate::{most_likely_episode, rollout};

use rand::SeedableRng;

use crate::error::{Error, Result};
use crate::limits::Meter;

/// The budget of one episode: each turn is a step of work and a stored step of memory
/// (its belief and labels), so a game without an end and a huge `max_turns` stop with
/// [`Error::BudgetExceeded`] instead of running out of memory.
pub(crate) struct EpisodeMeter {
    memory: Meter,
    work: Meter,
    /// The bytes a step holds outside the list of steps (its belief).
    step_heap: u64,
}

impl EpisodeMeter {
    /// The meter of an episode whose steps each hold `step_heap` bytes of their own (their
    /// belief) besides their place in the list, under `limits`.
    pub(crate) fn with_limits(limits: &crate::limits::Limits, step_heap: usize) -> Self {
        Self {
            memory: limits.memory_meter("bytes of an episode's steps"),
            work: limits.work_meter("turns of an episode"),
            step_heap: step_heap as u64 + 32,
        }
    }

    /// Counts one turn whose step goes into `steps`: a step of work, the step's own bytes,
    /// and, when the list is full, its growth (to twice its capacity), counted before the
    /// list grows.
    pub(crate) fn turn<T>(&mut self, steps: &mut Vec<T>) -> Result<()> {
        self.work.add(1)?;
        self.memory.add(self.step_heap)?;
        if steps.len() == steps.capacity() {
            let (cap, size) = (steps.capacity(), std::mem::size_of::<T>().max(1));
            let grown = cap.saturating_mul(2).max(4);
            self.memory.add(((grown - cap) as u64).saturating_mul(size as u64))?;
            steps.reserve_exact(grown - cap);
        }
        Ok(())
    }
}

/// [`Error::NonFinite`] for a return that overflowed.
pub(crate) fn check_return(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() { Ok(value) } else { Err(Error::NonFinite { what, context: None, value }) }
}

/// The crate's portable, value-stable random number generator: PCG-128 with 64-bit
/// output (`rand_pcg::Pcg64`, "Lcg128Xsl64"). Its outputs for a seed are fixed by the
/// algorithm, unlike `rand::rngs::StdRng`, which `rand` documents as not value-stable.
pub type SimRng = rand_pcg::Pcg64;

/// A [`SimRng`] seeded with `seed` (through `SeedableRng::seed_from_u64`).
///
/// # Example
/// ```
/// use cirl::rand::Rng;
/// let (mut a, mut b) = (cirl::eval::seeded(7), cirl::eval::seeded(7));
/// assert_eq!(a.next_u64(), b.next_u64());
/// ```
pub fn seeded(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}
