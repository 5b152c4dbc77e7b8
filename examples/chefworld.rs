//! Command-line front end to both ChefWorld encodings.
//!
//! ```text
//! cargo run --release --example chefworld -- [FLAGS]
//!   --variant seed|counts        the paper-text kitchen (default) or count ChefWorld
//!   --recipes LIST               seed: soup,salad or name:SPINACH/TOMATOES/BREAD entries;
//!                                counts: count vectors such as 0,2,1;1,0,2
//!   --cap N                      counts: the cap on every ingredient (default 2)
//!   --horizon N                  turns (default 4 for seed, 2 for counts)
//!   --beta B|rational            the human's rationality (default 5)
//!   --human pedagogic|literal    the human model (default pedagogic)
//!   --selection payoff|literal|uniform   equilibrium selection (default payoff)
//!   --prior p1,p2,...            the robot's prior over the recipes (default uniform)
//!   --discount G                 γ in [0, 1] (default 1)
//!   --solver tree|plans|pbvi|coordinator|grid|pomcp
//!                                the belief-tree equilibrium (default), exact conditional
//!                                plans, point-based plans, the coordinator POMDP
//!                                (rational human only), belief-grid value iteration, or
//!                                POMCP
//!   --points N                   pbvi: the belief set's size (default 64)
//!   --resolution K               pbvi and grid: the simplex grid's resolution
//!                                (default 2 for pbvi, 8 for grid)
//!   --simulations N              pomcp: the budget (default 100000)
//!   --seed S                     pomcp: the seed (default 0)
//!   --horizon none               pbvi, grid or pomcp with --discount < 1: no horizon
//!   --memory-limit BYTES         the memory budget (default 4 GiB, `cirl::limits`)
//!   --work-limit STEPS           the work budget (default 10^8 steps)
//! ```
//!
//! Bad flags and combinations (the coordinator with a Boltzmann or literal human,
//! `--selection` with a plan solver, `--points` without pbvi, an argument that is not
//! UTF-8, a number that overflows, …) and work past the budgets (`--simulations 10^15`,
//! `--resolution 1000000`) print a message and exit with code 2. The last line of the output is one JSON object:
//! `{"values": {...}, "expected": v, "nodes": n, "nonconverged": n}`, and for POMCP also
//! `"std_error": se`. For the tree solver `nodes` counts the solution's belief nodes (the
//! reachable tree) and `nonconverged` those whose fixed point did not converge; for the plan solvers `nodes` counts the
//! plans kept and `nonconverged` is 1 if point-based value iteration stopped above its
//! residual tolerance, else 0; for grid, `nodes` counts grid points over all states and
//! `nonconverged` the fixed-point runs that did not converge, plus 1 if the sweeps stopped
//! above the residual tolerance; for POMCP, `nodes` is the tree size, `nonconverged` is 0,
//! `values` holds each objective's mean return under the chosen action (`null` if never
//! drawn in the window) and `expected` the search's mean return with its standard error:
//! a search statistic, not the value of the POMCP policy (`Search::value`,
//! `docs/research.md`; `examples/pomcp_estimates` estimates that value honestly).

use std::process::ExitCode;

use std::sync::Arc;

use cirl::game::{CompileOptions, Tables};
use cirl::human::RuleSpec;
use cirl::limits::Limits;
use cirl::prelude::*;
use cirl::solver::{Budget, CoordinatorSolver, GridSolver, PlanSolution, PlanSolver, PointBasedSolver, Pomcp};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SolverKind {
    Tree,
    Plans,
    Pbvi,
    Coordinator,
    Grid,
    Pomcp,
}

#[derive(Debug)]
struct Args {
    counts: bool,
    cap_given: bool,
    selection_given: bool,
    recipes: Option<String>,
    cap: u8,
    horizon: Option<usize>,
    infinite: bool,
    solver: SolverKind,
    points: Option<usize>,
    resolution: Option<usize>,
    simulations: Option<u64>,
    seed: Option<u64>,
    beta: RuleSpec,
    human: HumanKind,
    selection: Selection,
    prior: Option<Vec<f64>>,
    discount: f64,
    limits: Limits,
}

