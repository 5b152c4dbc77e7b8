//! Meal Choice (Shah et al.'s assistance-games code, `meal_choice_graph.py`): against the
//! code's human the robot makes the dough, asks once she is back, and bakes her filling;
//! when she is back too late it guesses apple, the likelier. Values by hand and by second
//! methods; the Boltzmann humans, whose answers change nothing; bad parameters.

use cirl::Error;
use cirl::domains::{Meal, MealChoice, MealHuman, MealRobot, MealState, Pie};
use cirl::eval::{evaluate, most_likely_episode};
use cirl::game::CirlGame;
use cirl::human::{Boltzmann, HumanModel, LiteralHuman};
use cirl::prelude::*;
use cirl::solver::{PlanSolver, TreeSolution};

const G: f64 = 0.99;

/// The game and the code's human as a given human, solved.
fn solved(meal: MealChoice) -> (CompiledGame<MealChoice>, HumanModel, TreeSolution) {
    let game = CompiledGame::new(&meal).unwrap();
    let her = LiteralHuman::from_policy(&game, false, |_, s, r, th| meal.human_policy(s, r, th)).unwrap();
    let human = HumanModel::given(her);
    let sol = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
    (game, human, sol)
}

/// The second methods agree with the exact solver: the forward evaluation of the solution
/// and, for the given human, the plan solver. (For the literal Boltzmann human, whose
/// every answer has a positive probability, the plan solver's candidate plans pass the
/// default work budget of 10^8 steps: about 1.03·10^8.)
fn check_second_methods(game: &CompiledGame<MealChoice>, human: HumanModel, sol: &TreeSolution) {
    assert!((evaluate(game, sol).unwrap().expected - sol.expected_value()).abs() < 1e-9);
    if human.is_given() {
        let plans = PlanSolver::new(human).solve(game, Run::default()).unwrap();
        assert!((plans.expected_value() - sol.expected_value()).abs() < 1e-9);
    }
}

/// Guessing apple: serve an apple pie at turn 2, 2 with probability 0.875 and −1 with
/// 0.125.
fn guess_apple() -> f64 {
    (0.875 * 2.0 - 0.125) * G * G
}

#[test]
fn the_code_human_answers_a_query_once_she_is_back() {
    for feedback_time in 0..=MealChoice::HORIZON {
        let meal = MealChoice::new(feedback_time).unwrap();
        let game = CompiledGame::new(&meal).unwrap();
        for s in game.tables().states() {
            let state = *game.state(s).unwrap();
            if meal.is_terminal(&state) {
                assert_eq!(state.time, MealChoice::HORIZON);
                continue;
            }
            for r in meal.robot_actions(&state) {
                for theta in meal.objectives() {
                    let row = meal.human_policy(&state, &r, &theta);
                    assert_eq!(row.len(), 3);
                    assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-15 && row.iter().all(|&p| p == 0.0 || p == 1.0));
                    let said = meal.human_actions(&state)[row.iter().position(|&p| p == 1.0).unwrap()];
                    let answers = r == MealRobot::Query && state.time >= feedback_time;
                    assert_eq!(said, if answers { MealHuman::Answer(theta) } else { MealHuman::Noop });
                }
            }
        }
    }
}

#[test]
fn the_robot_asks_when_she_is_back_and_bakes_her_filling() {
    // feedback_time 3: the query at time 3 is answered within its turn (the code's human
    // reads the robot's move of the same step), so the robot bakes her filling at 4 and
    // serves it at 5. It makes the dough at time 2 (doing nothing before is as good, and
    // the first action wins ties).
    let (game, human, sol) = solved(MealChoice::default());
    for theta in [Pie::Apple, Pie::Blueberry] {
        let ep = most_likely_episode(&game, &sol, &theta).unwrap();
        let moves: Vec<MealRobot> = ep.steps.iter().map(|s| s.robot_action).collect();
        use MealRobot::*;
        assert_eq!(moves, [Noop, Noop, Create(Pie::Apple), Query, Create(theta), Create(Pie::Apple)], "{theta:?}");
        assert_eq!(ep.steps[3].human_action, MealHuman::Answer(theta));
        assert_eq!(ep.steps[5].state, MealState { meal: Meal::Filled(theta), time: 5 });
        assert_eq!(ep.final_state, MealState { meal: Meal::Served, time: 6 });
        assert_eq!(ep.probability, Some(1.0));
    }
    // By hand: −0.1 at time 3, +2 at time 5.
    let by_hand = -0.1 * G.powi(3) + 2.0 * G.powi(5);
    assert!((sol.expected_value() - by_hand).abs() < 1e-12, "{}", sol.expected_value());
    assert!(by_hand > guess_apple());
    check_second_methods(&game, human, &sol);
}

