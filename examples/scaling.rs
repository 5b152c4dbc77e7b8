//! The scaling table of docs/performance.md: the belief-tree solver, exact conditional-plan
//! value iteration and the coordinator-POMDP baseline on count ChefWorld with 3 to 5
//! ingredients and 2 to 6 objectives (rational human), and the plans at β = 5. It prints
//! the values and plan counts; the times in the docs come from `cargo bench -p cirl-bench --bench plans`.
//!
//! Run: `cargo run --release --example scaling`

use cirl::prelude::*;

fn main() -> Result<()> {
    let rational = HumanModel::pedagogic(Rational);
    let beta5 = HumanModel::pedagogic(Boltzmann::new(5.0)?);
    println!(
        "{:<6}{:>4}{:>7}{:>12}{:>12}{:>8}{:>12}{:>10}{:>12}{:>12}{:>8}",
        "ingr.", "|Θ|", "|S|", "tree", "plans", "kept", "coordinator", "coord.gen", "tree β=5", "plans β=5", "kept"
    );
    for n in 3..=5 {
        for k in 2..=6 {
            let game = CompiledGame::new(&CountChefWorld::scaling(n, k)?)?;
            let tree = ExactSolver::new(rational.clone()).solve(&game, Run::default())?;
            let plans = PlanSolver::new(rational.clone()).solve(&game, Run::default())?;
            let coord = CoordinatorSolver::new(rational.clone())?.solve(&game, Run::default());
            let (cv, cg) = match &coord {
                Ok(c) => (
                    format!("{:.4}", c.expected_value()),
                    c.steps().iter().map(|s| s.generated).sum::<usize>().to_string(),
                ),
                Err(e) => ("budget".to_string(), format!("{e}")),
            };
            let tree5 = ExactSolver::new(beta5.clone()).solve(&game, Run::default())?;
            let plans5 = match PlanSolver::new(beta5.clone()).solve(&game, Run::default()) {
                Ok(p) => (format!("{:.4}", p.expected_value()), p.num_plans().to_string()),
                Err(_) => {
                    let pb = PointBasedSolver::new(beta5.clone()).solve(&game, Run::default())?;
                    (format!("{:.4}*", pb.expected_value()), pb.num_plans().to_string())
                }
            };
            println!(
                "{n:<6}{k:>4}{:>7}{:>12.4}{:>12.4}{:>8}{cv:>12}{cg:>10}{:>12.4}{:>12}{:>8}",
                game.tables().num_states(),
                tree.expected_value(),
                plans.expected_value(),
                plans.num_plans(),
                tree5.expected_value(),
                plans5.0,
                plans5.1
            );
        }
    }
    println!("(* point-based: exact plan enumeration exceeded its budget)");
    Ok(())
}
