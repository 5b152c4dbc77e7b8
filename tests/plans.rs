//! Conditional-plan value iteration (generalized Bellman update), point-based VI and the
//! coordinator baseline, against each other and against the belief-tree solver.

mod common;

use std::sync::Arc;

use cirl::belief::Belief;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::{HumanActionId, ObjectiveId, Tables};
use cirl::prelude::{Policy, Solution, Solver};
use cirl::solver::Run;
use cirl::solver::{CoordinatorSolver, ExactSolver, PlanSolution, PlanSolver, PointBasedSolver, Pruning, SweepOptions};
use common::{BETAS, Toy, literal, pedagogic, tables};

fn table1() -> Arc<Tables> {
    tables(&CountChefWorld::table1())
}

fn betas() -> [f64; 4] {
    BETAS
}

fn sweeps(tolerance: f64, max: usize) -> SweepOptions {
    SweepOptions::default().with_tolerance(tolerance).unwrap().with_max_sweeps(max).unwrap()
}

/// Small games with stochastic transitions, discounting, non-uniform priors, three
/// objectives and terminal states.
fn small_games() -> Vec<Arc<Tables>> {
    vec![
        table1(),
        tables(&Toy::default()),
        tables(&Toy { discount: 0.8, horizon: Some(3), prior: vec![0.9, 0.1], ..Toy::default() }),
        tables(&Toy { objectives: 3, prior: vec![0.2, 0.3, 0.5], horizon: Some(2), ..Toy::default() }),
        tables(&CountChefWorld::new(2, 1, vec![vec![1, 0], vec![0, 1], vec![1, 1]], 2).unwrap()),
    ]
}

#[test]
fn table1_by_conditional_plans_is_the_papers_cirl_row() {
    // Paper, Table 1, CIRL row: 0.2916 0.7026 0.9727 1.0000 (to 4 decimals).
    let paper = [0.2916, 0.7026, 0.9727, 1.0000];
    let t = table1();
    for (beta, want) in betas().into_iter().zip(paper) {
        let plans = PlanSolver::new(pedagogic(beta)).solve(&t, Run::default()).unwrap();
        assert!((plans.expected_value() - want).abs() < 5e-5, "β = {beta}: {}", plans.expected_value());
        // Here the best plan is the payoff-dominant equilibrium of the belief-tree solver.
        let tree = ExactSolver::new(pedagogic(beta)).solve(&t, Run::default()).unwrap();
        assert!((plans.expected_value() - tree.expected_value()).abs() < 1e-12);
        for (a, b) in plans.values().iter().zip(tree.values().iter()) {
            assert!((a - b).abs() < 1e-12, "per-objective values differ at β = {beta}");
        }
    }
}

#[test]
fn literal_plans_are_the_literal_belief_tree_on_every_game() {
    // π_lit is a fixed likelihood: the game is an ordinary POMDP, the re-optimising robot
    // of the belief tree is optimal among plans, and pruning is exact.
    for (gi, t) in small_games().iter().enumerate() {
        for beta in betas() {
            let plans = PlanSolver::new(literal(beta)).solve(t, Run::default()).unwrap();
            let tree = ExactSolver::new(literal(beta)).solve(t, Run::default()).unwrap();
            let d = (plans.expected_value() - tree.expected_value()).abs();
            assert!(d < 1e-12, "game {gi}, β = {beta}: {d:e}");
        }
    }
}

#[test]
fn the_best_plan_is_never_worse_than_the_equilibrium() {
    // Every equilibrium of the belief tree is a plan (its continuations fixed), so the
    // value over all plans is at least the equilibrium's. Pruning is exact for the rational
    // human; for a Boltzmann human the comparison needs Pruning::None.
    for (gi, t) in small_games().iter().enumerate() {
        for beta in betas() {
            let pruning = if beta.is_infinite() { Pruning::Pointwise } else { Pruning::None };
            let plans = PlanSolver::new(pedagogic(beta)).with_pruning(pruning).solve(t, Run::default()).unwrap();
            let tree = ExactSolver::new(pedagogic(beta)).solve(t, Run::default()).unwrap();
            assert!(
                plans.expected_value() >= tree.expected_value() - 1e-12,
                "game {gi}, β = {beta}: plans {} < tree {}",
                plans.expected_value(),
                tree.expected_value()
            );
        }
    }
}

