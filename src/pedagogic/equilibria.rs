//! Equilibrium enumeration: the distinct fixed points of eq. 4 at one stage, reached from
//! many starts, with how informative each is.

use nalgebra::{DMatrix, DVector};

use super::{Backup, Continuation, Iteration, Pool, Selection, Stage, Start, stalled};
use crate::error::{Error, Result, check_param};
use crate::game::HumanActionId;
use crate::limits::{Work, uncounted};
use crate::tol;

/// The most starts of each kind an [`Enumeration`] accepts (a size from input, checked
/// before anything is run).
pub const MAX_STARTS: usize = 1 << 20;

/// The start set of an equilibrium enumeration ([`equilibria`], [`Selection::Enumerated`]),
/// validated when set.
///
/// - the literal and the uniform policy, always;
/// - every deterministic signalling convention, one action per objective
///   ([`Start::Convention`]), when there are at most `max_conventions` of them
///   (`|A_H|^|Θ|`; default 256), else none;
/// - `random_starts` seeded random policies ([`Start::Random`], default 16, seed 0);
/// - two converged fixed points are the same equilibrium when their policies differ by at
///   most `tolerance` in every entry (default 1e-6, far above the fixed point's own
///   tolerance of 1e-12 and far below the gaps between distinct equilibria).
///
/// # Example
/// ```
/// use cirl::pedagogic::Enumeration;
/// let e = Enumeration::default();
/// assert_eq!((e.random_starts(), e.seed(), e.max_conventions(), e.tolerance()), (16, 0, 256, 1e-6));
/// assert_eq!(e.conventions(2, 2), 4); // |A_H|^|Θ|
/// assert_eq!(e.conventions(4, 5), 0); // 1024 > 256: too many to try
/// let e = e.with_random_starts(100)?.with_seed(7).with_max_conventions(0)?.with_tolerance(1e-8)?;
/// assert_eq!(e.conventions(2, 2), 0);
/// assert!(Enumeration::default().with_tolerance(0.0).is_err());
/// assert!(Enumeration::default().with_random_starts(usize::MAX).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "EnumerationData"))]
pub struct Enumeration {
    random_starts: usize,
    seed: u64,
    max_conventions: usize,
    tolerance: f64,
}

impl Default for Enumeration {
    fn default() -> Self {
        Self { random_starts: 16, seed: 0, max_conventions: 256, tolerance: 1e-6 }
    }
}

impl Enumeration {
    /// The number of seeded random starts.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] above [`MAX_STARTS`].
    pub fn with_random_starts(self, n: usize) -> Result<Self> {
        Ok(Self { random_starts: check_starts("random_starts", n)?, ..self })
    }

    /// The seed of the random starts.
    pub fn with_seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }

    /// The most conventions tried; a stage with more tries none.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] above [`MAX_STARTS`].
    pub fn with_max_conventions(self, n: usize) -> Result<Self> {
        Ok(Self { max_conventions: check_starts("max_conventions", n)?, ..self })
    }

    /// The merge tolerance on `max |π₁ − π₂|`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless it is finite and > 0.
    pub fn with_tolerance(self, tolerance: f64) -> Result<Self> {
        let expected = "a positive, finite merge tolerance";
        check_param(tolerance.is_finite() && tolerance > 0.0, "tolerance", tolerance, expected)?;
        Ok(Self { tolerance, ..self })
    }

    /// The number of random starts.
    pub fn random_starts(&self) -> usize {
        self.random_starts
    }

    /// The seed of the random starts.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The most conventions tried.
    pub fn max_conventions(&self) -> usize {
        self.max_conventions
    }

    /// The merge tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The conventions tried at a stage with `nh` human actions and `nt` objectives:
    /// `nh^nt` if that is at most [`max_conventions`](Self::max_conventions), else 0.
    pub fn conventions(&self, nh: usize, nt: usize) -> usize {
        u32::try_from(nt).ok().and_then(|nt| nh.checked_pow(nt)).filter(|&n| n <= self.max_conventions).unwrap_or(0)
    }
}

fn check_starts(name: &'static str, n: usize) -> Result<usize> {
    check_param(n <= MAX_STARTS, name, n as f64, "at most 2^20 starts")?;
    Ok(n)
}

