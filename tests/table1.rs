//! Table 1 of the paper on count ChefWorld (`CountChefWorld::table1`).

mod common;

use cirl::prelude::*;
use cirl::solver::NodeStorage;
use common::{BETAS, human};

fn solve(kind: HumanKind, beta: f64, selection: Selection) -> cirl::solver::TreeSolution {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let solver = ExactSolver::new(human(kind, beta));
    let solver = if kind == HumanKind::Pedagogic { solver.with_selection(selection).unwrap() } else { solver };
    solver.solve(&game, Run::default()).unwrap()
}

/// From the paper's Table 1, CIRL row.
const PAPER_CIRL: [f64; 4] = [0.2916, 0.7026, 0.9727, 1.0000];
/// From the paper's Table 1, IRL row, rational column.
const PAPER_IRL_RATIONAL: f64 = 0.7083;

#[test]
fn cirl_row_matches_the_paper() {
    for (beta, paper) in BETAS.into_iter().zip(PAPER_CIRL) {
        let sol = solve(HumanKind::Pedagogic, beta, Selection::PayoffDominant);
        let v = sol.expected_value();
        assert!((v - paper).abs() < 1e-4, "β = {beta}: {v} vs paper {paper}");
        assert_eq!(sol.stats().nonconverged_nodes, 0);
        assert!(sol.termination().is_converged());
    }
}

#[test]
fn irl_rational_cell_matches_the_paper() {
    let v = solve(HumanKind::Literal, f64::INFINITY, Selection::PayoffDominant).expected_value();
    assert!((v - PAPER_IRL_RATIONAL).abs() < 1e-4, "{v}");
    // 0.7083 = 17/24: the literal rational human leaves the robot guessing in 7 of 24 cases.
    assert!((v - 17.0 / 24.0).abs() < 1e-12, "{v}");
}

/// From the paper's Table 1, IRL row (β = 1, 2.5, 5, rational).
const PAPER_IRL: [f64; 4] = [0.2351, 0.3783, 0.4555, 0.7083];

fn irl_baseline(beta: f64, gamma_h: f64) -> HumanModel {
    let literal = human(HumanKind::Literal, beta);
    literal.with_literal_model(LiteralModel::team_optimal(gamma_h).unwrap()).unwrap()
}

#[test]
fn the_authors_irl_baseline_gives_the_papers_irl_row() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    for (beta, paper) in BETAS.into_iter().zip(PAPER_IRL) {
        let h = irl_baseline(beta, 0.95);
        let tree = ExactSolver::new(h.clone()).solve(&game, Run::default()).unwrap();
        let v = tree.expected_value();
        assert!((v - paper).abs() < 1e-4, "β = {beta}: {v} vs paper {paper}");
        // The plan solver and the forward evaluation of the tree's policy agree.
        let plans = cirl::solver::PlanSolver::new(h).solve(&game, Run::default()).unwrap().expected_value();
        assert!((plans - v).abs() < 1e-12, "β = {beta}: plans {plans}, tree {v}");
        assert!((evaluate(&game, &tree).unwrap().expected - v).abs() < 1e-12);
    }
}

#[test]
fn the_irl_row_pins_the_human_discount() {
    // The match at γ_H = 0.95 is sharp: the neighbouring discounts miss the paper by more
    // than its last digit (values from the method, in the issue that introduced it).
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    for (gamma_h, want) in [(0.94, [0.2352, 0.3800, 0.4603]), (0.96, [0.2349, 0.3767, 0.4507])] {
        for ((beta, want), paper) in [1.0, 2.5, 5.0].into_iter().zip(want).zip(PAPER_IRL) {
            let v =
                ExactSolver::new(irl_baseline(beta, gamma_h)).solve(&game, Run::default()).unwrap().expected_value();
            assert!((v - want).abs() < 5e-5, "γ_H = {gamma_h}, β = {beta}: {v}");
            if beta > 1.0 {
                assert!((v - paper).abs() > 1e-3, "γ_H = {gamma_h}, β = {beta}: {v} vs paper {paper}");
            }
        }
    }
}

