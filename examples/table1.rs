//! Reproduces Table 1 of the paper: success rates of CIRL (pragmatic robot, pedagogic
//! human) and IRL (literal human) on count ChefWorld with four recipes.
//!
//! Rows: the paper's, our CIRL row, the authors' IRL baseline (the literal human with
//! the team-optimal Q* at γ_H = 0.95, `HumanModel::irl_baseline`), and the crate's
//! time-indexed literal human (`HumanModel::literal`), each beside the paper's cell.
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

use std::sync::Arc;

use cirl::prelude::*;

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

/// The discount γ_H of the authors' IRL baseline (their public code's default).
const GAMMA_H: f64 = 0.95;

/// One cell: `None` where the solver has no such model.
fn cell(kind: SolverKind, human: HumanModel, game: &CompiledGame<CountChefWorld>) -> Result<Option<(f64, usize)>> {
    Ok(match kind {
        SolverKind::Tree => {
            let sol = ExactSolver::new(human).solve(game, Run::default())?;
            Some((sol.expected_value(), sol.stats().nonconverged_nodes))
        }
        SolverKind::Plans => Some((PlanSolver::new(human).solve(game, Run::default())?.expected_value(), 0)),
        // The coordinator's human is the pedagogic rational one: n/a elsewhere.
        SolverKind::Coordinator => match CoordinatorSolver::new(human) {
            Ok(c) => Some((c.solve(game, Run::default())?.expected_value(), 0)),
            Err(Error::Unsupported { .. }) => None,
            Err(e) => return Err(e),
        },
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

/// Our rows: label, the paper's row it is compared with, the human model.
const ROWS: [(&str, usize); 3] = [("CIRL", 1), ("IRL (authors')", 0), ("IRL (time-indexed)", 0)];

fn human(row: usize, rule: Arc<dyn ChoiceRule>) -> Result<HumanModel> {
    match row {
        0 => Ok(HumanModel::new(HumanKind::Pedagogic, rule)),
        1 => HumanModel::new(HumanKind::Literal, rule).with_literal_model(LiteralModel::team_optimal(GAMMA_H)?),
        _ => Ok(HumanModel::new(HumanKind::Literal, rule)),
    }
}

fn run(kind: SolverKind) -> Result<()> {
    let game = CompiledGame::new(&CountChefWorld::table1())?;
    let columns = [
        ("β = 1", RuleSpec::Boltzmann { beta: 1.0 }),
        ("β = 2.5", RuleSpec::Boltzmann { beta: 2.5 }),
        ("β = 5", RuleSpec::Boltzmann { beta: 5.0 }),
        ("rational", RuleSpec::Rational),
    ];
    let mut ours = [[None; 4]; 3];
    let mut nonconverged = 0;
    for (j, (_, spec)) in columns.iter().enumerate() {
        for (i, row) in ours.iter_mut().enumerate() {
            if let Some((v, n)) = cell(kind, human(i, spec.build()?)?, &game)? {
                row[j] = Some(v);
                nonconverged += n;
            }
        }
    }
    println!("Table 1 (solver: {kind:?}): expected value (probability of success), count ChefWorld,");
    println!("recipes (0,2,1) (1,0,2) (2,1,1) (2,0,2), cap 2, horizon 2, uniform prior.\n");
    print!("{:<20}", "");
    for (name, _) in &columns {
        print!("{name:>20}");
    }
    println!();
    print!("{:<20}", "");
    for _ in &columns {
        print!("{:>10}{:>10}", "paper", "ours");
    }
    println!();
    for (i, (label, paper)) in ROWS.iter().enumerate() {
        print!("{label:<20}");
        for j in 0..4 {
            match ours[i][j] {
                Some(v) => print!("{:>10.4}{v:>10.4}", PAPER[*paper][j]),
                None => print!("{:>10.4}{:>10}", PAPER[*paper][j], "n/a"),
            }
        }
        println!();
    }
    println!();
    match kind {
        SolverKind::Tree => {
            println!("CIRL: the pragmatic-pedagogic equilibrium, payoff-dominant selection (docs/semantics.md).")
        }
        SolverKind::Plans => println!("CIRL: the best conditional plan (generalized Bellman update, exact VI)."),
        SolverKind::Coordinator => {
            println!("CIRL: the coordinator POMDP (rational human only; n/a: it has no Boltzmann or literal human).")
        }
    }
    println!("IRL: the literal human; the robot plans in belief space with her policy as its likelihood.");
    println!("- authors': π ∝ exp(β·Q*), Q* the infinite-horizon team-optimal Q with γ_H = {GAMMA_H}, the same");
    println!("  table at every turn (the authors' baseline; docs/theory.md);");
    println!("- time-indexed: π_lit,t ∝ exp(β·Q_lit,t) over the game's own two turns (the crate's default).");
    println!("Fixed points that did not converge: {nonconverged} nodes.");
    Ok(())
}
