//! The settings of eq. 4's fixed points: which one a solver selects ([`Selection`], from
//! which [`Start`]), how each run iterates ([`FixedPointOptions`]), and both together with
//! the enumeration of [`Selection::Enumerated`] ([`EquilibriumOptions`]).

use super::Enumeration;
use crate::error::{Error, Result, check_param};
use crate::human::HumanKind;
use crate::tol;

/// Equilibrium selection among the fixed points of eq. 4.
///
/// # Example
/// ```
/// use cirl::pedagogic::Selection;
/// assert_eq!(Selection::default(), Selection::PayoffDominant);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum Selection {
    /// Iterate from the literal and from the uniform policy and keep the fixed point with
    /// the larger `Σ_θ b(θ) Σ_aH π·Q`; the uniform start replaces the literal one only if
    /// better by more than [`tol::SELECTION`]. When the literal policy is itself uniform
    /// the two starts coincide and one run is made.
    #[default]
    PayoffDominant,
    /// Iterate from the literal policy only.
    LiteralStart,
    /// Iterate from the uniform policy only.
    UniformStart,
    /// Payoff-dominant over a richer start set: the literal and the uniform policy as for
    /// [`PayoffDominant`](Self::PayoffDominant), then every deterministic signalling
    /// convention (when there are at most [`Enumeration::max_conventions`]) and
    /// [`Enumeration::random_starts`] seeded random policies ([`Start`]). A convention or
    /// random start replaces the best fixed point so far only if its run converged and
    /// it is better by more than [`tol::SELECTION`]; the first start wins ties. The
    /// enumeration settings are [`EquilibriumOptions::with_enumeration`]'s. At the last turn,
    /// where `Q(π) = r` for every π, every start reaches `rule(r)` in one step, so the
    /// belief-tree and belief-grid solvers run only the literal and uniform starts there.
    Enumerated,
}

/// How a solver that computes the pedagogic equilibrium of eq. 4 (the belief-tree
/// [`ExactSolver`](crate::solver::ExactSolver) and the belief-grid
/// [`GridSolver`](crate::solver::GridSolver)) finds and selects it: the [`Selection`]
/// among the fixed points, the [`FixedPointOptions`] of each run, and the [`Enumeration`]
/// of [`Selection::Enumerated`]. These belong to the solution concept, not to the human:
/// solvers without a fixed point (conditional plans, POMCP) have no such setting.
///
/// # Example
/// ```
/// use cirl::pedagogic::{EquilibriumOptions, FixedPointOptions, Selection};
/// let o = EquilibriumOptions::default();
/// assert_eq!(o.selection(), Selection::PayoffDominant);
/// let o = o.with_selection(Selection::UniformStart).with_fixed_point(FixedPointOptions::default().strict(true));
/// assert!(o.fixed_point().is_strict());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EquilibriumOptions {
    pub(super) selection: Selection,
    pub(super) fixed_point: FixedPointOptions,
    #[cfg_attr(feature = "serde", serde(default))]
    pub(super) enumeration: Enumeration,
}

impl EquilibriumOptions {
    /// The same options with another selection.
    pub fn with_selection(self, selection: Selection) -> Self {
        Self { selection, ..self }
    }

    /// The same options with other fixed-point options (validated when they were built).
    pub fn with_fixed_point(self, fixed_point: FixedPointOptions) -> Self {
        Self { fixed_point, ..self }
    }

    /// The same options with another start set for [`Selection::Enumerated`] (validated
    /// when it was built; other selections do not use it).
    pub fn with_enumeration(self, enumeration: Enumeration) -> Self {
        Self { enumeration, ..self }
    }

    /// The equilibrium selection.
    pub fn selection(&self) -> Selection {
        self.selection
    }

    /// The fixed-point options of eq. 4.
    pub fn fixed_point(&self) -> &FixedPointOptions {
        &self.fixed_point
    }

    /// The start set of [`Selection::Enumerated`].
    pub fn enumeration(&self) -> &Enumeration {
        &self.enumeration
    }

    /// Whether a solve with these options and a human of `kind` reads the literal human's
    /// table: the literal human's policy, or a selection that starts from it.
    pub(crate) fn needs_literal(&self, kind: HumanKind) -> bool {
        kind == HumanKind::Literal || self.selection != Selection::UniformStart
    }

    /// These options with `selection`, for a human of `kind`.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for the literal human, whose policy is not a fixed point.
    pub(crate) fn select_for(self, kind: HumanKind, selection: Selection) -> Result<Self> {
        if kind == HumanKind::Literal {
            let reason = "the literal human's policy is fixed (π_lit), not a fixed point of eq. 4".to_string();
            return Err(Error::Unsupported { what: "an equilibrium selection for the literal human", reason });
        }
        Ok(self.with_selection(selection))
    }
}

