//! The rational robot (eq. 3).
//!
//! `a_R* = argmax_aR Σ_θ b(θ) Σ_aH π(a_H | θ)·Q(a_H, a_R; θ)`. Ties go to the first robot
//! action in the game's order unless another is better by more than
//! [`crate::tol::ROBOT_TIE`].

use crate::error::{Error, Result};
use crate::{prob, tol};

/// The robot's objective of eq. 3 for one robot action:
/// `Σ_θ b(θ) Σ_aH π(a_H | θ)·Q(a_H; θ)`, with `policy` and `q` laid out action-major
/// (`h·|Θ| + θ`), as everywhere in the crate.
///
/// # Example
/// ```
/// // two objectives, one human action
/// let v = cirl::robot::expected_value(&[0.25, 0.75], &[1.0, 1.0], &[4.0, 0.0]);
/// assert_eq!(v, 1.0);
/// ```
pub fn expected_value(belief: &[f64], policy: &[f64], q: &[f64]) -> f64 {
    let nt = belief.len();
    policy.iter().zip(q).enumerate().map(|(i, (p, qv))| belief[i % nt] * p * qv).sum()
}

/// The infallible core of [`choose`]: the first index of the maximum unless a later one is
/// better by more than `tol::ROBOT_TIE`. `values` must be non-empty and finite.
pub(crate) fn argmax_first(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] + tol::ROBOT_TIE {
            best = i;
        }
    }
    best
}

/// The rational robot's choice (eq. 3) among robot actions with expected values `values`.
///
/// # Errors
/// [`Error::EmptySet`] if `values` is empty; [`Error::NonFiniteValue`] for NaN or ±∞.
///
/// # Example
/// ```
/// assert_eq!(cirl::robot::choose(&[1.0, 1.0 + 1e-13, 0.5]).unwrap(), 0); // a tie
/// assert_eq!(cirl::robot::choose(&[1.0, 1.1]).unwrap(), 1);
/// ```
pub fn choose(values: &[f64]) -> Result<usize> {
    if values.is_empty() {
        return Err(Error::EmptySet { what: "robot action values", context: None });
    }
    prob::check_finite("robot action values", values)?;
    Ok(argmax_first(values))
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_the_first_action() {
        assert_eq!(choose(&[0.0, 0.0, 0.0]).unwrap(), 0);
        assert_eq!(choose(&[0.0, 5e-13, 9e-13]).unwrap(), 0);
        assert_eq!(choose(&[0.0, 0.5, 0.5 + 1e-13]).unwrap(), 1);
        assert_eq!(choose(&[0.0, 0.5, 0.5 + 1e-11]).unwrap(), 2);
    }

    #[test]
    fn bad_values_are_errors() {
        assert!(matches!(choose(&[]), Err(Error::EmptySet { .. })));
        assert!(matches!(choose(&[0.0, f64::NAN]), Err(Error::NonFiniteValue { index: 1, .. })));
    }

    #[test]
    fn expected_value_weights_by_belief_and_policy() {
        // 2 objectives × 2 actions, action-major
        let b = [0.5, 0.5];
        let pi = [1.0, 0.0, 0.0, 1.0];
        let q = [2.0, 9.0, 9.0, 4.0];
        assert_eq!(expected_value(&b, &pi, &q), 0.5 * 2.0 + 0.5 * 4.0);
    }
}