/// The serialized form of [`Enumeration`]; deserializing validates it.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct EnumerationData {
    random_starts: usize,
    seed: u64,
    max_conventions: usize,
    tolerance: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<EnumerationData> for Enumeration {
    type Error = Error;
    fn try_from(d: EnumerationData) -> Result<Self> {
        Self::default()
            .with_random_starts(d.random_starts)?
            .with_seed(d.seed)
            .with_max_conventions(d.max_conventions)?
            .with_tolerance(d.tolerance)
    }
}

/// The policy a start iterates from, an `|A_H| × |Θ|` block laid out as `stage.reward`
/// (column θ is `π(· | θ)`).
///
/// - the literal start ([`Start::Literal`]) is `stage.literal`;
/// - the uniform start is `1/|A_H|` everywhere;
/// - [`Start::Convention`]`(c)`: column θ is the point mass on `(c / |A_H|^θ) mod |A_H|`;
/// - [`Start::Random`]`(k)`: column θ is `e_a / Σ e`, `e_a = −ln u_a` with `u_a` uniform in
///   (0, 1] from the SplitMix64 stream of `(seed, k)`: a flat Dirichlet draw, the same on
///   every platform.
///
/// # Errors
/// [`Error::EmptySet`] for the literal start without `stage.literal`;
/// [`Error::LengthMismatch`] if `stage.reward` is not a whole number of columns.
///
/// # Example
/// ```
/// use cirl::game::StateId;
/// use cirl::pedagogic::{Enumeration, Stage, Start, start_policy};
/// let stage = Stage { state: StateId::new(0), belief: &[0.5, 0.5], reward: &[0.0; 4], literal: None };
/// let e = Enumeration::default();
/// // Convention 1: θ = 0 presses action 1, θ = 1 presses action 0 (the crossed convention).
/// assert_eq!(start_policy(Start::Convention(1), &stage, &e)?, vec![0.0, 1.0, 1.0, 0.0]);
/// let r = start_policy(Start::Random(0), &stage, &e)?;
/// assert!((r[0] + r[1] - 1.0).abs() < 1e-15 && r.iter().all(|&p| p > 0.0));
/// assert_eq!(r, start_policy(Start::Random(0), &stage, &e)?); // seeded
/// assert!(start_policy(Start::Literal, &stage, &e).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn start_policy(start: Start, stage: &Stage<'_>, enumeration: &Enumeration) -> Result<Vec<f64>> {
    start_policy_in(&mut Pool::default(), start, stage, enumeration)
}

/// [`start_policy`] in a vector from `pool`.
#[inline]
pub(crate) fn start_policy_in(
    pool: &mut Pool,
    start: Start,
    stage: &Stage<'_>,
    enumeration: &Enumeration,
) -> Result<Vec<f64>> {
    let (n, nt) = (stage.reward.len(), stage.belief.len());
    if nt == 0 || n == 0 || !n.is_multiple_of(nt) {
        return Err(Error::LengthMismatch { what: "reward", expected: nt.max(1) * (n / nt.max(1)).max(1), found: n });
    }
    let nh = n / nt;
    Ok(match start {
        Start::Literal => pool.copy(stage.literal_policy()?),
        Start::Uniform => pool.filled(n, 1.0 / nh as f64),
        Start::Convention(c) => {
            let mut out = pool.filled(n, 0.0);
            let mut rest = c;
            for th in 0..nt {
                out[th * nh + rest % nh] = 1.0;
                rest /= nh;
            }
            out
        }
        Start::Random(k) => {
            let mut state = enumeration.seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            let mut out = pool.filled(n, 0.0);
            for col in out.chunks_mut(nh) {
                for p in col.iter_mut() {
                    // u in (0, 1]: the top 53 bits, plus one.
                    let u = ((splitmix64(&mut state) >> 11) + 1) as f64 / (1u64 << 53) as f64;
                    *p = -u.ln();
                }
                let total: f64 = col.iter().sum();
                if total > 0.0 {
                    col.iter_mut().for_each(|p| *p /= total);
                } else {
                    col.fill(1.0 / nh as f64);
                }
            }
            out
        }
    })
}

