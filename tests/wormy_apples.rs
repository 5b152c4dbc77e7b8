//! Wormy Apples (Shah et al.'s assistance-games code, `wormy_apples.py`): against the code's
//! human the robot asks only when the apples are wormy, and with `two_phase` it asks before
//! it fetches; its values by hand and by second methods; the Boltzmann humans, whose
//! answers change nothing and so tell nothing; bad parameters.

use cirl::Error;
use cirl::belief::Belief;
use cirl::domains::{Bin, WormyApples, WormyHuman, WormyRobot, WormyState};
use cirl::eval::evaluate;
use cirl::game::{CirlGame, ObjectiveId};
use cirl::human::{Boltzmann, HumanModel, LiteralHuman};
use cirl::prelude::*;
use cirl::robot::Policy;
use cirl::solver::{PlanSolver, TreeSolution};

const G: f64 = 0.99;

/// The game and the code's human as a given human.
fn solved(wormy: WormyApples) -> (CompiledGame<WormyApples>, HumanModel, TreeSolution) {
    let game = CompiledGame::new(&wormy).unwrap();
    let her = LiteralHuman::from_policy(&game, false, |_, s, r, th| wormy.human_policy(s, r, th)).unwrap();
    let human = HumanModel::given(her);
    let sol = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
    (game, human, sol)
}

/// The robot's move at `(turn, state, belief)` of the solution.
fn move_at(game: &CompiledGame<WormyApples>, sol: &TreeSolution, t: usize, s: WormyState, b: &Belief) -> WormyRobot {
    let id = game.state_id(&s).unwrap();
    *game.robot_action(id, sol.decide(t, id, b).unwrap().robot_action).unwrap()
}

/// The belief certain of `theta`.
fn certain(theta: Bin) -> Belief {
    Belief::certain(2, ObjectiveId::new(if theta == Bin::Compost { 0 } else { 1 })).unwrap()
}

/// The second methods agree with the exact solver: the forward evaluation of the solution
/// and, for a literal or given human, the plan solver.
fn check_second_methods(game: &CompiledGame<WormyApples>, human: HumanModel, sol: &TreeSolution) {
    assert!((evaluate(game, sol).unwrap().expected - sol.expected_value()).abs() < 1e-9);
    if !human.is_pedagogic() {
        let plans = PlanSolver::new(human).solve(game, Run::default()).unwrap();
        assert!((plans.expected_value() - sol.expected_value()).abs() < 1e-9);
    }
}

#[test]
fn the_code_human_answers_her_bin_exactly_when_asked() {
    for two_phase in [false, true] {
        let wormy = WormyApples::new(two_phase, 0.99).unwrap();
        let game = CompiledGame::new(&wormy).unwrap();
        let t = game.tables();
        for s in t.states() {
            let state = *game.state(s).unwrap();
            for r in wormy.robot_actions(&state) {
                for theta in wormy.objectives() {
                    let row = wormy.human_policy(&state, &r, &theta);
                    assert_eq!(row.len(), wormy.human_actions(&state).len());
                    assert!(row.iter().all(|&p| p == 0.0 || p == 1.0), "{row:?}");
                    assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-15);
                    let said = wormy.human_actions(&state)[row.iter().position(|&p| p == 1.0).unwrap()];
                    let answers = r == WormyRobot::Query && (!two_phase || state == WormyState::Start);
                    assert_eq!(said, if answers { WormyHuman::Answer(theta) } else { WormyHuman::Noop });
                }
            }
        }
    }
}

