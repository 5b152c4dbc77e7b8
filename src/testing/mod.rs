//! Property testing for users of the crate (feature `proptest`): strategies for beliefs,
//! likelihoods, policies and random finite CIRL games, and checkers that assert the laws
//! of eq. 2 (the belief update) and of a choice rule (eq. 1 and its kin) for any function
//! a user passes in.
//!
//! The strategies return [`proptest`] strategies of the re-exported version
//! ([`crate::proptest`]), so a user's crate needs no proptest dependency of its own.
//!
//! # Example
//! A complete property test of a user's own belief update, here one computed in log
//! space, against the crate's laws and against the crate's own update:
//! ```
//! use cirl::belief::Belief;
//! use cirl::proptest::prelude::*;
//! use cirl::testing;
//!
//! /// b'(θ) ∝ exp(ln ℓ(θ) + ln b(θ)), normalised by the log-sum-exp.
//! fn log_update(b: &Belief, likelihood: &[f64]) -> cirl::Result<Belief> {
//!     if likelihood.len() != b.len() {
//!         let (expected, found) = (b.len(), likelihood.len());
//!         return Err(cirl::Error::LengthMismatch { what: "likelihood", expected, found });
//!     }
//!     let logs: Vec<f64> = b.iter().zip(likelihood).map(|(p, l)| p.ln() + l.ln()).collect();
//!     let max = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
//!     if max == f64::NEG_INFINITY {
//!         return Err(cirl::Error::ZeroEvidence);
//!     }
//!     let z: f64 = logs.iter().map(|x| (x - max).exp()).sum();
//!     Belief::new(logs.iter().map(|x| (x - max).exp() / z).collect())
//! }
//!
//! // Every law of eq. 2, on 256 generated cases (deterministic).
//! testing::check_belief_laws(log_update, 256).unwrap();
//!
//! // Or a property of your own, with the crate's strategies.
//! let mut runner = cirl::proptest::test_runner::TestRunner::deterministic();
//! let cases = testing::belief(3).prop_flat_map(|b| (Just(b), testing::likelihood(3)));
//! runner
//!     .run(&cases, |(b, l)| {
//!         if let (Ok(ours), Ok(theirs)) = (log_update(&b, &l), b.update(&l)) {
//!             prop_assert!(cirl::approx::abs_diff_eq!(ours, theirs, epsilon = 1e-12));
//!         }
//!         Ok(())
//!     })
//!     .unwrap();
//! ```

mod games;
mod laws;
mod strategies;

pub use games::{RandomGameConfig, random_game};
pub use laws::{LawViolation, check_belief_laws, check_choice_rule_laws};
pub use strategies::{belief, likelihood, policy, q_values};
