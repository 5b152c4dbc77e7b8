//! The misspecification matrix: the robot's assumed human against the human who really
//! acts, evaluated exactly by forward enumeration (no Monte Carlo).
//!
//! Run: `cargo run --release --example misspecification` (about 5 s)
//!
//! - Robots (rows): a belief-tree solution that assumes the time-indexed literal human
//!   ("literal"), the authors' IRL baseline (γ_H = 0.95, "IRL"), or the pedagogic human
//!   ("pedagogic"), each with its assumed β_R.
//! - Humans (columns), each with a true β_H: literal (π_lit), pedagogic (her equilibrium
//!   policy, tracking the belief her own solution's robot would hold), uniform, and
//!   best-responding (the rule applied to the Q of the deployed robot's strategy).
//! - Games: Table 1 (count ChefWorld, four recipes, horizon 2) and seed ChefWorld (soup
//!   and salad, horizon 4).
//!
//! Cells are expected values (the probability of success in both games).

use std::sync::Arc;

use cirl::prelude::*;

const ROBOTS: [&str; 3] = ["literal", "IRL", "pedagogic"];
const HUMANS: [&str; 4] = ["literal", "pedagogic", "uniform", "best-resp."];

fn rule(beta: f64) -> Result<Arc<dyn ChoiceRule>> {
    if beta.is_infinite() { RuleSpec::Rational.build() } else { RuleSpec::Boltzmann { beta }.build() }
}

fn robot<G: CirlGame>(game: &CompiledGame<G>, kind: usize, beta: f64) -> Result<TreeSolution> {
    let human = match kind {
        0 => HumanModel::new(HumanKind::Literal, rule(beta)?),
        1 => HumanModel::new(HumanKind::Literal, rule(beta)?).with_literal_model(LiteralModel::team_optimal(0.95)?)?,
        _ => HumanModel::new(HumanKind::Pedagogic, rule(beta)?),
    };
    ExactSolver::new(human).solve(game, Run::default())
}

/// Every robot of `betas_r` against every human of β_H, one row per robot.
fn matrix<G: CirlGame>(game: &CompiledGame<G>, beta_r: f64, beta_h: f64) -> Result<Vec<[f64; 4]>> {
    let r_h = rule(beta_h)?;
    let lit = LiteralHuman::new(game.tables(), r_h.as_ref())?;
    let her_equilibrium =
        ExactSolver::new(HumanModel::new(HumanKind::Pedagogic, Arc::clone(&r_h))).solve(game, Run::default())?;
    let mut rows = Vec::new();
    for kind in 0..ROBOTS.len() {
        let robot = robot(game, kind, beta_r)?;
        let cells: [Evaluation; 4] = [
            evaluate_against(game, &robot, &humans::Literal::new(lit.clone()))?,
            evaluate_against(game, &robot, &humans::Equilibrium::new(&her_equilibrium, lit.clone()))?,
            evaluate_against(game, &robot, &humans::Uniform)?,
            evaluate_best_response(game, &robot, r_h.as_ref())?,
        ];
        rows.push(cells.map(|e| e.expected));
    }
    Ok(rows)
}

fn name(beta: f64) -> String {
    if beta.is_infinite() { "rational".to_string() } else { format!("{beta}") }
}

fn print(rows: &[[f64; 4]]) {
    print!("    {:<26}", "robot assumes \\ human");
    for h in HUMANS {
        print!("{h:>12}");
    }
    println!();
    for (r, row) in ROBOTS.iter().zip(rows) {
        print!("    {r:<22}");
        for v in row {
            print!("{v:>12.4}");
        }
        println!();
    }
}

fn run<G: CirlGame>(label: &str, game: &CompiledGame<G>) -> Result<()> {
    println!("{label}\n");
    for beta in [1.0, 2.5, 5.0, f64::INFINITY] {
        println!("  β_R = β_H = {}:", name(beta));
        print(&matrix(game, beta, beta)?);
        println!();
    }
    println!("  β_H = 2.5, the robot's β_R varies (rows: literal and pedagogic robots):");
    print!("    {:<26}", "robot, β_R \\ human");
    for h in HUMANS {
        print!("{h:>12}");
    }
    println!();
    for beta_r in [1.0, 2.5, 5.0, f64::INFINITY] {
        let rows = matrix(game, beta_r, 2.5)?;
        for kind in [0, 2] {
            print!("    {:<26}", format!("{}, β_R = {}", ROBOTS[kind], name(beta_r)));
            for v in rows[kind] {
                print!("{v:>12.4}");
            }
            println!();
        }
    }
    println!();
    Ok(())
}

fn main() -> Result<()> {
    run(
        "Table 1 game (count ChefWorld, recipes (0,2,1) (1,0,2) (2,1,1) (2,0,2), horizon 2)",
        &CompiledGame::new(&CountChefWorld::table1())?,
    )?;
    run("Seed ChefWorld (soup and salad, horizon 4, uniform prior)", &CompiledGame::new(&ChefWorld::paper())?)?;
    println!("Diagonal cells (literal/literal and pedagogic/pedagogic at equal β) are the solvers' own values.");
    println!("A pedagogic human whose robot leaves her equilibrium path acts literally from then on.");
    Ok(())
}
