//! Reproduces Table 1 of the paper: success rates of CIRL (pragmatic robot, pedagogic
//! human) and IRL (literal human) on count ChefWorld with four recipes.
//!
//! Run: `cargo run --release --example table1`

use cirl::prelude::*;

/// The paper's Table 1 (IRL row, then CIRL row), columns β = 1, 2.5, 5, rational.
const PAPER: [[f64; 4]; 2] = [[0.2351, 0.3783, 0.4555, 0.7083], [0.2916, 0.7026, 0.9727, 1.0000]];

fn main() -> Result<()> {
    let game = CompiledGame::new(&CountChefWorld::table1())?;
    let columns = [
        ("β = 1", Rationality::boltzmann(1.0)?),
        ("β = 2.5", Rationality::boltzmann(2.5)?),
        ("β = 5", Rationality::boltzmann(5.0)?),
        ("rational", Rationality::rational()),
    ];
    let mut ours = [[0.0; 4]; 2];
    let mut nonconverged = 0;
    for (j, (_, beta)) in columns.iter().enumerate() {
        for (i, model) in [HumanModel::Literal, HumanModel::Pedagogic].into_iter().enumerate() {
            let sol = ExactSolver::new(model, *beta).solve(&game)?;
            ours[i][j] = sol.expected_value();
            nonconverged += sol.stats().nonconverged_nodes;
        }
    }
    println!("Table 1: expected value (probability of success), count ChefWorld,");
    println!("recipes (0,2,1) (1,0,2) (2,1,1) (2,0,2), cap 2, horizon 2, uniform prior.\n");
    print!("{:<12}", "");
    for (name, _) in &columns {
        print!("{name:>20}");
    }
    println!();
    print!("{:<12}", "");
    for _ in &columns {
        print!("{:>10}{:>10}", "paper", "ours");
    }
    println!();
    for (i, row) in ["IRL", "CIRL"].iter().enumerate() {
        print!("{row:<12}");
        for j in 0..4 {
            print!("{:>10.4}{:>10.4}", PAPER[i][j], ours[i][j]);
        }
        println!();
    }
    println!();
    println!("CIRL: the pragmatic-pedagogic equilibrium, payoff-dominant selection (semantics.md).");
    println!("IRL: the literal human; the robot plans in belief space with π_lit as its likelihood.");
    println!("The paper does not define its Boltzmann IRL model precisely enough to reproduce the");
    println!("three Boltzmann IRL cells; ours are shown beside them. The rational IRL cell matches.");
    println!("Fixed points that did not converge: {nonconverged} nodes.");
    Ok(())
}
