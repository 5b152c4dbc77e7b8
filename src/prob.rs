//! Crate-internal checks for probability vectors, shared by the game compiler, the belief
//! and the human models.

use crate::error::{Error, Result};
use crate::tol;

/// Checks that `p` is a non-empty probability vector: every entry finite and `≥ 0`, and
/// `|Σ p − 1| ≤ tol::DISTRIBUTION_SUM`.
pub(crate) fn check_distribution(what: &'static str, context: Option<&dyn Fn() -> String>, p: &[f64]) -> Result<()> {
    let ctx = || context.map(|c| c());
    if p.is_empty() {
        return Err(Error::EmptySet { what, context: ctx() });
    }
    check_probabilities(what, context, p)?;
    let sum: f64 = p.iter().sum();
    if (sum - 1.0).abs() > tol::DISTRIBUTION_SUM {
        return Err(Error::NotADistribution { what, context: ctx(), sum, tolerance: tol::DISTRIBUTION_SUM });
    }
    Ok(())
}

/// Checks that every entry of `p` is finite and `≥ 0` (a likelihood need not sum to 1).
pub(crate) fn check_probabilities(what: &'static str, context: Option<&dyn Fn() -> String>, p: &[f64]) -> Result<()> {
    match p.iter().position(|v| !v.is_finite() || *v < 0.0) {
        Some(index) => Err(Error::InvalidProbability { what, context: context.map(|c| c()), index, value: p[index] }),
        None => Ok(()),
    }
}

/// Checks that `prior` is a distribution over `n` objectives.
pub(crate) fn check_prior(prior: &[f64], n: usize) -> Result<()> {
    if prior.len() != n {
        return Err(Error::LengthMismatch { what: "prior", expected: n, found: prior.len() });
    }
    check_distribution("prior", None, prior)
}

/// Checks that every entry of `v` is finite.
pub(crate) fn check_finite(what: &'static str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFiniteValue { what, index, value: v[index] }),
        None => Ok(()),
    }
}

/// Checks γ ∈ [0, 1] (NaN is out of range).
pub(crate) fn check_discount(discount: f64) -> Result<()> {
    if (0.0..=1.0).contains(&discount) {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: "discount", value: discount, expected: "a discount γ in [0, 1]" })
    }
}

/// Checks γ ∈ [0, 1] and the horizon rule (γ = 1 needs a horizon; a horizon is ≥ 1).
pub(crate) fn check_discount_horizon(discount: f64, horizon: Option<usize>) -> Result<()> {
    check_discount(discount)?;
    match horizon {
        Some(0) => {
            Err(Error::InvalidParameter { name: "horizon", value: 0.0, expected: "a horizon of at least 1 turn" })
        }
        None if discount >= 1.0 => Err(Error::MissingHorizon { discount }),
        _ => Ok(()),
    }
}
