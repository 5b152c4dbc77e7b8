//! The exact solver's parallel solve (`ExactSolver::with_parallel`, the `rayon` feature)
//! is the serial solve bit for bit, under either memo rule: values, every node of the
//! reachable tree, the statistics, and the errors of a budget. Under `MemoBelief::First`
//! a helper thread solves ahead; under `MemoBelief::Centre` two workers share one memo.
//! The two rules agree to 1e-9.
//!
//! On a machine with one core rayon's pool has one thread and neither runs; CI runs these
//! on two.

#![cfg(feature = "rayon")]

mod common;

use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::CompiledGame;
use cirl::human::{HumanKind, HumanModel};
use cirl::limits::Limits;
use cirl::pedagogic::Selection;
use cirl::prelude::{Solution, Solver};
use cirl::proptest::prelude::*;
use cirl::proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use cirl::solver::{ExactSolver, MemoBelief, TreeSolution};
use cirl::testing::{RandomGameConfig, random_game};
use common::human;

/// The bits of everything a solution holds: root values, and per reachable node its
/// place, belief, robot action and values, human policy, Q, value and children.
fn bits(sol: &TreeSolution) -> Vec<u64> {
    let mut out: Vec<u64> = sol.values().iter().map(|v| v.to_bits()).collect();
    for node in sol.nodes() {
        out.extend([node.turn as u64, node.state.index() as u64, node.robot_action.index() as u64]);
        for x in
            node.belief.iter().chain(&node.robot_values).chain(&node.human_policy).chain(&node.q).chain(&node.value)
        {
            out.push(x.to_bits());
        }
        out.push(node.nonconverged as u64);
        for c in &node.children {
            out.extend([c.human_action.index() as u64, c.next_state.index() as u64, u64::from(c.on_path)]);
            out.push(c.probability.to_bits());
            out.push(c.node.map_or(u64::MAX, |n| n.index() as u64));
        }
    }
    out
}

/// Solves serially and in parallel under each memo rule, checks that each pair agrees bit
/// for bit and that the rules' root values agree to 1e-9, and returns the serial solve of
/// the default rule.
fn same<G: cirl::game::CirlGame>(game: &CompiledGame<G>, human: &HumanModel) -> TreeSolution {
    let [first, centre] = [MemoBelief::First, MemoBelief::Centre].map(|rule| {
        let solver = ExactSolver::new(human.clone()).with_memo_belief(rule);
        let serial = solver.solve(game).unwrap();
        let parallel = solver.with_parallel(true).solve(game).unwrap();
        assert_eq!(parallel.stats(), serial.stats(), "{rule:?}");
        assert_eq!(parallel.termination(), serial.termination(), "{rule:?}");
        assert_eq!(parallel.nodes().len(), serial.nodes().len(), "{rule:?}");
        assert!(bits(&parallel) == bits(&serial), "{rule:?}: a value or node differs");
        serial
    });
    close(&first, &centre);
    first
}

/// The two memo rules' root values agree to 1e-9 (each is the value of a belief within
/// the memo's rounding of the other's).
fn close(first: &TreeSolution, centre: &TreeSolution) {
    for (a, b) in first.values().iter().zip(centre.values().iter()) {
        assert!((a - b).abs() <= 1e-9, "first {a}, centre {b}");
    }
}

#[test]
fn seed_chefworld_at_every_horizon_is_the_serial_solve() {
    for horizon in 4..=8 {
        let game = CompiledGame::new(&ChefWorld::paper().with_horizon(horizon).unwrap()).unwrap();
        let sol = same(&game, &human(HumanKind::Pedagogic, 5.0));
        // The serial solve's own numbers (docs/performance.md): thousands of memo entries
        // at horizon 8, which the parallel solve shares.
        if horizon == 8 {
            assert_eq!(sol.stats().memo_nodes(), 93_450);
        }
    }
}

