//! The pedagogic fixed-point backup (eq. 4) and equilibrium selection.
//!
//! At a node (turn t, state s, belief b) and for one robot action `a_R`, the human's
//! policy for every θ is a fixed point `π = softmax_β(Q(π))` with
//!
//! `Q(π)[a_H][θ] = r(s, a_H, a_R; θ) + γ·C(a_H, f_b(b, π(a_H | ·)))[θ]`,
//!
//! where `C(a_H, b')[θ] = Σ_s' T(s' | s, a_H, a_R)·V_{t+1}(s', b')[θ]` is the continuation
//! the caller supplies (a solver recursing into the next turn) and `f_b` is the belief
//! transition of eq. 2 ([`crate::belief::transition_into`]). The iteration
//! `π ← softmax_β(Q(π))` stops when `max |Δπ| <` [`tol::FIXED_POINT`], after at most
//! [`tol::FIXED_POINT_MAX_ITER`] iterations; a run that did not converge is reported.
//!
//! The fixed point is not unique (paper §4). [`Selection`] chooses among the fixed points
//! reached from the literal policy and from the uniform policy.
//!
//! Every policy and Q block here is laid out action-major: entry `h·|Θ| + θ`.

use crate::belief;
use crate::error::{Error, Result};
use crate::human::Rationality;
use crate::{prob, robot, tol};

/// The continuation of a stage: `continuation(h, b', out)` writes
/// `out[θ] = Σ_s' T(s' | s, h, a_R)·V_{t+1}(s', b')[θ]`.
pub type Continuation<'a> = dyn FnMut(usize, &[f64], &mut [f64]) + 'a;

/// Equilibrium selection among the fixed points of eq. 4.
///
/// # Example
/// ```
/// use cirl::pedagogic::Selection;
/// assert_eq!(Selection::default(), Selection::PayoffDominant);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Selection {
    /// Iterate from the literal and from the uniform policy and keep the fixed point with
    /// the larger `Σ_θ b(θ) Σ_aH π·Q`; the uniform start replaces the literal one only if
    /// better by more than [`tol::SELECTION`].
    #[default]
    PayoffDominant,
    /// Iterate from the literal policy only.
    LiteralStart,
    /// Iterate from the uniform policy only.
    UniformStart,
}

/// Which start a fixed point was reached from.
///
/// # Example
/// ```
/// assert_ne!(cirl::pedagogic::Start::Literal, cirl::pedagogic::Start::Uniform);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// The literal human's policy ([`crate::human::LiteralHuman`]).
    Literal,
    /// The uniform policy.
    Uniform,
}

/// Convergence settings of the fixed-point iteration.
///
/// # Example
/// ```
/// let o = cirl::pedagogic::FixedPointOptions::default();
/// assert_eq!((o.tolerance, o.max_iterations), (1e-12, 500));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPointOptions {
    /// Stop when `max |Δπ|` is below this.
    pub tolerance: f64,
    /// At most this many evaluations of `Q(π)` per start.
    pub max_iterations: usize,
}

impl Default for FixedPointOptions {
    fn default() -> Self {
        Self { tolerance: tol::FIXED_POINT, max_iterations: tol::FIXED_POINT_MAX_ITER }
    }
}

/// One stage of eq. 4: the belief, the immediate rewards and the literal start.
///
/// # Example
/// ```
/// let stage = cirl::pedagogic::Stage { belief: &[0.5, 0.5], reward: &[0.0; 4], literal: None };
/// assert_eq!(stage.belief.len(), 2);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Stage<'a> {
    /// `b(θ)`, length |Θ|.
    pub belief: &'a [f64],
    /// `r(s, a_H, a_R; θ)`, action-major `|A_H| × |Θ|`.
    pub reward: &'a [f64],
    /// The literal human's policy, laid out as `reward`; needed unless the selection is
    /// [`Selection::UniformStart`].
    pub literal: Option<&'a [f64]>,
}

