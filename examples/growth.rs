//! The cost-growth table of `docs/performance.md`: how the work of each solver grows with
//! the horizon and with |Θ|, on seed ChefWorld (soup and salad, β = 5, pedagogic) and on
//! count ChefWorld with 5 ingredients and 2 to 6 recipes (horizon 3, β = 5, pedagogic).
//!
//! For each solve it prints the work counts (memo entries, reachable nodes, evaluations of
//! `Q(π)` per fixed-point run, plans, grid points, tree nodes) and the wall time of that one solve in this process. The counts
//! come from the method; the times are single whole-solve measurements for the growth
//! table (the benchmarks are in `benches/`).
//!
//! Then the work that should be linear: the exact solve of a one-state chain of n turns
//! (the literal human, and the pedagogic one under every selection) for n from 10^4 to
//! 10^6, and the game-file loader ([`cirl::spec::file::load`]) on files of 10^4 to 10^5
//! states, objectives or human actions a state. Each prints its times (the best of 3 runs,
//! each the first solve or load in a fresh process) and the fitted exponent: the
//! least-squares slope of log time on log size, 1 for linear growth.
//!
//! Run: `cargo run --release --features spec --example growth` (about three minutes), or with `--quick`
//! for the small sizes only (what CI runs).

use std::time::Instant;

use cirl::game::CirlGame;
use cirl::pedagogic::Selection;
use cirl::prelude::*;

fn timed<T, E>(f: impl FnOnce() -> std::result::Result<T, E>) -> std::result::Result<(T, f64), E> {
    let start = Instant::now();
    let out = f()?;
    Ok((out, start.elapsed().as_secs_f64()))
}

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--point") {
        return point(&args[1..]);
    }
    let quick = args.iter().any(|a| a == "--quick");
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
            Err(e) => return Err(e.into()),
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

    println!();
    chain_growth(quick)?;
    println!();
    loader_growth(quick)?;
    Ok(())
}

/// A chain of one state that loops on itself for `horizon` turns, with `nh` human actions,
/// one robot action and `nt` objectives: the first human action pays 1 under every
/// objective, the others 0. With one human action or one objective the belief never
/// moves, so the reachable tree and the memo have one node per turn.
struct Chain {
    nh: usize,
    nt: usize,
    horizon: usize,
}

impl CirlGame for Chain {
    type State = ();
    type HumanAction = usize;
    type RobotAction = ();
    type Objective = usize;
    type Reward = f64;
    fn initial_state(&self) {}
    fn objectives(&self) -> Vec<usize> {
        (0..self.nt).collect()
    }
    fn prior(&self) -> Vec<f64> {
        vec![1.0 / self.nt as f64; self.nt]
    }
    fn human_actions(&self, _: &()) -> Vec<usize> {
        (0..self.nh).collect()
    }
    fn robot_actions(&self, _: &()) -> Vec<()> {
        vec![()]
    }
    fn transition(&self, _: &(), _: &usize, _: &()) -> Vec<((), f64)> {
        vec![((), 1.0)]
    }
    fn reward(&self, _: &(), h: &usize, _: &(), _: &usize) -> f64 {
        if *h == 0 { 1.0 } else { 0.0 }
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(self.horizon)
    }
}

/// The least-squares slope of `ln y` on `ln x`.
fn exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (xs, ys): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// The best of `RUNS` wall times of one measurement, each taken in a fresh process (this
/// example run again with `--point` and the measurement's arguments), so that every size
/// pays the same costs: a repeat inside one process would reuse the heap the run before
/// it touched, which favours the small sizes, whose memory fits the caches and is not
/// given back to the system.
fn fresh<T: ToString>(args: &[T]) -> std::result::Result<f64, Box<dyn std::error::Error>> {
    const RUNS: usize = 3;
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let out = std::process::Command::new(std::env::current_exe()?)
            .arg("--point")
            .args(args.iter().map(ToString::to_string))
            .output()?;
        if !out.status.success() {
            return Err(format!("a measurement failed: {}", String::from_utf8_lossy(&out.stderr)).into());
        }
        best = best.min(String::from_utf8(out.stdout)?.trim().parse::<f64>()?);
    }
    Ok(best)
}

/// One measurement, in this process (`--point chain SOLVER NH NT N` or `--point loader
/// WHAT N`): prints the seconds of the one solve or load.
fn point(args: &[String]) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let num = |i: usize| -> std::result::Result<usize, Box<dyn std::error::Error>> {
        Ok(args.get(i).ok_or("missing argument")?.parse()?)
    };
    let secs = match args.first().map(String::as_str) {
        Some("chain") => {
            let (solver, nh, nt, n) = (num(1)?, num(2)?, num(3)?, num(4)?);
            let (_, solver) = chain_solvers()?.into_iter().nth(solver).ok_or("no such solver")?;
            let game = CompiledGame::new(&Chain { nh, nt, horizon: n })?;
            // A chain of 10^6 turns passes the default budgets (the literal human's tables
            // and the belief tree take about 1 KB a turn).
            let (sol, secs) = timed(|| solver.solve(&game, Run::default().with_limits(Limits::unlimited())))?;
            let st = sol.stats();
            // One node per turn, each with the same work: the count grows linearly.
            assert_eq!((st.nodes, st.memo_nodes()), (n, n - 1), "at {n} turns");
            secs
        }
        Some("loader") => {
            let n = num(2)?;
            let (ns, nt, na) = match args[1].as_str() {
                "states" => (n, 4, 2),
                "objectives" => (4, n, 2),
                _ => (4, 4, n),
            };
            let text = game_file(ns, nt, na);
            let path = std::env::temp_dir().join(format!("cirl-growth-{}.json", std::process::id()));
            std::fs::write(&path, &text)?;
            let loaded = timed(|| cirl::spec::file::load(&path.to_string_lossy()));
            let _ = std::fs::remove_file(&path);
            let (game, secs) = loaded?;
            let t = game.tables();
            assert_eq!((t.num_states(), t.num_objectives(), t.num_human_actions(t.initial_state())?), (ns, nt, na));
            secs
        }
        _ => return Err("--point takes chain or loader".into()),
    };
    println!("{secs}");
    Ok(())
}

