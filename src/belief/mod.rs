//! The robot's Bayesian belief over objectives and its transition (eq. 2).
//!
//! `b'(θ) ∝ π(a_H | θ)·b(θ)`: the human's action is the robot's only evidence about θ
//! (T does not depend on θ). When no objective in the support of `b` could have taken
//! the action (zero evidence), Bayes' rule is undefined: [`Belief::update`] returns
//! [`Error::ZeroEvidence`], and the solvers' belief transition
//! [`Belief::update_or_keep`] leaves the belief unchanged (an off-path action).

mod grid;

pub use grid::SimplexGrid;

use nalgebra::DVector;

use crate::error::{Error, Result, check_id, check_len};
use crate::game::ObjectiveId;
use crate::prob;

/// A validated probability distribution over the objectives Θ.
///
/// # Example
/// ```
/// use cirl::belief::Belief;
/// let b = Belief::uniform(2).unwrap();
/// let b = b.update(&[0.9, 0.3]).unwrap(); // eq. 2
/// assert!((b[0] - 0.75).abs() < 1e-15);
/// assert!(b.update(&[0.0, 0.0]).is_err()); // zero evidence
/// ```
#[derive(Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "Vec<f64>", into = "Vec<f64>")
)]
pub struct Belief {
    p: DVector<f64>,
}

/// `Belief([0.25, 0.75])`: the probabilities, without the storage's internals.
impl std::fmt::Debug for Belief {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("Belief").field(&self.p.as_slice()).finish()
    }
}

/// `[0.25, 0.75]`: the probabilities in objective order.
///
/// ```
/// use cirl::belief::Belief;
/// let b = Belief::new(vec![0.25, 0.75]).unwrap();
/// assert_eq!(b.to_string(), "[0.25, 0.75]");
/// assert_eq!(format!("{b:?}"), "Belief([0.25, 0.75])");
/// ```
impl std::fmt::Display for Belief {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.p.as_slice())
    }
}

impl Belief {
    /// A belief with probabilities `p` (one per objective).
    ///
    /// # Errors
    /// [`Error::EmptySet`] for an empty vector; [`Error::InvalidProbability`] for a
    /// negative, NaN or infinite entry; [`Error::NotADistribution`] if the entries do not
    /// sum to 1 within [`crate::tol::DISTRIBUTION_SUM`].
    ///
    /// # Example
    /// ```
    /// use cirl::belief::Belief;
    /// assert!(Belief::new(vec![0.2, 0.8]).is_ok());
    /// assert!(Belief::new(vec![0.2, 0.7]).is_err());
    /// ```
    pub fn new(p: Vec<f64>) -> Result<Self> {
        prob::check_distribution("belief", None, &p)?;
        Ok(Self { p: DVector::from_vec(p) })
    }