const USAGE: &str = "usage: chefworld [--variant seed|counts] [--recipes LIST] [--cap N] [--horizon N] \
[--beta B|rational] [--human pedagogic|literal] [--selection payoff|literal|uniform] [--prior p1,p2,...] [--discount G] \
[--solver tree|plans|pbvi|coordinator|grid|pomcp] [--points N] [--resolution K] [--simulations N] [--seed S] \
[--horizon none] [--memory-limit BYTES] [--work-limit STEPS]";

fn parse_args(mut it: impl Iterator<Item = String>) -> std::result::Result<Args, String> {
    let mut a = Args {
        counts: false,
        cap_given: false,
        selection_given: false,
        recipes: None,
        cap: 2,
        horizon: None,
        infinite: false,
        solver: SolverKind::Tree,
        points: None,
        resolution: None,
        simulations: None,
        seed: None,
        beta: RuleSpec::Boltzmann { beta: 5.0 },
        human: HumanKind::Pedagogic,
        selection: Selection::PayoffDominant,
        prior: None,
        discount: 1.0,
        limits: Limits::default(),
    };
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let bad = |what: &str| format!("invalid value {value:?} for {flag}: expected {what}");
        match flag.as_str() {
            "--variant" => {
                a.counts = match value.as_str() {
                    "seed" => false,
                    "counts" => true,
                    _ => return Err(bad("seed or counts")),
                }
            }
            "--recipes" => a.recipes = Some(value),
            "--cap" => {
                a.cap = value.parse().map_err(|_| bad("a whole number from 0 to 255"))?;
                a.cap_given = true;
            }
            "--horizon" if value == "none" => a.infinite = true,
            "--horizon" => {
                let h: usize = value.parse().map_err(|_| bad("a whole number of turns"))?;
                if h == 0 {
                    return Err(bad("a horizon of at least 1 turn"));
                }
                a.horizon = Some(h);
            }
            "--beta" => {
                a.beta = if value == "rational" {
                    RuleSpec::Rational
                } else {
                    let b: f64 = value
                        .parse()
                        .ok()
                        .filter(|b: &f64| b.is_finite())
                        .ok_or_else(|| bad("a finite number > 0, or rational"))?;
                    let spec = RuleSpec::Boltzmann { beta: b };
                    spec.build().map_err(|e| e.to_string())?;
                    spec
                }
            }
            "--human" => {
                a.human = match value.as_str() {
                    "pedagogic" => HumanKind::Pedagogic,
                    "literal" => HumanKind::Literal,
                    _ => return Err(bad("pedagogic or literal")),
                }
            }
            "--selection" => {
                a.selection_given = true;
                a.selection = match value.as_str() {
                    "payoff" => Selection::PayoffDominant,
                    "literal" => Selection::LiteralStart,
                    "uniform" => Selection::UniformStart,
                    _ => return Err(bad("payoff, literal or uniform")),
                }
            }
            "--prior" => {
                let p: std::result::Result<Vec<f64>, _> = value.split(',').map(|x| x.trim().parse::<f64>()).collect();
                a.prior = Some(p.map_err(|_| bad("comma-separated probabilities"))?);
            }
            "--discount" => {
                let g: f64 = value.parse().map_err(|_| bad("a number in [0, 1]"))?;
                if !(0.0..=1.0).contains(&g) {
                    return Err(bad("a discount in [0, 1]"));
                }
                a.discount = g;
            }
            "--solver" => {
                a.solver = match value.as_str() {
                    "tree" => SolverKind::Tree,
                    "plans" => SolverKind::Plans,
                    "pbvi" => SolverKind::Pbvi,
                    "coordinator" => SolverKind::Coordinator,
                    "grid" => SolverKind::Grid,
                    "pomcp" => SolverKind::Pomcp,
                    _ => return Err(bad("tree, plans, pbvi, coordinator, grid or pomcp")),
                }
            }
            "--points" => match value.parse::<usize>() {
                Ok(n) if n > 0 => a.points = Some(n),
                _ => return Err(bad("a whole number of belief points ≥ 1")),
            },
            "--resolution" => match value.parse::<usize>() {
                Ok(k) if k > 0 => a.resolution = Some(k),
                _ => return Err(bad("a grid resolution ≥ 1")),
            },
            "--simulations" => match value.parse::<u64>() {
                Ok(n) if n > 0 => a.simulations = Some(n),
                _ => return Err(bad("a whole number of simulations ≥ 1")),
            },
            "--seed" => a.seed = Some(value.parse::<u64>().map_err(|_| bad("a whole number"))?),
            "--memory-limit" => {
                let n = value.parse::<u64>().map_err(|_| bad("a number of bytes ≥ 1"))?;
                a.limits = a.limits.with_memory(n).map_err(|e| e.to_string())?;
            }
            "--work-limit" => {
                let n = value.parse::<u64>().map_err(|_| bad("a number of steps ≥ 1"))?;
                a.limits = a.limits.with_work(n).map_err(|e| e.to_string())?;
            }
            _ => return Err(format!("unknown flag {flag}\n{USAGE}")),
        }
    }
    if a.cap_given && !a.counts {
        return Err("--cap applies to --variant counts only".to_string());
    }
    if a.selection_given && a.human == HumanKind::Literal {
        return Err("--selection applies to --human pedagogic only (the literal human has no fixed point)".to_string());
    }
    if a.selection_given && !matches!(a.solver, SolverKind::Tree | SolverKind::Grid) {
        return Err(
            "--selection applies to --solver tree and grid only (the others take the best plan or search)".to_string()
        );
    }
    if a.solver == SolverKind::Coordinator && a.beta != RuleSpec::Rational {
        return Err(format!(
            "--solver coordinator needs --beta rational (the coordinator POMDP's human is rational), not {}",
            a.beta
        ));
    }
    if a.solver == SolverKind::Coordinator && a.human == HumanKind::Literal {
        return Err("--solver coordinator has no literal human; use --solver plans --human literal".to_string());
    }
    if a.points.is_some() && a.solver != SolverKind::Pbvi {
        return Err("--points applies to --solver pbvi only".to_string());
    }
    if a.resolution.is_some() && !matches!(a.solver, SolverKind::Pbvi | SolverKind::Grid) {
        return Err("--resolution applies to --solver pbvi and grid only".to_string());
    }
    if (a.simulations.is_some() || a.seed.is_some()) && a.solver != SolverKind::Pomcp {
        return Err("--simulations and --seed apply to --solver pomcp only".to_string());
    }
    if a.infinite && (!matches!(a.solver, SolverKind::Pbvi | SolverKind::Grid | SolverKind::Pomcp) || a.discount >= 1.0)
    {
        return Err("--horizon none needs --solver pbvi, grid or pomcp and --discount < 1".to_string());
    }
    Ok(a)
}

