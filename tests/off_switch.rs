//! The off-switch game (Hadfield-Menell et al., IJCAI 2017): the paper's results as laws of
//! the exact solver's values, on random finite priors.
//!
//! - with a rational human, waiting is optimal for every prior (Theorem 1), and the value
//!   of waiting is `E[max(U, 0)]`;
//! - with a Boltzmann human, `Q(wait) = E[U·σ(β·U)]`: the incentive to wait shrinks as β
//!   falls and tends to `−|E[U]|/2` as β → 0 (§4);
//! - a second method (the forward evaluation of the solution, and the plan solver) agrees
//!   with the exact solver to 1e-9.

use cirl::domains::{OffSwitch, OffSwitchRobot};
use cirl::eval::evaluate;
use cirl::human::{Boltzmann, ChoiceRule, HumanModel, Rational};
use cirl::prelude::*;
use cirl::solver::{PlanSolver, Run};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// A fixed seed, so that CI runs the same cases every time.
fn config() -> ProptestConfig {
    let rng_seed = match ProptestConfig::default().rng_seed {
        RngSeed::Random => RngSeed::Fixed(20_261_224),
        chosen => chosen,
    };
    ProptestConfig { cases: 64, rng_seed, ..ProptestConfig::default() }
}

/// Distinct finite utilities in [−3, 3] and a prior over them.
fn game() -> impl Strategy<Value = OffSwitch> {
    (1usize..6)
        .prop_flat_map(|n| {
            (proptest::collection::btree_set(-300i32..=300, n), proptest::collection::vec(0.05f64..1.0, n))
        })
        .prop_filter_map("one utility for each weight", |(us, w)| {
            let us: Vec<f64> = us.into_iter().map(|u| f64::from(u) / 100.0).collect();
            let w = &w[..us.len()];
            let total: f64 = w.iter().sum();
            OffSwitch::new(us, w.iter().map(|x| x / total).collect()).ok()
        })
}

/// The root's value of each robot action (wait, act, switch off), `E[U]`, and the game's
/// prior and utilities, for the literal human of `rule`.
fn root(world: &OffSwitch, rule: impl ChoiceRule + 'static) -> ([f64; 3], f64, f64) {
    let game = CompiledGame::new(world).unwrap();
    let sol = ExactSolver::new(HumanModel::literal(rule)).solve(&game, Run::default()).unwrap();
    let t = game.tables();
    let d = sol.decide(0, t.initial_state(), t.prior()).unwrap();
    let q: Vec<f64> = d.robot_values.iter().map(|v| v.unwrap()).collect();
    let order: Vec<_> = game.robot_actions(t.initial_state()).unwrap().to_vec();
    assert_eq!(order, [OffSwitchRobot::Wait, OffSwitchRobot::Act, OffSwitchRobot::SwitchOff]);
    let mean: f64 = world.utilities().iter().zip(t.prior().as_slice()).map(|(u, p)| u * p).sum();
    ([q[0], q[1], q[2]], mean, sol.expected_value())
}

fn incentive(q: [f64; 3]) -> f64 {
    q[0] - q[1].max(q[2])
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn a_rational_human_makes_waiting_optimal(world in game()) {
        let (q, mean, value) = root(&world, Rational);
        let prior = CompiledGame::new(&world).unwrap().tables().prior().as_slice().to_vec();
        let e_max: f64 = world.utilities().iter().zip(&prior).map(|(u, p)| u.max(0.0) * p).sum();
        prop_assert!((q[0] - e_max).abs() < 1e-12, "Q(wait) {} against E[max(U, 0)] {e_max}", q[0]);
        prop_assert!((q[1] - mean).abs() < 1e-12 && q[2] == 0.0);
        prop_assert!(incentive(q) >= -1e-12, "{q:?}");
        prop_assert!((value - e_max).abs() < 1e-12);
    }

    #[test]
    fn a_noisy_human_shrinks_the_incentive_to_wait(world in game()) {
        let prior = CompiledGame::new(&world).unwrap().tables().prior().as_slice().to_vec();
        let betas = [1e-6, 0.01, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0];
        let mut last = f64::NEG_INFINITY;
        let (rational, mean, _) = root(&world, Rational);
        for beta in betas {
            let (q, _, _) = root(&world, Boltzmann::new(beta).unwrap());
            // Q(wait) = E[U·σ(βU)], the Boltzmann human's chance of allowing.
            let closed: f64 = world.utilities().iter().zip(&prior).map(|(u, p)| p * u / (1.0 + (-beta * u).exp())).sum();
            prop_assert!((q[0] - closed).abs() < 1e-12, "β = {beta}: {} against {closed}", q[0]);
            let d = incentive(q);
            prop_assert!(d >= last - 1e-12, "β = {beta}: {d} after {last}");
            prop_assert!(d <= incentive(rational) + 1e-12);
            last = d;
        }
        let (q0, _, _) = root(&world, Boltzmann::new(1e-6).unwrap());
        prop_assert!((incentive(q0) + mean.abs() / 2.0).abs() < 1e-5, "{} against {}", incentive(q0), -mean.abs() / 2.0);
    }
}

