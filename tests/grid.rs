//! Belief-grid value iteration against the exact belief-tree solver.

mod common;

use std::sync::Arc;

use cirl::Error;
use cirl::belief::Belief;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::CompiledGame;
use cirl::pedagogic::Selection;
use cirl::prelude::{Policy, Solution, Solver};
use cirl::solver::Run;
use cirl::solver::{ExactSolver, GridSolver, SweepOptions};
use common::{literal, pedagogic};

fn sweeps(tolerance: f64, max: usize) -> SweepOptions {
    SweepOptions::default().with_tolerance(tolerance).unwrap().with_max_sweeps(max).unwrap()
}

#[test]
fn the_grid_value_converges_to_the_exact_value_on_soup_and_salad() {
    // Seed ChefWorld (soup and salad, horizon 4, γ = 1). Errors from the method, as in
    // docs/performance.md: β = 1: 0.176 (k ≤ 4), 0.025 (k = 8), < 1e-12 from k = 16 on.
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    for beta in [1.0, 5.0, f64::INFINITY] {
        let exact = ExactSolver::new(pedagogic(beta)).solve(&game, Run::default()).unwrap().expected_value();
        let errors: Vec<f64> = [2, 4, 8, 16, 32]
            .iter()
            .map(|&k| {
                let g =
                    GridSolver::new(pedagogic(beta)).with_resolution(k).unwrap().solve(&game, Run::default()).unwrap();
                (g.expected_value() - exact).abs()
            })
            .collect();
        for w in errors.windows(2) {
            assert!(w[1] <= w[0] + 1e-12, "β = {beta}: errors {errors:?} grow");
        }
        assert!(errors[3] < 1e-9 && errors[4] < 1e-9, "β = {beta}: {errors:?}");
    }
}

#[test]
fn on_table1_the_grid_reaches_the_tree_values() {
    // From the method: the pedagogic grid value equals the tree's at every k ≥ 4 here; the
    // literal one is within 1e-2 at k = 8 and, at k = 32, within 6e-4 (β = 1) or exact.
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    for beta in common::BETAS {
        let ped = ExactSolver::new(pedagogic(beta)).solve(&game, Run::default()).unwrap().expected_value();
        let lit = ExactSolver::new(literal(beta)).solve(&game, Run::default()).unwrap().expected_value();
        let g = |k, is_literal: bool| {
            let s = GridSolver::new(if is_literal { literal(beta) } else { pedagogic(beta) });
            s.with_resolution(k).unwrap().solve(&game, Run::default()).unwrap().expected_value()
        };
        assert!((g(4, false) - ped).abs() < 1e-12, "β = {beta}");
        assert!((g(8, true) - lit).abs() < 1e-2, "β = {beta}");
        let bound = if beta < 2.0 { 6e-4 } else { 1e-12 };
        assert!((g(32, true) - lit).abs() < bound, "β = {beta}");
    }
}

#[test]
fn discounted_sweeps_stop_on_the_residual_and_match_a_long_finite_horizon() {
    let w = ChefWorld::paper().with_discount(0.9).unwrap();
    let t = Arc::new(CompiledGame::new(&w).unwrap().tables().with_horizon(None).unwrap());
    let solver = GridSolver::new(pedagogic(5.0))
        .with_selection(Selection::LiteralStart)
        .unwrap()
        .with_resolution(8)
        .unwrap()
        .with_sweeps(sweeps(1e-10, 1000));
    let inf = solver.solve(&t, Run::default()).unwrap();
    let s = inf.stats();
    assert!(s.converged && s.residual.unwrap() < 1e-10 && s.sweeps > 1);
    assert!(inf.termination().is_converged() && inf.termination().iterations == s.sweeps as u64);
    assert!(s.fixed_point_iterations >= s.fixed_point_runs && s.fixed_point_runs > 0);
    // The value of H backward steps differs from the infinite-horizon one by at most γ^H
    // (one unit of reward per episode).
    let h = 60;
    let fin = solver.solve(&Arc::new(t.with_horizon(Some(h)).unwrap()), Run::default()).unwrap();
    assert!((inf.expected_value() - fin.expected_value()).abs() <= 0.9f64.powi(h as i32) + 1e-9);
    // Rational: salad in two turns, soup in three.
    let r = GridSolver::new(pedagogic(f64::INFINITY)).solve(&t, Run::default()).unwrap();
    assert!((r.expected_value() - (0.9 + 0.81) / 2.0).abs() < 1e-9);
}

#[test]
fn a_cycling_iteration_is_reported_not_hidden() {
    // With β = 5 and the uniform start the selected fixed point can jump between sweeps;
    // at k = 16 the sweeps cycle (docs/theory.md). The report says so.
    let w = ChefWorld::paper().with_discount(0.9).unwrap();
    let t = Arc::new(CompiledGame::new(&w).unwrap().tables().with_horizon(None).unwrap());
    let solver = GridSolver::new(pedagogic(5.0))
        .with_selection(Selection::UniformStart)
        .unwrap()
        .with_resolution(16)
        .unwrap()
        .with_sweeps(sweeps(1e-9, 40));
    let sol = solver.solve(&t, Run::default()).unwrap();
    let s = sol.stats();
    assert_eq!(s.converged, s.residual.unwrap() < 1e-9);
    assert_eq!(s.sweeps, if s.converged { s.sweeps } else { 40 });
    assert!(sol.expected_value().is_finite());
    assert_eq!(sol.termination().is_converged(), s.converged);
    // Strict sweeps turn the cycle into an error.
    let strict = solver.with_sweeps(sweeps(1e-9, 40).strict(true)).solve(&t, Run::default());
    assert_eq!(strict.is_err(), !s.converged);
    assert!(!s.converged, "from the method: the sweeps cycle here (docs/theory.md)");
}

#[test]
fn decisions_and_interpolation_are_consistent() {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(3).unwrap()).unwrap();
    let t = game.tables();
    let sol = GridSolver::new(pedagogic(2.0)).solve(&game, Run::default()).unwrap();
    let root = sol.root().unwrap();
    let d = sol.decide(0, t.initial_state(), t.prior()).unwrap();
    assert_eq!(&d, root);
    // At a grid point the lookahead is the stored grid value.
    let g = Belief::new(sol.grid().point(1).unwrap().to_vec()).unwrap();
    let v = sol.interpolated(0, t.initial_state(), &g).unwrap();
    let d = sol.decide(0, t.initial_state(), &g).unwrap();
    for (a, b) in v.iter().zip(d.values.iter()) {
        assert!((a - b).abs() < 1e-12);
    }
    // Errors.
    assert!(matches!(sol.decide(3, t.initial_state(), t.prior()), Err(Error::OutsideStateSpace { .. })));
    assert!(matches!(Belief::new(vec![0.7, 0.7]), Err(Error::NotADistribution { .. })));
    let three = Belief::uniform(3).unwrap();
    assert!(matches!(sol.decide(0, t.initial_state(), &three), Err(Error::LengthMismatch { .. })));
    assert!(matches!(
        GridSolver::new(pedagogic(f64::INFINITY)).with_resolution(0),
        Err(Error::InvalidParameter { .. })
    ));
    // Deterministic, bit for bit.
    let again = GridSolver::new(pedagogic(2.0)).solve(&game, Run::default()).unwrap();
    assert_eq!(again, sol);
}
