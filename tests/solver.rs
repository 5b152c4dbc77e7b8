//! Laws of the exact solver: agreement with the forward evaluation, per-node
//! consistency, determinism, reduction to the full-information game.

#![allow(clippy::needless_range_loop)] // index arithmetic over θ and a_H reads as the formulas

mod common;

use cirl::domains::{ChefWorld, CountChefWorld, Recipe};
use cirl::eval::{evaluate, most_likely_episode, rollout};
use cirl::game::{ActionPair, CompiledGame, Tables};
use cirl::human::{LiteralHuman, Rationality};
use cirl::pedagogic::Selection;
use cirl::solver::{ExactSolver, HumanModel, Solution};
use common::Toy;
use rand::SeedableRng;
use rand::rngs::StdRng;

fn betas() -> Vec<Rationality> {
    vec![Rationality::boltzmann(1.0).unwrap(), Rationality::boltzmann(5.0).unwrap(), Rationality::rational()]
}

fn solvers() -> Vec<ExactSolver> {
    let mut out = Vec::new();
    for beta in betas() {
        out.push(ExactSolver::literal(beta));
        for sel in [Selection::PayoffDominant, Selection::LiteralStart, Selection::UniformStart] {
            out.push(ExactSolver::pedagogic(beta).with_selection(sel));
        }
    }
    out
}

fn games() -> Vec<Tables> {
    vec![
        CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().clone(),
        CompiledGame::new(&ChefWorld::paper().with_horizon(3).unwrap()).unwrap().tables().clone(),
        CompiledGame::new(&Toy::default()).unwrap().tables().clone(),
        CompiledGame::new(&Toy { discount: 0.8, horizon: Some(4), prior: vec![0.9, 0.1], ..Toy::default() })
            .unwrap()
            .tables()
            .clone(),
    ]
}

#[test]
fn forward_evaluation_agrees_with_the_solver() {
    for (gi, t) in games().iter().enumerate() {
        for solver in solvers() {
            let sol = solver.solve_tables(t).unwrap();
            let ev = evaluate(t, &sol).unwrap();
            for k in 0..t.num_objectives() {
                let (a, b) = (ev.values[k], sol.values()[k]);
                assert!((a - b).abs() < 1e-9, "game {gi}, {solver:?}, θ {k}: forward {a} vs solver {b}");
            }
            assert!((ev.expected - sol.expected_value()).abs() < 1e-9);
            assert!(ev.episodes > 0);
        }
    }
}

/// Every reachable node is an equilibrium: the robot's action is the first best of its
/// recorded values, the human's policy is softmax_β(Q) (pedagogic) or π_lit (literal),
/// each value is Σ π·Q, and the children hold the Bayes posterior.
fn check_nodes(t: &Tables, sol: &Solution, solver: &ExactSolver, beta: Rationality) {
    let lit = LiteralHuman::new(t, beta).unwrap();
    let nt = t.num_objectives();
    for id in sol.reachable() {
        let n = sol.node(id);
        assert_eq!(n.robot_action, cirl::robot::choose(&n.robot_values).unwrap());
        let nh = t.num_human_actions(n.state);
        for k in 0..nt {
            let q: Vec<f64> = (0..nh).map(|h| n.q[(k, h)]).collect();
            let want = match solver.model() {
                HumanModel::Pedagogic => beta.policy(&q).unwrap(),
                HumanModel::Literal => {
                    let p = lit.policy(n.turn, n.state, n.robot_action);
                    (0..nh).map(|h| p[h * nt + k]).collect()
                }
            };
            let v: f64 = (0..nh).map(|h| n.human_policy[(k, h)] * q[h]).sum();
            assert!((v - n.value[k]).abs() < 1e-12);
            for h in 0..nh {
                assert!((n.human_policy[(k, h)] - want[h]).abs() < 1e-10, "node {id} θ {k} a_H {h}");
            }
        }
        for c in &n.children {
            if let Some(cid) = c.node {
                let child = sol.node(cid);
                let lik: Vec<f64> = (0..nt).map(|k| n.human_policy[(k, c.human_action)]).collect();
                let z: f64 = lik.iter().zip(n.belief.iter()).map(|(l, b)| l * b).sum();
                for k in 0..nt {
                    let want = if c.on_path { lik[k] * n.belief[k] / z } else { n.belief[k] };
                    assert!((child.belief[k] - want).abs() < 1e-9);
                }
                assert_eq!(child.turn, n.turn + 1);
                assert_eq!(child.state, c.next_state);
            }
        }
    }
}

