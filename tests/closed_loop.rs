//! Closed-loop episodes: online robots against simulated humans.

use cirl::Error;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::eval::{GridRobot, PlanRobot, PomcpRobot, Robot, SimulatedHuman, TreeRobot, closed_loop};
use cirl::game::{CompiledGame, Tables};
use cirl::human::{LiteralHuman, Rationality};
use cirl::solver::{Budget, ExactSolver, GridSolver, PlanSolver, Pomcp};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Mean return and its standard error over `n` episodes, θ drawn from the prior.
fn average<'a>(
    t: &Tables,
    mut robot: impl FnMut() -> Box<dyn Robot + 'a>,
    human: &SimulatedHuman<'_>,
    n: usize,
    seed: u64,
) -> (f64, f64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let returns: Vec<f64> = (0..n)
        .map(|_| {
            let u: f64 = rng.random();
            let mut acc = 0.0;
            let theta = t.prior().iter().position(|p| {
                acc += p;
                u < acc
            });
            let theta = theta.unwrap_or(t.num_objectives() - 1);
            closed_loop(t, robot().as_mut(), human, theta, None, &mut rng).unwrap().discounted_return
        })
        .collect();
    let mean = returns.iter().sum::<f64>() / n as f64;
    let var = returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, (var / n as f64).sqrt())
}

fn table1() -> Tables {
    CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone()
}

#[test]
fn a_robot_reading_its_solution_against_the_human_it_assumes_earns_the_solved_value() {
    let t = table1();
    let beta = Rationality::boltzmann(5.0).unwrap();
    let lit = LiteralHuman::new(&t, beta).unwrap();
    let cirl = ExactSolver::pedagogic(beta).solve_tables(&t).unwrap();
    let human = SimulatedHuman::Equilibrium { solution: &cirl, literal: &lit };
    let v = cirl.expected_value();
    let (m, se) = average(&t, || Box::new(TreeRobot::new(&cirl)), &human, 4000, 1);
    assert!((m - v).abs() < 4.0 * se, "tree robot: {m} ± {se} vs {v}");
    // The best plan is the equilibrium here, so the plan robot earns the same.
    let plans = PlanSolver::pedagogic(beta).solve_tables(&t).unwrap();
    let (m, se) = average(&t, || Box::new(PlanRobot::new(&plans)), &human, 4000, 2);
    assert!((m - v).abs() < 4.0 * se, "plan robot: {m} ± {se} vs {v}");
    // The literal robot with the literal human earns the literal value.
    let irl = ExactSolver::literal(beta).solve_tables(&t).unwrap();
    let (m, se) = average(&t, || Box::new(TreeRobot::new(&irl)), &SimulatedHuman::Literal(&lit), 4000, 3);
    assert!((m - irl.expected_value()).abs() < 4.0 * se, "literal: {m} ± {se} vs {}", irl.expected_value());
}

#[test]
fn a_grid_robot_on_seed_chefworld_earns_the_exact_value() {
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let t = game.tables();
    let beta = Rationality::boltzmann(5.0).unwrap();
    let lit = LiteralHuman::new(t, beta).unwrap();
    let exact = ExactSolver::pedagogic(beta).solve(&game).unwrap();
    let grid = GridSolver::pedagogic(beta).with_resolution(16).unwrap().solve(&game).unwrap();
    let human = SimulatedHuman::Equilibrium { solution: &exact, literal: &lit };
    let (m, se) = average(t, || Box::new(GridRobot::new(&grid, t.prior())), &human, 3000, 4);
    assert!((m - exact.expected_value()).abs() < 4.0 * se, "{m} ± {se} vs {}", exact.expected_value());
}

#[test]
fn a_model_mismatch_costs_the_literal_robot() {
    // The pedagogic human teaches; the literal robot reads her actions as if she did not.
    let t = table1();
    let beta = Rationality::boltzmann(5.0).unwrap();
    let lit = LiteralHuman::new(&t, beta).unwrap();
    let cirl = ExactSolver::pedagogic(beta).solve_tables(&t).unwrap();
    let irl = ExactSolver::literal(beta).solve_tables(&t).unwrap();
    let human = SimulatedHuman::Equilibrium { solution: &cirl, literal: &lit };
    let (pragmatic, se1) = average(&t, || Box::new(TreeRobot::new(&cirl)), &human, 3000, 5);
    let (literal, se2) = average(&t, || Box::new(TreeRobot::new(&irl)), &human, 3000, 5);
    assert!(pragmatic - literal > 5.0 * (se1 * se1 + se2 * se2).sqrt(), "{pragmatic} vs {literal}");
    // A uniformly random human defeats both.
    let (random, _) = average(&t, || Box::new(TreeRobot::new(&cirl)), &SimulatedHuman::Uniform, 2000, 6);
    assert!(random < literal);
}

