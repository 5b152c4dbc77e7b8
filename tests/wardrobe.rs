//! Wardrobe (Shah et al.'s assistance-games code, `wardrobe.py`): the code's human is the
//! argmax of 30 sweeps of joint value iteration, recomputed here from the compiled tables;
//! against her the robot pushes the wardrobe to her corner with her, at values pinned from
//! the exact solver and checked by second methods; the Boltzmann humans.

use cirl::Error;
use cirl::domains::{Direction, GridCell, Wardrobe, WardrobeState};
use cirl::eval::{evaluate, most_likely_episode};
use cirl::game::{ActionPair, CirlGame, HumanActionId, ObjectiveId, RobotActionId};
use cirl::human::{Boltzmann, HumanModel, LiteralHuman};
use cirl::limits::Limits;
use cirl::prelude::*;
use cirl::solver::{PlanSolver, TreeSolution};

const G: f64 = 0.7;

fn corners() -> [GridCell; 4] {
    [GridCell::new(0, 0), GridCell::new(0, 2), GridCell::new(2, 0), GridCell::new(2, 2)]
}

/// The game, the code's human as a given human, and the exact solution for her.
fn solved() -> (Wardrobe, CompiledGame<Wardrobe>, HumanModel, TreeSolution) {
    let wardrobe = Wardrobe::new();
    let game = CompiledGame::new(&wardrobe).unwrap();
    let her = LiteralHuman::from_policy(&game, false, |_, s, r, th| wardrobe.human_policy(s, r, th)).unwrap();
    let human = HumanModel::given(her);
    let sol = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
    (wardrobe, game, human, sol)
}

#[test]
fn the_code_human_is_the_first_argmax_of_30_sweeps_of_joint_value_iteration() {
    // `_compute_human_policy` again, on the compiled tables rather than the domain's own
    // transition: Q(s, j) = r + γ·V(s') over the joint actions j = a_H·4 + a_R, 30 sweeps
    // from V = 0, and her part of the first j of greatest Q.
    let wardrobe = Wardrobe::new();
    let game = CompiledGame::new(&wardrobe).unwrap();
    let t = game.tables();
    let n = t.num_states();
    let pair = |j: usize| ActionPair::new(RobotActionId::new(j % 4), HumanActionId::new(j / 4));
    for (k, corner) in corners().iter().enumerate() {
        let theta = ObjectiveId::new(k);
        let mut v = vec![0.0; n];
        let mut q = vec![[0.0; 16]; n];
        for _ in 0..30 {
            let gv: Vec<f64> = v.iter().map(|x| G * x).collect();
            for s in t.states() {
                for (j, qj) in q[s.index()].iter_mut().enumerate() {
                    let (next, p) = t.transition(s, pair(j)).unwrap();
                    assert_eq!(p, [1.0]);
                    *qj = t.reward(s, pair(j), theta).unwrap() + gv[next[0].index()];
                }
            }
            for (vs, qs) in v.iter_mut().zip(&q) {
                *vs = qs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            }
        }
        for s in t.states() {
            let qs = &q[s.index()];
            let best = (0..16).fold(0, |b, j| if qs[j] > qs[b] { j } else { b });
            let state = game.state(s).unwrap();
            for r in Direction::ALL {
                let row = wardrobe.human_policy(state, &r, corner);
                let mut expected = vec![0.0; 4];
                expected[best / 4] = 1.0;
                assert_eq!(row, expected, "{state}, θ {corner}");
            }
        }
        // The joint optimum from the start, by hand: two pushes, each after the pair has
        // met behind the wardrobe. North first (both from (1,0) at turn 1), then east or
        // west from the top corner at turn 4, reaches (0,2) and (2,2) at turn 4; the
        // bottom corners need a first push from (1,2) or (2,1), at turn 3, and the second
        // at turn 6.
        let turn = if corner.y == 2 { 4 } else { 6 };
        assert!((v[t.initial_state().index()] - G.powi(turn)).abs() < 1e-15, "θ {corner}");
    }
    // Her first move: east to meet the robot at (1,0) for the top corners, north (the
    // first of the tied moves) for the bottom ones.
    let start = wardrobe.initial_state();
    let first: Vec<Direction> = corners().iter().map(|c| wardrobe.human_move(&start, c).unwrap()).collect();
    assert_eq!(first, [Direction::North, Direction::East, Direction::North, Direction::East]);
}

#[test]
fn outside_the_game_the_policy_is_uniform() {
    let wardrobe = Wardrobe::new();
    let on_the_wardrobe =
        WardrobeState { human: GridCell::new(1, 1), robot: GridCell::new(0, 0), wardrobe: GridCell::new(1, 1) };
    assert_eq!(wardrobe.human_policy(&on_the_wardrobe, &Direction::North, &GridCell::new(0, 0)), vec![0.25; 4]);
    let start = wardrobe.initial_state();
    assert_eq!(wardrobe.human_policy(&start, &Direction::North, &GridCell::new(1, 0)), vec![0.25; 4]);
    assert_eq!(wardrobe.human_move(&start, &GridCell::new(1, 0)), None);
}

