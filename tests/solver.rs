//! Laws of the exact solver: agreement with the forward evaluation, per-node
//! consistency, determinism, reduction to the full-information game.

#![allow(clippy::needless_range_loop)] // index arithmetic over θ and a_H reads as the formulas

mod common;

use std::sync::Arc;

use cirl::domains::{ChefWorld, CountChefWorld, Recipe};
use cirl::eval::{evaluate, most_likely_episode, rollout, seeded};
use cirl::game::Views;
use cirl::game::{ActionPair, CompiledGame, HumanActionId, ObjectiveId, RobotActionId, StateId, Tables};
use cirl::human::{HumanKind, HumanModel, LiteralHuman};
use cirl::pedagogic::Selection;
use cirl::prelude::{Policy, Solution, Solver};
use cirl::solver::Run;
use cirl::solver::{ExactSolver, TreeSolution};
use common::{Toy, human, rule, tables};

const BETAS: [f64; 3] = [1.0, 5.0, f64::INFINITY];

/// The solvers of every human model and selection, with their β.
fn solvers() -> Vec<(ExactSolver, f64)> {
    let mut out = Vec::new();
    for beta in BETAS {
        out.push((ExactSolver::new(human(HumanKind::Literal, beta)), beta));
        for sel in [Selection::PayoffDominant, Selection::LiteralStart, Selection::UniformStart] {
            out.push((ExactSolver::new(human(HumanKind::Pedagogic, beta)).with_selection(sel).unwrap(), beta));
        }
    }
    out
}

/// The games, each with a compiled game for the typed API.
fn games() -> Vec<Arc<Tables>> {
    vec![
        tables(&CountChefWorld::table1()),
        tables(&ChefWorld::paper().with_horizon(3).unwrap()),
        tables(&Toy::default()),
        tables(&Toy { discount: 0.8, horizon: Some(4), prior: vec![0.9, 0.1], ..Toy::default() }),
    ]
}

fn check_forward<G: cirl::game::CirlGame>(game: &CompiledGame<G>, gi: usize) {
    let t = game.tables();
    for (solver, _) in solvers() {
        let sol = solver.solve(game, Run::default()).unwrap();
        let ev = evaluate(game, &sol).unwrap();
        for k in 0..t.num_objectives() {
            let (a, b) = (ev.values[k], sol.values()[k]);
            assert!((a - b).abs() < 1e-9, "game {gi}, {solver:?}, θ {k}: forward {a} vs solver {b}");
        }
        assert!((ev.expected - sol.expected_value()).abs() < 1e-9);
        assert!(ev.episodes > 0);
    }
}

#[test]
fn forward_evaluation_agrees_with_the_solver() {
    check_forward(&CompiledGame::new(&CountChefWorld::table1()).unwrap(), 0);
    check_forward(&CompiledGame::new(&ChefWorld::paper().with_horizon(3).unwrap()).unwrap(), 1);
    check_forward(&CompiledGame::new(&Toy::default()).unwrap(), 2);
    let toy = Toy { discount: 0.8, horizon: Some(4), prior: vec![0.9, 0.1], ..Toy::default() };
    check_forward(&CompiledGame::new(&toy).unwrap(), 3);
}

