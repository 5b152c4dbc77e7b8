//! The misspecification evaluation: a deployed robot against a human who acts otherwise.

mod common;

use cirl::eval::{evaluate_against, evaluate_best_response, humans};
use cirl::prelude::*;
use cirl::solver::TreeSolution;
use common::human;
use proptest::prelude::*;

fn solve<G: CirlGame>(game: &CompiledGame<G>, kind: HumanKind, beta: f64) -> TreeSolution {
    ExactSolver::new(human(kind, beta)).solve(game, Run::default()).unwrap()
}

/// `[literal, pedagogic, best response]` humans of β_H against the robot.
fn row<G: CirlGame>(game: &CompiledGame<G>, robot: &TreeSolution, beta_h: f64) -> [f64; 3] {
    let h = human(HumanKind::Pedagogic, beta_h);
    let lit = LiteralHuman::new(game.tables(), h.rule().as_ref()).unwrap();
    let hers = ExactSolver::new(h.clone()).solve(game, Run::default()).unwrap();
    [
        evaluate_against(game, robot, &humans::Literal::new(lit.clone())).unwrap().expected,
        evaluate_against(game, robot, &humans::Equilibrium::new(&hers, lit)).unwrap().expected,
        evaluate_best_response(game, robot, h.rule().as_ref()).unwrap().expected,
    ]
}

#[test]
fn table1_matrix_at_beta_5() {
    // Values from the method (examples/misspecification); the diagonal is Table 1's.
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let lit_robot = solve(&game, HumanKind::Literal, 5.0);
    let ped_robot = solve(&game, HumanKind::Pedagogic, 5.0);
    let lit = row(&game, &lit_robot, 5.0);
    let ped = row(&game, &ped_robot, 5.0);
    let want_lit = [0.6955, 0.8520, 0.9719];
    let want_ped = [0.6578, 0.9727, 0.9727];
    for (got, want) in lit.iter().chain(&ped).zip(want_lit.iter().chain(&want_ped)) {
        assert!((got - want).abs() < 1e-4, "{lit:?} {ped:?}");
    }
    // The assumed pairings are the solvers' own values.
    assert!((lit[0] - lit_robot.expected_value()).abs() < 1e-12);
    assert!((ped[1] - ped_robot.expected_value()).abs() < 1e-12);
    // Milli & Dragan (2019): a pedagogic human helps even the literal robot, and the
    // pedagogic robot facing a literal human does worse than the literal robot does.
    assert!(lit[1] > lit[0] + 0.1);
    assert!(ped[0] < lit[0] - 0.03);
}

#[test]
fn seed_chefworld_pedagogic_robot_loses_against_a_literal_human() {
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let lit = row(&game, &solve(&game, HumanKind::Literal, 5.0), 5.0);
    let ped = row(&game, &solve(&game, HumanKind::Pedagogic, 5.0), 5.0);
    // From the method. The literal robot's first action is not the pedagogic solution's,
    // so the pedagogic human loses track at once and acts literally: equal cells.
    for (got, want) in [(lit[0], 0.8404), (lit[1], 0.8404), (ped[0], 0.7845), (ped[1], 0.9901)] {
        assert!((got - want).abs() < 1e-4, "{lit:?} {ped:?}");
    }
}

#[test]
fn a_rational_best_response_is_the_best_teammate() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    for (kind, beta) in [(HumanKind::Literal, 2.5), (HumanKind::Pedagogic, 2.5), (HumanKind::Pedagogic, 1.0)] {
        let robot = solve(&game, kind, beta);
        let br = evaluate_best_response(&game, &robot, &Rational).unwrap().expected;
        for beta_h in [1.0, 5.0, f64::INFINITY] {
            for other in row(&game, &robot, beta_h) {
                assert!(br >= other - 1e-12, "{kind:?} β {beta}: best response {br} < {other}");
            }
        }
        let uniform = evaluate_against(&game, &robot, &humans::Uniform).unwrap().expected;
        assert!(br >= uniform);
    }
}

#[test]
fn misspecified_evaluation_checks_its_inputs() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let other = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let robot = solve(&game, HumanKind::Pedagogic, 2.5);
    let foreign = LiteralHuman::new(other.tables(), &Rational).unwrap();
    assert!(matches!(evaluate_against(&game, &robot, &humans::Literal::new(foreign)), Err(Error::WrongGame { .. })));
    assert!(matches!(evaluate_best_response(&other, &robot, &Rational), Err(Error::WrongGame { .. })));
    // A human whose policy is not a distribution over the state's actions.
    #[derive(Clone)]
    struct Broken;
    impl<G: cirl::game::CirlGame> humans::SimulatedHuman<G> for Broken {
        fn reset(&mut self, _: &dyn cirl::game::TypedModel<G>, _: ObjectiveId) -> Result<()> {
            Ok(())
        }
        fn policy(
            &mut self,
            t: &dyn cirl::game::TypedModel<G>,
            _: usize,
            s: StateId,
            _: cirl::game::RobotActionId,
        ) -> Result<cirl::nalgebra::DVector<f64>> {
            Ok(cirl::nalgebra::DVector::from_element(t.num_actions(s)?.1, 0.5))
        }
    }
    assert!(matches!(evaluate_against(&game, &robot, &Broken), Err(Error::NotADistribution { .. })));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// On random games the assumed pairings reproduce the solvers' values, and a rational
    /// best response is at least as good as the assumed human.
    #[test]
    fn assumed_humans_reproduce_the_solver(
        game in cirl::testing::random_game(&cirl::testing::RandomGameConfig::default()),
        beta in prop::sample::select(vec![1.0, 3.0, f64::INFINITY]),
    ) {
        let game = CompiledGame::new(&game).unwrap();
        let h = human(HumanKind::Pedagogic, beta);
        let lit = LiteralHuman::new(game.tables(), h.rule().as_ref()).unwrap();
        let ped = ExactSolver::new(h.clone()).solve(&game, Run::default()).unwrap();
        let own = evaluate_against(&game, &ped, &humans::Equilibrium::new(&ped, lit.clone())).unwrap();
        prop_assert!((own.expected - ped.expected_value()).abs() < 1e-9);
        let lit_robot = ExactSolver::new(human(HumanKind::Literal, beta)).solve(&game, Run::default()).unwrap();
        let own = evaluate_against(&game, &lit_robot, &humans::Literal::new(lit)).unwrap();
        prop_assert!((own.expected - lit_robot.expected_value()).abs() < 1e-9);
        for robot in [&ped, &lit_robot] {
            let br = evaluate_best_response(&game, robot, &Rational).unwrap().expected;
            prop_assert!(br >= evaluate(&game, robot).unwrap().expected - 1e-9);
        }
    }
}