/// What every solver reports.
struct Summary {
    values: Vec<Option<f64>>,
    std_error: Option<f64>,
    expected: f64,
    nodes: usize,
    nonconverged: usize,
    first_robot_action: Option<cirl::game::RobotActionId>,
    detail: String,
}

fn plan_summary(sol: &PlanSolution, nonconverged: usize, detail: String) -> Summary {
    Summary {
        values: sol.values().iter().map(|&v| Some(v)).collect(),
        std_error: None,
        expected: sol.expected_value(),
        nodes: sol.num_plans(),
        nonconverged,
        first_robot_action: sol.root_plan().map(|p| p.robot_action),
        detail,
    }
}

fn solve(tables: &Arc<Tables>, args: &Args) -> Result<Summary> {
    let human = HumanModel::new(args.human, args.beta.build()?);
    let human = if args.human == HumanKind::Pedagogic { human.with_selection(args.selection)? } else { human };
    let steps = |sol: &PlanSolution| {
        let s: Vec<String> = sol.steps().iter().map(|s| format!("t{}: {}/{}", s.turn, s.generated, s.kept)).collect();
        format!("plans generated/kept per turn: {}", s.join(", "))
    };
    Ok(match args.solver {
        SolverKind::Tree => {
            let sol = ExactSolver::new(human).solve_tables(tables)?;
            let s = sol.stats();
            Summary {
                values: sol.values().iter().map(|&v| Some(v)).collect(),
                std_error: None,
                expected: sol.expected_value(),
                nodes: s.nodes,
                nonconverged: s.nonconverged_nodes,
                first_robot_action: sol.root().and_then(|r| sol.node(r).ok()).map(|n| n.robot_action),
                detail: format!(
                    "{} nodes ({} memo entries), {} fixed-point iterations, {} non-converged nodes",
                    s.nodes,
                    s.memo_nodes(),
                    s.fixed_point_iterations,
                    s.nonconverged_nodes
                ),
            }
        }
        SolverKind::Plans => {
            let sol = PlanSolver::new(human).solve_tables(tables)?;
            plan_summary(&sol, 0, steps(&sol))
        }
        SolverKind::Coordinator => {
            let sol = CoordinatorSolver::new(human)?.solve_tables(tables)?;
            plan_summary(&sol, 0, steps(&sol))
        }
        SolverKind::Pbvi => {
            let mut pb = PointBasedSolver::new(human);
            if let Some(n) = args.points {
                pb = pb.with_points(n)?;
            }
            if let Some(k) = args.resolution {
                pb = pb.with_resolution(k)?;
            }
            let tables = if args.infinite { Arc::new(tables.with_horizon(None)?) } else { Arc::clone(tables) };
            let sol = pb.solve_tables(&tables)?;
            let st = sol.point_stats().expect("point-based solutions carry their stats");
            let detail = format!(
                "{} belief points ({} on the grid), {} expansion rounds, {} sweeps, residual {}, converged {}",
                st.points,
                st.grid_points,
                st.expansion_rounds,
                st.sweeps,
                st.residual.map_or("n/a (finite horizon)".to_string(), |r| format!("{r:e}")),
                st.converged
            );
            plan_summary(&sol, usize::from(!st.converged), detail)
        }
        SolverKind::Grid => {
            let mut g = GridSolver::new(human);
            if let Some(k) = args.resolution {
                g = g.with_resolution(k)?;
            }
            let tables = if args.infinite { Arc::new(tables.with_horizon(None)?) } else { Arc::clone(tables) };
            let sol = g.solve_tables(&tables)?;
            let st = sol.stats();
            Summary {
                values: sol.values().iter().map(|&v| Some(v)).collect(),
                std_error: None,
                expected: sol.expected_value(),
                nodes: st.grid_points * tables.num_states(),
                nonconverged: st.nonconverged_runs + usize::from(!st.converged),
                first_robot_action: sol.root().map(|d| d.robot_action),
                detail: format!(
                    "{} grid points per state, {} sweeps, residual {}, converged {}, {} fixed-point iterations, {} non-converged runs",
                    st.grid_points,
                    st.sweeps,
                    st.residual.map_or("n/a (finite horizon)".to_string(), |r| format!("{r:e}")),
                    st.converged,
                    st.fixed_point_iterations,
                    st.nonconverged_runs
                ),
            }
        }
        SolverKind::Pomcp => {
            let tables = if args.infinite { Arc::new(tables.with_horizon(None)?) } else { Arc::clone(tables) };
            let p = Pomcp::new(human)
                .with_budget(Budget::Simulations(args.simulations.unwrap_or(100_000)))?
                .with_seed(args.seed.unwrap_or(0));
            let s = p.search(&tables, 0, tables.initial_state(), tables.prior())?;
            Summary {
                values: s.values_by_objective(),
                std_error: s.std_error,
                expected: s.value,
                nodes: s.tree_nodes,
                nonconverged: 0,
                first_robot_action: Some(s.robot_action),
                detail: format!(
                    "{} simulations, {} tree nodes, search mean return {:.6} ± {:.6} (standard error; a search \
                     statistic, not the policy's value: docs/research.md)",
                    s.simulations,
                    s.tree_nodes,
                    s.value,
                    s.std_error.unwrap_or(f64::NAN)
                ),
            }
        }
    })
}