    /// The uniform belief over `n` objectives.
    ///
    /// # Errors
    /// [`Error::EmptySet`] if `n == 0`.
    pub fn uniform(n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::EmptySet { what: "belief", context: None });
        }
        Ok(Self { p: DVector::from_element(n, 1.0 / n as f64) })
    }

    /// The point mass on objective `k` of `n`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `k` is not one of the `n` objectives.
    ///
    /// # Example
    /// ```
    /// use cirl::{belief::Belief, game::ObjectiveId};
    /// assert_eq!(Belief::certain(3, ObjectiveId::new(1))?.as_slice(), &[0.0, 1.0, 0.0]);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn certain(n: usize, k: ObjectiveId) -> Result<Self> {
        check_id("objective", k.index(), n)?;
        let mut p = DVector::zeros(n);
        p[k.index()] = 1.0;
        Ok(Self { p })
    }

    /// Number of objectives.
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// Always `false`: a belief has at least one objective.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The probabilities as a slice.
    pub fn as_slice(&self) -> &[f64] {
        self.p.as_slice()
    }

    /// The probabilities as a nalgebra vector.
    pub fn as_vector(&self) -> &DVector<f64> {
        &self.p
    }

    /// The probability of objective `objective`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if the belief has no such objective.
    ///
    /// # Example
    /// ```
    /// use cirl::{belief::Belief, game::ObjectiveId};
    /// assert_eq!(Belief::uniform(2)?.get(ObjectiveId::new(1))?, 0.5);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn get(&self, objective: ObjectiveId) -> Result<f64> {
        Ok(self.p[check_id("objective", objective.index(), self.len())?])
    }

    /// The probabilities in objective order.
    ///
    /// # Example
    /// ```
    /// let b = cirl::belief::Belief::new(vec![0.25, 0.75])?;
    /// assert_eq!(b.iter().sum::<f64>(), 1.0);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn iter(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.p.iter().copied()
    }

    /// A belief the crate computed itself (a posterior of eq. 2, a prior it validated), or
    /// the empty placeholder of tables being built: not checked again, outside debug
    /// builds.
    pub(crate) fn trusted(p: DVector<f64>) -> Self {
        debug_assert!(p.is_empty() || crate::prob::check_distribution("belief", None, p.as_slice()).is_ok(), "{p:?}");
        Self { p }
    }

    /// Swaps the probabilities with `p`, which must be a distribution (as for
    /// [`trusted`](Self::trusted)): `p` gets the old ones. An update in place, with no
    /// allocation.
    pub(crate) fn swap_trusted(&mut self, p: &mut DVector<f64>) {
        debug_assert!(crate::prob::check_distribution("belief", None, p.as_slice()).is_ok(), "{p:?}");
        std::mem::swap(&mut self.p, p);
    }

    /// Copies `other`'s probabilities into this belief (in place when the lengths agree).
    pub(crate) fn assign(&mut self, other: &Belief) {
        if self.p.len() == other.p.len() {
            self.p.copy_from(&other.p);
        } else {
            self.p = other.p.clone();
        }
    }

    /// The probabilities as a `Vec`, copied.
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::belief::Belief::uniform(2)?.to_vec(), vec![0.5, 0.5]);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn to_vec(&self) -> Vec<f64> {
        self.p.as_slice().to_vec()
    }

    /// The probabilities as a `Vec`.
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::belief::Belief::uniform(2)?.into_vec(), vec![0.5, 0.5]);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn into_vec(self) -> Vec<f64> {
        self.p.data.into()
    }

    /// The evidence of an observation, `Σ_θ ℓ(θ)·b(θ)`: the probability the robot gives
    /// to the action whose likelihood is `ℓ(θ) = π(a_H | θ)`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if the likelihood's length differs from the belief's;
    /// [`Error::InvalidProbability`] for a negative, NaN or infinite likelihood.
    ///
    /// # Example
    /// ```
    /// let b = cirl::belief::Belief::new(vec![0.5, 0.5])?;
    /// assert_eq!(b.evidence(&[1.0, 0.0])?, 0.5);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn evidence(&self, likelihood: &[f64]) -> Result<f64> {
        self.check_likelihood(likelihood)?;
        Ok(self.p.iter().zip(likelihood).map(|(b, l)| l * b).sum())
    }

    /// Bayes' rule (eq. 2): `b'(θ) = ℓ(θ)·b(θ) / Σ_θ' ℓ(θ')·b(θ')`, where
    /// `likelihood[θ] = π(a_H | θ)` for the observed action.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if the likelihood's length differs from the belief's;
    /// [`Error::InvalidProbability`] for a negative, NaN or infinite likelihood;
    /// [`Error::ZeroEvidence`] if `Σ ℓ·b = 0` (no objective in the support could have
    /// taken the action).
    ///
    /// # Example
    /// ```
    /// use cirl::{Error, belief::Belief};
    /// let b = Belief::new(vec![0.5, 0.5])?;
    /// assert_eq!(b.update(&[1.0, 3.0])?.as_slice(), &[0.25, 0.75]);
    /// assert_eq!(b.update(&[0.0, 0.0]), Err(Error::ZeroEvidence));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn update(&self, likelihood: &[f64]) -> Result<Self> {
        self.check_likelihood(likelihood)?;
        let mut out = vec![0.0; self.len()];
        let evidence = posterior_into(self.as_slice(), |k| likelihood[k], &mut out);
        evidence.map(|_| Self { p: DVector::from_vec(out) }).ok_or(Error::ZeroEvidence)
    }

    /// The solvers' belief transition `f_b` (eq. 2 with the off-path rule): Bayes' rule,
    /// or the belief unchanged when the evidence is zero, i.e. when the human took an
    /// action that no objective in the support would take (off the equilibrium path).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] and [`Error::InvalidProbability`] for a bad likelihood,
    /// as [`update`](Self::update); zero evidence is not an error here.
    ///
    /// # Example
    /// ```
    /// use cirl::belief::Belief;
    /// let b = Belief::new(vec![1.0, 0.0])?;
    /// assert_eq!(b.update_or_keep(&[0.0, 1.0])?, b); // off path: unchanged
    /// assert_eq!(Belief::uniform(2)?.update_or_keep(&[0.0, 1.0])?.as_slice(), &[0.0, 1.0]);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn update_or_keep(&self, likelihood: &[f64]) -> Result<Self> {
        self.check_likelihood(likelihood)?;
        let mut out = vec![0.0; self.len()];
        transition_into(self.as_slice(), |k| likelihood[k], &mut out);
        Ok(Self { p: DVector::from_vec(out) })
    }

    fn check_likelihood(&self, likelihood: &[f64]) -> Result<()> {
        check_len("likelihood", self.len(), likelihood.len())?;
        prob::check_probabilities("likelihood", None, likelihood)
    }
}

impl TryFrom<Vec<f64>> for Belief {
    type Error = Error;
    fn try_from(p: Vec<f64>) -> Result<Self> {
        Self::new(p)
    }
}