#[test]
fn every_human_model_and_selection_is_the_serial_solve() {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(6).unwrap()).unwrap();
    for beta in [1.0, 5.0, f64::INFINITY] {
        same(&game, &human(HumanKind::Literal, beta));
        for selection in [Selection::PayoffDominant, Selection::LiteralStart, Selection::UniformStart] {
            same(&game, &human(HumanKind::Pedagogic, beta).with_selection(selection).unwrap());
        }
    }
    let irl = HumanModel::irl_baseline(cirl::human::Boltzmann::new(5.0).unwrap(), 0.95).unwrap();
    same(&game, &irl);
    let enumerated = human(HumanKind::Pedagogic, 5.0).with_selection(Selection::Enumerated).unwrap();
    let small = CompiledGame::new(&ChefWorld::paper().with_horizon(4).unwrap()).unwrap();
    same(&small, &enumerated);
}

#[test]
fn count_chefworld_is_the_serial_solve() {
    // Table 1's recipes over 5 turns (3 ingredients, cap 2).
    let recipes = vec![vec![0, 2, 1], vec![1, 0, 2], vec![2, 1, 1], vec![2, 0, 2]];
    let world = CountChefWorld::new(3, 2, recipes, 5).unwrap();
    let game = CompiledGame::new(&world).unwrap();
    same(&game, &human(HumanKind::Pedagogic, 5.0));
    same(&game, &human(HumanKind::Literal, 5.0));
}

#[test]
fn random_games_are_the_serial_solve() {
    // Horizons 1 to 5 (the helper runs from 4), two objectives: fast cases, deterministic.
    let config = RandomGameConfig::default().with_horizon(5).with_objectives(2);
    let rng = TestRng::deterministic_rng(RngAlgorithm::ChaCha);
    let mut runner =
        TestRunner::new_with_rng(Config { cases: 300, failure_persistence: None, ..Config::default() }, rng);
    runner
        .run(&random_game(&config), |g| {
            let game = CompiledGame::new(&g).unwrap();
            for beta in [2.0, f64::INFINITY] {
                let human = human(HumanKind::Pedagogic, beta);
                for rule in [MemoBelief::First, MemoBelief::Centre] {
                    let solver = ExactSolver::new(human.clone()).with_memo_belief(rule);
                    let serial = solver.solve(&game).unwrap();
                    let parallel = solver.with_parallel(true).solve(&game).unwrap();
                    prop_assert_eq!(parallel.stats(), serial.stats(), "{:?} {:?}", rule, g);
                    prop_assert!(bits(&parallel) == bits(&serial), "{:?} {:?}", rule, g);
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn a_budget_is_met_alike() {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(7).unwrap()).unwrap();
    let human = human(HumanKind::Pedagogic, 5.0);
    // Under a budget the serial solve fits in, the helper runs out of its own and stops:
    // the solve goes on alone, to the same numbers.
    let needed = 8 << 20;
    let tight = game.clone().with_limits(Limits::default().with_memory(needed).unwrap());
    let serial = ExactSolver::new(human.clone()).solve(&tight).unwrap();
    let helped = ExactSolver::new(human.clone()).with_parallel(true).solve(&tight).unwrap();
    assert!(bits(&helped) == bits(&serial));
    // Under the centre rule each worker counts what it solves, a part of the serial
    // solve's entries, and the entries the second solved count when they join: the total
    // is the serial solve's, which fits.
    let centre = ExactSolver::new(human.clone()).with_memo_belief(MemoBelief::Centre);
    let serial = centre.solve(&tight).unwrap();
    let parallel = centre.clone().with_parallel(true).solve(&tight).unwrap();
    assert!(bits(&parallel) == bits(&serial));
    // Under one it does not fit in, every solve fails on the memory budget.
    let small = game.with_limits(Limits::default().with_memory(1 << 20).unwrap());
    for rule in [MemoBelief::First, MemoBelief::Centre] {
        for parallel in [false, true] {
            let solver = ExactSolver::new(human.clone()).with_memo_belief(rule).with_parallel(parallel);
            let err = solver.solve(&small).unwrap_err();
            assert!(matches!(err, cirl::Error::BudgetExceeded { setting: "Limits::with_memory", .. }), "{err}");
        }
    }
}