/// Every reachable node is an equilibrium: the robot's action is the first best of its
/// recorded values, the human's policy is rule(Q) (pedagogic) or π_lit (literal), each
/// value is Σ π·Q, and the children hold the Bayes posterior.
fn check_nodes(t: &Tables, sol: &TreeSolution, h: &HumanModel, beta: f64) {
    let lit = LiteralHuman::new(t, rule(beta).as_ref()).unwrap();
    let nt = t.num_objectives();
    for id in sol.reachable() {
        let n = sol.node(id).unwrap();
        assert_eq!(n.robot_action, cirl::robot::choose(n.robot_values.as_slice()).unwrap());
        let nh = t.num_human_actions(n.state).unwrap();
        for k in 0..nt {
            let q: Vec<f64> = (0..nh).map(|a| n.q[(a, k)]).collect();
            let want: Vec<f64> = match h.kind() {
                HumanKind::Pedagogic => {
                    let mut out = vec![0.0; nh];
                    let ctx = cirl::human::ChoiceContext::new(ObjectiveId::new(k), n.state);
                    h.rule().policy(&ctx, &q, &mut out);
                    out
                }
                _ => {
                    let p = lit.policy(n.turn, n.state, n.robot_action).unwrap();
                    (0..nh).map(|a| p[(a, k)]).collect()
                }
            };
            let v: f64 = (0..nh).map(|a| n.human_policy[(a, k)] * q[a]).sum();
            assert!((v - n.value[k]).abs() < 1e-12);
            for a in 0..nh {
                assert!((n.human_policy[(a, k)] - want[a]).abs() < 1e-10, "node {id} θ {k} a_H {a}");
            }
        }
        for c in &n.children {
            if let Some(cid) = c.node {
                let child = sol.node(cid).unwrap();
                let lik: Vec<f64> = (0..nt).map(|k| n.human_policy[(c.human_action.index(), k)]).collect();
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
        for beta in BETAS {
            for h in [human(HumanKind::Literal, beta), human(HumanKind::Pedagogic, beta)] {
                let sol = ExactSolver::new(h.clone()).solve(&t, Run::default()).unwrap();
                // A node whose fixed point hit the cap is reported, not an equilibrium.
                // Its words say "not converged" exactly when it did not converge.
                let words = sol.termination().to_string();
                if sol.stats().nonconverged_nodes == 0 {
                    assert!(sol.termination().is_converged());
                    assert!(words.starts_with("converged") && !words.contains("not converged"), "{words}");
                    check_nodes(&t, &sol, &h, beta);
                    checked += 1;
                } else {
                    assert!(!sol.termination().is_converged());
                    assert!(words.starts_with("not converged") && words.contains("hit their iteration cap"), "{words}");
                }
            }
        }
    }
    assert!(checked >= 20, "only {checked} of 24 solutions converged everywhere");
}

#[test]
fn solving_is_deterministic_bit_for_bit() {
    let t = tables(&ChefWorld::paper().with_horizon(3).unwrap());
    let s = ExactSolver::new(human(HumanKind::Pedagogic, 5.0));
    let (a, b) = (s.solve(&t, Run::default()).unwrap(), s.solve(&t, Run::default()).unwrap());
    assert_eq!(a.nodes(), b.nodes());
    assert_eq!(a.stats(), b.stats());
    assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
}

#[test]
fn a_certain_prior_reduces_to_the_full_information_game() {
    // With b0 a point mass on θ, the belief never moves, Q does not depend on π, and the
    // value is the literal (full-information) team value V_lit,0(s0; θ).
    for t in games() {
        for beta in BETAS {
            let lit = LiteralHuman::new(&t, rule(beta).as_ref()).unwrap();
            for k in 0..t.num_objectives() {
                let mut prior = vec![0.0; t.num_objectives()];
                prior[k] = 1.0;
                let tk = Arc::new(t.with_prior(prior).unwrap());
                let s0 = tk.initial_state();
                for h in [human(HumanKind::Pedagogic, beta), human(HumanKind::Literal, beta)] {
                    let sol = ExactSolver::new(h).solve(&tk, Run::default()).unwrap();
                    let want = lit.value(0, s0).unwrap()[k];
                    assert!((sol.values()[k] - want).abs() < 1e-12, "θ {k}: {} vs {want}", sol.values()[k]);
                }
            }
        }
    }
}

#[test]
fn monte_carlo_rollouts_estimate_the_value() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let sol = ExactSolver::new(human(HumanKind::Pedagogic, 2.5)).solve(&game, Run::default()).unwrap();
    let mut rng = seeded(2024);
    for (k, recipe) in game.objectives().iter().enumerate() {
        let n = 4000;
        let returns: Vec<f64> =
            (0..n).map(|_| rollout(&game, &sol, recipe, &mut rng).unwrap().discounted_return).collect();
        let mean = returns.iter().sum::<f64>() / n as f64;
        let var = returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let se = (var / n as f64).sqrt();
        let v = sol.values()[k];
        assert!((mean - v).abs() < 4.5 * se + 1e-12, "θ {k}: mean {mean} ± {se} vs exact {v}");
    }
    // Same seed, same episodes.
    let recipes = game.objectives();
    let a: Vec<_> = (0..20).map(|i| rollout(&game, &sol, &recipes[i % 4], &mut seeded(i as u64)).unwrap()).collect();
    let b: Vec<_> = (0..20).map(|i| rollout(&game, &sol, &recipes[i % 4], &mut seeded(i as u64)).unwrap()).collect();
    assert_eq!(a, b);
    assert!(matches!(rollout(&game, &sol, &vec![9, 9, 9], &mut rng), Err(cirl::Error::Unknown { .. })));
}

#[test]
fn seeded_episodes_are_value_stable() {
    // The simulations draw from the crate's PCG-128 generator; these outputs of seed 7 are
    // pinned (from the method, `cirl::eval::seeded(7)`), so a change of generator or of
    // the sampler is a visible, value-breaking change.
    use cirl::rand::Rng;
    let mut rng = seeded(7);
    assert_eq!(rng.next_u64(), 0x0021_3964_d113_e80f);
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let sol = ExactSolver::new(human(HumanKind::Pedagogic, 1.0)).solve(&game, Run::default()).unwrap();
    let returns: Vec<f64> =
        (0..8).map(|i| rollout(&game, &sol, &vec![0, 2, 1], &mut seeded(i)).unwrap().discounted_return).collect();
    assert_eq!(returns, vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0]);
}

