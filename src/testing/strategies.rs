//! Strategies for the quantities of eq. 1 and eq. 2.

use nalgebra::DMatrix;
use proptest::prelude::*;

use crate::belief::Belief;

/// Beliefs over `k ≥ 1` objectives: each entry 0 (with probability about 1/4) or drawn in
/// `[0.01, 1)`, then normalised; at least one entry is positive. Shrinks towards fewer
/// distinct values.
///
/// # Example
/// ```
/// use cirl::proptest::prelude::*;
/// let mut runner = cirl::proptest::test_runner::TestRunner::deterministic();
/// runner.run(&cirl::testing::belief(3), |b| {
///     prop_assert_eq!(b.len(), 3);
///     prop_assert!((b.as_slice().iter().sum::<f64>() - 1.0).abs() < 1e-12);
///     Ok(())
/// }).unwrap();
/// ```
pub fn belief(k: usize) -> impl Strategy<Value = Belief> {
    let k = k.max(1);
    prop::collection::vec(prop_oneof![1 => Just(0.0), 3 => 0.01f64..1.0], k).prop_filter_map("some mass", |w| {
        let s: f64 = w.iter().sum();
        (s > 0.0).then(|| Belief::new(w.iter().map(|x| x / s).collect()).ok()).flatten()
    })
}

/// Likelihood vectors `ℓ(θ) = π(a_H | θ)` of length `k`: entries in `[0, 1]`, exact zeros
/// included (about 1 in 5), not normalised (a likelihood need not sum to 1).
///
/// # Example
/// ```
/// use cirl::proptest::prelude::*;
/// let mut runner = cirl::proptest::test_runner::TestRunner::deterministic();
/// runner.run(&cirl::testing::likelihood(4), |l| {
///     prop_assert_eq!(l.len(), 4);
///     prop_assert!(l.iter().all(|&x| (0.0..=1.0).contains(&x)));
///     Ok(())
/// }).unwrap();
/// ```
pub fn likelihood(k: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(prop_oneof![1 => Just(0.0), 1 => Just(1.0), 3 => 0.0f64..=1.0], k.max(1))
}

/// Human policy tables of `n ≥ 1` actions and `k ≥ 1` objectives: `n × k` matrices whose
/// columns are distributions (the crate's layout: row `a_H`, column θ), with exact zeros.
///
/// # Example
/// ```
/// use cirl::proptest::prelude::*;
/// let mut runner = cirl::proptest::test_runner::TestRunner::deterministic();
/// runner.run(&cirl::testing::policy(2, 3), |pi| {
///     prop_assert_eq!(pi.shape(), (3, 2));
///     for col in pi.column_iter() {
///         prop_assert!((col.sum() - 1.0).abs() < 1e-12);
///     }
///     Ok(())
/// }).unwrap();
/// ```
pub fn policy(k: usize, n: usize) -> impl Strategy<Value = DMatrix<f64>> {
    let (k, n) = (k.max(1), n.max(1));
    prop::collection::vec(prop::collection::vec(prop_oneof![1 => Just(0.0), 3 => 0.01f64..1.0], n), k).prop_map(
        move |cols| {
            let mut m = DMatrix::zeros(n, k);
            for (th, col) in cols.iter().enumerate() {
                let s: f64 = col.iter().sum();
                for (h, w) in col.iter().enumerate() {
                    // A column of zeros becomes the point mass on the first action.
                    m[(h, th)] = if s > 0.0 { w / s } else { f64::from(u8::from(h == 0)) };
                }
            }
            m
        },
    )
}

/// Action values `Q(a_H)` for 1 to `max_len` actions: multiples of 1/8 in `[−20, 20]`, so
/// that sums and shifts by multiples of 1/8 are exact and ties are exact ties.
///
/// # Example
/// ```
/// use cirl::proptest::prelude::*;
/// let mut runner = cirl::proptest::test_runner::TestRunner::deterministic();
/// runner.run(&cirl::testing::q_values(5), |q| {
///     prop_assert!(!q.is_empty() && q.len() <= 5);
///     prop_assert!(q.iter().all(|v| (v * 8.0).fract() == 0.0));
///     Ok(())
/// }).unwrap();
/// ```
pub fn q_values(max_len: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((-160i32..=160).prop_map(|x| f64::from(x) / 8.0), 1..=max_len.max(1))
}