#[test]
fn on_seed_chefworld_a_commitment_beats_the_subgame_perfect_equilibrium() {
    // The documented difference (docs/theory.md): values from the two solvers.
    let t = tables(&ChefWorld::paper());
    let plans = PlanSolver::new(pedagogic(1.0)).solve(&t, Run::default()).unwrap();
    let tree = ExactSolver::new(pedagogic(1.0)).solve(&t, Run::default()).unwrap();
    assert!(plans.expected_value() > tree.expected_value() + 1e-3);
    // The rational human leaves no room for threats: both make the recipe for sure.
    let plans = PlanSolver::new(pedagogic(f64::INFINITY)).solve(&t, Run::default()).unwrap().expected_value();
    let tree = ExactSolver::new(pedagogic(f64::INFINITY)).solve(&t, Run::default()).unwrap().expected_value();
    assert!((plans - 1.0).abs() < 1e-12 && (tree - 1.0).abs() < 1e-12);
}

#[test]
fn pruning_is_exact_for_the_rational_and_literal_human() {
    for (gi, t) in small_games().iter().enumerate() {
        for solver in [PlanSolver::new(pedagogic(f64::INFINITY)), PlanSolver::new(literal(2.0))] {
            let pruned = solver.solve(t, Run::default()).unwrap();
            let all = solver.clone().with_pruning(Pruning::None).solve(t, Run::default()).unwrap();
            assert!((pruned.expected_value() - all.expected_value()).abs() < 1e-12, "game {gi}");
            assert!(pruned.num_plans() <= all.num_plans());
        }
    }
}

#[test]
fn the_coordinator_pomdp_has_the_generalized_updates_values() {
    for (gi, t) in small_games().iter().enumerate() {
        let coord = CoordinatorSolver::new(pedagogic(f64::INFINITY)).unwrap().solve(t, Run::default()).unwrap();
        let plans = PlanSolver::new(pedagogic(f64::INFINITY)).solve(t, Run::default()).unwrap();
        assert!((coord.expected_value() - plans.expected_value()).abs() < 1e-12, "game {gi}");
        // The same α-vectors survive pruning, so the value agrees at every belief too.
        let s0 = t.initial_state();
        for k in 0..t.num_objectives() {
            let b = Belief::certain(t.num_objectives(), ObjectiveId::new(k)).unwrap();
            assert!((coord.value(0, s0, &b).unwrap() - plans.value(0, s0, &b).unwrap()).abs() < 1e-12, "game {gi}");
        }
        // At the last turn the coordinator generates |A_H|^|Θ| rules per plan.
        let rules = (t.num_human_actions(s0).unwrap() as f64).powi(t.num_objectives() as i32) as usize;
        // (Every state of these games has the same number of human actions.)
        assert_eq!(coord.steps()[0].generated, plans.steps()[0].generated * rules, "game {gi}");
    }
}

fn check_lower_bound(pb: &PlanSolution, exact: &PlanSolution, what: &str) {
    assert!(
        pb.expected_value() <= exact.expected_value() + 1e-12,
        "{what}: point-based {} above exact {}",
        pb.expected_value(),
        exact.expected_value()
    );
}