/// The selected fixed point of one stage.
///
/// # Example
/// See [`Backup::solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct FixedPoint {
    /// `π(a_H | θ)`, action-major.
    pub policy: Vec<f64>,
    /// `Q(π)(a_H; θ)`, action-major; consistent with `policy`.
    pub q: Vec<f64>,
    /// `V(θ) = Σ_aH π(a_H | θ)·Q(a_H; θ)`.
    pub value: Vec<f64>,
    /// `Σ_θ b(θ)·V(θ)`, the robot's objective of eq. 3 for this `a_R`.
    pub expected: f64,
    /// Where the selected fixed point was reached from.
    pub start: Start,
    /// Starts iterated (1, or 2 for [`Selection::PayoffDominant`] unless the literal
    /// policy is the uniform one).
    pub runs: usize,
    /// Evaluations of `Q(π)` over every start tried.
    pub iterations: usize,
    /// Starts tried that did not converge (0, 1 or 2).
    pub nonconverged: usize,
}

/// The pedagogic backup of eq. 4 for one (node, robot action), with equilibrium selection.
///
/// # Example
/// The paper's §4 example as one stage: the human presses blue (0) or red (1); the robot
/// then fetches the object it believes she wants. The continuation is the value of that
/// fetch, `b'(θ)` for the objective θ (fetch the more likely colour, split on a tie).
/// From the literal start (the uniform policy here, since no press earns a reward),
/// the fixed point has no information; from a slightly informative start both
/// conventions are reachable, which is why selection matters.
/// ```
/// use cirl::human::Rationality;
/// use cirl::pedagogic::{Backup, Selection, Stage};
///
/// let backup = Backup::new(Rationality::boltzmann(5.0).unwrap(), 1.0).unwrap();
/// let stage = Stage { belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&[0.5; 4]) };
/// let mut fetch = |_h: usize, b: &[f64], out: &mut [f64]| {
///     let pick = if b[0] > b[1] { [1.0, 0.0] } else if b[1] > b[0] { [0.0, 1.0] } else { [0.5, 0.5] };
///     out.copy_from_slice(&pick);
/// };
/// let fp = backup.solve(&stage, &mut fetch).unwrap();
/// assert_eq!(fp.nonconverged, 0);
/// assert!((fp.expected - 0.5).abs() < 1e-12); // the babbling equilibrium
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backup {
    rationality: Rationality,
    discount: f64,
    selection: Selection,
    options: FixedPointOptions,
}

impl Backup {
    /// A backup with the default [`Selection`] and [`FixedPointOptions`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `discount ∉ [0, 1]`.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::Backup};
    /// assert!(Backup::new(Rationality::rational(), 0.95).is_ok());
    /// assert!(Backup::new(Rationality::rational(), -1.0).is_err());
    /// ```
    pub fn new(rationality: Rationality, discount: f64) -> Result<Self> {
        prob::check_discount(discount)?;
        Ok(Self { rationality, discount, selection: Selection::default(), options: FixedPointOptions::default() })
    }

    /// The same backup with another selection rule.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::{Backup, Selection}};
    /// let b = Backup::new(Rationality::rational(), 1.0).unwrap().with_selection(Selection::UniformStart);
    /// assert_eq!(b.selection(), Selection::UniformStart);
    /// ```
    pub fn with_selection(mut self, selection: Selection) -> Self {
        self.selection = selection;
        self
    }

