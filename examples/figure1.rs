//! Figure 1 of the paper as text: ChefWorld with soup and salad, the robot's prior wrong
//! (soup 0.2, salad 0.8), horizon 4, β = 5, and soup the true objective. For the literal
//! (standard IRL) and the pedagogic (CIRL) solution it prints the most likely episode.
//!
//! Run: `cargo run --release --example figure1`

use cirl::domains::{ChefWorld, Recipe};
use cirl::prelude::*;

fn main() -> Result<()> {
    let world = ChefWorld::paper().with_horizon(4)?.with_prior(vec![0.2, 0.8])?;
    let game = CompiledGame::new(&world)?;
    let beta = Rationality::boltzmann(5.0)?;
    let soup = game.objective_index(&Recipe::soup()).expect("soup is an objective");
    println!("ChefWorld: soup vs salad, robot prior soup 0.2 / salad 0.8, horizon 4, β = 5.");
    println!("The human wants soup.\n");
    for (title, model) in [
        ("Standard IRL (literal human)", HumanModel::Literal),
        ("CIRL (pedagogic human, pragmatic robot)", HumanModel::Pedagogic),
    ] {
        let sol = ExactSolver::new(model, beta).solve(&game)?;
        let ep = most_likely_episode(game.tables(), &sol, soup)?;
        println!("{title}");
        println!("  {:<5} {:<16} {:<14} {:>14}", "turn", "robot", "human", "P(soup) before");
        for st in &ep.steps {
            println!(
                "  {:<5} {:<16} {:<14} {:>14.4}",
                st.turn + 1,
                format!("{:?}", game.robot_actions(st.state)[st.robot_action]),
                format!("{:?}", game.human_actions(st.state)[st.human_action]),
                st.belief[soup],
            );
        }
        let end = game.state(ep.final_state);
        let served = game.objectives().iter().find(|r| r.target() == *end).map_or("nothing", |r| r.name());
        println!("  final belief in soup {:.4}; kitchen: {end}; dish served: {served}", ep.final_belief[soup]);
        let values: Vec<String> =
            game.objectives().iter().zip(sol.values().iter()).map(|(r, v)| format!("{} {v:.4}", r.name())).collect();
        println!("  value per objective: {}; expected under the prior {:.4}", values.join(", "), sol.expected_value());
        println!(
            "  ({} nodes, {} fixed-point iterations, {} non-converged nodes)\n",
            sol.stats().nodes,
            sol.stats().fixed_point_iterations,
            sol.stats().nonconverged_nodes
        );
    }
    Ok(())
}