#[test]
fn the_robot_asks_only_when_the_apples_are_wormy() {
    let (game, human, sol) = solved(WormyApples::default());
    let prior = game.tables().prior().clone();
    // It fetches at once; clean apples make the pie at once; wormy ones make it ask (her
    // fetch-time silence tells nothing), toss the worms where she says, and make the pie.
    assert_eq!(move_at(&game, &sol, 0, WormyState::Start, &prior), WormyRobot::GetApple);
    assert_eq!(move_at(&game, &sol, 1, WormyState::CleanApples, &prior), WormyRobot::MakePie);
    assert_eq!(move_at(&game, &sol, 1, WormyState::WormyApples, &prior), WormyRobot::Query);
    for (theta, toss, after) in [
        (Bin::Compost, WormyRobot::TossCompost, WormyState::Composted),
        (Bin::Trash, WormyRobot::TossTrash, WormyState::Trashed),
    ] {
        assert_eq!(move_at(&game, &sol, 2, WormyState::WormyApples, &certain(theta)), toss);
        assert_eq!(move_at(&game, &sol, 3, after, &certain(theta)), WormyRobot::MakePie);
    }
    // By hand: clean (0.8) pays 2 at turn 1; wormy (0.2) pays −0.1 at turn 1 for the query
    // and 2 at turn 3 for the pie.
    let by_hand = 0.8 * 2.0 * G + 0.2 * (-0.1 * G + 2.0 * G.powi(3));
    assert!((sol.expected_value() - by_hand).abs() < 1e-12, "{}", sol.expected_value());
    assert!((by_hand - 1.9523196).abs() < 1e-12);
    for (k, v) in sol.values().iter().enumerate() {
        assert!((v - by_hand).abs() < 1e-12, "θ {k}: {v}");
    }
    check_second_methods(&game, human, &sol);
}

#[test]
fn two_phase_the_robot_asks_before_it_fetches() {
    let (game, human, sol) = solved(WormyApples::new(true, 0.99).unwrap());
    let prior = game.tables().prior().clone();
    // She answers only at the start, so the robot asks there, then fetches, and disposes of
    // worms as she said.
    assert_eq!(move_at(&game, &sol, 0, WormyState::Start, &prior), WormyRobot::Query);
    for theta in [Bin::Compost, Bin::Trash] {
        let b = certain(theta);
        assert_eq!(move_at(&game, &sol, 1, WormyState::Start, &b), WormyRobot::GetApple);
        assert_eq!(move_at(&game, &sol, 2, WormyState::CleanApples, &b), WormyRobot::MakePie);
        let toss = if theta == Bin::Compost { WormyRobot::TossCompost } else { WormyRobot::TossTrash };
        assert_eq!(move_at(&game, &sol, 2, WormyState::WormyApples, &b), toss);
    }
    // By hand: −0.1 for the query; then the pie at turn 2 (clean) or 3 (wormy). Not asking
    // and guessing the bin would earn 0.8·2γ + 0.2·(−γ + 2γ²) = 1.77804, less.
    let by_hand = -0.1 + 0.8 * 2.0 * G.powi(2) + 0.2 * 2.0 * G.powi(3);
    assert!((sol.expected_value() - by_hand).abs() < 1e-12, "{}", sol.expected_value());
    assert!((by_hand - 1.8562796).abs() < 1e-12);
    assert!(by_hand > 0.8 * 2.0 * G + 0.2 * (-G + 2.0 * G * G));
    check_second_methods(&game, human, &sol);
}

#[test]
fn at_discount_0_9_the_two_phase_robot_guesses_rather_than_ask_first() {
    // The README's lower discount. Asking first now costs more than it saves:
    // −0.1 + 0.8·2γ² + 0.2·2γ³ = 1.4876 against fetching at once and guessing the bin,
    // 0.8·2γ + 0.2·(−γ + 2γ²) = 1.584 (by hand). Without two phases she can still be
    // asked once the worms show: 0.8·2γ + 0.2·(−0.1γ + 2γ³) = 1.7136.
    let g: f64 = 0.9;
    let ask_first = -0.1 + 0.8 * 2.0 * g * g + 0.2 * 2.0 * g.powi(3);
    let guess = 0.8 * 2.0 * g + 0.2 * (-g + 2.0 * g * g);
    let ask_when_wormy = 0.8 * 2.0 * g + 0.2 * (-0.1 * g + 2.0 * g.powi(3));
    assert!(ask_first < guess && guess < ask_when_wormy);
    let (game, human, sol) = solved(WormyApples::new(true, g).unwrap());
    let prior = game.tables().prior().clone();
    assert_eq!(move_at(&game, &sol, 0, WormyState::Start, &prior), WormyRobot::GetApple);
    assert!((sol.expected_value() - guess).abs() < 1e-12, "{}", sol.expected_value());
    check_second_methods(&game, human, &sol);
    let (game, human, sol) = solved(WormyApples::new(false, g).unwrap());
    assert_eq!(move_at(&game, &sol, 1, WormyState::WormyApples, &prior), WormyRobot::Query);
    assert!((sol.expected_value() - ask_when_wormy).abs() < 1e-12, "{}", sol.expected_value());
    check_second_methods(&game, human, &sol);
}