/// SplitMix64: the next 64 random bits of `state`.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// How much an equilibrium tells the robot about θ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum Signalling {
    /// Each objective the belief allows has its own most likely action (the modal action
    /// identifies θ; with a Boltzmann human the other actions keep some probability).
    Separating,
    /// The human's action carries no information: `I(θ; a_H) ≤ 10⁻⁶·H(b)` (babbling),
    /// or the belief is already certain.
    Pooling,
    /// Neither: some information, but objectives share a most likely action.
    Partial,
}

/// `separating`, `pooling` or `partial`.
impl std::fmt::Display for Signalling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Signalling::Separating => "separating",
            Signalling::Pooling => "pooling",
            Signalling::Partial => "partial",
        })
    }
}

/// One equilibrium of a stage: a fixed point of eq. 4 and what it is worth.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Equilibrium {
    /// `π(a_H | θ)`, `|A_H| × |Θ|`: the fixed point reached from the first start in
    /// [`starts`](Self::starts).
    pub policy: DMatrix<f64>,
    /// `Q(π)(a_H; θ)`, consistent with `policy`.
    pub q: DMatrix<f64>,
    /// `V(θ) = Σ_aH π(a_H | θ)·Q(a_H; θ)`.
    pub value: DVector<f64>,
    /// `Σ_θ b(θ)·V(θ)`.
    pub expected: f64,
    /// The mutual information between θ and `a_H` under `b`, in bits:
    /// `I = Σ_θ b(θ) Σ_aH π(a_H | θ)·log₂(π(a_H | θ) / p(a_H))`, `p(a_H) = Σ_θ b(θ)·π(a_H | θ)`.
    pub information: f64,
    /// The entropy of the belief, `H(b) = −Σ_θ b(θ)·log₂ b(θ)` bits: the most `information`
    /// can be.
    pub entropy: f64,
    /// Separating, pooling or partial.
    pub signalling: Signalling,
    /// Every start whose run converged to this equilibrium, in the order tried.
    pub starts: Vec<Start>,
    /// The last `max |rule(Q(π)) − π|` of the first run.
    pub residual: f64,
}

/// Every equilibrium an enumeration found at one stage, in the order first reached.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Equilibria {
    /// The distinct fixed points of converged runs.
    pub equilibria: Vec<Equilibrium>,
    /// The starts whose runs hit the iteration cap (not equilibria).
    pub nonconverged: Vec<Start>,
    /// Starts run.
    pub runs: usize,
    /// Evaluations of `Q(π)` over every run.
    pub iterations: usize,
}

impl Equilibria {
    /// The payoff-dominant equilibrium: the largest `expected`, the first found unless
    /// another is better by more than [`tol::SELECTION`] (what [`Selection::Enumerated`]
    /// selects when the literal and uniform runs converge).
    pub fn payoff_dominant(&self) -> Option<&Equilibrium> {
        self.equilibria.iter().fold(None, |best: Option<&Equilibrium>, e| {
            if best.is_none_or(|b| e.expected > b.expected + tol::SELECTION) { Some(e) } else { best }
        })
    }
}

/// The distinct fixed points of eq. 4 at `stage`, reached from the starts of `enumeration`
/// (see [`Enumeration`]), merged within its tolerance, each with its value, its
/// informativeness and the starts that reached it.
///
/// The runs use `backup`'s rule, discount and fixed-point options; its selection is not
/// used. The literal start needs `stage.literal`.
///
/// # Errors
/// Those of [`Backup::solve`] on the stage (lengths, distributions, non-finite rewards),
/// [`Error::EmptySet`] without a literal policy, the continuation's errors and the choice
/// rule's.
///
/// # Example
/// The paper's §4 example as one stage (the robot then fetches the more likely colour):
/// two separating conventions and the babbling one.
/// ```
/// use std::sync::Arc;
/// use cirl::game::StateId;
/// use cirl::human::Boltzmann;
/// use cirl::pedagogic::{Backup, Enumeration, EquilibriumOptions, Signalling, Stage, Start, equilibria};
/// let backup = Backup::new(Arc::new(Boltzmann::new(5.0)?), EquilibriumOptions::default(), 1.0)?;
/// let stage = Stage { state: StateId::new(0), belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&[0.5; 4]) };
/// let mut fetch = |_h, b: &[f64], out: &mut [f64]| {
///     let pick = if b[0] > b[1] { [1.0, 0.0] } else if b[1] > b[0] { [0.0, 1.0] } else { [0.5, 0.5] };
///     out.copy_from_slice(&pick);
///     Ok(())
/// };
/// let found = equilibria(&backup, &stage, &mut fetch, &Enumeration::default())?;
/// let kinds: Vec<_> = found.equilibria.iter().map(|e| e.signalling).collect();
/// assert_eq!(kinds, [Signalling::Pooling, Signalling::Separating, Signalling::Separating]);
/// assert_eq!(found.equilibria[0].starts[0], Start::Literal); // babbling, worth 0.5
/// assert!((found.equilibria[0].expected - 0.5).abs() < 1e-12);
/// let p = 1.0 / (1.0 + (-5.0f64).exp()); // each convention is worth P(the modal press)
/// assert!(found.equilibria[1..].iter().all(|e| (e.expected - p).abs() < 1e-12));
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn equilibria(
    backup: &Backup,
    stage: &Stage<'_>,
    continuation: &mut Continuation<'_>,
    enumeration: &Enumeration,
) -> Result<Equilibria> {
    equilibria_counted(backup, stage, continuation, enumeration, &mut uncounted)
}