impl From<Belief> for Vec<f64> {
    fn from(b: Belief) -> Vec<f64> {
        b.into_vec()
    }
}

impl std::ops::Index<ObjectiveId> for Belief {
    type Output = f64;
    fn index(&self, k: ObjectiveId) -> &f64 {
        &self.p[k.index()]
    }
}

/// Beliefs compare approximately entry by entry (through nalgebra's `approx` support), so
/// property tests can write `assert_relative_eq!(a, b, epsilon = 1e-12)`.
///
/// # Example
/// ```
/// use approx::assert_abs_diff_eq;
/// use cirl::belief::Belief;
/// let b = Belief::new(vec![0.25, 0.75]).unwrap();
/// assert_abs_diff_eq!(b.update(&[0.5, 0.5]).unwrap(), b, epsilon = 1e-15);
/// ```
impl approx::AbsDiffEq for Belief {
    type Epsilon = f64;
    fn default_epsilon() -> f64 {
        f64::EPSILON
    }
    fn abs_diff_eq(&self, other: &Self, epsilon: f64) -> bool {
        self.p.len() == other.p.len() && self.p.abs_diff_eq(&other.p, epsilon)
    }
}

impl approx::RelativeEq for Belief {
    fn default_max_relative() -> f64 {
        f64::EPSILON
    }
    fn relative_eq(&self, other: &Self, epsilon: f64, max_relative: f64) -> bool {
        self.p.len() == other.p.len() && self.p.relative_eq(&other.p, epsilon, max_relative)
    }
}

impl std::ops::Index<usize> for Belief {
    type Output = f64;
    fn index(&self, k: usize) -> &f64 {
        &self.p[k]
    }
}

/// Bayes' rule into `out`: `out[θ] = ℓ(θ)·b(θ) / Σ ℓ·b`. Returns the evidence `Σ ℓ·b`,
/// or `None` (leaving `out` untouched) when it is 0. `likelihood(θ)` must be finite and
/// non-negative; `out.len() == prior.len()`.
pub(crate) fn posterior_into(prior: &[f64], likelihood: impl Fn(usize) -> f64, out: &mut [f64]) -> Option<f64> {
    let evidence: f64 = prior.iter().enumerate().map(|(k, b)| likelihood(k) * b).sum();
    if evidence <= 0.0 || !evidence.is_finite() {
        return None;
    }
    for (k, o) in out.iter_mut().enumerate() {
        *o = likelihood(k) * prior[k] / evidence;
    }
    Some(evidence)
}

/// The solvers' belief transition `b' = f_b(b, π(a_H | ·))`: Bayes' rule, except that an
/// action with zero evidence (off the equilibrium path) leaves the belief unchanged.
/// Returns whether the action had positive evidence.
pub(crate) fn transition_into(prior: &[f64], likelihood: impl Fn(usize) -> f64, out: &mut [f64]) -> bool {
    if posterior_into(prior, likelihood, out).is_some() {
        true
    } else {
        out.copy_from_slice(prior);
        false
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
mod tests {
    use super::*;

    #[test]
    fn invalid_beliefs_are_errors() {
        assert!(matches!(Belief::new(vec![]), Err(Error::EmptySet { .. })));
        assert!(matches!(Belief::new(vec![0.5, 0.6]), Err(Error::NotADistribution { .. })));
        assert!(matches!(Belief::new(vec![1.5, -0.5]), Err(Error::InvalidProbability { index: 1, .. })));
        assert!(matches!(Belief::new(vec![f64::NAN, 1.0]), Err(Error::InvalidProbability { index: 0, .. })));
        assert!(matches!(Belief::uniform(0), Err(Error::EmptySet { .. })));
        assert!(matches!(Belief::certain(2, ObjectiveId::new(2)), Err(Error::IdOutOfRange { .. })));
    }

    #[test]
    fn invalid_likelihoods_are_errors() {
        let b = Belief::uniform(2).unwrap();
        assert!(matches!(b.update(&[1.0]), Err(Error::LengthMismatch { .. })));
        assert!(matches!(b.update(&[1.0, -0.1]), Err(Error::InvalidProbability { index: 1, .. })));
        assert!(matches!(b.update(&[f64::NAN, 0.1]), Err(Error::InvalidProbability { .. })));
        assert_eq!(b.update(&[0.0, 0.0]), Err(Error::ZeroEvidence));
    }

    #[test]
    fn zero_evidence_outside_support() {
        let b = Belief::certain(3, ObjectiveId::new(0)).unwrap();
        assert_eq!(b.update(&[0.0, 1.0, 1.0]), Err(Error::ZeroEvidence));
        let mut out = [9.0; 3];
        assert!(!transition_into(b.as_slice(), |k| [0.0, 1.0, 1.0][k], &mut out));
        assert_eq!(out, [1.0, 0.0, 0.0]);
    }
}
