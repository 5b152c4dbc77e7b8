//! Figure 1 of the paper as text: ChefWorld with soup and salad, the robot's prior wrong
//! (soup 0.2, salad 0.8), horizon 4, β = 5, and soup the true objective. For the literal
//! (standard IRL) and the pedagogic (CIRL) solution it prints the most likely episode.
//!
//! Run: `cargo run --release --example figure1`

use std::sync::Arc;

use cirl::prelude::*;

fn main() -> Result<()> {
    let world = ChefWorld::paper().with_horizon(4)?.with_prior(vec![0.2, 0.8])?;
    let game = CompiledGame::new(&world)?;
    let beta: Arc<dyn ChoiceRule> = Arc::new(Boltzmann::new(5.0)?);
    println!("ChefWorld: soup vs salad, robot prior soup 0.2 / salad 0.8, horizon 4, β = 5.");
    println!("The human wants soup.\n");
    for (title, kind) in [
        ("Standard IRL (literal human)", HumanKind::Literal),
        ("CIRL (pedagogic human, pragmatic robot)", HumanKind::Pedagogic),
    ] {
        let sol = ExactSolver::new(HumanModel::new(kind, beta.clone())).solve(&game, Run::default())?;
        let ep = most_likely_episode(&game, &sol, &Recipe::soup())?;
        let p_soup = ep.belief_in_truth();
        println!("{title}");
        println!("  {:<5} {:<16} {:<14} {:>14}", "turn", "robot", "human", "P(soup) before");
        for (st, p) in ep.steps.iter().zip(&p_soup) {
            let (robot, human) = (format!("{:?}", st.robot_action), format!("{:?}", st.human_action));
            println!("  {:<5} {robot:<16} {human:<14} {p:>14.4}", st.turn + 1);
        }
        let end = &ep.final_state;
        let served = game.objectives().iter().find(|r| r.target() == *end).map_or("nothing", |r| r.name());
        let last = p_soup.last().copied().unwrap_or(0.0);
        println!("  final belief in soup {last:.4}; kitchen: {end}; dish served: {served}");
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
