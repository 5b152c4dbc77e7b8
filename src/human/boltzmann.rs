//! The Boltzmann (soft-max) noisily rational human of eq. 1.

use crate::error::{Error, Result};
use crate::{prob, tol};

/// The human's rationality coefficient β of eq. 1: `π(a_H) ∝ exp(β·Q(a_H))`.
///
/// β ∈ (0, ∞) is the Boltzmann human; β = ∞ ([`Rationality::rational`]) is the rational
/// limit, uniform over the actions whose Q is within [`tol::RATIONAL_TIE`] of the maximum.
///
/// # Example
/// ```
/// use cirl::human::Rationality;
/// let h = Rationality::boltzmann(1.0).unwrap();
/// let p = h.policy(&[0.0, 2f64.ln()]).unwrap();
/// assert!((p[1] - 2.0 / 3.0).abs() < 1e-12);
/// assert_eq!(Rationality::rational().policy(&[1.0, 3.0, 3.0]).unwrap(), vec![0.0, 0.5, 0.5]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rationality {
    beta: f64,
}

impl Rationality {
    /// A Boltzmann human with coefficient `beta`; `f64::INFINITY` gives the rational human.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`name: "beta"`) if `beta` is NaN or `≤ 0`.
    ///
    /// # Example
    /// ```
    /// use cirl::human::Rationality;
    /// assert_eq!(Rationality::boltzmann(2.5).unwrap().beta(), 2.5);
    /// assert!(Rationality::boltzmann(0.0).is_err());
    /// ```
    pub fn boltzmann(beta: f64) -> Result<Self> {
        if beta.is_nan() || beta <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "beta",
                value: beta,
                expected: "a rationality coefficient β > 0 (or +∞ for the rational human)",
            });
        }
        Ok(Self { beta })
    }

    /// The rational human, β = ∞.
    ///
    /// # Example
    /// ```
    /// assert!(cirl::human::Rationality::rational().is_rational());
    /// ```
    pub fn rational() -> Self {
        Self { beta: f64::INFINITY }
    }

    /// β (`f64::INFINITY` for the rational human).
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::human::Rationality::rational().beta(), f64::INFINITY);
    /// ```
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Whether this is the rational limit β = ∞.
    ///
    /// # Example
    /// ```
    /// assert!(!cirl::human::Rationality::boltzmann(5.0).unwrap().is_rational());
    /// ```
    pub fn is_rational(&self) -> bool {
        self.beta == f64::INFINITY
    }

    /// `π(a_H) ∝ exp(β·Q(a_H))` for the action values `q`, computed stably (subtracting
    /// the maximum); for β = ∞, uniform over `{a : Q(a) ≥ max Q − 1e-9}`.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for an empty `q`; [`Error::NonFiniteValue`] if an entry is NaN
    /// or infinite.
    ///
    /// # Example
    /// ```
    /// let p = cirl::human::Rationality::boltzmann(1e-9).unwrap().policy(&[0.0, 5.0]).unwrap();
    /// assert!((p[0] - 0.5).abs() < 1e-8); // β → 0: uniform
    /// ```
    pub fn policy(&self, q: &[f64]) -> Result<Vec<f64>> {
        if q.is_empty() {
            return Err(Error::EmptySet { what: "human action values", context: None });
        }
        prob::check_finite("human action values", q)?;
        let mut out = vec![0.0; q.len()];
        self.policy_strided(q.len(), |i| q[i], |i, p| out[i] = p);
        Ok(out)
    }

    /// The infallible core of [`policy`](Self::policy) over `n ≥ 1` finite values read by
    /// `q(i)` and written by `write(i, p)` (so that callers can use strided storage).
    pub(crate) fn policy_strided(&self, n: usize, q: impl Fn(usize) -> f64, mut write: impl FnMut(usize, f64)) {
        let max = (0..n).map(&q).fold(f64::NEG_INFINITY, f64::max);
        if self.is_rational() {
            let best = (0..n).filter(|&i| q(i) >= max - tol::RATIONAL_TIE).count() as f64;
            for i in 0..n {
                write(i, if q(i) >= max - tol::RATIONAL_TIE { 1.0 / best } else { 0.0 });
            }
        } else {
            let z: f64 = (0..n).map(|i| (self.beta * (q(i) - max)).exp()).sum();
            for i in 0..n {
                write(i, (self.beta * (q(i) - max)).exp() / z);
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn boltzmann_matches_closed_form() {
        let p = Rationality::boltzmann(2.0).unwrap().policy(&[0.0, 1.0]).unwrap();
        let e = (2.0f64).exp();
        assert_relative_eq!(p[1], e / (1.0 + e), epsilon = 1e-15);
        assert_relative_eq!(p[0] + p[1], 1.0, epsilon = 1e-15);
    }

    #[test]
    fn huge_values_do_not_overflow() {
        let p = Rationality::boltzmann(50.0).unwrap().policy(&[1e6, 1e6 - 1.0]).unwrap();
        assert!(p.iter().all(|x| x.is_finite()));
        assert_relative_eq!(p[0], 1.0 / (1.0 + (-50.0f64).exp()), epsilon = 1e-15);
    }

    #[test]
    fn rational_ties_within_tolerance() {
        let p = Rationality::rational().policy(&[1.0, 1.0 - 5e-10, 0.5]).unwrap();
        assert_eq!(p, vec![0.5, 0.5, 0.0]);
        let p = Rationality::rational().policy(&[1.0, 1.0 - 2e-9]).unwrap();
        assert_eq!(p, vec![1.0, 0.0]);
    }

    #[test]
    fn infinite_beta_is_rational() {
        assert!(Rationality::boltzmann(f64::INFINITY).unwrap().is_rational());
    }

    #[test]
    fn bad_beta_and_bad_values_are_errors() {
        for beta in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
            assert!(matches!(Rationality::boltzmann(beta), Err(Error::InvalidParameter { name: "beta", .. })));
        }
        let h = Rationality::rational();
        assert!(matches!(h.policy(&[]), Err(Error::EmptySet { .. })));
        assert!(matches!(h.policy(&[1.0, f64::NAN]), Err(Error::NonFiniteValue { index: 1, .. })));
        assert!(matches!(h.policy(&[f64::INFINITY]), Err(Error::NonFiniteValue { index: 0, .. })));
    }
}