#[test]
fn the_robot_pushes_the_wardrobe_to_her_corner_with_her() {
    let (_, game, human, sol) = solved();
    // The turn at which the wardrobe enters each corner, from the exact solution's episodes
    // (her moves and the transitions are deterministic, so each θ has one): the top corners
    // need 4 turns and the bottom ones 6 when both know θ. The robot learns θ only from her
    // moves. Her first move splits {(0,0), (2,0)} (north) from {(0,2), (2,2)} (east); after
    // the push north the robot goes east, towards (2,2) where the push west to (0,2) starts,
    // and for (2,2) she goes west: two turns lost. For (0,0) her joint plan and the robot's
    // part of it differ the same way, and the push comes at the last turn.
    let turns = [8, 4, 6, 6];
    for (corner, turn) in corners().iter().zip(turns) {
        let ep = most_likely_episode(&game, &sol, corner).unwrap();
        assert_eq!(ep.probability, Some(1.0));
        assert_eq!(ep.final_state.wardrobe, *corner);
        assert!((ep.discounted_return - G.powi(turn)).abs() < 1e-12, "θ {corner}: {}", ep.discounted_return);
        let paid: Vec<usize> = ep.steps.iter().filter(|s| s.reward > 0.0).map(|s| s.turn).collect();
        assert_eq!(paid, [turn as usize], "θ {corner}");
        // Every move of the wardrobe is a push by both, in one direction, from one cell.
        for s in ep.steps.iter().filter(|s| s.next_state.wardrobe != s.state.wardrobe) {
            assert_eq!(s.human_action, s.robot_action);
            assert_eq!(s.state.human, s.state.robot);
        }
    }
    // The exact solver's value, which the episodes decompose: (γ⁸ + γ⁴ + 2γ⁶)/4. The turns
    // are the solver's (pinned above); the value 0.1332615025 is also what the belief tree
    // of Shah et al.'s own reduced POMDP gives (scripts/shah-compare, docs/suite.md).
    let exact = (G.powi(8) + G.powi(4) + 2.0 * G.powi(6)) / 4.0;
    assert!((sol.expected_value() - exact).abs() < 1e-12, "{}", sol.expected_value());
    assert!((sol.expected_value() - 0.1332615025).abs() < 1e-12);
    // Below what the pair earns when the robot knows θ too, (2γ⁴ + 2γ⁶)/4.
    assert!(sol.expected_value() < (2.0 * G.powi(4) + 2.0 * G.powi(6)) / 4.0);
    // Second methods.
    assert!((evaluate(&game, &sol).unwrap().expected - sol.expected_value()).abs() < 1e-9);
    let plans = PlanSolver::new(human).solve(&game, Run::default()).unwrap();
    assert!((plans.expected_value() - sol.expected_value()).abs() < 1e-9);
}

#[test]
fn the_boltzmann_humans_are_too_noisy_to_push_and_too_many_to_solve_pedagogically() {
    let game = CompiledGame::new(&Wardrobe::new()).unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    // The literal human at β = 5: the reward is at least four turns away (γ⁴ ≈ 0.24), so
    // the Q values of her first moves differ by a few hundredths and she moves almost at
    // random (each move with probability 0.22 to 0.30 at the start); the two rarely meet
    // to push. A regression pin of the exact solver's own value (as in
    // tests/golden/runs.txt), under a tenth of the code's human's.
    let literal = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default()).unwrap();
    assert!((literal.expected_value() - 0.011627874420380836).abs() < 1e-12, "{}", literal.expected_value());
    assert!((evaluate(&game, &literal).unwrap().expected - literal.expected_value()).abs() < 1e-9);
    // Every move of hers has positive probability, so each turn's 16 action pairs lead to
    // as many beliefs: the pedagogic human's tree, with a fixed point per node and robot
    // action, passes the default 4 GiB (after about 40 seconds in a release build); within 64 MiB the solve
    // stops at once with the typed error.
    let small = Run::default().with_limits(Limits::default().with_memory(64 << 20).unwrap());
    let e = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, small).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { setting: "Limits::with_memory", .. }), "{e}");
}

/// The built-in `wardrobe` is the domain, with the code's human as its own: the same exact
/// value for her, to the bit.
#[cfg(feature = "spec")]
#[test]
fn the_built_in_is_the_domain_with_the_codes_human() {
    let (built, own) = cirl::spec::BuiltIn::named("wardrobe").unwrap().compile_with_human().unwrap();
    let (_, _, _, sol) = solved();
    let mine = ExactSolver::new(HumanModel::given(own.unwrap())).solve(&built, Run::default()).unwrap();
    assert_eq!(
        mine.values().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        sol.values().iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
}
