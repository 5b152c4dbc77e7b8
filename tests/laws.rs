//! proptest laws of the belief update (eq. 2), the human models (eq. 1 and the other
//! built-in rules), the belief grid's interpolation, and the solvers on random games,
//! through the crate's public `cirl::testing` strategies and checkers.

use cirl::belief::{Belief, SimplexGrid};
use cirl::game::{CompiledGame, ObjectiveId, StateId};
use cirl::human::{Boltzmann, ChoiceContext, ChoiceRule, EpsilonGreedy, HumanModel, Rational};
use cirl::pedagogic::{FixedPointOptions, Selection};
use cirl::prelude::{Policy, Solution, Solver};
use cirl::proptest::prelude::*;
use cirl::solver::Run;
use cirl::solver::{ExactSolver, PlanSolver};
use cirl::testing::{self, RandomGameConfig};

#[test]
fn the_belief_update_obeys_the_laws_of_eq_2() {
    testing::check_belief_laws(|b: &Belief, l: &[f64]| b.update(l), 512).unwrap();
}

#[test]
fn the_built_in_choice_rules_obey_the_choice_laws() {
    for beta in [1e-3, 0.5, 2.0, 10.0] {
        testing::check_choice_rule_laws(&Boltzmann::new(beta).unwrap(), 256).unwrap();
    }
    testing::check_choice_rule_laws(&Rational, 256).unwrap();
    for e in [0.0, 0.1, 1.0] {
        testing::check_choice_rule_laws(&EpsilonGreedy::new(e).unwrap(), 256).unwrap();
    }
}

#[test]
fn the_law_checkers_catch_broken_functions() {
    // An update that ignores the likelihood's zeros on the prior's support breaks Bayes.
    let sloppy = |b: &Belief, l: &[f64]| {
        let l: Vec<f64> = l.iter().map(|x| x.max(1e-3)).collect();
        b.update(&l)
    };
    assert_eq!(testing::check_belief_laws(sloppy, 256).unwrap_err().law, "Bayes");
    // An update that reports zero evidence as a uniform belief hides it.
    let hiding = |b: &Belief, l: &[f64]| match b.update(l) {
        Err(cirl::Error::ZeroEvidence) => Belief::uniform(b.len()),
        other => other,
    };
    assert_eq!(testing::check_belief_laws(hiding, 256).unwrap_err().law, "zero evidence");
    // A rule whose β depends on the scale of Q is not translation invariant.
    #[derive(Debug)]
    struct ScaleDependent;
    impl ChoiceRule for ScaleDependent {
        fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) {
            let mean = q.iter().sum::<f64>() / q.len() as f64;
            cirl::human::softmax(1.0 + mean.abs(), q, out);
        }
    }
    assert_eq!(testing::check_choice_rule_laws(&ScaleDependent, 256).unwrap_err().law, "translation invariance");
}

#[test]
fn a_law_violation_reads_as_the_law_states_it() {
    // 0.2 printed the shrunk input in Debug form: nalgebra's `VecStorage { data: …,
    // nrows: Dyn(2), … }` and an unnamed third tuple element. Each part is named now.
    let hiding = |b: &Belief, l: &[f64]| match b.update(l) {
        Err(cirl::Error::ZeroEvidence) => Belief::uniform(b.len()),
        other => other,
    };
    let v = testing::check_belief_laws(hiding, 256).unwrap_err();
    let text = v.to_string();
    assert!(text.starts_with("law violated: zero evidence: the belief [") && text.contains("(on b = ["), "{text}");
    for internal in ["VecStorage", "Dyn(", "nrows", "Belief {", "Ok(", "Err("] {
        assert!(!text.contains(internal), "{internal} in {text}");
    }
    let sloppy = |b: &Belief, l: &[f64]| b.update(&l.iter().map(|x| x.max(1e-3)).collect::<Vec<_>>());
    let v = testing::check_belief_laws(sloppy, 256).unwrap_err();
    assert!(v.input.starts_with("b = [") && v.input.contains(", ℓ = ["), "{}", v.input);
    assert!(!v.input.contains("ℓ2"), "the Bayes law reads one likelihood: {}", v.input);
    #[derive(Debug)]
    struct FirstBias;
    impl ChoiceRule for FirstBias {
        fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) {
            cirl::human::softmax(1.0, q, out);
            if out.len() > 1 {
                let shift = out[1] / 2.0;
                out[0] += shift;
                out[1] -= shift;
            }
        }
    }
    let text = testing::check_choice_rule_laws(&FirstBias, 256).unwrap_err().to_string();
    assert!(text.contains("(on q = [") && text.contains(", objective ") && text.contains(", state "), "{text}");
    assert!(!text.contains("ChoiceContext") && !text.contains("ObjectiveId"), "{text}");
}