#[test]
fn the_robot_asks_as_soon_as_it_can_and_guesses_apple_when_she_is_back_too_late() {
    for feedback_time in 0..=MealChoice::HORIZON {
        let (game, human, sol) = solved(MealChoice::new(feedback_time).unwrap());
        let ep = most_likely_episode(&game, &sol, &Pie::Blueberry).unwrap();
        let asked = ep.steps.iter().position(|s| s.robot_action == MealRobot::Query);
        // Serving takes three creates and her filling must be chosen at the dough, after
        // her answer: a query at time q ≥ 1 (the dough first, at 0, so that it costs
        // γ·0.1 rather than 0.1) serves at q + 2, so a query at 4 or later is too late.
        let (expected, query) = match feedback_time {
            0..=3 => {
                let q = feedback_time.max(1) as i32;
                (-0.1 * G.powi(q) + 2.0 * G.powi(q + 2), Some(q as usize))
            }
            _ => (guess_apple(), None),
        };
        assert!((sol.expected_value() - expected).abs() < 1e-12, "{feedback_time}: {}", sol.expected_value());
        assert_eq!(asked, query, "{feedback_time}");
        // She likes blueberry; the robot that asks serves it, the one that guesses apple.
        let served = ep.steps.iter().find(|s| s.state.meal != Meal::Served && s.next_state.meal == Meal::Served);
        let served = served.map(|s| s.state.meal);
        let pie = if query.is_some() { Pie::Blueberry } else { Pie::Apple };
        assert_eq!(served, Some(Meal::Filled(pie)), "{feedback_time}");
        check_second_methods(&game, human, &sol);
    }
}

#[test]
fn the_boltzmann_humans_tell_nothing_so_the_robot_guesses_apple() {
    // Her answers change neither the state nor the reward, so they all have the same Q for
    // her: the literal Boltzmann human is uniform and tells nothing, and the pedagogic
    // fixed point from that start is the same babbling human. Whenever she is back, the
    // robot guesses apple.
    let beta = Boltzmann::new(5.0).unwrap();
    for feedback_time in [0, 3] {
        let game = CompiledGame::new(&MealChoice::new(feedback_time).unwrap()).unwrap();
        for human in [HumanModel::literal(beta), HumanModel::pedagogic(beta)] {
            let sol = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
            assert!((sol.expected_value() - guess_apple()).abs() < 1e-12, "{human:?}: {}", sol.expected_value());
            check_second_methods(&game, human, &sol);
        }
    }
}

#[test]
fn bad_parameters_are_typed_errors() {
    for bad in [MealChoice::HORIZON + 1, 100, usize::MAX] {
        let e = MealChoice::new(bad).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { name: "feedback_time", .. }), "{e}");
    }
    assert_eq!(MealChoice::new(6).unwrap().feedback_time(), 6);
    assert_eq!(MealChoice::default(), MealChoice::new(3).unwrap());
}

/// The built-in `meal-choice` is the domain, with the code's human as its own: the same
/// exact values, to the bit, for her and for the pedagogic human at β = 5.
#[cfg(feature = "spec")]
#[test]
fn the_built_in_is_the_domain_with_the_codes_human() {
    use cirl::spec::BuiltIn;
    for feedback_time in [3, 5] {
        let mut spec = BuiltIn::named("meal-choice").unwrap();
        spec.set_text("feedback_time", &feedback_time.to_string()).unwrap();
        let (built, own) = spec.compile_with_human().unwrap();
        let (game, _, sol) = solved(MealChoice::new(feedback_time).unwrap());
        let mine = ExactSolver::new(HumanModel::given(own.unwrap())).solve(&built, Run::default()).unwrap();
        assert_eq!(mine.expected_value().to_bits(), sol.expected_value().to_bits());
        let model = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
        let a = ExactSolver::new(model.clone()).solve(&built, Run::default()).unwrap();
        let b = ExactSolver::new(model).solve(&game, Run::default()).unwrap();
        assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
    }
}