#[test]
fn every_reachable_node_is_consistent() {
    let mut checked = 0;
    for t in games() {
        for beta in betas() {
            for solver in [ExactSolver::literal(beta), ExactSolver::pedagogic(beta)] {
                let sol = solver.solve_tables(&t).unwrap();
                // A node whose fixed point hit the cap is reported, not an equilibrium.
                if sol.stats().nonconverged_nodes == 0 {
                    check_nodes(&t, &sol, &solver, beta);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 20, "only {checked} of 24 solutions converged everywhere");
}

#[test]
fn solving_is_deterministic_bit_for_bit() {
    let t = CompiledGame::new(&ChefWorld::paper().with_horizon(3).unwrap()).unwrap().tables().clone();
    let s = ExactSolver::pedagogic(Rationality::boltzmann(5.0).unwrap());
    let (a, b) = (s.solve_tables(&t).unwrap(), s.solve_tables(&t).unwrap());
    assert_eq!(a.nodes(), b.nodes());
    assert_eq!(a.stats(), b.stats());
    assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
}

#[test]
fn a_certain_prior_reduces_to_the_full_information_game() {
    // With b0 a point mass on θ, the belief never moves, Q does not depend on π, and the
    // value is the literal (full-information) team value V_lit,0(s0; θ).
    for t in games() {
        for beta in betas() {
            let lit = LiteralHuman::new(&t, beta).unwrap();
            for k in 0..t.num_objectives() {
                let mut prior = vec![0.0; t.num_objectives()];
                prior[k] = 1.0;
                let tk = t.with_prior(prior).unwrap();
                for solver in [ExactSolver::pedagogic(beta), ExactSolver::literal(beta)] {
                    let v = solver.solve_tables(&tk).unwrap().values()[k];
                    let want = lit.value(0, t.initial_state())[k];
                    assert!((v - want).abs() < 1e-9, "{solver:?} θ {k}: {v} vs {want}");
                }
            }
        }
    }
}

#[test]
fn monte_carlo_rollouts_estimate_the_value() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let sol = ExactSolver::pedagogic(Rationality::boltzmann(2.5).unwrap()).solve(&game).unwrap();
    let mut rng = StdRng::seed_from_u64(2024);
    for k in 0..4 {
        let n = 4000;
        let returns: Vec<f64> =
            (0..n).map(|_| rollout(game.tables(), &sol, k, &mut rng).unwrap().discounted_return).collect();
        let mean = returns.iter().sum::<f64>() / n as f64;
        let var = returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let se = (var / n as f64).sqrt();
        let v = sol.values()[k];
        assert!((mean - v).abs() < 4.5 * se + 1e-12, "θ {k}: mean {mean} ± {se} vs exact {v}");
    }
    // Same seed, same episodes.
    let a: Vec<_> =
        (0..20).map(|i| rollout(game.tables(), &sol, i % 4, &mut StdRng::seed_from_u64(i as u64)).unwrap()).collect();
    let b: Vec<_> =
        (0..20).map(|i| rollout(game.tables(), &sol, i % 4, &mut StdRng::seed_from_u64(i as u64)).unwrap()).collect();
    assert_eq!(a, b);
    assert!(rollout(game.tables(), &sol, 4, &mut rng).is_err());
}

#[test]
fn figure1_pragmatic_robot_corrects_a_wrong_prior() {
    // The paper's Figure 1: the robot believes salad (0.8), the human wants soup. Under
    // standard IRL the most likely episode does not serve soup; under the
    // pragmatic-pedagogic equilibrium it does.
    let w = ChefWorld::paper().with_horizon(4).unwrap().with_prior(vec![0.2, 0.8]).unwrap();
    let game = CompiledGame::new(&w).unwrap();
    let beta = Rationality::boltzmann(5.0).unwrap();
    let soup = game.objective_index(&Recipe::soup()).unwrap();
    let served = |model| {
        let sol = ExactSolver::new(model, beta).solve(&game).unwrap();
        let ep = most_likely_episode(game.tables(), &sol, soup).unwrap();
        (*game.state(ep.final_state) == Recipe::soup().target(), ep.final_belief[soup], sol.values()[soup])
    };
    let (irl_soup, irl_belief, irl_value) = served(HumanModel::Literal);
    let (cirl_soup, cirl_belief, cirl_value) = served(HumanModel::Pedagogic);
    assert!(!irl_soup && cirl_soup);
    assert!(irl_belief < 0.5 && cirl_belief > 0.9, "{irl_belief} {cirl_belief}");
    assert!(cirl_value > irl_value + 0.3, "{cirl_value} {irl_value}");
}

#[test]
fn stochastic_transitions_are_handled() {
    let g = CompiledGame::new(&Toy::default()).unwrap();
    let (next, p) = g.tables().transition(0, ActionPair { robot: 0, human: 1 });
    assert_eq!((next, p), (&[1usize, 2][..], &[0.3, 0.7][..]));
    let sol = ExactSolver::pedagogic(Rationality::boltzmann(2.0).unwrap()).solve(&g).unwrap();
    assert!(sol.expected_value().is_finite());
    assert!(sol.reachable().len() > 3);
}