/// [`equilibria`] with each evaluation of `Q(π)` counted on `work` as it is done.
pub(crate) fn equilibria_counted(
    backup: &Backup,
    stage: &Stage<'_>,
    continuation: &mut Continuation<'_>,
    enumeration: &Enumeration,
    work: &mut Work<'_>,
) -> Result<Equilibria> {
    let backup = Backup { selection: Selection::Enumerated, enumeration: *enumeration, ..backup.clone() };
    backup.check_stage(stage)?;
    let nt = stage.belief.len();
    let mut ready = |h: HumanActionId, b: &[f64], out: &mut [f64]| continuation(h, b, out).map(|()| true);
    let mut out = Equilibria { equilibria: Vec::new(), nonconverged: Vec::new(), runs: 0, iterations: 0 };
    let (mut i, mut pool) = (0, Pool::default());
    while let Some(start) = backup.start(i, stage)? {
        i += 1;
        let policy = start_policy_in(&mut pool, start, stage, enumeration)?;
        let fp = Iteration::new(policy, start, nt, &mut pool)
            .resume(&backup, stage, &[], &mut pool, &mut ready, work)?
            .ok_or_else(stalled)?;
        out.runs += 1;
        out.iterations += fp.iterations;
        if fp.nonconverged > 0 {
            out.nonconverged.push(start);
            continue;
        }
        let same = |e: &&mut Equilibrium| {
            e.policy.iter().zip(fp.policy.iter()).all(|(a, b)| (a - b).abs() <= enumeration.tolerance)
        };
        if let Some(e) = out.equilibria.iter_mut().find(|e| same(e)) {
            e.starts.push(start);
            continue;
        }
        let (information, entropy) = information(stage.belief, &fp.policy);
        let signalling = signalling(stage.belief, &fp.policy, information, entropy);
        out.equilibria.push(Equilibrium {
            policy: fp.policy,
            q: fp.q,
            value: fp.value,
            expected: fp.expected,
            information,
            entropy,
            signalling,
            starts: vec![start],
            residual: fp.residual,
        });
    }
    Ok(out)
}

/// `(I(θ; a_H), H(b))` in bits for the policy `pi` (`|A_H| × |Θ|`) under `b`.
fn information(b: &[f64], pi: &DMatrix<f64>) -> (f64, f64) {
    let entropy: f64 = b.iter().filter(|&&p| p > 0.0).map(|&p| -p * p.log2()).sum();
    let mut info = 0.0;
    for a in 0..pi.nrows() {
        let pa: f64 = b.iter().enumerate().map(|(th, &w)| w * pi[(a, th)]).sum();
        for (th, &w) in b.iter().enumerate() {
            let p = pi[(a, th)];
            if w > 0.0 && p > 0.0 && pa > 0.0 {
                info += w * p * (p / pa).log2();
            }
        }
    }
    (info.clamp(0.0, entropy.max(0.0)), entropy.max(0.0))
}