#[test]
fn a_replanning_pomcp_robot_earns_close_to_the_exact_value_but_can_learn_another_convention() {
    let t = table1();
    let beta = Rationality::boltzmann(5.0).unwrap();
    let lit = LiteralHuman::new(&t, beta).unwrap();
    let cirl = ExactSolver::pedagogic(beta).solve_tables(&t).unwrap();
    let human = SimulatedHuman::Equilibrium { solution: &cirl, literal: &lit };
    let planner =
        Pomcp::pedagogic(beta).with_exploration(0.5).unwrap().with_budget(Budget::Simulations(20_000)).unwrap();
    let mut k = 0;
    let (m, se) = average(
        &t,
        || {
            k += 1;
            Box::new(PomcpRobot::new(planner.clone(), k, t.prior()))
        },
        &human,
        300,
        7,
    );
    // From the method (800 episodes): 0.945 ± 0.008 against the exact 0.9727.
    let v = cirl.expected_value();
    assert!(m > v - 0.06 && m < v + 4.0 * se, "{m} ± {se} vs {v}");
    // The shortfall: the simulated humans' learning dynamics sometimes settle on another
    // signalling convention than the payoff-dominant equilibrium's (paper §4: the fixed
    // point is not unique). Seed 14 is one; a human who uses the exact convention is then
    // misread.
    let root = cirl.node(cirl.root().unwrap());
    let exact_code: Vec<usize> = (0..4)
        .map(|th| (0..4).max_by(|&a, &b| root.human_policy[(th, a)].total_cmp(&root.human_policy[(th, b)])).unwrap())
        .collect();
    let s = planner.clone().with_seed(14).search(&t, 0, t.initial_state(), t.prior()).unwrap();
    let f = s.human_frequencies();
    let learned: Vec<usize> =
        (0..4).map(|th| (0..4).max_by(|&a, &b| f[a * 4 + th].total_cmp(&f[b * 4 + th])).unwrap()).collect();
    assert_eq!(s.robot_action, root.robot_action);
    assert_ne!(learned[0], exact_code[0], "θ = 0 signals with another action: {learned:?} vs {exact_code:?}");
}

#[test]
fn episodes_are_deterministic_and_bad_input_is_an_error() {
    let t = table1();
    let beta = Rationality::boltzmann(2.0).unwrap();
    let lit = LiteralHuman::new(&t, beta).unwrap();
    let sol = ExactSolver::pedagogic(beta).solve_tables(&t).unwrap();
    let human = SimulatedHuman::Literal(&lit);
    let run =
        |seed| closed_loop(&t, &mut TreeRobot::new(&sol), &human, 1, None, &mut StdRng::seed_from_u64(seed)).unwrap();
    assert_eq!(run(9), run(9));
    assert!(matches!(
        closed_loop(&t, &mut TreeRobot::new(&sol), &human, 4, None, &mut StdRng::seed_from_u64(0)),
        Err(Error::Unknown { .. })
    ));
    let w = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let g = CompiledGame::new(&w).unwrap();
    let grid = GridSolver::pedagogic(Rationality::rational()).with_resolution(4).unwrap().solve(&g).unwrap();
    let mut robot = GridRobot::new(&grid, g.tables().prior());
    let e = closed_loop(g.tables(), &mut robot, &SimulatedHuman::Uniform, 0, None, &mut StdRng::seed_from_u64(0));
    assert!(matches!(e, Err(Error::MissingHorizon { .. })));
    let ep = closed_loop(g.tables(), &mut robot, &SimulatedHuman::Uniform, 0, Some(5), &mut StdRng::seed_from_u64(0));
    assert!(ep.unwrap().steps.len() <= 5);
}