#[test]
fn the_time_indexed_literal_cells_are_ours() {
    // The crate's default literal human (Q_lit,t over the game's own two turns) is not the
    // paper's IRL baseline: its Boltzmann cells are higher. From the method, as printed by
    // `examples/table1`, pinned against regressions; the rational cell is the paper's.
    let ours = [0.2682, 0.5484, 0.6955];
    for (beta, want) in BETAS.into_iter().zip(ours) {
        let v = solve(HumanKind::Literal, beta, Selection::PayoffDominant).expected_value();
        assert!((v - want).abs() < 1e-4, "β = {beta}: {v}");
    }
}

#[test]
fn literal_start_selection_gives_the_other_equilibrium_at_beta_2_5() {
    // docs/semantics.md: with literal-start-only selection the β = 2.5 cell is 0.6954; the
    // paper's 0.7026 is the payoff-dominant equilibrium.
    let lit = solve(HumanKind::Pedagogic, 2.5, Selection::LiteralStart).expected_value();
    assert!((lit - 0.6954).abs() < 1e-4, "{lit}");
    let pd = solve(HumanKind::Pedagogic, 2.5, Selection::PayoffDominant).expected_value();
    let uni = solve(HumanKind::Pedagogic, 2.5, Selection::UniformStart).expected_value();
    assert!(pd >= lit.max(uni) - 1e-12, "payoff dominant {pd}, literal {lit}, uniform {uni}");
}

#[test]
fn cirl_beats_irl_for_every_beta() {
    for beta in BETAS {
        let c = solve(HumanKind::Pedagogic, beta, Selection::PayoffDominant).expected_value();
        let i = solve(HumanKind::Literal, beta, Selection::PayoffDominant).expected_value();
        assert!(c > i + 0.02, "β = {beta}: CIRL {c}, IRL {i}");
    }
}

#[test]
fn statistics_count_both_starts() {
    let pd = solve(HumanKind::Pedagogic, 2.5, Selection::PayoffDominant).stats().clone();
    let lit = solve(HumanKind::Pedagogic, 2.5, Selection::LiteralStart).stats().clone();
    // Every (memo entry, robot action) runs one start, or two where the literal policy is
    // not uniform; payoff-dominant selection visits at least the literal start's beliefs.
    assert!(pd.fixed_point_runs > pd.memo_nodes() && pd.fixed_point_runs > lit.fixed_point_runs);
    assert!(pd.fixed_point_iterations > lit.fixed_point_iterations);
    assert!(pd.memo_nodes() >= lit.memo_nodes());
    // From the method: the root is the only memo entry (turn 1 is the last turn, read in
    // closed form); the solution keeps the 5 reachable nodes: the root and the 4 distinct
    // (state, posterior) nodes its human actions lead to (5 reachable in 0.1 too).
    assert_eq!((pd.nodes, pd.memo_nodes_by_turn.as_slice()), (5, &[1, 0][..]));
    let irl = solve(HumanKind::Literal, 2.5, Selection::PayoffDominant).stats().clone();
    assert_eq!((irl.fixed_point_runs, irl.fixed_point_iterations), (0, 0));
}

#[test]
fn keeping_every_node_gives_the_belief_tree_of_0_1() {
    // 0.1 stored a node for every belief it visited: 55 nodes at β = 2.5 (its test pinned
    // 55, from the method). NodeStorage::All keeps the same set; the values do not change.
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let human = human(HumanKind::Pedagogic, 2.5);
    let lean = ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
    let all = ExactSolver::new(human).with_storage(NodeStorage::All).solve(&game, Run::default()).unwrap();
    assert_eq!(all.nodes().len(), 55);
    assert_eq!(all.stats().memo_nodes(), 55);
    assert_eq!(lean.values(), all.values());
    assert_eq!(lean.reachable().len(), all.reachable().len());
    for (a, b) in lean.reachable().into_iter().zip(all.reachable()) {
        let (a, b) = (lean.node(a).unwrap(), all.node(b).unwrap());
        assert_eq!(
            (a.value.clone(), a.human_policy.clone(), a.robot_action),
            (b.value.clone(), b.human_policy.clone(), b.robot_action)
        );
    }
}
