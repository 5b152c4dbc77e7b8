//! What POMCP's root estimate measures, and an honest estimate of the POMCP policy's value.
//!
//! Run: `cargo run --release --example pomcp_estimates [-- --quick]` (11 minutes on a 2-core VM;
//! `--quick`, a few seconds, does horizon 3 only).
//!
//! Seed ChefWorld (soup and salad), literal human at β = 5, POMCP with 20 000 simulations
//! per search. For each horizon and rollout it prints:
//! - the exact optimum (the literal belief-tree solution: no robot does better);
//! - the root estimate `Search::value ± std_error` of one search from the start;
//! - the exact value of the POMCP policy, a `PomcpRobot` replanning every turn, by forward
//!   enumeration of its histories (`eval::evaluate_robot`; horizons ≤ 5);
//! - the closed-loop estimate of that value from seeded episodes (`eval::estimate`).
//!
//! The root estimate is the mean return of the search's own simulations: the literal
//! rollout lets the rollout robot know θ (optimistic: it can exceed the optimum), and the
//! UCB exploration below the root lowers it. The closed-loop estimate is the value of
//! what the robot does, with an honest standard error.

use cirl::prelude::*;

fn main() -> Result<()> {
    let quick = std::env::args().any(|a| a == "--quick");
    let (horizons, sims, episodes): (&[usize], u64, usize) =
        if quick { (&[3], 5_000, 200) } else { (&[3, 5, 8], 20_000, 400) };
    let beta = Boltzmann::new(5.0)?;
    let human = HumanModel::literal(beta);
    println!(
        "Seed ChefWorld, literal human β = 5, POMCP {sims} simulations per search, {episodes} closed-loop episodes.\n"
    );
    println!(
        "{:>3} {:>8} {:>8}  {:>17} {:>12} {:>17}  {:>9}",
        "H", "rollout", "optimum", "root estimate", "policy exact", "closed loop", "root − exact (SE)"
    );
    for &h in horizons {
        let game = CompiledGame::new(&ChefWorld::paper().with_horizon(h)?)?;
        let optimum = ExactSolver::new(human.clone()).solve(&game, Run::default())?.expected_value();
        let lit = humans::Literal::new(LiteralHuman::new(game.tables(), &beta)?);
        for (name, rollout) in [("literal", Rollout::Literal), ("uniform", Rollout::Uniform)] {
            let planner = Pomcp::new(human.clone()).with_budget(Budget::Simulations(sims))?.with_rollout(rollout);
            let root =
                planner.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())?;
            let se = root.std_error.unwrap_or(f64::NAN);
            let robot = PomcpRobot::new(planner, 0);
            let exact = if h <= 5 { Some(evaluate_robot(&game, &robot, &lit)?.expected) } else { None };
            let e = estimate(&game, &mut robot.clone(), &mut lit.clone(), episodes, None, &mut seeded(1))?;
            let truth = exact.unwrap_or(e.mean);
            println!(
                "{h:>3} {name:>8} {optimum:>8.4}  {:>8.4} ± {se:.4} {:>12} {:>8.4} ± {:.4}  {:>+9.1}",
                root.value,
                exact.map_or("-".to_string(), |v| format!("{v:.4}")),
                e.mean,
                e.std_error.unwrap_or(f64::NAN),
                (root.value - truth) / se
            );
        }
    }
    println!("\nroot − exact: the root estimate's distance to the policy's value (its exact value, else the");
    println!("closed-loop mean) in units of its own standard error.");
    Ok(())
}
