//! Statistical tests of the adapted POMCP against the exact solver (several seeds, one
//! interval each).

use cirl::Error;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::{CompiledGame, Tables};
use cirl::human::Rationality;
use cirl::solver::{Budget, ExactSolver, HumanModel, Pomcp, Rollout};

/// Runs `seeds` searches and checks, for each, that the chosen action is the exact
/// solver's and that the exact value lies within `z` standard errors of the estimate.
/// `z = 4` is a 99.99 % interval for one seed; the residual bias of POMCP's mean (the
/// exploration below the root) is a fraction of a standard error at these budgets
/// (docs/performance.md has the z-scores from the method).
fn check(t: &Tables, model: HumanModel, beta: Rationality, c: f64, sims: u64, seeds: u64, z: f64) {
    let exact = ExactSolver::new(model, beta).solve_tables(t).unwrap();
    let want = exact.node(exact.root().unwrap()).robot_action;
    for seed in 0..seeds {
        let s = Pomcp::new(model, beta)
            .with_exploration(c)
            .unwrap()
            .with_budget(Budget::Simulations(sims))
            .unwrap()
            .with_seed(seed)
            .search(t, 0, t.initial_state(), t.prior())
            .unwrap();
        assert_eq!(s.robot_action, want, "seed {seed}: POMCP chose {} ({:?})", s.robot_action, s.actions);
        let dz = (s.value - exact.expected_value()) / s.std_error;
        assert!(
            dz.abs() <= z,
            "seed {seed}: {} ± {} vs exact {} (z = {dz:.2})",
            s.value,
            s.std_error,
            exact.expected_value()
        );
        assert!(s.std_error < 2e-3, "seed {seed}: the interval is informative");
    }
}

#[test]
fn on_table1_pomcp_finds_the_exact_action_and_value() {
    // Table 1 configuration, pedagogic human, β = 5: exact value 0.9727 (the paper's cell),
    // robot action 3 (add ingredient 2) by a margin of 0.24.
    let t = CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone();
    check(&t, HumanModel::Pedagogic, Rationality::boltzmann(5.0).unwrap(), 0.5, 500_000, 4, 4.0);
}

#[test]
fn on_seed_chefworld_at_horizon_3_pomcp_finds_the_exact_action_and_value() {
    // Literal human, β = 1: exact value 0.5177, robot action 3 (slice bread) by 0.058.
    let t = CompiledGame::new(&ChefWorld::paper().with_horizon(3).unwrap()).unwrap().tables().clone();
    check(&t, HumanModel::Literal, Rationality::boltzmann(1.0).unwrap(), 1.0, 300_000, 4, 4.0);
}

#[test]
fn the_same_seed_gives_the_same_tree() {
    let t = CompiledGame::new(&ChefWorld::paper().with_horizon(3).unwrap()).unwrap().tables().clone();
    let p = Pomcp::pedagogic(Rationality::boltzmann(2.0).unwrap()).with_budget(Budget::Simulations(5000)).unwrap();
    let a = p.clone().with_seed(11).search(&t, 0, t.initial_state(), t.prior()).unwrap();
    let b = p.clone().with_seed(11).search(&t, 0, t.initial_state(), t.prior()).unwrap();
    assert_eq!(a, b);
    let c = p.with_seed(12).search(&t, 0, t.initial_state(), t.prior()).unwrap();
    assert_ne!(a, c, "another seed, another tree");
}

#[test]
fn rollouts_budgets_and_progress() {
    let t = CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone();
    let base = Pomcp::pedagogic(Rationality::rational()).with_budget(Budget::Simulations(2000)).unwrap();
    for r in [
        Rollout::None,
        Rollout::Uniform,
        Rollout::Literal,
        Rollout::custom(|_, _, _, _, _| cirl::game::ActionPair { robot: 0, human: 0 }),
    ] {
        let s = base.clone().with_rollout(r).search(&t, 0, t.initial_state(), t.prior()).unwrap();
        assert_eq!(s.simulations, 2000);
        assert!(s.value.is_finite() && s.tree_nodes > 0);
    }
    // A time budget stops; the progress callback sees every interval and the end.
    let p = base.clone().with_budget(Budget::Time(std::time::Duration::from_millis(20))).unwrap();
    let mut calls = 0;
    let s = p.search_with_progress(&t, 0, t.initial_state(), t.prior(), &mut |_| calls += 1).unwrap();
    assert!(s.simulations > 0 && calls as u64 == s.simulations / 1000 + 1);
    // The window holds the second half of a simulation budget.
    let s = base.search(&t, 0, t.initial_state(), t.prior()).unwrap();
    assert_eq!(s.actions.iter().map(|a| a.window).sum::<u64>(), 1000);
}

#[test]
fn bad_input_is_a_typed_error() {
    let t = CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone();
    let p = Pomcp::pedagogic(Rationality::rational());
    assert!(matches!(
        p.clone().with_budget(Budget::Simulations(0)),
        Err(Error::InvalidParameter { name: "budget", .. })
    ));
    assert!(matches!(p.clone().with_exploration(f64::INFINITY), Err(Error::InvalidParameter { .. })));
    let s0 = t.initial_state();
    assert!(matches!(p.search(&t, 0, s0, &[0.5, 0.5]), Err(Error::LengthMismatch { .. })));
    assert!(matches!(p.search(&t, 0, s0, &[0.5, 0.5, 0.5, 0.5]), Err(Error::NotADistribution { .. })));
    assert!(matches!(p.search(&t, 2, s0, t.prior()), Err(Error::OutsideStateSpace { .. })));
    let ruined = (0..t.num_states()).find(|&s| t.is_terminal(s)).unwrap();
    assert!(matches!(p.search(&t, 0, ruined, t.prior()), Err(Error::OutsideStateSpace { .. })));
}
