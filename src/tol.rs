//! Every numerical tolerance of the crate, named in one place.
//!
//! These values are part of the semantics (`docs/semantics.md`, section 8): changing one can change
//! which action or which equilibrium a solver returns.

/// A probability vector is accepted when `|Σ p − 1| ≤ DISTRIBUTION_SUM`.
pub const DISTRIBUTION_SUM: f64 = 1e-9;

/// The rational human (β = ∞) is uniform over the actions whose Q is within this of the
/// maximum.
pub const RATIONAL_TIE: f64 = 1e-9;

/// The robot keeps the first action in the game's order unless another is better by
/// more than this (eq. 3 tie rule).
pub const ROBOT_TIE: f64 = 1e-12;

/// The pedagogic fixed point (eq. 4) has converged when `max |Δπ| < FIXED_POINT`.
pub const FIXED_POINT: f64 = 1e-12;

/// At most this many fixed-point iterations per start; a node that needs more is
/// counted as not converged.
pub const FIXED_POINT_MAX_ITER: usize = 500;

/// Equilibrium selection: the uniform-start fixed point replaces the literal-start one
/// only if its expected value is larger by more than this.
pub const SELECTION: f64 = 1e-12;

/// The exact solver memoises nodes on the belief rounded to this grid.
pub const MEMO_ROUNDING: f64 = 1e-10;

/// Pointwise dominance pruning of α-vectors: `u` dominates `v` when
/// `u(θ) ≥ v(θ) − PRUNE` for every θ (the earlier of two equal vectors is kept).
pub const PRUNE: f64 = 1e-12;

/// The stationary literal human (γ < 1, no horizon) iterates `V_lit` until
/// `max |ΔV| ≤ LITERAL_RESIDUAL`.
pub const LITERAL_RESIDUAL: f64 = 1e-12;

/// At most this many sweeps for the stationary literal human.
pub const LITERAL_MAX_SWEEPS: usize = 100_000;

/// A fit of β ([`crate::human::fit_beta`]) locates the maximum-likelihood β and the ends of
/// its interval to within this in `ln β` (a relative precision of about 1e-6 in β).
pub const FIT_LOG_BETA: f64 = 1e-6;

/// A fit of β takes the log-likelihood to have reached its rational limit ℓ(∞) when
/// `|ℓ(β) − ℓ(∞)| ≤ FIT_LIMIT·(1 + |ℓ(∞)|)`, and reports β = ∞ when no β scanned does
/// better than ℓ(∞) by more than that.
pub const FIT_LIMIT: f64 = 1e-9;
