//! Unit tests of the parent module.

#![allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
use super::*;
use crate::human::{Boltzmann, Rational};

/// The §4 button game as one stage: the continuation is the fetch value under the
/// posterior (the robot fetches the more likely colour).
fn fetch(_h: HumanActionId, b: &[f64], out: &mut [f64]) -> Result<()> {
    let pick = if b[0] > b[1] + 1e-12 {
        [1.0, 0.0]
    } else if b[1] > b[0] + 1e-12 {
        [0.0, 1.0]
    } else {
        [0.5, 0.5]
    };
    out.copy_from_slice(&pick);
    Ok(())
}

/// The backup of the pedagogic human of `rule` under `selection` and `fixed_point`.
fn backup_with(rule: impl ChoiceRule + 'static, selection: Selection, fixed_point: FixedPointOptions) -> Backup {
    let options = EquilibriumOptions::default().with_selection(selection).with_fixed_point(fixed_point);
    Backup::new(Arc::new(rule), options, 1.0).unwrap()
}

/// The backup of the pedagogic human of `rule` under `selection`.
fn backup(rule: impl ChoiceRule + 'static, selection: Selection) -> Backup {
    backup_with(rule, selection, FixedPointOptions::default())
}

fn stage<'a>(literal: &'a [f64]) -> Stage<'a> {
    Stage { state: StateId::new(0), belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(literal) }
}

#[test]
fn informative_start_reaches_a_separating_equilibrium() {
    let b = backup(Boltzmann::new(5.0).unwrap(), Selection::LiteralStart);
    // A literal start leaning blue-blue/red-red (column θ: π(· | θ)).
    let lit = [0.6, 0.4, 0.4, 0.6];
    let fp = b.solve(&stage(&lit), &mut fetch).unwrap();
    assert_eq!(fp.nonconverged, 0);
    let p_blue_blue = 1.0 / (1.0 + (-5.0f64).exp());
    assert!((fp.policy[(0, 0)] - p_blue_blue).abs() < 1e-12, "{:?}", fp.policy);
    assert!((fp.expected - p_blue_blue).abs() < 1e-12);
    assert!(fp.residual < 1e-12);
    // The mirrored start reaches the mirrored convention, with the same value.
    let lit = [0.4, 0.6, 0.6, 0.4];
    let fp2 = b.solve(&stage(&lit), &mut fetch).unwrap();
    assert!((fp2.policy[(1, 0)] - p_blue_blue).abs() < 1e-12);
    assert!((fp2.expected - fp.expected).abs() < 1e-12);
}

#[test]
fn payoff_dominant_keeps_the_better_start() {
    let beta = Boltzmann::new(5.0).unwrap();
    let lit = [0.6, 0.4, 0.4, 0.6];
    let fp = backup(beta, Selection::PayoffDominant).solve(&stage(&lit), &mut fetch).unwrap();
    assert_eq!(fp.start, Start::Literal); // uniform start stays babbling, worth 0.5
    assert!(fp.expected > 0.99);
    let uni = backup(beta, Selection::UniformStart).solve(&stage(&lit), &mut fetch).unwrap();
    assert_eq!(uni.start, Start::Uniform);
    assert!((uni.expected - 0.5).abs() < 1e-12);
    assert!(fp.iterations > uni.iterations);
}

/// A rational human whose best reply flips with the posterior.
fn cycling(options: FixedPointOptions) -> Result<FixedPoint> {
    let b = backup_with(Rational, Selection::LiteralStart, options);
    let lit = [1.0, 0.0];
    let stage = Stage { state: StateId::new(0), belief: &[1.0], reward: &[0.0, 0.0], literal: Some(&lit) };
    // Policy-dependent continuation that rewards the currently unlikely action.
    let mut last = [1.0, 0.0];
    let mut anti = |h: HumanActionId, _b: &[f64], out: &mut [f64]| {
        out[0] = 1.0 - last[h.index()];
        if h.index() == 1 {
            last = if last[0] > 0.5 { [0.0, 1.0] } else { [1.0, 0.0] };
        }
        Ok(())
    };
    b.solve(&stage, &mut anti)
}

#[test]
fn a_cycle_is_reported_as_nonconverged_or_an_error_when_strict() {
    let options = FixedPointOptions::default().with_max_iterations(20).unwrap();
    let fp = cycling(options).unwrap();
    assert_eq!((fp.nonconverged, fp.iterations), (1, 21));
    assert_eq!(fp.residual, 1.0);
    let e = cycling(options.strict(true)).unwrap_err();
    assert!(matches!(e, Error::NotConverged { iterations: 20, .. }), "{e}");
    // A constant continuation converges at once to the better action.
    let b = backup(Rational, Selection::LiteralStart);
    let lit = [1.0, 0.0];
    let stage = Stage { state: StateId::new(0), belief: &[1.0], reward: &[0.0, 0.0], literal: Some(&lit) };
    let mut flip = |h: HumanActionId, _: &[f64], out: &mut [f64]| {
        out[0] = if h.index() == 0 { 0.0 } else { 1.0 };
        Ok(())
    };
    let fp = b.solve(&stage, &mut flip).unwrap();
    assert_eq!(fp.nonconverged, 0);
    assert_eq!(fp.policy.as_slice(), &[0.0, 1.0]);
}

