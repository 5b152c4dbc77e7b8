//! Human models.
//!
//! - [`boltzmann`]: the noisily rational choice rule of eq. 1, `π(a_H) ∝ exp(β·Q)`, with
//!   its rational limit β = ∞ ([`Rationality`]).
//! - [`literal`]: the human of the "standard IRL" baseline, who acts as if the robot
//!   already knew θ ([`LiteralHuman`]).
//!
//! The pedagogic human (eq. 4) is a fixed point of the Boltzmann rule and the belief
//! transition; it lives in [`crate::pedagogic`].

pub mod boltzmann;
pub mod literal;

pub use boltzmann::Rationality;
pub use literal::LiteralHuman;
