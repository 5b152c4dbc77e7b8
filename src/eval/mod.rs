//! Evaluation and simulation of a solved game.
//!
//! - [`evaluate`]: the exact expected value of a [`Solution`](crate::solver::Solution)'s policies, by enumerating
//!   every human and nature branch and re-deriving the robot's belief with eq. 2;
//! - [`rollout`]: seeded Monte Carlo episodes for a given true objective;
//! - [`most_likely_episode`]: the single most probable episode for a true objective.

mod forward;
mod simulate;

pub use forward::{Evaluation, evaluate};
pub use simulate::{Step, Trajectory, most_likely_episode, rollout};