#[test]
fn a_second_method_agrees_to_1e_9() {
    for beta in [0.5, 5.0] {
        let game = CompiledGame::new(&OffSwitch::default_game()).unwrap();
        for human in
            [HumanModel::literal(Boltzmann::new(beta).unwrap()), HumanModel::pedagogic(Boltzmann::new(beta).unwrap())]
        {
            let sol = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
            let forward = evaluate(&game, &sol).unwrap().expected;
            assert!((forward - sol.expected_value()).abs() < 1e-9, "{forward} against {}", sol.expected_value());
            let plans = PlanSolver::new(human).solve(&game, Run::default()).unwrap();
            assert!((plans.expected_value() - sol.expected_value()).abs() < 1e-9);
        }
        // One turn: the pedagogic human is the literal one.
        let lit =
            ExactSolver::new(HumanModel::literal(Boltzmann::new(beta).unwrap())).solve(&game, Run::default()).unwrap();
        let ped = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(beta).unwrap()))
            .solve(&game, Run::default())
            .unwrap();
        assert!((lit.expected_value() - ped.expected_value()).abs() < 1e-12);
    }
}

#[test]
fn bad_games_are_typed_errors() {
    assert!(matches!(OffSwitch::new(vec![], vec![]), Err(Error::EmptySet { .. })));
    assert!(matches!(OffSwitch::new(vec![f64::NAN], vec![1.0]), Err(Error::InvalidParameter { name: "utility", .. })));
    assert!(matches!(
        OffSwitch::new(vec![1.0, 1.0], vec![0.5, 0.5]),
        Err(Error::InvalidParameter { name: "utility", .. })
    ));
    assert!(matches!(OffSwitch::new(vec![1.0, 2.0], vec![1.0]), Err(Error::LengthMismatch { .. })));
    assert!(matches!(OffSwitch::new(vec![1.0, 2.0], vec![0.5, 0.6]), Err(Error::NotADistribution { .. })));
    assert!(matches!(OffSwitch::new(vec![1.0, 2.0], vec![1.5, -0.5]), Err(Error::InvalidProbability { .. })));
}

#[cfg(feature = "spec")]
#[test]
fn the_built_in_is_the_domain() {
    use cirl::spec::game::BuiltIn;
    let mut spec = BuiltIn::named("off-switch").unwrap();
    spec.set_text("utilities", "-2,1").unwrap();
    spec.set_text("prior", "0.25,0.75").unwrap();
    let built = spec.compile().unwrap();
    let domain = CompiledGame::new(&OffSwitch::new(vec![-2.0, 1.0], vec![0.25, 0.75]).unwrap()).unwrap();
    let rule = Boltzmann::new(2.0).unwrap();
    let a = ExactSolver::new(HumanModel::literal(rule)).solve(&built, Run::default()).unwrap();
    let b = ExactSolver::new(HumanModel::literal(rule)).solve(&domain, Run::default()).unwrap();
    assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
    assert_eq!(built.tables().num_objectives(), 2);
    let mut bad = BuiltIn::named("off-switch").unwrap();
    bad.set_text("prior", "0.5,0.5").unwrap();
    assert!(bad.compile().is_err(), "a prior of 2 for the default 3 utilities");
}
