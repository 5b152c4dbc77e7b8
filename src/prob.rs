//! Crate-internal checks for probability vectors, shared by the game compiler, the belief
//! and the human models.

use crate::error::{Error, Result, check_len, check_param};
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
    check_len("prior", n, prior.len())?;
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
    check_param((0.0..=1.0).contains(&discount), "discount", discount, "a discount γ in [0, 1]")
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

/// Draws an index in `0..n` with probability proportional to `weight(i)` (non-negative,
/// not all zero), from one uniform draw of `rng`; rounding falls to the last positive
/// weight. The one sampler of the crate's simulations (rollouts, POMCP, closed loop), with
/// [`sample_slice`], its form for weights in a slice.
pub(crate) fn sample<R: rand::Rng + ?Sized>(n: usize, weight: impl Fn(usize) -> f64, rng: &mut R) -> usize {
    sample_from((0..n).map(&weight), rng)
}

/// [`sample`] with the weights in a slice: the same draw, the same sum and the same
/// index, without the closure's bounds checks (the samplers of POMCP's inner loop).
pub(crate) fn sample_slice<R: rand::Rng + ?Sized>(weights: &[f64], rng: &mut R) -> usize {
    sample_from(weights.iter().copied(), rng)
}

/// The sampler of [`sample`] and [`sample_slice`], over the weights in order (read twice:
/// once for their sum).
fn sample_from<R: rand::Rng + ?Sized>(weights: impl Iterator<Item = f64> + Clone, rng: &mut R) -> usize {
    use rand::RngExt;
    let u: f64 = rng.random();
    let total: f64 = weights.clone().sum();
    let mut acc = 0.0;
    let mut last = 0;
    for (i, w) in weights.enumerate() {
        if w > 0.0 {
            acc += w;
            last = i;
            if u * total < acc {
                return i;
            }
        }
    }
    last
}

/// The index of the first largest of `values` (0 for none): numpy's `argmax`, and the
/// deterministic counterpart of [`sample`]. A value replaces the best so far only if it is
/// strictly greater, so a NaN never does.
pub(crate) fn first_max(values: impl IntoIterator<Item = f64>) -> usize {
    let mut it = values.into_iter().enumerate();
    let Some((_, first)) = it.next() else { return 0 };
    it.fold((0, first), |best, (i, v)| if v > best.1 { (i, v) } else { best }).0
}

/// Checks a grid resolution `k ≥ 1` (beliefs in multiples of `1/k`).
pub(crate) fn check_resolution(k: usize) -> Result<()> {
    check_param(k != 0, "resolution", 0.0, "a grid resolution of at least 1")
}

/// Checks a Bellman-residual tolerance (finite, > 0) and a sweep limit (≥ 1).
pub(crate) fn check_sweeps(tolerance: f64, max_sweeps: usize) -> Result<()> {
    let expected = "a finite Bellman-residual tolerance > 0";
    check_param(tolerance.is_finite() && tolerance > 0.0, "tolerance", tolerance, expected)?;
    check_param(max_sweeps != 0, "max_sweeps", 0.0, "at least 1 sweep")
}

/// Whether two vectors are the same bit for bit (`-0.0` and `0.0` differ, a NaN equals
/// itself).
pub(crate) fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// `Σ_k a_k·b_k` summed exactly as nalgebra's `dot` sums it (eight partial sums over
/// blocks of eight, then the rest in order), so that a value computed here and one
/// computed with nalgebra agree bit for bit; without nalgebra's per-call overhead, for
/// the hot loops. `a` and `b` have the same length.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (mut acc, mut res, mut i) = ([0.0f64; 8], 0.0f64, 0);
    while n - i >= 8 {
        for k in 0..8 {
            acc[k] += a[i + k] * b[i + k];
        }
        i += 8;
    }
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for k in i..n {
        res += a[k] * b[k];
    }
    res
}

#[cfg(test)]
mod dot_tests {
    use nalgebra::DVectorView;

    #[test]
    fn dot_is_nalgebras_bit_for_bit() {
        // Lengths across the block boundaries, signed zeros and mixed magnitudes.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in 0..40 {
            for _ in 0..50 {
                let a: Vec<f64> = (0..n).map(|_| next() * 10f64.powi((next() * 8.0) as i32)).collect();
                let mut b: Vec<f64> = (0..n).map(|_| next()).collect();
                if n > 0 {
                    b[0] = -0.0;
                }
                let ours = super::dot(&a, &b);
                let theirs = DVectorView::from_slice(&a, n).dot(&DVectorView::from_slice(&b, n));
                assert_eq!(ours.to_bits(), theirs.to_bits(), "n = {n}");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// The slice form is the closure form: the same index from the same stream, for
    /// weights with zeros, unnormalised weights and a single weight.
    #[test]
    fn the_slice_sampler_draws_what_the_closure_sampler_draws() {
        let cases: [&[f64]; 4] = [&[0.2, 0.0, 0.5, 0.3], &[3.0, 1.0], &[1.0], &[0.0, 0.0, 1e-300, 2.0]];
        for w in cases {
            let (mut a, mut b) = (Pcg64::seed_from_u64(9), Pcg64::seed_from_u64(9));
            let mut counts = vec![0usize; w.len()];
            for _ in 0..2000 {
                let i = super::sample(w.len(), |i| w[i], &mut a);
                assert_eq!(super::sample_slice(w, &mut b), i);
                counts[i] += 1;
            }
            // Zero weights are never drawn; positive ones are (2000 draws, p ≥ 0.2).
            for (c, &p) in counts.iter().zip(w) {
                assert_eq!(*c == 0, p == 0.0 || p < 1e-200, "{w:?}: {counts:?}");
            }
        }
    }

    /// numpy's argmax: the first of equal largest values; a NaN never replaces the best.
    #[test]
    fn first_max_takes_the_first_of_the_largest() {
        let first = |v: &[f64]| super::first_max(v.iter().copied());
        assert_eq!(first(&[0.25, 0.5, 0.5, 0.1]), 1);
        assert_eq!(first(&[2.0, f64::NAN, 3.0]), 2);
        assert_eq!(first(&[f64::NEG_INFINITY, f64::NEG_INFINITY]), 0);
        assert_eq!(first(&[]), 0);
    }
}
