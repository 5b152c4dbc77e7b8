//! Choice rules written outside the crate run through every solver.

mod common;

use std::sync::Arc;

use cirl::Error;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::CompiledGame;
use cirl::human::{Boltzmann, ChoiceContext, ChoiceRule, HumanKind, HumanModel, LiteralHuman, softmax};
use cirl::prelude::{Solution, Solver};
use cirl::solver::Run;
use cirl::solver::{Budget, CoordinatorSolver, ExactSolver, GridSolver, PlanSolver, PointBasedSolver, Pomcp};

/// `π(a_H | θ) ∝ exp(β_θ·Q)`.
#[derive(Debug)]
struct PerObjectiveBeta(Vec<f64>);

impl ChoiceRule for PerObjectiveBeta {
    fn policy(&self, ctx: &ChoiceContext, q: &[f64], out: &mut [f64]) {
        softmax(self.0[ctx.objective.index()], q, out);
    }
}

fn humans(kind: HumanKind) -> (HumanModel, HumanModel) {
    let custom: Arc<dyn ChoiceRule> = Arc::new(PerObjectiveBeta(vec![2.5; 4]));
    let builtin: Arc<dyn ChoiceRule> = Arc::new(Boltzmann::new(2.5).unwrap());
    (HumanModel::new(kind, custom), HumanModel::new(kind, builtin))
}

#[test]
fn a_per_objective_rule_with_one_beta_is_the_boltzmann_rule_in_every_solver() {
    // With β_θ = 2.5 for every θ the user's rule computes what Boltzmann(2.5) computes, so
    // every solver must give the same result, bit for bit: the solvers reach the rule only
    // through the trait.
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    for kind in [HumanKind::Pedagogic, HumanKind::Literal] {
        let (custom, builtin) = humans(kind);
        let same = |a: &dyn Fn(&HumanModel) -> Vec<f64>| assert_eq!(a(&custom), a(&builtin), "{kind:?}");
        same(&|h| ExactSolver::new(h.clone()).solve(&game, Run::default()).unwrap().values().as_slice().to_vec());
        same(&|h| {
            GridSolver::new(h.clone())
                .with_resolution(4)
                .unwrap()
                .solve(&game, Run::default())
                .unwrap()
                .values()
                .as_slice()
                .to_vec()
        });
        same(&|h| PlanSolver::new(h.clone()).solve(&game, Run::default()).unwrap().values().as_slice().to_vec());
        same(&|h| PointBasedSolver::new(h.clone()).solve(&game, Run::default()).unwrap().values().as_slice().to_vec());
        same(&|h| {
            let s = Pomcp::new(h.clone())
                .with_budget(Budget::Simulations(3000))
                .unwrap()
                .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())
                .unwrap();
            vec![s.value, s.robot_action.index() as f64, s.tree_nodes as f64]
        });
    }
    // And it keeps the paper's CIRL cell.
    let (custom, _) = humans(HumanKind::Pedagogic);
    let v = ExactSolver::new(custom).solve(&game, Run::default()).unwrap().expected_value();
    assert!((v - 0.7026).abs() < 5e-5, "{v}");
}

#[test]
fn different_betas_per_objective_change_the_human_the_robot_reads() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let mixed = HumanModel::new(HumanKind::Pedagogic, Arc::new(PerObjectiveBeta(vec![10.0, 1.0, 10.0, 1.0])));
    let sol = ExactSolver::new(mixed).solve(&game, Run::default()).unwrap();
    let v = sol.values();
    // From the method (examples/custom_rule.rs): the sure-handed recipes are made almost
    // surely (0.9998), the sloppy ones rarely (0.2145 and 0.3688).
    assert!(v[0] > 0.999 && v[2] > 0.999, "{v:?}");
    assert!(v[1] < 0.4 && v[3] < 0.4, "{v:?}");
    assert!(sol.termination().is_converged());
}

/// A rule that breaks the contract: its output is not a distribution.
#[derive(Debug)]
struct Leaky;

impl ChoiceRule for Leaky {
    fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) {
        out.fill(0.9 / q.len() as f64);
    }
}

#[test]
fn a_rule_that_breaks_the_contract_is_a_typed_error_in_every_solver() {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(2).unwrap()).unwrap();
    let bad = |e: Error| matches!(e, Error::NotADistribution { what: "choice rule output", .. });
    for kind in [HumanKind::Pedagogic, HumanKind::Literal] {
        let h = HumanModel::new(kind, Arc::new(Leaky));
        assert!(bad(ExactSolver::new(h.clone()).solve(&game, Run::default()).unwrap_err()), "{kind:?} tree");
        assert!(bad(GridSolver::new(h.clone()).solve(&game, Run::default()).unwrap_err()), "{kind:?} grid");
        assert!(bad(PlanSolver::new(h.clone()).solve(&game, Run::default()).unwrap_err()), "{kind:?} plans");
        assert!(
            bad(PointBasedSolver::new(h.clone()).solve(&game, Run::default()).unwrap_err()),
            "{kind:?} point-based"
        );
        assert!(
            bad(Pomcp::new(h.clone())
                .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())
                .unwrap_err()),
            "{kind:?} pomcp"
        );
    }
    assert!(bad(LiteralHuman::new(game.tables(), &Leaky).unwrap_err()));
    // The coordinator cannot use a rule that is not the rational one.
    let e = CoordinatorSolver::new(HumanModel::pedagogic(PerObjectiveBeta(vec![1.0, 2.0]))).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }));
}