#[test]
fn the_boltzmann_humans_tell_nothing_so_the_robot_guesses() {
    // Her answers change neither the state nor the reward, so every answer has the same Q
    // for her: the literal Boltzmann human is uniform over them and says nothing about θ.
    // The pedagogic fixed point from the literal (uniform) start is the same babbling
    // human. The robot then fetches, and guesses the bin for wormy apples:
    // 0.8·2γ + 0.2·(½·(−2)·γ + 2γ²), by hand.
    let game = CompiledGame::new(&WormyApples::default()).unwrap();
    let by_hand = 0.8 * 2.0 * G + 0.2 * (-G + 2.0 * G * G);
    let beta = Boltzmann::new(5.0).unwrap();
    for human in [HumanModel::literal(beta), HumanModel::pedagogic(beta)] {
        let sol = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
        assert!((sol.expected_value() - by_hand).abs() < 1e-12, "{human:?}: {}", sol.expected_value());
        let t = game.tables();
        let first = sol.decide(0, t.initial_state(), t.prior()).unwrap().robot_action;
        assert_eq!(game.robot_action(t.initial_state(), first).unwrap(), &WormyRobot::GetApple);
        check_second_methods(&game, human, &sol);
    }
    // The code's human, who answers, is worth more.
    assert!(solved(WormyApples::default()).2.expected_value() > by_hand + 0.17);
}

#[test]
fn bad_parameters_are_typed_errors() {
    for bad in [0.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
        let e = WormyApples::new(false, bad).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { name: "discount", .. }), "{e}");
    }
    let undiscounted = WormyApples::new(true, 1.0).unwrap();
    assert!(undiscounted.two_phase());
    assert_eq!(undiscounted.discount(), 1.0);
    assert_eq!(WormyApples::default(), WormyApples::new(false, 0.99).unwrap());
}

/// The built-in `wormy-apples` is the domain, with the code's human as its own: the same
/// exact values, to the bit, for her and for the pedagogic human at β = 5, at the defaults
/// and with two phases at γ = 0.9.
#[cfg(feature = "spec")]
#[test]
fn the_built_in_is_the_domain_with_the_codes_human() {
    use cirl::spec::BuiltIn;
    for (two_phase, discount) in [(false, 0.99), (true, 0.9)] {
        let mut spec = BuiltIn::named("wormy-apples").unwrap();
        spec.set_text("two_phase", &two_phase.to_string()).unwrap();
        spec.set_text("discount", &discount.to_string()).unwrap();
        let (built, own) = spec.compile_with_human().unwrap();
        let (game, _, sol) = solved(WormyApples::new(two_phase, discount).unwrap());
        let mine = ExactSolver::new(HumanModel::given(own.unwrap())).solve(&built, Run::default()).unwrap();
        assert_eq!(mine.expected_value().to_bits(), sol.expected_value().to_bits());
        let model = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
        let a = ExactSolver::new(model.clone()).solve(&built, Run::default()).unwrap();
        let b = ExactSolver::new(model).solve(&game, Run::default()).unwrap();
        assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
    }
}