proptest! {
    #[test]
    fn the_off_path_update_is_bayes_or_the_identity(
        (b, l) in (1usize..=6).prop_flat_map(|k| (testing::belief(k), testing::likelihood(k)))
    ) {
        let kept = b.update_or_keep(&l).unwrap();
        match b.update(&l) {
            Ok(post) => prop_assert_eq!(kept, post),
            Err(cirl::Error::ZeroEvidence) => prop_assert_eq!(kept, b),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn policy_tables_have_distributions_in_their_columns(pi in testing::policy(4, 5)) {
        prop_assert_eq!(pi.shape(), (5, 4));
        for col in pi.column_iter() {
            prop_assert!((col.sum() - 1.0).abs() < 1e-12 && col.iter().all(|&p| p >= 0.0));
        }
    }

    #[test]
    fn softmax_tends_to_the_uniform_and_to_the_argmax(
        q in testing::q_values(8),
        at in 0usize..8,
    ) {
        let ctx = ChoiceContext::new(ObjectiveId::new(0), StateId::new(0));
        let mut p = vec![0.0; q.len()];
        Boltzmann::new(1e-12).unwrap().policy(&ctx, &q, &mut p);
        let u = 1.0 / q.len() as f64;
        prop_assert!(p.iter().all(|x| (x - u).abs() < 1e-9), "β → 0: {:?}", p);
        // Make action `at` the unique maximum by 1/8; β = 10^5 is the argmax to 1e-12.
        let at = at % q.len();
        let mut q = q;
        let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        q[at] = max + 0.125;
        Boltzmann::new(1e5).unwrap().policy(&ctx, &q, &mut p);
        prop_assert!((p[at] - 1.0).abs() < 1e-12, "{:?}", p);
        Rational.policy(&ctx, &q, &mut p);
        for (i, x) in p.iter().enumerate() {
            prop_assert_eq!(*x, if i == at { 1.0 } else { 0.0 });
        }
    }

    /// Freudenthal interpolation is a convex combination of at most |Θ| grid points that
    /// reproduces the belief, and it interpolates linear functions exactly.
    #[test]
    fn grid_interpolation_is_a_convex_combination_that_reproduces_the_belief(
        b in (1usize..=6).prop_flat_map(testing::belief),
        k in 1usize..12,
    ) {
        let p = b.as_slice();
        let g = SimplexGrid::new(p.len(), k).unwrap();
        let mut w = Vec::new();
        g.interpolate(p, &mut w).unwrap();
        prop_assert!(!w.is_empty() && w.len() <= p.len());
        prop_assert!(w.iter().all(|&(i, l)| i < g.len() && l > 0.0));
        prop_assert!((w.iter().map(|&(_, l)| l).sum::<f64>() - 1.0).abs() < 1e-12);
        let mut x = vec![0.0; p.len()];
        for &(i, l) in &w {
            for (xj, q) in x.iter_mut().zip(g.point(i).unwrap()) {
                *xj += l * q;
            }
        }
        prop_assert!(x.iter().zip(p).all(|(a, c)| (a - c).abs() < 1e-12), "{:?} vs {:?}", x, p);
        let f = |q: &[f64]| q.iter().enumerate().map(|(j, v)| (j as f64 + 1.0) * v).sum::<f64>();
        let fi: f64 = w.iter().map(|&(i, l)| l * f(g.point(i).unwrap())).sum();
        prop_assert!((fi - f(p)).abs() < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On random games the belief tree's policy is evaluated exactly to its own value, for
    /// the literal and the pedagogic human; the best plan is never below the equilibrium
    /// for the rational human; and a damping factor selects the same equilibrium.
    #[test]
    fn solvers_agree_on_random_games(
        game in testing::random_game(&RandomGameConfig::default().with_horizon(2)),
        beta in prop_oneof![Just(0.5), Just(2.0), Just(f64::INFINITY)],
    ) {
        let game = CompiledGame::new(&game).unwrap();
        let rule: std::sync::Arc<dyn ChoiceRule> =
            if beta.is_infinite() { std::sync::Arc::new(Rational) } else { std::sync::Arc::new(Boltzmann::new(beta).unwrap()) };
        for kind in [cirl::human::HumanKind::Literal, cirl::human::HumanKind::Pedagogic] {
            let sol = ExactSolver::new(HumanModel::new(kind, rule.clone())).solve(&game, Run::default()).unwrap();
            let ev = cirl::eval::evaluate(&game, &sol).unwrap();
            prop_assert!((ev.expected - sol.expected_value()).abs() < 1e-9, "{kind:?}: {} vs {}", ev.expected, sol.expected_value());
        }
        if beta.is_infinite() {
            let tree = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default()).unwrap().expected_value();
            let plans = PlanSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default()).unwrap().expected_value();
            prop_assert!(plans >= tree - 1e-9, "plans {plans} < tree {tree}");
        }
        let plain = ExactSolver::new(HumanModel::new(cirl::human::HumanKind::Pedagogic, rule.clone()))
            .with_selection(Selection::LiteralStart)
            .unwrap();
        let damped = plain.clone().with_fixed_point(FixedPointOptions::default().with_damping(0.5).unwrap().with_max_iterations(2000).unwrap());
        let (a, b) = (plain.solve(&game, Run::default()).unwrap(), damped.solve(&game, Run::default()).unwrap());
        if a.termination().is_converged() && b.termination().is_converged() {
            let d = a.decide(0, game.tables().initial_state(), game.tables().prior());
            let e = b.decide(0, game.tables().initial_state(), game.tables().prior());
            if let (Ok(d), Ok(e)) = (d, e) {
                prop_assert_eq!(d.robot_action, e.robot_action);
                prop_assert!((d.human_policy - e.human_policy).abs().max() < 1e-9);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// The lean storage (the last turn in closed form, the reachable tree rebuilt from the
    /// memoised values) and the storage that keeps every visited belief give the same
    /// values, the same reachable tree and the same nodes in it, bit for bit; the kept
    /// nodes are the memo's entries (plus the last turn's visited beliefs).
    #[test]
    fn lean_and_full_storage_give_the_same_tree(
        game in testing::random_game(&RandomGameConfig::default().with_horizon(4).with_objectives(3)),
        beta in prop_oneof![Just(0.5), Just(2.0), Just(f64::INFINITY)],
        selection in prop_oneof![Just(Selection::PayoffDominant), Just(Selection::LiteralStart), Just(Selection::UniformStart)],
    ) {
        use cirl::solver::NodeStorage;
        let game = CompiledGame::new(&game).unwrap();
        let rule: std::sync::Arc<dyn ChoiceRule> =
            if beta.is_infinite() { std::sync::Arc::new(Rational) } else { std::sync::Arc::new(Boltzmann::new(beta).unwrap()) };
        for kind in [cirl::human::HumanKind::Literal, cirl::human::HumanKind::Pedagogic] {
            let solver = ExactSolver::new(HumanModel::new(kind, rule.clone()));
            let solver = if kind == cirl::human::HumanKind::Pedagogic { solver.with_selection(selection).unwrap() } else { solver };
            let lean = solver.solve(&game, Run::default()).unwrap();
            let all = solver.with_storage(NodeStorage::All).solve(&game, Run::default()).unwrap();
            prop_assert_eq!(lean.values(), all.values());
            prop_assert_eq!(lean.nodes().len(), lean.reachable().len());
            prop_assert_eq!(all.nodes().len(), all.stats().memo_nodes());
            let (r, q) = (lean.reachable(), all.reachable());
            prop_assert_eq!(r.len(), q.len());
            for (a, b) in r.into_iter().zip(q) {
                let (a, b) = (lean.node(a).unwrap(), all.node(b).unwrap());
                prop_assert_eq!((a.turn, a.state, a.robot_action), (b.turn, b.state, b.robot_action));
                prop_assert_eq!((&a.value, &a.human_policy, &a.q), (&b.value, &b.human_policy, &b.q));
                prop_assert_eq!(a.children.len(), b.children.len());
            }
            // The last turn has no memo entry in the lean storage.
            let st = lean.stats();
            prop_assert_eq!(st.memo_nodes_by_turn.len(), lean.horizon().unwrap());
            prop_assert_eq!(st.memo_nodes_by_turn.last().copied(), Some(0));
        }
    }
}