#[test]
fn figure1_pragmatic_robot_corrects_a_wrong_prior() {
    // The paper's Figure 1: the robot believes salad (0.8), the human wants soup. Under
    // standard IRL the most likely episode does not serve soup; under the
    // pragmatic-pedagogic equilibrium it does.
    let w = ChefWorld::paper().with_horizon(4).unwrap().with_prior(vec![0.2, 0.8]).unwrap();
    let game = CompiledGame::new(&w).unwrap();
    let soup = game.objective_id(&Recipe::soup()).unwrap();
    let served = |kind| {
        let sol = ExactSolver::new(human(kind, 5.0)).solve(&game, Run::default()).unwrap();
        let ep = most_likely_episode(&game, &sol, &Recipe::soup()).unwrap();
        (ep.final_state == Recipe::soup().target(), *ep.belief_in_truth().last().unwrap(), sol.values()[soup.index()])
    };
    let (irl_soup, irl_belief, irl_value) = served(HumanKind::Literal);
    let (cirl_soup, cirl_belief, cirl_value) = served(HumanKind::Pedagogic);
    assert!(!irl_soup && cirl_soup);
    assert!(irl_belief < 0.5 && cirl_belief > 0.9, "{irl_belief} {cirl_belief}");
    assert!(cirl_value > irl_value + 0.3, "{cirl_value} {irl_value}");
}

#[test]
fn stochastic_transitions_are_handled() {
    let t = tables(&Toy::default());
    let a = ActionPair::new(RobotActionId::new(0), HumanActionId::new(1));
    let (next, p) = t.transition(StateId::new(0), a).unwrap();
    assert_eq!((next, p), (&[StateId::new(1), StateId::new(2)][..], &[0.3, 0.7][..]));
    let sol = ExactSolver::new(human(HumanKind::Pedagogic, 2.0)).solve(&t, Run::default()).unwrap();
    assert!(sol.expected_value().is_finite());
    assert!(sol.reachable().len() > 3);
}

#[test]
fn the_policy_of_a_tree_solution_answers_from_its_nodes() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let sol = ExactSolver::new(human(HumanKind::Pedagogic, 5.0)).solve(&game, Run::default()).unwrap();
    let t = game.tables();
    let root = sol.node(sol.root().unwrap()).unwrap();
    let d = sol.decide(0, t.initial_state(), t.prior()).unwrap();
    assert_eq!((d.robot_action, &d.human_policy, &d.values), (root.robot_action, &root.human_policy, &root.value));
    // A belief the solve never reached is an error, not a guess.
    let odd = cirl::belief::Belief::new(vec![0.1, 0.2, 0.3, 0.4]).unwrap();
    assert!(matches!(sol.decide(0, t.initial_state(), &odd), Err(cirl::Error::Unknown { .. })));
    assert!(matches!(sol.decide(2, t.initial_state(), t.prior()), Err(cirl::Error::OutsideStateSpace { .. })));
    assert!(sol.node(cirl::game::NodeId::new(10_000)).is_err());
}

/// The two memo rules compute each entry's value at beliefs within the memo's rounding of
/// each other, so their root values agree to 1e-9 (on every human model and selection).
#[test]
fn the_two_memo_rules_agree_to_1e_9() {
    use cirl::solver::MemoBelief;
    let close = |game: &Arc<Tables>, solver: &ExactSolver| {
        let first = solver.solve(game, Run::default()).unwrap();
        let centre = solver.clone().with_memo_belief(MemoBelief::Centre).solve(game, Run::default()).unwrap();
        for (a, b) in first.values().iter().zip(centre.values().iter()) {
            assert!((a - b).abs() <= 1e-9, "{solver:?}: first {a}, centre {b}");
        }
    };
    let pedagogic = ExactSolver::new(human(HumanKind::Pedagogic, 5.0));
    for horizon in 4..=7 {
        close(&tables(&ChefWorld::paper().with_horizon(horizon).unwrap()), &pedagogic);
    }
    let seed6 = tables(&ChefWorld::paper().with_horizon(6).unwrap());
    for (solver, _) in solvers() {
        close(&seed6, &solver);
    }
    let recipes = vec![vec![0, 2, 1], vec![1, 0, 2], vec![2, 1, 1], vec![2, 0, 2]];
    let counts = tables(&CountChefWorld::new(3, 2, recipes, 5).unwrap());
    close(&counts, &pedagogic);
}
