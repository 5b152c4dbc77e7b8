//! Command-line front end to both ChefWorld encodings.
//!
//! ```text
//! cargo run --release --features clap,spec --example chefworld -- [FLAGS]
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
//!   --memo-belief first|centre   tree: the belief a memo entry's value is computed at
//!                                (`MemoBelief`; default first)
//! ```
//!
//! The flags are parsed by clap (`--beta 5` and `--beta=5` both work; `--help` describes
//! every flag) and the JSON line is written by serde_json.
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

use cirl::prelude::*;
use clap::{Parser, ValueEnum};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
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
    memo_belief: MemoBelief,
}

/// The flags, parsed by clap: each value is checked by its parser, so a bad value exits
/// with code 2 and a message naming the flag.
#[derive(Parser, Debug)]
#[command(
    name = "chefworld",
    about = "Solve ChefWorld (the paper's kitchen, or count ChefWorld) with any solver; the last line is one JSON object."
)]
struct Flags {
    /// The paper-text kitchen (seed) or count ChefWorld (counts).
    #[arg(long, value_enum, default_value_t = Variant::Seed)]
    variant: Variant,
    /// seed: soup,salad or name:SPINACH/TOMATOES/BREAD entries; counts: count vectors such as 0,2,1;1,0,2.
    #[arg(long)]
    recipes: Option<String>,
    /// counts: the cap on every ingredient (default 2).
    #[arg(long)]
    cap: Option<u8>,
    /// Turns (default 4 for seed, 2 for counts), or `none` with --discount < 1 (pbvi, grid, pomcp).
    #[arg(long, value_parser = parse_horizon)]
    horizon: Option<Horizon>,
    /// The human's rationality: a finite number > 0, or `rational`.
    #[arg(long, value_parser = parse_beta, default_value = "5")]
    beta: RuleSpec,
    /// The human model.
    #[arg(long, value_enum, default_value_t = HumanFlag::Pedagogic)]
    human: HumanFlag,
    /// The equilibrium selection (tree and grid solvers, pedagogic human).
    #[arg(long, value_enum)]
    selection: Option<SelectionFlag>,
    /// The robot's prior over the recipes, comma-separated (default uniform).
    #[arg(long, value_parser = parse_prior)]
    prior: Option<Prior>,
    /// γ in [0, 1].
    #[arg(long, value_parser = parse_discount, default_value = "1")]
    discount: f64,
    /// The belief-tree equilibrium, exact conditional plans, point-based plans, the
    /// coordinator POMDP (rational human only), belief-grid value iteration, or POMCP.
    #[arg(long, value_enum, default_value_t = SolverKind::Tree)]
    solver: SolverKind,
    /// pbvi: the belief set's size (default 64).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    points: Option<u64>,
    /// pbvi and grid: the simplex grid's resolution (default 2 for pbvi, 8 for grid).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    resolution: Option<u64>,
    /// pomcp: the budget (default 100000).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    simulations: Option<u64>,
    /// pomcp: the seed (default 0).
    #[arg(long)]
    seed: Option<u64>,
    /// The memory budget in bytes (default 4 GiB, `cirl::limits`).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    memory_limit: Option<u64>,
    /// The work budget in steps (default 10^8).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    work_limit: Option<u64>,
    /// tree: the belief a memo entry's value is computed at (default first).
    #[arg(long, value_enum)]
    memo_belief: Option<MemoFlag>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MemoFlag {
    First,
    Centre,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Variant {
    Seed,
    Counts,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum HumanFlag {
    Pedagogic,
    Literal,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SelectionFlag {
    Payoff,
    Literal,
    Uniform,
}

/// A horizon flag: a number of turns, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Horizon {
    Turns(usize),
    None,
}

/// A prior flag (a newtype: clap reads a `Vec` as a repeated flag).
#[derive(Debug, Clone, PartialEq)]
struct Prior(Vec<f64>);

fn parse_horizon(v: &str) -> std::result::Result<Horizon, String> {
    if v == "none" {
        return Ok(Horizon::None);
    }
    match v.parse::<usize>() {
        Ok(h) if h > 0 => Ok(Horizon::Turns(h)),
        _ => Err("expected a horizon of at least 1 turn, or none".to_string()),
    }
}

fn parse_beta(v: &str) -> std::result::Result<RuleSpec, String> {
    if v == "rational" {
        return Ok(RuleSpec::Rational);
    }
    let b: f64 = v.parse().ok().filter(|b: &f64| b.is_finite()).ok_or("expected a finite number > 0, or rational")?;
    let spec = RuleSpec::Boltzmann { beta: b };
    spec.build().map_err(|e| e.to_string())?;
    Ok(spec)
}

fn parse_prior(v: &str) -> std::result::Result<Prior, String> {
    let p: std::result::Result<Vec<f64>, _> = v.split(',').map(|x| x.trim().parse::<f64>()).collect();
    p.map(Prior).map_err(|_| "expected comma-separated probabilities".to_string())
}

fn parse_discount(v: &str) -> std::result::Result<f64, String> {
    match v.parse::<f64>() {
        Ok(g) if (0.0..=1.0).contains(&g) => Ok(g),
        _ => Err("expected a discount in [0, 1]".to_string()),
    }
}

/// The flags as the solve uses them, after the checks of combinations.
fn parse_args(f: Flags) -> std::result::Result<Args, String> {
    let mut limits = Limits::default();
    if let Some(n) = f.memory_limit {
        limits = limits.with_memory(n).map_err(|e| e.to_string())?;
    }
    if let Some(n) = f.work_limit {
        limits = limits.with_work(n).map_err(|e| e.to_string())?;
    }
    let size = |n: Option<u64>| n.map(|n| usize::try_from(n).unwrap_or(usize::MAX));
    let a = Args {
        counts: f.variant == Variant::Counts,
        cap_given: f.cap.is_some(),
        selection_given: f.selection.is_some(),
        recipes: f.recipes,
        cap: f.cap.unwrap_or(2),
        horizon: match f.horizon {
            Some(Horizon::Turns(h)) => Some(h),
            _ => None,
        },
        infinite: f.horizon == Some(Horizon::None),
        solver: f.solver,
        points: size(f.points),
        resolution: size(f.resolution),
        simulations: f.simulations,
        seed: f.seed,
        beta: f.beta,
        human: match f.human {
            HumanFlag::Pedagogic => HumanKind::Pedagogic,
            HumanFlag::Literal => HumanKind::Literal,
        },
        selection: match f.selection {
            None | Some(SelectionFlag::Payoff) => Selection::PayoffDominant,
            Some(SelectionFlag::Literal) => Selection::LiteralStart,
            Some(SelectionFlag::Uniform) => Selection::UniformStart,
        },
        prior: f.prior.map(|p| p.0),
        discount: f.discount,
        limits,
        memo_belief: match f.memo_belief {
            None | Some(MemoFlag::First) => MemoBelief::First,
            Some(MemoFlag::Centre) => MemoBelief::Centre,
        },
    };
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
    if f.memo_belief.is_some() && a.solver != SolverKind::Tree {
        return Err("--memo-belief applies to --solver tree only".to_string());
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
    // The equilibrium selection is the belief-tree and grid solvers' (the literal human
    // has none).
    let pedagogic = args.human == HumanKind::Pedagogic;
    let steps = |sol: &PlanSolution| {
        let s: Vec<String> = sol.steps().iter().map(|s| format!("t{}: {}/{}", s.turn, s.generated, s.kept)).collect();
        format!("plans generated/kept per turn: {}", s.join(", "))
    };
    Ok(match args.solver {
        SolverKind::Tree => {
            let solver = ExactSolver::new(human).with_memo_belief(args.memo_belief);
            let solver = if pedagogic { solver.with_selection(args.selection)? } else { solver };
            let sol = solver.solve(tables, Run::default().with_limits(args.limits))?;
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
            let sol = PlanSolver::new(human).solve(tables, Run::default().with_limits(args.limits))?;
            plan_summary(&sol, 0, steps(&sol))
        }
        SolverKind::Coordinator => {
            let sol = CoordinatorSolver::new(human)?.solve(tables, Run::default().with_limits(args.limits))?;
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
            let sol = pb.solve(&tables, Run::default().with_limits(args.limits))?;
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
            if pedagogic {
                g = g.with_selection(args.selection)?;
            }
            if let Some(k) = args.resolution {
                g = g.with_resolution(k)?;
            }
            let tables = if args.infinite { Arc::new(tables.with_horizon(None)?) } else { Arc::clone(tables) };
            let sol = g.solve(&tables, Run::default().with_limits(args.limits))?;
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
            let s =
                p.search(&*tables, 0, tables.initial_state(), tables.prior(), Run::default().with_limits(args.limits))?;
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
    let line = JsonLine {
        values: Ordered(names.iter().map(String::as_str).zip(sum.values.iter().copied()).collect()),
        expected: sum.expected,
        nodes: sum.nodes,
        nonconverged: sum.nonconverged,
        std_error: sum.std_error,
    };
    let mut out = serde_json::Serializer::with_formatter(Vec::new(), Spaced);
    serde::Serialize::serialize(&line, &mut out)
        .map_err(|e| Error::Unsupported { what: "the JSON summary", reason: e.to_string() })?;
    println!("{}", String::from_utf8_lossy(&out.into_inner()));
    Ok(())
}

/// serde_json's compact output with a space after every `:` and `,`, as the documented
/// line has.
struct Spaced;

impl serde_json::ser::Formatter for Spaced {
    fn begin_array_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
        if first { Ok(()) } else { w.write_all(b", ") }
    }
    fn begin_object_key<W: ?Sized + std::io::Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
        if first { Ok(()) } else { w.write_all(b", ") }
    }
    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }
}

/// The last line: `{"values": {...}, "expected": v, "nodes": n, "nonconverged": n}`, and
/// `"std_error"` for POMCP. Non-finite numbers are written as null.
#[derive(serde::Serialize)]
struct JsonLine<'a> {
    values: Ordered<'a>,
    expected: f64,
    nodes: usize,
    nonconverged: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    std_error: Option<f64>,
}

/// The values per recipe, in the game's order.
struct Ordered<'a>(Vec<(&'a str, Option<f64>)>);

impl serde::Serialize for Ordered<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, &v.filter(|x| x.is_finite()))?;
        }
        m.end()
    }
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
    // clap exits with code 2 on a bad flag or value (and 0 for --help); an argument that
    // is not UTF-8 is such an error, not a panic.
    let flags = Flags::parse();
    match parse_args(flags).and_then(|a| run(&a)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("chefworld: {msg}");
            ExitCode::from(2)
        }
    }
}