    /// The same backup with other convergence settings.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a tolerance that is not positive and finite, or 0
    /// iterations.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::{Backup, FixedPointOptions}};
    /// let b = Backup::new(Rationality::rational(), 1.0).unwrap();
    /// assert!(b.with_options(FixedPointOptions { tolerance: 1e-10, max_iterations: 100 }).is_ok());
    /// assert!(b.with_options(FixedPointOptions { tolerance: 0.0, max_iterations: 100 }).is_err());
    /// ```
    pub fn with_options(mut self, options: FixedPointOptions) -> Result<Self> {
        if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
            return Err(Error::InvalidParameter {
                name: "tolerance",
                value: options.tolerance,
                expected: "a positive, finite tolerance",
            });
        }
        if options.max_iterations == 0 {
            return Err(Error::InvalidParameter {
                name: "max_iterations",
                value: 0.0,
                expected: "at least 1 iteration",
            });
        }
        self.options = options;
        Ok(self)
    }

    /// The selection rule.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::{Backup, Selection}};
    /// assert_eq!(Backup::new(Rationality::rational(), 1.0).unwrap().selection(), Selection::PayoffDominant);
    /// ```
    pub fn selection(&self) -> Selection {
        self.selection
    }

    /// Solves the stage's fixed point under the selection rule.
    ///
    /// `continuation(h, b', out)` must write `out[θ] = Σ_s' T(s' | s, h, a_R)·V_{t+1}(s', b')[θ]`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if `reward` (or `literal`) is not `|A_H| × |Θ|` or empty;
    /// [`Error::EmptySet`] if no literal policy is given and the selection needs one;
    /// the belief's and the literal policy's distribution errors; [`Error::NonFiniteValue`]
    /// for a non-finite reward.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::{Backup, Stage}};
    /// // One objective, two actions, no future: the fixed point is softmax(r) at once.
    /// let b = Backup::new(Rationality::boltzmann(1.0).unwrap(), 1.0).unwrap();
    /// let stage = Stage { belief: &[1.0], reward: &[0.0, 2f64.ln()], literal: Some(&[0.5, 0.5]) };
    /// let fp = b.solve(&stage, &mut |_, _, out: &mut [f64]| out.fill(0.0)).unwrap();
    /// assert!((fp.policy[1] - 2.0 / 3.0).abs() < 1e-12);
    /// ```
    pub fn solve(&self, stage: &Stage<'_>, continuation: &mut Continuation<'_>) -> Result<FixedPoint> {
        let nt = stage.belief.len();
        prob::check_distribution("belief", None, stage.belief)?;
        if stage.reward.is_empty() || !stage.reward.len().is_multiple_of(nt) {
            return Err(Error::LengthMismatch {
                what: "reward",
                expected: nt * (stage.reward.len() / nt).max(1),
                found: stage.reward.len(),
            });
        }
        prob::check_finite("reward", stage.reward)?;
        let nh = stage.reward.len() / nt;
        match (stage.literal, self.selection) {
            (None, Selection::UniformStart) => {}
            (None, _) => return Err(Error::EmptySet { what: "literal policy", context: None }),
            (Some(lit), _) => {
                if lit.len() != stage.reward.len() {
                    return Err(Error::LengthMismatch {
                        what: "literal policy",
                        expected: stage.reward.len(),
                        found: lit.len(),
                    });
                }
                for th in 0..nt {
                    let col: Vec<f64> = (0..nh).map(|h| lit[h * nt + th]).collect();
                    prob::check_distribution("literal policy", None, &col)?;
                }
            }
        }
        Ok(self.run(stage, continuation))
    }

    /// The infallible core of [`solve`](Self::solve) for validated input.
    pub(crate) fn run(&self, stage: &Stage<'_>, continuation: &mut Continuation<'_>) -> FixedPoint {
        let n = stage.reward.len();
        let nt = stage.belief.len();
        let uniform = || vec![1.0 / (n / nt) as f64; n];
        match self.selection {
            Selection::LiteralStart => {
                self.iterate(stage, stage.literal.expect("validated").to_vec(), Start::Literal, continuation)
            }
            Selection::UniformStart => self.iterate(stage, uniform(), Start::Uniform, continuation),
            Selection::PayoffDominant => {
                let literal = stage.literal.expect("validated");
                let lit = self.iterate(stage, literal.to_vec(), Start::Literal, continuation);
                let uniform = uniform();
                if literal.iter().zip(&uniform).all(|(a, b)| a.to_bits() == b.to_bits()) {
                    // The two starts coincide, so do their fixed points: the literal one is kept.
                    return lit;
                }
                let uni = self.iterate(stage, uniform, Start::Uniform, continuation);
                let (iterations, nonconverged) = (lit.iterations + uni.iterations, lit.nonconverged + uni.nonconverged);
                let mut best = if uni.expected > lit.expected + tol::SELECTION { uni } else { lit };
                best.runs = 2;
                best.iterations = iterations;
                best.nonconverged = nonconverged;
                best
            }
        }
    }

    /// Evaluates `Q(π)` for a fixed policy `π` (no iteration): the literal human model,
    /// where the likelihood of eq. 2 is `π_lit` itself.
    pub(crate) fn evaluate(
        &self,
        stage: &Stage<'_>,
        policy: Vec<f64>,
        continuation: &mut Continuation<'_>,
    ) -> FixedPoint {
        let mut scratch = Scratch::new(stage.belief.len());
        let mut q = vec![0.0; policy.len()];
        self.q_of(stage, &policy, &mut q, &mut scratch, continuation);
        finish(stage, policy, q, Start::Literal, 1, 0)
    }

    fn iterate(
        &self,
        stage: &Stage<'_>,
        mut policy: Vec<f64>,
        start: Start,
        continuation: &mut Continuation<'_>,
    ) -> FixedPoint {
        let nt = stage.belief.len();
        let nh = policy.len() / nt;
        let mut scratch = Scratch::new(nt);
        let mut q = vec![0.0; policy.len()];
        let mut next = vec![0.0; policy.len()];
        for k in 1..=self.options.max_iterations {
            self.q_of(stage, &policy, &mut q, &mut scratch, continuation);
            for th in 0..nt {
                self.rationality.policy_strided(nh, |h| q[h * nt + th], |h, p| next[h * nt + th] = p);
            }
            let delta = policy.iter().zip(&next).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if delta < self.options.tolerance {
                // (policy, q) is a consistent pair, with softmax(q) within tolerance of policy.
                return finish(stage, policy, q, start, k, 0);
            }
            std::mem::swap(&mut policy, &mut next);
        }
        self.q_of(stage, &policy, &mut q, &mut scratch, continuation);
        finish(stage, policy, q, start, self.options.max_iterations + 1, 1)
    }

    /// `Q(π)[h][θ] = r[h][θ] + γ·C(h, f_b(b, π(h | ·)))[θ]`.
    fn q_of(
        &self,
        stage: &Stage<'_>,
        policy: &[f64],
        q: &mut [f64],
        scratch: &mut Scratch,
        continuation: &mut Continuation<'_>,
    ) {
        let nt = stage.belief.len();
        for h in 0..policy.len() / nt {
            let lik = &policy[h * nt..(h + 1) * nt];
            belief::transition_into(stage.belief, |k| lik[k], &mut scratch.posterior);
            continuation(h, &scratch.posterior, &mut scratch.cont);
            for th in 0..nt {
                q[h * nt + th] = stage.reward[h * nt + th] + self.discount * scratch.cont[th];
            }
        }
    }
}

