//! RedBlue (Shah et al.'s assistance-games code, `redblue.py`): the behaviour the paper
//! describes, that the robot waits before it picks a colour, and its values by hand and by
//! a second method.

use cirl::domains::{Colour, RedBlue, RedBlueRobot, RedBlueState, Walk};
use cirl::eval::{evaluate, most_likely_episode};
use cirl::human::{Boltzmann, HumanModel, Rational};
use cirl::prelude::*;
use cirl::solver::PlanSolver;

fn game() -> CompiledGame<RedBlue> {
    CompiledGame::new(&RedBlue).unwrap()
}

#[test]
fn the_robot_waits_until_she_has_shown_her_colour() {
    // Against the rational human (who takes θ's colour at the fork, as the code's human
    // does) the robot waits twice and then fetches her colour: γ·1 + γ²·1 = 0.9 + 0.81,
    // by hand; fetching at once would earn 0.5 + 0.9.
    let game = game();
    for model in [
        HumanModel::literal(Rational),
        HumanModel::literal(Boltzmann::new(5.0).unwrap()),
        HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()),
    ] {
        let sol = ExactSolver::new(model.clone()).solve(&game, Run::default()).unwrap();
        for theta in [Colour::Red, Colour::Blue] {
            let ep = most_likely_episode(&game, &sol, &theta).unwrap();
            let moves: Vec<RedBlueRobot> = ep.steps.iter().map(|s| s.robot_action).collect();
            assert_eq!(moves[..2], [RedBlueRobot::Wait, RedBlueRobot::Wait], "{model:?} {theta:?}");
            assert_eq!(moves[2], RedBlueRobot::Fetch(theta), "{model:?} {theta:?}");
            assert_eq!(ep.steps[2].state, RedBlueState { human: Walk::Took(theta), robot: None });
        }
        if model.rule().is_rational() {
            assert!((sol.expected_value() - (0.9 + 0.81)).abs() < 1e-12, "{}", sol.expected_value());
        } else {
            assert!(sol.expected_value() < 0.9 + 0.81 && sol.expected_value() > 0.5 + 0.9);
        }
        // The second methods: the forward evaluation of the solution, and for the literal
        // human the plan solver (for the pedagogic one plans have another solution
        // concept: her best reply to a committed plan).
        assert!((evaluate(&game, &sol).unwrap().expected - sol.expected_value()).abs() < 1e-9);
        if !model.is_pedagogic() {
            let plans = PlanSolver::new(model).solve(&game, Run::default()).unwrap();
            assert!((plans.expected_value() - sol.expected_value()).abs() < 1e-9);
        }
    }
}

#[cfg(feature = "spec")]
#[test]
fn the_built_in_is_the_domain() {
    let built = cirl::spec::game::BuiltIn::named("redblue").unwrap().compile().unwrap();
    let model = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
    let a = ExactSolver::new(model.clone()).solve(&built, Run::default()).unwrap();
    let b = ExactSolver::new(model).solve(&game(), Run::default()).unwrap();
    assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
}

/// The code's hand-written human (`RedBlue::human_policy`), given as data, is the built-in's
/// own human: at the fork she takes her colour, so the robot waits for it and earns
/// γ·1 + γ²·1 (by hand), as against the rational human.
#[cfg(feature = "spec")]
#[test]
fn the_codes_human_is_the_built_ins_own() {
    use cirl::human::LiteralHuman;
    let game = game();
    let human = LiteralHuman::from_policy(&game, false, |_, s, r, th| RedBlue.human_policy(s, r, th)).unwrap();
    let sol = ExactSolver::new(HumanModel::given(human.clone())).solve(&game, Run::default()).unwrap();
    assert!((sol.expected_value() - (0.9 + 0.81)).abs() < 1e-12, "{}", sol.expected_value());
    assert!((evaluate(&game, &sol).unwrap().expected - sol.expected_value()).abs() < 1e-9);
    let plans = PlanSolver::new(HumanModel::given(human)).solve(&game, Run::default()).unwrap();
    assert!((plans.expected_value() - sol.expected_value()).abs() < 1e-9);
    let (built, own) = cirl::spec::game::BuiltIn::named("redblue").unwrap().compile_with_human().unwrap();
    let b = ExactSolver::new(HumanModel::given(own.unwrap())).solve(&built, Run::default()).unwrap();
    assert_eq!(b.expected_value().to_bits(), sol.expected_value().to_bits());
}
