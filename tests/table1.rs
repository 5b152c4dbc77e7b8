//! Table 1 of the paper on count ChefWorld (`CountChefWorld::table1`).

mod common;

use cirl::prelude::*;
use common::{BETAS, human};

fn solve(kind: HumanKind, beta: f64, selection: Selection) -> cirl::solver::TreeSolution {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let h = human(kind, beta);
    let h = if kind == HumanKind::Pedagogic { h.with_selection(selection).unwrap() } else { h };
    ExactSolver::new(h).solve(&game).unwrap()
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

#[test]
fn irl_boltzmann_cells_are_ours_not_the_papers() {
    // The paper does not define its Boltzmann IRL model precisely enough to recover
    // 0.2351 0.3783 0.4555. These are this crate's literal-human values (from the method,
    // as printed by `examples/table1`), pinned as golden values against regressions.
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
    let pd = solve(HumanKind::Pedagogic, 2.5, Selection::PayoffDominant).stats();
    let lit = solve(HumanKind::Pedagogic, 2.5, Selection::LiteralStart).stats();
    // Every (node, robot action) runs one start, or two where the literal policy is not
    // uniform; payoff-dominant selection visits at least the literal start's nodes.
    assert!(pd.fixed_point_runs > pd.nodes && pd.fixed_point_runs > lit.fixed_point_runs);
    assert!(pd.fixed_point_iterations > lit.fixed_point_iterations);
    assert!(pd.nodes >= lit.nodes);
    // From the method: 55 nodes, 379 runs and 542 iterations at β = 2.5 (as in 0.1).
    assert_eq!((pd.nodes, pd.fixed_point_runs, pd.fixed_point_iterations), (55, 379, 542));
    let irl = solve(HumanKind::Literal, 2.5, Selection::PayoffDominant).stats();
    assert_eq!((irl.fixed_point_runs, irl.fixed_point_iterations), (0, 0));
}