/// Solves a compiled game and prints the summary and the JSON line.
fn report<G: CirlGame>(game: &CompiledGame<G>, names: &[String], args: &Args) -> Result<()> {
    let t = game.tables();
    let sum = solve(t, args)?;
    println!(
        "{} recipes, {} states, horizon {}, γ = {}, β = {}, human {:?}, solver {:?}{}",
        names.len(),
        t.num_states(),
        if args.infinite { "none".to_string() } else { t.horizon().map_or("none".to_string(), |h| h.to_string()) },
        t.discount(),
        match args.beta {
            RuleSpec::Boltzmann { beta } => beta.to_string(),
            other => other.to_string(),
        },
        args.human,
        args.solver,
        if args.solver == SolverKind::Tree { format!(", selection {:?}", args.selection) } else { String::new() }
    );
    if let Some(r) = sum.first_robot_action {
        println!("first robot action: {:?}", game.robot_action(t.initial_state(), r)?);
    }
    for (name, v) in names.iter().zip(&sum.values) {
        match v {
            Some(v) => println!("value[{name}] = {v:.6}"),
            None => println!("value[{name}] = n/a"),
        }
    }
    println!("expected {:.6}; {}", sum.expected, sum.detail);
    let values: Vec<String> = names
        .iter()
        .zip(&sum.values)
        .map(|(n, v)| format!("{}: {}", json_string(n), v.map_or("null".to_string(), json_number)))
        .collect();
    let std_error = sum.std_error.map_or(String::new(), |se| format!(", \"std_error\": {}", json_number(se)));
    println!(
        "{{\"values\": {{{}}}, \"expected\": {}, \"nodes\": {}, \"nonconverged\": {}{std_error}}}",
        values.join(", "),
        json_number(sum.expected),
        sum.nodes,
        sum.nonconverged
    );
    Ok(())
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn json_number(v: f64) -> String {
    // Rust's shortest round-trip form of a finite number is JSON; a POMCP standard error
    // from fewer than two returns is infinite, which JSON writes as null.
    if v.is_finite() { format!("{v}") } else { "null".to_string() }
}

fn run(args: &Args) -> std::result::Result<(), String> {
    // A budget error names the library's setting; here the flag raises it.
    let err = |e: Error| {
        let msg = e.to_string();
        msg.replace("Limits::with_memory", "--memory-limit BYTES").replace("Limits::with_work", "--work-limit STEPS")
    };
    let options = CompileOptions::default().with_limits(args.limits);
    if args.counts {
        let text = args.recipes.as_deref().unwrap_or("0,2,1;1,0,2;2,1,1;2,0,2");
        let recipes: Vec<Vec<u8>> = text
            .split(';')
            .map(|r| r.split(',').map(|x| x.trim().parse::<u8>()).collect::<std::result::Result<Vec<u8>, _>>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| format!("invalid value {text:?} for --recipes: expected count vectors such as 0,2,1;1,0,2"))?;
        let n = recipes.first().map_or(0, Vec::len);
        let mut w = CountChefWorld::new(n, args.cap, recipes, args.horizon.unwrap_or(2)).map_err(err)?;
        w = w.with_discount(args.discount, Some(args.horizon.unwrap_or(2))).map_err(err)?;
        if let Some(p) = &args.prior {
            w = w.with_prior(p.clone()).map_err(err)?;
        }
        let names: Vec<String> = w.recipes().iter().map(|r| CountChefWorld::recipe_name(r)).collect();
        let game = CompiledGame::with_options(&w, options).map_err(err)?;
        report(&game, &names, args).map_err(err)
    } else {
        let text = args.recipes.as_deref().unwrap_or("soup,salad");
        let recipes = text.split(',').map(|r| Recipe::parse(r.trim())).collect::<Result<Vec<_>>>().map_err(err)?;
        let mut w = ChefWorld::new(recipes).map_err(err)?.with_horizon(args.horizon.unwrap_or(4)).map_err(err)?;
        w = w.with_discount(args.discount).map_err(err)?;
        if let Some(p) = &args.prior {
            w = w.with_prior(p.clone()).map_err(err)?;
        }
        let names: Vec<String> = w.recipes().iter().map(|r| r.name().to_string()).collect();
        let game = CompiledGame::with_options(&w, options).map_err(err)?;
        report(&game, &names, args).map_err(err)
    }
}

fn main() -> ExitCode {
    // Arguments as the OS gives them: one that is not UTF-8 is a usage error, not a panic.
    let args: std::result::Result<Vec<String>, String> = std::env::args_os()
        .skip(1)
        .map(|a| a.into_string().map_err(|a| format!("argument {a:?} is not valid UTF-8")))
        .collect();
    let args = match args {
        Ok(args) => args,
        Err(msg) => {
            eprintln!("chefworld: {msg}");
            return ExitCode::from(2);
        }
    };
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let result = parse_args(args.into_iter()).and_then(|a| run(&a));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("chefworld: {msg}");
            ExitCode::from(2)
        }
    }
}