/// Which start a fixed point was reached from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum Start {
    /// The literal human's policy ([`crate::human::LiteralHuman`]).
    Literal,
    /// The uniform policy.
    Uniform,
    /// A deterministic signalling convention: objective θ plays action
    /// `(c / |A_H|^θ) mod |A_H|` with probability 1, for the index `c`
    /// ([`Selection::Enumerated`], [`equilibria`](super::equilibria)).
    Convention(usize),
    /// The `k`-th seeded random policy: each column drawn uniformly from the simplex
    /// (a flat Dirichlet) from [`Enumeration::seed`] and `k`.
    Random(usize),
}

/// Settings of the fixed-point iteration of eq. 4, validated when set.
///
/// - tolerance: stop when `max |Δπ|` is below it (default [`tol::FIXED_POINT`] = 1e-12);
/// - max iterations: at most this many evaluations of `Q(π)` per start (default
///   [`tol::FIXED_POINT_MAX_ITER`] = 500);
/// - damping α ∈ (0, 1]: iterate `π ← (1 − α)·π + α·rule(Q(π))`; the default α = 1 is the
///   plain iteration, and damping leaves the fixed points themselves unchanged (a damped
///   iteration stops at a point with `rule(Q(π)) ≈ π` too);
/// - strict: a run that hits the iteration cap is [`Error::NotConverged`] instead of a
///   counted, reported non-convergence (default off).
///
/// # Example
/// ```
/// use cirl::pedagogic::FixedPointOptions;
/// let o = FixedPointOptions::default();
/// assert_eq!((o.tolerance(), o.max_iterations(), o.damping(), o.is_strict()), (1e-12, 500, 1.0, false));
/// let o = o.with_tolerance(1e-10)?.with_max_iterations(50)?.with_damping(0.5)?.strict(true);
/// assert_eq!(o.max_iterations(), 50);
/// assert!(FixedPointOptions::default().with_tolerance(0.0).is_err());
/// assert!(FixedPointOptions::default().with_damping(1.5).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "FixedPointData"))]
#[non_exhaustive]
pub struct FixedPointOptions {
    pub(super) tolerance: f64,
    pub(super) max_iterations: usize,
    pub(super) damping: f64,
    pub(super) strict: bool,
}

impl Default for FixedPointOptions {
    fn default() -> Self {
        Self { tolerance: tol::FIXED_POINT, max_iterations: tol::FIXED_POINT_MAX_ITER, damping: 1.0, strict: false }
    }
}

impl FixedPointOptions {
    /// The convergence tolerance on `max |Δπ|`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless it is finite and > 0.
    pub fn with_tolerance(self, tolerance: f64) -> Result<Self> {
        check_param(tolerance.is_finite() && tolerance > 0.0, "tolerance", tolerance, "a positive, finite tolerance")?;
        Ok(Self { tolerance, ..self })
    }

    /// The iteration cap per start.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    pub fn with_max_iterations(self, max_iterations: usize) -> Result<Self> {
        check_param(max_iterations != 0, "max_iterations", 0.0, "at least 1 iteration")?;
        Ok(Self { max_iterations, ..self })
    }

    /// The damping factor α of `π ← (1 − α)·π + α·rule(Q(π))`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `α ∈ (0, 1]`.
    pub fn with_damping(self, damping: f64) -> Result<Self> {
        check_param(damping > 0.0 && damping <= 1.0, "damping", damping, "a damping factor in (0, 1]")?;
        Ok(Self { damping, ..self })
    }

    /// Whether a run that hits the iteration cap is an error ([`Error::NotConverged`]).
    pub fn strict(self, strict: bool) -> Self {
        Self { strict, ..self }
    }

    /// The tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The iteration cap per start.
    pub fn max_iterations(&self) -> usize {
        self.max_iterations
    }

    /// The damping factor α (1: plain iteration).
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// Whether non-convergence is an error.
    pub fn is_strict(&self) -> bool {
        self.strict
    }
}

/// The serialized form of [`FixedPointOptions`]; deserializing validates it.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct FixedPointData {
    tolerance: f64,
    max_iterations: usize,
    damping: f64,
    strict: bool,
}

#[cfg(feature = "serde")]
impl TryFrom<FixedPointData> for FixedPointOptions {
    type Error = Error;
    fn try_from(d: FixedPointData) -> Result<Self> {
        Ok(Self::default()
            .with_tolerance(d.tolerance)?
            .with_max_iterations(d.max_iterations)?
            .with_damping(d.damping)?
            .strict(d.strict))
    }
}