#[test]
fn point_based_values_are_never_above_the_exact_ones_and_reach_them_on_small_games() {
    for (gi, t) in small_games().iter().enumerate() {
        for beta in betas() {
            let exact = PlanSolver::new(pedagogic(beta)).with_pruning(Pruning::None).solve(t, Run::default()).unwrap();
            for (points, limit) in [(1, 1), (8, 1), (64, 4096)] {
                let pb = PointBasedSolver::new(pedagogic(beta))
                    .with_points(points)
                    .unwrap()
                    .with_resolution(1)
                    .unwrap()
                    .with_enumeration_limit(limit)
                    .solve(t, Run::default())
                    .unwrap();
                check_lower_bound(&pb, &exact, &format!("game {gi}, β = {beta}, {points} points"));
                assert!(pb.point_stats().unwrap().points <= points.max(t.num_objectives() + 1));
            }
            let lit = PlanSolver::new(literal(beta)).solve(t, Run::default()).unwrap();
            let pb = PointBasedSolver::new(literal(beta)).solve(t, Run::default()).unwrap();
            check_lower_bound(&pb, &lit, "literal");
        }
        // With exhaustive point backups and the default set the rational human's value is exact.
        let exact = PlanSolver::new(pedagogic(f64::INFINITY)).solve(t, Run::default()).unwrap().expected_value();
        let pb = PointBasedSolver::new(pedagogic(f64::INFINITY)).solve(t, Run::default()).unwrap().expected_value();
        assert!((pb - exact).abs() < 1e-12, "game {gi}: {pb} vs {exact}");
    }
}

#[test]
fn point_based_table1_reaches_the_papers_cirl_row() {
    let t = table1();
    for (beta, want) in betas().into_iter().zip([0.2916, 0.7026, 0.9727, 1.0000]) {
        let pb = PointBasedSolver::new(pedagogic(beta)).solve(&t, Run::default()).unwrap();
        assert!((pb.expected_value() - want).abs() < 5e-5, "β = {beta}: {}", pb.expected_value());
    }
}

#[test]
fn discounted_point_based_vi_converges_between_finite_horizon_bounds() {
    // Toy never ends from states 0 and 2, so the infinite-horizon value is a limit.
    let gamma = 0.5;
    let t = tables(&Toy { discount: gamma, horizon: None, ..Toy::default() });
    let rmax = 1.0_f64; // |r| ≤ 1 in Toy
    let h = 5;
    let tail = gamma.powi(h as i32) * rmax / (1.0 - gamma);
    let finite = Arc::new(t.with_horizon(Some(h)).unwrap());
    // The exact H-step values: plans for the rational human; for the literal human the
    // belief tree, which equals the plan value (literal_plans_are_the_literal_belief_tree…)
    // and stays small at H = 5.
    let cases = [
        (
            PointBasedSolver::new(pedagogic(f64::INFINITY)),
            PlanSolver::new(pedagogic(f64::INFINITY)).solve(&finite, Run::default()).unwrap().expected_value(),
        ),
        (
            PointBasedSolver::new(literal(2.0)),
            ExactSolver::new(literal(2.0)).solve(&finite, Run::default()).unwrap().expected_value(),
        ),
    ];
    for (pb, v_h) in cases {
        let pb = pb.with_sweeps(sweeps(1e-10, 5000)).solve(&t, Run::default()).unwrap();
        let stats = pb.point_stats().unwrap();
        // The rational answer and the fixed π_lit make the backup monotone and a γ-contraction.
        assert!(stats.converged && stats.residual.unwrap() < 1e-10, "residual {:?}", stats.residual);
        assert_eq!(pb.horizon(), None);
        // |V_∞ − V_H| ≤ γ^H·rmax/(1−γ). The point-based value is exact at b0 here (b0 is in
        // the set and the backups are enumerated).
        let v = pb.expected_value();
        assert!((v - v_h).abs() <= tail + 1e-9, "{v} vs {v_h} ± {tail}");
    }
}

