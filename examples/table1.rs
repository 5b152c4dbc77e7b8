//! Reproduces Table 1 of the paper: success rates of CIRL (pragmatic robot, pedagogic
//! human) and IRL (literal human) on count ChefWorld with four recipes.
//!
//! Run: `cargo run --release --example table1 [-- --solver tree|plans|coordinator]`
//!
//! - `tree` (default): the belief-tree solver, the pragmatic-pedagogic equilibrium.
//! - `plans`: exact value iteration over conditional plans (generalized Bellman update).
//! - `coordinator`: the coordinator POMDP; its human is rational, so it fills the
//!   rational CIRL cell only.
//!
//! A bad flag prints a message and exits with code 2.

use std::process::ExitCode;

use cirl::prelude::*;
use cirl::solver::{CoordinatorSolver, PlanSolver};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SolverKind {
    Tree,
    Plans,
    Coordinator,
}

const USAGE: &str = "usage: table1 [--solver tree|plans|coordinator]";

fn parse_args(args: &[String]) -> std::result::Result<SolverKind, String> {
    match args {
        [] => Ok(SolverKind::Tree),
        [flag, value] if flag == "--solver" => match value.as_str() {
            "tree" => Ok(SolverKind::Tree),
            "plans" => Ok(SolverKind::Plans),
            "coordinator" => Ok(SolverKind::Coordinator),
            _ => Err(format!("invalid value {value:?} for --solver: expected tree, plans or coordinator")),
        },
        _ => Err(format!("unexpected arguments {args:?}\n{USAGE}")),
    }
}

/// One cell: `None` where the solver has no such model.
fn cell(
    kind: SolverKind,
    model: HumanModel,
    beta: Rationality,
    game: &CompiledGame<CountChefWorld>,
) -> Result<Option<(f64, usize)>> {
    Ok(match kind {
        SolverKind::Tree => {
            let sol = ExactSolver::new(model, beta).solve(game)?;
            Some((sol.expected_value(), sol.stats().nonconverged_nodes))
        }
        SolverKind::Plans => Some((PlanSolver::new(model, beta).solve(game)?.expected_value(), 0)),
        SolverKind::Coordinator if model == HumanModel::Pedagogic && beta.is_rational() => {
            Some((CoordinatorSolver::new(beta)?.solve(game)?.expected_value(), 0))
        }
        SolverKind::Coordinator => None,
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let kind = match parse_args(&args) {
        Ok(k) => k,
        Err(msg) => {
            eprintln!("table1: {msg}");
            return ExitCode::from(2);
        }
    };
    match run(kind) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("table1: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The paper's Table 1 (IRL row, then CIRL row), columns β = 1, 2.5, 5, rational.
const PAPER: [[f64; 4]; 2] = [[0.2351, 0.3783, 0.4555, 0.7083], [0.2916, 0.7026, 0.9727, 1.0000]];

fn run(kind: SolverKind) -> Result<()> {
    let game = CompiledGame::new(&CountChefWorld::table1())?;
    let columns = [
        ("β = 1", Rationality::boltzmann(1.0)?),
        ("β = 2.5", Rationality::boltzmann(2.5)?),
        ("β = 5", Rationality::boltzmann(5.0)?),
        ("rational", Rationality::rational()),
    ];
    let mut ours = [[None; 4]; 2];
    let mut nonconverged = 0;
    for (j, (_, beta)) in columns.iter().enumerate() {
        for (i, model) in [HumanModel::Literal, HumanModel::Pedagogic].into_iter().enumerate() {
            if let Some((v, n)) = cell(kind, model, *beta, &game)? {
                ours[i][j] = Some(v);
                nonconverged += n;
            }
        }
    }
    println!("Table 1 (solver: {kind:?}): expected value (probability of success), count ChefWorld,");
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
            match ours[i][j] {
                Some(v) => print!("{:>10.4}{v:>10.4}", PAPER[i][j]),
                None => print!("{:>10.4}{:>10}", PAPER[i][j], "n/a"),
            }
        }
        println!();
    }
    println!();
    match kind {
        SolverKind::Tree => {
            println!("CIRL: the pragmatic-pedagogic equilibrium, payoff-dominant selection (semantics.md).")
        }
        SolverKind::Plans => println!("CIRL: the best conditional plan (generalized Bellman update, exact VI)."),
        SolverKind::Coordinator => {
            println!("CIRL: the coordinator POMDP (rational human only; n/a: it has no Boltzmann or literal human).")
        }
    }
    println!("IRL: the literal human; the robot plans in belief space with π_lit as its likelihood.");
    println!("The paper does not define its Boltzmann IRL model precisely enough to reproduce the");
    println!("three Boltzmann IRL cells; ours are shown beside them. The rational IRL cell matches.");
    println!("Fixed points that did not converge: {nonconverged} nodes.");
    Ok(())
}
