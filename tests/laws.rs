//! proptest laws of the belief update (eq. 2), the human model (eq. 1) and the belief
//! grid's interpolation.

use cirl::belief::{Belief, SimplexGrid, posterior_into};
use cirl::human::Rationality;
use proptest::prelude::*;

/// A prior over 1..=6 objectives, with some exact zeros, normalised.
fn prior() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(prop_oneof![Just(0.0), 0.01f64..1.0], 1..=6).prop_filter_map("some mass", |w| {
        let s: f64 = w.iter().sum();
        (s > 0.0).then(|| w.iter().map(|x| x / s).collect())
    })
}

/// A prior and two likelihood vectors of its length, each positive on every objective.
fn prior_and_likelihoods() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    prior().prop_flat_map(|p| {
        let n = p.len();
        (Just(p), prop::collection::vec(0.001f64..1.0, n), prop::collection::vec(0.001f64..1.0, n))
    })
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

proptest! {
    #[test]
    fn posterior_sums_to_one_and_zero_prior_stays_zero((p, l, _) in prior_and_likelihoods()) {
        let post = Belief::new(p.clone()).unwrap().update(&l).unwrap();
        let sum: f64 = post.as_slice().iter().sum();
        prop_assert!((sum - 1.0).abs() < 1e-12);
        for (k, &pk) in p.iter().enumerate() {
            if pk == 0.0 {
                prop_assert_eq!(post[k].to_bits(), 0.0f64.to_bits());
            } else {
                prop_assert!(post[k] > 0.0);
            }
        }
    }

    #[test]
    fn uninformative_likelihood_changes_nothing(p in prior(), c in 1e-6f64..10.0) {
        let b = Belief::new(p.clone()).unwrap();
        let post = b.update(&vec![c; p.len()]).unwrap();
        prop_assert!(close(post.as_slice(), &p, 1e-15), "{:?} vs {:?}", post, p);
    }

    #[test]
    fn two_updates_commute((p, l1, l2) in prior_and_likelihoods()) {
        let b = Belief::new(p).unwrap();
        let ab = b.update(&l1).unwrap().update(&l2).unwrap();
        let ba = b.update(&l2).unwrap().update(&l1).unwrap();
        prop_assert!(approx::abs_diff_eq!(ab, ba, epsilon = 1e-12), "{:?} vs {:?}", ab, ba);
        // ... and equal one update with the product likelihood.
        let prod: Vec<f64> = l1.iter().zip(&l2).map(|(a, c)| a * c).collect();
        let once = b.update(&prod).unwrap();
        prop_assert!(close(ab.as_slice(), once.as_slice(), 1e-12));
    }

    #[test]
    fn zero_evidence_is_explicit(p in prior()) {
        // A likelihood that vanishes on the whole support of p.
        let l: Vec<f64> = p.iter().map(|&x| if x > 0.0 { 0.0 } else { 1.0 }).collect();
        prop_assert_eq!(Belief::new(p.clone()).unwrap().update(&l), Err(cirl::Error::ZeroEvidence));
        let mut out = vec![0.0; p.len()];
        prop_assert!(posterior_into(&p, |k| l[k], &mut out).is_none());
    }

    #[test]
    fn softmax_is_invariant_to_adding_a_constant(
        q in prop::collection::vec(-50.0f64..50.0, 1..8),
        c in -1e3f64..1e3,
        beta in 0.01f64..20.0,
    ) {
        let h = Rationality::boltzmann(beta).unwrap();
        let shifted: Vec<f64> = q.iter().map(|x| x + c).collect();
        let (a, b) = (h.policy(&q).unwrap(), h.policy(&shifted).unwrap());
        prop_assert!(close(&a, &b, 1e-9), "{:?} vs {:?}", a, b);
        prop_assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rational_policy_is_invariant_to_adding_a_constant(
        q in prop::collection::vec(-20i32..20, 1..8),
        c in -100i32..100,
    ) {
        let h = Rationality::rational();
        let q: Vec<f64> = q.into_iter().map(f64::from).collect();
        let shifted: Vec<f64> = q.iter().map(|x| x + f64::from(c)).collect();
        prop_assert_eq!(h.policy(&q).unwrap(), h.policy(&shifted).unwrap());
    }

    #[test]
    fn beta_to_zero_gives_the_uniform_policy(q in prop::collection::vec(-100.0f64..100.0, 1..8)) {
        let p = Rationality::boltzmann(1e-12).unwrap().policy(&q).unwrap();
        let u = 1.0 / q.len() as f64;
        prop_assert!(p.iter().all(|x| (x - u).abs() < 1e-9), "{:?}", p);
    }

    #[test]
    fn beta_to_infinity_gives_the_argmax(
        q in prop::collection::vec(-100.0f64..100.0, 2..8),
        gap in 0.01f64..10.0,
        at in 0usize..8,
    ) {
        // Make action `at` the unique maximum by at least `gap`.
        let at = at % q.len();
        let mut q = q;
        let max = q.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        q[at] = max + gap;
        let big = Rationality::boltzmann(1e5).unwrap().policy(&q).unwrap();
        prop_assert!((big[at] - 1.0).abs() < 1e-12, "{:?}", big);
        let rational = Rationality::rational().policy(&q).unwrap();
        for (i, p) in rational.iter().enumerate() {
            prop_assert_eq!(*p, if i == at { 1.0 } else { 0.0 });
        }
    }

    #[test]
    fn better_actions_are_more_likely(q in prop::collection::vec(-10.0f64..10.0, 2..8), beta in 0.1f64..10.0) {
        let p = Rationality::boltzmann(beta).unwrap().policy(&q).unwrap();
        for i in 0..q.len() {
            for j in 0..q.len() {
                if q[i] > q[j] {
                    prop_assert!(p[i] >= p[j]);
                }
            }
        }
    }
}

proptest! {
    /// Freudenthal interpolation is a convex combination of at most |Θ| grid points that
    /// reproduces the belief, and it is exact at grid points.
    #[test]
    fn grid_interpolation_is_a_convex_combination_that_reproduces_the_belief(p in prior(), k in 1usize..12) {
        let g = SimplexGrid::new(p.len(), k).unwrap();
        let mut w = Vec::new();
        g.interpolate(&p, &mut w);
        prop_assert!(!w.is_empty() && w.len() <= p.len());
        prop_assert!(w.iter().all(|&(i, l)| i < g.len() && l > 0.0));
        prop_assert!((w.iter().map(|&(_, l)| l).sum::<f64>() - 1.0).abs() < 1e-12);
        let mut b = vec![0.0; p.len()];
        for &(i, l) in &w {
            for (x, q) in b.iter_mut().zip(g.point(i)) {
                *x += l * q;
            }
        }
        prop_assert!(close(&b, &p, 1e-12), "{:?} vs {:?}", b, p);
        // A linear function of b is interpolated exactly.
        let f = |q: &[f64]| q.iter().enumerate().map(|(j, x)| (j as f64 + 1.0) * x).sum::<f64>();
        let fi: f64 = w.iter().map(|&(i, l)| l * f(g.point(i))).sum();
        prop_assert!((fi - f(&p)).abs() < 1e-12);
    }
}