#[test]
fn damping_reaches_the_same_fixed_point() {
    for damping in [1.0, 0.7, 0.3] {
        let damped = FixedPointOptions::default().with_damping(damping).unwrap();
        let b = backup_with(Boltzmann::new(5.0).unwrap(), Selection::LiteralStart, damped);
        let lit = [0.6, 0.4, 0.4, 0.6];
        let fp = b.solve(&stage(&lit), &mut fetch).unwrap();
        let p_blue_blue = 1.0 / (1.0 + (-5.0f64).exp());
        assert!((fp.policy[(0, 0)] - p_blue_blue).abs() < 1e-11, "damping {damping}: {:?}", fp.policy);
    }
}

/// A pool's vectors hold what was asked for whatever they held before, it keeps only
/// vectors with an allocation of at most `POOL_VECTOR_MAX` numbers and at most
/// `POOL_MAX` of them, and a backup that reuses them computes what a fresh one does.
#[test]
fn the_pool_hands_out_clean_vectors() {
    let mut pool = Pool::default();
    pool.give(vec![7.0; 9]);
    assert_eq!(pool.filled(3, 0.5), [0.5; 3]);
    pool.give(vec![f64::NAN; 2]);
    assert_eq!(pool.copy(&[1.0, 2.0, 3.0, 4.0]), [1.0, 2.0, 3.0, 4.0]);
    pool.give(Vec::new());
    pool.give(vec![0.0; POOL_VECTOR_MAX + 1]);
    assert!(pool.spare.is_empty());
    for _ in 0..POOL_MAX + 5 {
        pool.give(vec![1.0]);
    }
    assert_eq!(pool.spare.len(), POOL_MAX);
    // The same stage solved with a fresh pool and with one full of stale vectors.
    let b = backup(Boltzmann::new(5.0).unwrap(), Selection::PayoffDominant);
    let lit = [0.6, 0.4, 0.4, 0.6];
    let mut fetch_ready = |h: HumanActionId, p: &[f64], out: &mut [f64]| fetch(h, p, out).map(|()| true);
    let fresh = StageRun::new(Mode::Select)
        .resume(&b, &stage(&lit), &[], &mut Pool::default(), &mut fetch_ready, &mut crate::limits::uncounted)
        .unwrap();
    let reused = StageRun::new(Mode::Select)
        .resume(&b, &stage(&lit), &[], &mut pool, &mut fetch_ready, &mut crate::limits::uncounted)
        .unwrap();
    let fresh = fresh.unwrap();
    assert_eq!(Some(&fresh), reused.as_ref());
    pool.give_fixed_point(fresh);
    assert!(pool.spare.len() <= POOL_MAX);
}

#[test]
fn bad_stages_are_errors() {
    let b = backup(Rational, Selection::PayoffDominant);
    let mut c = |_: HumanActionId, _: &[f64], out: &mut [f64]| {
        out.fill(0.0);
        Ok(())
    };
    let s0 = StateId::new(0);
    let bad_belief = Stage { state: s0, belief: &[0.5, 0.6], reward: &[0.0; 4], literal: Some(&[0.5; 4]) };
    assert!(matches!(b.solve(&bad_belief, &mut c), Err(Error::NotADistribution { .. })));
    let bad_len = Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0; 3], literal: Some(&[0.5; 4]) };
    assert!(matches!(b.solve(&bad_len, &mut c), Err(Error::LengthMismatch { .. })));
    let no_lit = Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0; 4], literal: None };
    assert!(matches!(b.solve(&no_lit, &mut c), Err(Error::EmptySet { .. })));
    let bad_lit = Stage { state: s0, belief: &[0.5, 0.5], reward: &[0.0; 4], literal: Some(&[0.9; 4]) };
    assert!(matches!(b.solve(&bad_lit, &mut c), Err(Error::NotADistribution { .. })));
    let nan = Stage { state: s0, belief: &[0.5, 0.5], reward: &[f64::NAN; 4], literal: Some(&[0.5; 4]) };
    assert!(matches!(b.solve(&nan, &mut c), Err(Error::NonFiniteValue { .. })));
    let rational = Arc::new(Rational);
    assert!(matches!(Backup::new(rational, EquilibriumOptions::default(), 1.5), Err(Error::InvalidParameter { .. })));
}