/// The chain's solvers: the literal human, and the pedagogic one under every selection.
fn chain_solvers() -> Result<Vec<(&'static str, ExactSolver)>> {
    let rule = Boltzmann::new(5.0)?;
    let pedagogic = || ExactSolver::new(HumanModel::pedagogic(rule));
    Ok(vec![
        ("literal", ExactSolver::new(HumanModel::literal(rule))),
        ("payoff-dominant", pedagogic()),
        ("literal start", pedagogic().with_selection(Selection::LiteralStart)?),
        ("uniform start", pedagogic().with_selection(Selection::UniformStart)?),
        ("enumerated", pedagogic().with_selection(Selection::Enumerated)?),
    ])
}

/// The exact solve of a one-state chain by its number of turns.
fn chain_growth(quick: bool) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let sizes: &[usize] =
        if quick { &[10_000, 31_623, 100_000] } else { &[10_000, 31_623, 100_000, 316_228, 1_000_000] };
    for (nh, nt) in [(1, 2), (2, 1)] {
        println!("one-state chain, {nh} human action(s), 1 robot action, {nt} objective(s), β = 5: seconds by turns");
        print!("{:>16}", "human");
        for n in sizes {
            print!(" {n:>10}");
        }
        println!(" {:>9} {:>11}", "exponent", "Q evals/turn");
        for (k, (name, solver)) in chain_solvers()?.into_iter().enumerate() {
            print!("{name:>16}");
            let mut points = Vec::new();
            for &n in sizes {
                let secs =
                    fresh(&[String::from("chain"), k.to_string(), nh.to_string(), nt.to_string(), n.to_string()])?;
                points.push((n as f64, secs));
                print!(" {secs:>10.4}");
            }
            // The work per turn is the same at every size; read it off the smallest.
            let n = sizes[0];
            let game = CompiledGame::new(&Chain { nh, nt, horizon: n })?;
            let evals = solver.solve(&game, Run::default())?.stats().fixed_point_iterations;
            println!(" {:>9.3} {:>11.2}", exponent(&points), evals as f64 / n as f64);
        }
    }
    Ok(())
}

/// A game file of `ns` states in a ring, `nt` objectives and `na` human actions a state
/// (`a0`, `a1`, …): each state has two robot actions, a default successor of three states,
/// one transition entry and two reward entries, one of them naming an objective.
fn game_file(ns: usize, nt: usize, na: usize) -> String {
    use std::fmt::Write;
    let objectives: Vec<String> = (0..nt).map(|o| format!("\"o{o}\"")).collect();
    let human: Vec<String> = (0..na).map(|a| format!("\"a{a}\"")).collect();
    let human = human.join(", ");
    let mut text = format!(
        "{{\"format\": \"cirl-game/2\", \"discount\": 0.9, \"objectives\": [{}], \"states\": [",
        objectives.join(", ")
    );
    for i in 0..ns {
        let (a, b, c) = ((i + 1) % ns, (i * 7 + 3) % ns, (i * 13 + 5) % ns);
        let next = if a == b || b == c || a == c {
            format!("\"s{a}\"")
        } else {
            format!("{{\"s{a}\": 0.5, \"s{b}\": 0.25, \"s{c}\": 0.25}}")
        };
        let _ = write!(
            text,
            "{}{{\"name\": \"s{i}\", \"human_actions\": [{human}], \"robot_actions\": [\"x\", \"y\"], \"next\": {next}, \
             \"transitions\": [{{\"robot\": \"x\", \"human\": \"a0\", \"next\": \"s{b}\"}}], \
             \"rewards\": [{{\"objective\": \"o{}\", \"human\": \"a0\", \"reward\": 1.0}}, {{\"robot\": \"y\", \"reward\": 0.5}}]}}",
            if i == 0 { "" } else { ", " },
            i % nt
        );
    }
    text.push_str("]}");
    text
}

/// The game-file loader by the number of states, of objectives and of human actions.
fn loader_growth(quick: bool) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let sizes: &[usize] = if quick { &[1_000, 3_162, 10_000] } else { &[10_000, 31_623, 100_000] };
    println!("game-file loader (cirl::spec::file::load): seconds by size");
    print!("{:>16} {:>10}", "size", "");
    for n in sizes {
        print!(" {n:>10}");
    }
    println!(" {:>9}", "exponent");
    for what in ["states", "objectives", "human actions"] {
        print!("{what:>16} {:>10}", "");
        let mut points = Vec::new();
        for &n in sizes {
            let secs = fresh(&["loader", what, n.to_string().as_str()])?;
            points.push((n as f64, secs));
            print!(" {secs:>10.4}");
        }
        println!(" {:>9.3}", exponent(&points));
    }
    Ok(())
}