#[test]
fn a_boltzmann_point_based_iteration_reports_its_residual_when_it_does_not_converge() {
    // Σ π·Q under a soft-max is not monotone in Q, so the generalized backup with a
    // Boltzmann human is not a monotone operator, and value iteration can cycle: on Toy at
    // β = 2 it does (docs/theory.md). The report must say so, not hide it.
    let t = tables(&Toy { discount: 0.8, horizon: None, ..Toy::default() });
    let pb = PointBasedSolver::new(pedagogic(2.0)).with_sweeps(sweeps(1e-10, 200)).solve(&t, Run::default()).unwrap();
    let stats = pb.point_stats().unwrap();
    let residual = stats.residual.unwrap();
    assert_eq!(stats.converged, residual < 1e-10);
    assert_eq!(pb.termination().is_converged(), stats.converged);
    assert_eq!(pb.termination().residual, Some(residual));
    // Under strict sweep options the same run is an error.
    let strict =
        PointBasedSolver::new(pedagogic(2.0)).with_sweeps(sweeps(1e-10, 200).strict(true)).solve(&t, Run::default());
    assert_eq!(strict.is_err(), !stats.converged);
    assert!(residual.is_finite() && pb.expected_value().is_finite());
    // Whatever the residual, the value is a real plan's, so it lies below the bound of the
    // exact 6-step value plus the discounted tail.
    let exact = PlanSolver::new(pedagogic(2.0))
        .with_pruning(Pruning::None)
        .solve(&Arc::new(t.with_horizon(Some(3)).unwrap()), Run::default())
        .unwrap()
        .expected_value();
    assert!(pb.expected_value() <= exact + 0.8f64.powi(3) / 0.2 + 1e-9);
}

#[test]
fn solutions_are_deterministic_bit_for_bit() {
    let t = tables(&ChefWorld::paper().with_horizon(3).unwrap());
    assert_eq!(
        PlanSolver::new(pedagogic(2.0)).solve(&t, Run::default()).unwrap(),
        PlanSolver::new(pedagogic(2.0)).solve(&t, Run::default()).unwrap()
    );
    let pb = PointBasedSolver::new(pedagogic(2.0)).with_enumeration_limit(1);
    assert_eq!(pb.solve(&t, Run::default()).unwrap(), pb.solve(&t, Run::default()).unwrap());
    let c = CoordinatorSolver::new(pedagogic(f64::INFINITY)).unwrap();
    assert_eq!(c.solve(&table1(), Run::default()).unwrap(), c.solve(&table1(), Run::default()).unwrap());
}

#[test]
fn the_root_plan_is_consistent_with_its_continuations() {
    // α(θ) = Σ_h π_θ(h)·(r + γ·Σ_s' T·α_σ(h, s')(θ)), re-derived from the stored plans.
    for t in small_games() {
        let sol = PlanSolver::new(pedagogic(2.0)).solve(&t, Run::default()).unwrap();
        let s0 = t.initial_state();
        let plan = sol.root_plan().unwrap();
        let nt = t.num_objectives();
        for th in 0..nt {
            let mut alpha = 0.0;
            for h in 0..t.num_human_actions(s0).unwrap() {
                let a = cirl::game::ActionPair::new(plan.robot_action, HumanActionId::new(h));
                let (next, prob) = t.transition(s0, a).unwrap();
                let mut q = t.reward(s0, a, ObjectiveId::new(th)).unwrap();
                for (&sn, &p) in next.iter().zip(prob) {
                    if let Some(k) = plan.next(&t, s0, HumanActionId::new(h), sn).unwrap() {
                        q += t.discount() * p * sol.plans(1, sn).unwrap()[k].alpha[th];
                    }
                }
                alpha += plan.policy[(h, th)] * q;
            }
            assert!((alpha - plan.alpha[th]).abs() < 1e-12);
        }
        // The stats add up.
        assert_eq!(sol.num_plans(), sol.steps().iter().map(|s| s.kept).sum::<usize>());
        assert!(sol.steps().iter().all(|s| s.kept <= s.generated));
    }
}
