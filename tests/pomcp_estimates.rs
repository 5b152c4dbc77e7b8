//! POMCP's root estimate against the value of the POMCP policy, and the closed-loop
//! estimate of that value (issue 11, item 4).

use cirl::eval::{estimate, evaluate_robot, humans, seeded};
use cirl::prelude::*;
use cirl::solver::{Budget, Pomcp, PomcpRobot};

fn literal_setup(h: usize) -> (CompiledGame<ChefWorld>, HumanModel, humans::Literal, f64) {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(h).unwrap()).unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    let human = HumanModel::literal(beta);
    let optimum = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap().expected_value();
    let lit = humans::Literal::new(LiteralHuman::new(game.tables(), &beta).unwrap());
    (game, human, lit, optimum)
}

#[test]
fn the_closed_loop_estimate_is_within_4_se_of_the_pomcp_policys_exact_value() {
    // Seed ChefWorld at horizon 3 against the literal human it assumes.
    let (game, human, lit, optimum) = literal_setup(3);
    let planner = Pomcp::new(human).with_budget(Budget::Simulations(2000)).unwrap();
    let robot = PomcpRobot::new(planner, 5);
    let exact = evaluate_robot(&game, &robot, &lit).unwrap();
    // No robot beats the Bayes-optimal belief-tree solution against the human it solves for.
    assert!(exact.expected <= optimum + 1e-12, "{} > {optimum}", exact.expected);
    let e = estimate(&game, &mut robot.clone(), &mut lit.clone(), 600, None, &mut seeded(2)).unwrap();
    let se = e.std_error.unwrap();
    assert!((e.mean - exact.expected).abs() < 4.0 * se, "closed loop {} ± {se}, exact {}", e.mean, exact.expected);
    // The exact value of a seeded robot is deterministic.
    assert_eq!(exact, evaluate_robot(&game, &robot, &lit).unwrap());

    // Table 1 with a pedagogic POMCP robot against the pedagogic human of the equilibrium.
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap();
    let her = humans::Equilibrium::new(&cirl, LiteralHuman::new(game.tables(), &beta).unwrap());
    let planner = Pomcp::new(HumanModel::pedagogic(beta)).with_budget(Budget::Simulations(2000)).unwrap();
    let robot = PomcpRobot::new(planner, 1);
    let exact = evaluate_robot(&game, &robot, &her).unwrap().expected;
    let e = estimate(&game, &mut robot.clone(), &mut her.clone(), 600, None, &mut seeded(4)).unwrap();
    let se = e.std_error.unwrap();
    assert!((e.mean - exact).abs() < 4.0 * se, "closed loop {} ± {se}, exact {exact}", e.mean);
}

#[test]
fn the_root_estimate_is_a_search_statistic_not_the_policys_value() {
    // Horizon 8, literal rollout: the root estimate exceeds the optimum, which no robot's
    // value can: the rollout robot knows θ (docs/research.md).
    let (game, human, _, optimum) = literal_setup(8);
    let s = Pomcp::new(human)
        .with_budget(Budget::Simulations(20_000))
        .unwrap()
        .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())
        .unwrap();
    let se = s.std_error.unwrap();
    assert!(s.value > optimum + 5.0 * se, "root {} ± {se}, optimum {optimum}", s.value);
    // Horizon 4: the exploration below the root pulls the estimate under the value of the
    // policy the search chooses by more than 5 of its standard errors.
    let (game, human, lit, _) = literal_setup(4);
    let planner = Pomcp::new(human).with_budget(Budget::Simulations(5000)).unwrap();
    let s = planner.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()).unwrap();
    let exact = evaluate_robot(&game, &PomcpRobot::new(planner, 0), &lit).unwrap().expected;
    let se = s.std_error.unwrap();
    assert!(s.value < exact - 5.0 * se, "root {} ± {se}, policy {exact}", s.value);
}

#[test]
fn estimate_rejects_bad_input() {
    let (game, human, lit, _) = literal_setup(2);
    let planner = Pomcp::new(human).with_budget(Budget::Simulations(100)).unwrap();
    let mut robot = PomcpRobot::new(planner, 0);
    let e = estimate(&game, &mut robot, &mut lit.clone(), 0, None, &mut seeded(0)).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { name: "episodes", .. }), "{e}");
    let e = estimate(&game, &mut robot, &mut lit.clone(), usize::MAX, None, &mut seeded(0)).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { .. }), "{e}");
    let one = estimate(&game, &mut robot, &mut lit.clone(), 1, None, &mut seeded(0)).unwrap();
    assert_eq!((one.episodes, one.std_error), (1, None));
}
