//! The cost-growth table of `docs/performance.md`: how the work of each solver grows with
//! the horizon and with |Θ|, on seed ChefWorld (soup and salad, β = 5, pedagogic) and on
//! count ChefWorld with 5 ingredients and 2 to 6 recipes (horizon 3, β = 5, pedagogic).
//!
//! For each solve it prints the work counts (memo entries, reachable nodes, evaluations of
//! `Q(π)` per fixed-point run, plans, grid points, tree nodes) and the wall time of that one solve in this process. The counts
//! come from the method; the times are single whole-solve measurements for the growth
//! table (the benchmarks are in `benches/`).
//!
//! Run: `cargo run --release --example growth` (about two minutes), or with `--quick` for
//! the small sizes only (what CI runs).

use std::time::Instant;

use cirl::prelude::*;

fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<(T, f64)> {
    let start = Instant::now();
    let out = f()?;
    Ok((out, start.elapsed().as_secs_f64()))
}

fn main() -> Result<()> {
    let quick = std::env::args().any(|a| a == "--quick");
    let human = HumanModel::pedagogic(Boltzmann::new(5.0)?);
    let max_h = if quick { 6 } else { 10 };

    println!("seed ChefWorld, β = 5, pedagogic: growth with the horizon");
    println!(
        "{:>3} {:>12} {:>10} {:>10} {:>14} {:>10} {:>10} {:>10} {:>12} {:>10}",
        "H",
        "tree memo",
        "reachable",
        "tree s",
        "closed form",
        "iters/run",
        "grid k=8 s",
        "plans",
        "plans s",
        "pomcp 10k s"
    );
    let mut plans_fit = true;
    for h in 2..=max_h {
        let game = CompiledGame::new(&ChefWorld::paper().with_horizon(h)?)?;
        let (tree, ts) = timed(|| ExactSolver::new(human.clone()).solve(&game, Run::default()))?;
        let st = tree.stats();
        let (_, gs) = timed(|| GridSolver::new(human.clone()).with_resolution(8)?.solve(&game, Run::default()))?;
        // Exact plan enumeration passes its work budget past horizon 4.
        let plans = match timed(|| {
            if plans_fit { PlanSolver::new(human.clone()).solve(&game, Run::default()).map(Some) } else { Ok(None) }
        }) {
            Ok((Some(p), ps)) => (p.num_plans().to_string(), format!("{ps:.4}")),
            Ok((None, _)) => ("budget".to_string(), "-".to_string()),
            Err(Error::BudgetExceeded { .. }) => {
                plans_fit = false;
                ("budget".to_string(), "-".to_string())
            }
            Err(e) => return Err(e),
        };
        let pomcp = Pomcp::new(human.clone()).with_budget(Budget::Simulations(10_000))?;
        let (_, ms) =
            timed(|| pomcp.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()))?;
        println!(
            "{h:>3} {:>12} {:>10} {ts:>10.4} {:>14} {:>10.3} {gs:>10.4} {:>10} {:>12} {ms:>10.4}",
            st.memo_nodes(),
            tree.reachable().len(),
            st.closed_form_evaluations,
            // Evaluations of Q(π) per fixed-point run: what an accelerated iteration could cut.
            st.fixed_point_iterations as f64 / st.fixed_point_runs.max(1) as f64,
            plans.0,
            plans.1
        );
    }

    println!();
    println!("count ChefWorld, 5 ingredients, horizon 3, β = 5, pedagogic: growth with |Θ|");
    println!(
        "{:>3} {:>6} {:>12} {:>10} {:>10} {:>8} {:>10} {:>12} {:>10}",
        "|Θ|", "|S|", "tree memo", "reachable", "tree s", "plans", "plans s", "point-based s", "pomcp 10k s"
    );
    let max_k = if quick { 3 } else { 6 };
    for k in 2..=max_k {
        let game = CompiledGame::new(&CountChefWorld::scaling(5, k)?)?;
        let (tree, ts) = timed(|| ExactSolver::new(human.clone()).solve(&game, Run::default()))?;
        let (plans, ps) = timed(|| PlanSolver::new(human.clone()).solve(&game, Run::default()))?;
        let (_, bs) = timed(|| PointBasedSolver::new(human.clone()).solve(&game, Run::default()))?;
        let pomcp = Pomcp::new(human.clone()).with_budget(Budget::Simulations(10_000))?;
        let (_, ms) =
            timed(|| pomcp.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()))?;
        println!(
            "{k:>3} {:>6} {:>12} {:>10} {ts:>10.4} {:>8} {ps:>10.4} {bs:>12.4} {ms:>10.4}",
            game.tables().num_states(),
            tree.stats().memo_nodes(),
            tree.reachable().len(),
            plans.num_plans()
        );
    }
    Ok(())
}