struct Scratch {
    posterior: Vec<f64>,
    cont: Vec<f64>,
}

impl Scratch {
    fn new(nt: usize) -> Self {
        Self { posterior: vec![0.0; nt], cont: vec![0.0; nt] }
    }
}

fn finish(
    stage: &Stage<'_>,
    policy: Vec<f64>,
    q: Vec<f64>,
    start: Start,
    iterations: usize,
    nonconverged: usize,
) -> FixedPoint {
    let nt = stage.belief.len();
    let mut value = vec![0.0; nt];
    for (i, (p, qv)) in policy.iter().zip(&q).enumerate() {
        value[i % nt] += p * qv;
    }
    let expected = robot::expected_value(stage.belief, &policy, &q);
    FixedPoint { policy, q, value, expected, start, runs: 1, iterations, nonconverged }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
mod tests {
    use super::*;

    /// The §4 button game as one stage: the continuation is the fetch value under the
    /// posterior (the robot fetches the more likely colour).
    fn fetch(_h: usize, b: &[f64], out: &mut [f64]) {
        let pick = if b[0] > b[1] + 1e-12 {
            [1.0, 0.0]
        } else if b[1] > b[0] + 1e-12 {
            [0.0, 1.0]
        } else {
            [0.5, 0.5]
        };
        out.copy_from_slice(&pick);
    }

    #[test]
    fn informative_start_reaches_a_separating_equilibrium() {
        let b = Backup::new(Rationality::boltzmann(5.0).unwrap(), 1.0).unwrap().with_selection(Selection::LiteralStart);
        // A literal start leaning blue-blue/red-red.
        let lit = [0.6, 0.4, 0.4, 0.6];
        let stage = Stage { belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&lit) };
        let fp = b.solve(&stage, &mut fetch).unwrap();
        assert_eq!(fp.nonconverged, 0);
        let p_blue_blue = 1.0 / (1.0 + (-5.0f64).exp());
        assert!((fp.policy[0] - p_blue_blue).abs() < 1e-12, "{:?}", fp.policy);
        assert!((fp.expected - p_blue_blue).abs() < 1e-12);
        // The mirrored start reaches the mirrored convention, with the same value.
        let lit = [0.4, 0.6, 0.6, 0.4];
        let stage = Stage { literal: Some(&lit), ..stage };
        let fp2 = b.solve(&stage, &mut fetch).unwrap();
        assert!((fp2.policy[1] - p_blue_blue).abs() < 1e-12);
        assert!((fp2.expected - fp.expected).abs() < 1e-12);
    }

    #[test]
    fn payoff_dominant_keeps_the_better_start() {
        let b = Backup::new(Rationality::boltzmann(5.0).unwrap(), 1.0).unwrap();
        let lit = [0.6, 0.4, 0.4, 0.6];
        let stage = Stage { belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&lit) };
        let fp = b.solve(&stage, &mut fetch).unwrap();
        assert_eq!(fp.start, Start::Literal); // uniform start stays babbling, worth 0.5
        assert!(fp.expected > 0.99);
        let uni = b.with_selection(Selection::UniformStart).solve(&stage, &mut fetch).unwrap();
        assert_eq!(uni.start, Start::Uniform);
        assert!((uni.expected - 0.5).abs() < 1e-12);
        assert!(fp.iterations > uni.iterations);
    }

    #[test]
    fn a_cycle_is_reported_as_nonconverged() {
        // Rational human whose best reply flips with the posterior: Q favours the action
        // that is *less* likely under the current policy.
        let b = Backup::new(Rationality::rational(), 1.0)
            .unwrap()
            .with_selection(Selection::LiteralStart)
            .with_options(FixedPointOptions { tolerance: 1e-12, max_iterations: 20 })
            .unwrap();
        let lit = [1.0, 0.0];
        let stage = Stage { belief: &[1.0], reward: &[0.0, 0.0], literal: Some(&lit) };
        let mut flip = |h: usize, b: &[f64], out: &mut [f64]| {
            let _ = b;
            out[0] = if h == 0 { 0.0 } else { 1.0 };
        };
        // Constant continuation: converges at once to action 1.
        let fp = b.solve(&stage, &mut flip).unwrap();
        assert_eq!(fp.nonconverged, 0);
        assert_eq!(fp.policy, vec![0.0, 1.0]);
        // Policy-dependent continuation that rewards the currently unlikely action.
        let mut last = [1.0, 0.0];
        let mut anti = |h: usize, _b: &[f64], out: &mut [f64]| {
            out[0] = 1.0 - last[h];
            if h == 1 {
                last = if last[0] > 0.5 { [0.0, 1.0] } else { [1.0, 0.0] };
            }
        };
        let fp = b.solve(&stage, &mut anti).unwrap();
        assert_eq!(fp.nonconverged, 1);
        assert_eq!(fp.iterations, 21);
    }

    #[test]
    fn bad_stages_are_errors() {
        let b = Backup::new(Rationality::rational(), 1.0).unwrap();
        let mut c = |_: usize, _: &[f64], out: &mut [f64]| out.fill(0.0);
        let bad_belief = Stage { belief: &[0.5, 0.6], reward: &[0.0; 4], literal: Some(&[0.5; 4]) };
        assert!(matches!(b.solve(&bad_belief, &mut c), Err(Error::NotADistribution { .. })));
        let bad_len = Stage { belief: &[0.5, 0.5], reward: &[0.0; 3], literal: Some(&[0.5; 4]) };
        assert!(matches!(b.solve(&bad_len, &mut c), Err(Error::LengthMismatch { .. })));
        let no_lit = Stage { belief: &[0.5, 0.5], reward: &[0.0; 4], literal: None };
        assert!(matches!(b.solve(&no_lit, &mut c), Err(Error::EmptySet { .. })));
        let bad_lit = Stage { belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&[0.9; 4]) };
        assert!(matches!(b.solve(&bad_lit, &mut c), Err(Error::NotADistribution { .. })));
        let nan = Stage { belief: &[0.5, 0.5], reward: &[f64::NAN; 4], literal: Some(&[0.5; 4]) };
        assert!(matches!(b.solve(&nan, &mut c), Err(Error::NonFiniteValue { .. })));
        assert!(matches!(Backup::new(Rationality::rational(), 1.5), Err(Error::InvalidParameter { .. })));
    }
}
