//! A choice rule written outside the crate: a Boltzmann human whose rationality β depends
//! on her objective. It runs unchanged through the exact belief tree, the belief grid,
//! conditional plans, point-based value iteration and POMCP, and drives a simulated human
//! in closed loop.
//!
//! On Table 1 (count ChefWorld, four recipes) the human is sure-handed for two recipes
//! (β = 10) and sloppy for the other two (β = 1): the crate's laws of choice rules hold
//! for the rule, and each solver's value is printed beside the uniform-β human's.
//!
//! Run: `cargo run --release --features proptest --example custom_rule`

use std::sync::Arc;

use cirl::prelude::*;

/// `π(a_H | θ) ∝ exp(β_θ·Q(a_H; θ))`.
#[derive(Debug)]
struct PerObjectiveBeta(Vec<f64>);

impl ChoiceRule for PerObjectiveBeta {
    fn policy(&self, ctx: &ChoiceContext, q: &[f64], out: &mut [f64]) {
        softmax(self.0[ctx.objective.index()], q, out);
    }
}

fn main() -> Result<()> {
    let rule = Arc::new(PerObjectiveBeta(vec![10.0, 1.0, 10.0, 1.0]));
    cirl::testing::check_choice_rule_laws(rule.as_ref(), 256)
        .map_err(|v| Error::Unsupported { what: "the per-objective rule", reason: v.to_string() })?;
    println!("The per-objective rule obeys the choice-rule laws (distribution, monotone, shift, permutation).\n");

    let game = CompiledGame::new(&CountChefWorld::table1())?;
    let mixed = HumanModel::new(HumanKind::Pedagogic, rule.clone());
    let uniform = HumanModel::pedagogic(Boltzmann::new(5.0)?);
    println!("Table 1 game, value per recipe and expected, pedagogic human:");
    println!("{:<28} {:>8} {:>8} {:>8} {:>8} {:>9}", "solver", "(0,2,1)", "(1,0,2)", "(2,1,1)", "(2,0,2)", "expected");
    let row = |name: &str, v: &cirl::nalgebra::DVector<f64>, e: f64| {
        println!("{name:<28} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {e:>9.4}", v[0], v[1], v[2], v[3]);
    };
    for (label, human) in [("β = (10, 1, 10, 1)", &mixed), ("β = 5 for every recipe", &uniform)] {
        println!("  {label}");
        let tree = ExactSolver::new(human.clone()).solve(&game, Run::default())?;
        row("    belief tree (equilibrium)", tree.values(), tree.expected_value());
        let grid = GridSolver::new(human.clone()).with_resolution(4)?.solve(&game, Run::default())?;
        row("    belief grid, k = 4", grid.values(), grid.expected_value());
        let plans = PlanSolver::new(human.clone()).solve(&game, Run::default())?;
        row("    conditional plans", plans.values(), plans.expected_value());
        let pbvi = PointBasedSolver::new(human.clone()).solve(&game, Run::default())?;
        row("    point-based plans", pbvi.values(), pbvi.expected_value());
        let search = Pomcp::new(human.clone()).with_budget(Budget::Simulations(100_000))?.search(
            &game,
            0,
            game.tables().initial_state(),
            game.tables().prior(),
            Run::default(),
        )?;
        println!(
            "{:<28} robot action {:?}, value {:.4} ± {:.4}",
            "    POMCP (100 000 sims)",
            game.robot_action(game.tables().initial_state(), search.robot_action)?,
            search.value,
            search.std_error.unwrap_or(f64::NAN)
        );
    }

    // The literal human with the same rule, and the rule's human in closed loop against
    // the robot that assumes a uniform β = 5.
    let literal = ExactSolver::new(HumanModel::new(HumanKind::Literal, rule.clone())).solve(&game, Run::default())?;
    println!("\nLiteral human with the per-objective rule: expected {:.4}", literal.expected_value());
    let truth = ExactSolver::new(mixed).solve(&game, Run::default())?;
    let assumed = ExactSolver::new(uniform).solve(&game, Run::default())?;
    let fallback = LiteralHuman::new(game.tables(), rule.as_ref())?;
    let mut human = humans::Equilibrium::new(&truth, fallback);
    let mut rng = seeded(3);
    let n = 4000;
    let mut total = 0.0;
    for i in 0..n {
        let recipe = &game.objectives()[i % 4];
        total +=
            closed_loop(&game, &mut BeliefRobot::new(&assumed), &mut human, recipe, None, &mut rng)?.discounted_return;
    }
    println!(
        "A robot that assumes β = 5 everywhere, facing the per-objective human ({n} episodes): mean return {:.4} \
         (it would earn {:.4} if it knew her rule).",
        total / n as f64,
        truth.expected_value()
    );
    Ok(())
}