/// The [`Signalling`] label of a policy.
fn signalling(b: &[f64], pi: &DMatrix<f64>, information: f64, entropy: f64) -> Signalling {
    if entropy <= 1e-12 || information <= 1e-6 * entropy {
        return Signalling::Pooling;
    }
    let mut modal = Vec::new();
    for (th, _) in b.iter().enumerate().filter(|(_, w)| **w > 0.0) {
        let col = pi.column(th);
        let max = col.max();
        let best: Vec<usize> = (0..col.len()).filter(|&a| col[a] >= max - tol::RATIONAL_TIE).collect();
        match best.as_slice() {
            [a] if !modal.contains(a) => modal.push(*a),
            _ => return Signalling::Partial,
        }
    }
    Signalling::Separating
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn information_of_known_policies() {
        let b = [0.5, 0.5];
        // A perfect separating policy tells everything: 1 bit.
        let sep = DMatrix::from_column_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let (i, h) = information(&b, &sep);
        assert!((i - 1.0).abs() < 1e-15 && (h - 1.0).abs() < 1e-15);
        assert_eq!(signalling(&b, &sep, i, h), Signalling::Separating);
        // Identical columns tell nothing.
        let pool = DMatrix::from_column_slice(2, 2, &[0.7, 0.3, 0.7, 0.3]);
        let (i, h) = information(&b, &pool);
        assert!(i.abs() < 1e-15);
        assert_eq!(signalling(&b, &pool, i, h), Signalling::Pooling);
        // Three objectives, two actions: two of them share a modal action.
        let b3 = [0.4, 0.3, 0.3];
        let part = DMatrix::from_column_slice(2, 3, &[0.9, 0.1, 0.1, 0.9, 0.8, 0.2]);
        let (i, h) = information(&b3, &part);
        assert!(i > 0.1 && i < h);
        assert_eq!(signalling(&b3, &part, i, h), Signalling::Partial);
        // A certain belief: nothing left to learn.
        let (i, h) = information(&[1.0, 0.0], &sep);
        assert_eq!((i, h), (0.0, 0.0));
        assert_eq!(signalling(&[1.0, 0.0], &sep, i, h), Signalling::Pooling);
    }

    #[test]
    fn bad_stages_are_errors() {
        let rational = std::sync::Arc::new(crate::human::Rational);
        let backup = Backup::new(rational, crate::pedagogic::EquilibriumOptions::default(), 1.0).unwrap();
        let mut zero = |_: HumanActionId, _: &[f64], out: &mut [f64]| {
            out.fill(0.0);
            Ok(())
        };
        let e = Enumeration::default();
        let s0 = crate::game::StateId::new(0);
        let lit = [0.5; 4];
        let bad = [
            Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0; 3], literal: Some(&lit) },
            Stage { state: s0, belief: &[0.7, 0.7], reward: &[0.0; 4], literal: Some(&lit) },
            Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0, f64::NAN, 0.0, 0.0], literal: Some(&lit) },
            Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0; 4], literal: None },
            Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&[1.0, 1.0, 0.5, 0.5]) },
        ];
        for stage in bad {
            assert!(equilibria(&backup, &stage, &mut zero, &e).is_err(), "{stage:?}");
        }
        // A continuation's error is passed on.
        let stage = Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&lit) };
        let mut failing =
            |_: HumanActionId, _: &[f64], _: &mut [f64]| Err(Error::EmptySet { what: "a test value", context: None });
        assert!(matches!(
            equilibria(&backup, &stage, &mut failing, &e),
            Err(Error::EmptySet { what: "a test value", .. })
        ));
    }

    #[test]
    fn conventions_cover_every_map_once() {
        let stage =
            Stage { state: crate::game::StateId::new(0), belief: &[0.2, 0.3, 0.5], reward: &[0.0; 6], literal: None };
        let e = Enumeration::default();
        assert_eq!(e.conventions(2, 3), 8);
        let mut seen = Vec::new();
        for c in 0..8 {
            let p = start_policy(Start::Convention(c), &stage, &e).unwrap();
            let map: Vec<usize> = p.chunks(2).map(|col| col.iter().position(|&x| x > 0.5).unwrap()).collect();
            assert!(!seen.contains(&map));
            seen.push(map);
        }
        // Different seeds give different random starts; each column is a distribution.
        let a = start_policy(Start::Random(3), &stage, &e).unwrap();
        let b = start_policy(Start::Random(3), &stage, &e.with_seed(1)).unwrap();
        assert_ne!(a, b);
        for col in a.chunks(2) {
            assert!((col.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        }
    }
}
