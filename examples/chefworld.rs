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
//! ```
//!
//! Bad flags print a message and exit with code 2. The last line of the output is one
//! JSON object: `{"values": {...}, "expected": v, "nodes": n, "nonconverged": n}`.

use std::process::ExitCode;

use cirl::domains::{ChefWorld, CountChefWorld, Recipe};
use cirl::prelude::*;

#[derive(Debug)]
struct Args {
    counts: bool,
    cap_given: bool,
    selection_given: bool,
    recipes: Option<String>,
    cap: u8,
    horizon: Option<usize>,
    beta: Rationality,
    human: HumanModel,
    selection: Selection,
    prior: Option<Vec<f64>>,
    discount: f64,
}

const USAGE: &str = "usage: chefworld [--variant seed|counts] [--recipes LIST] [--cap N] [--horizon N] \
[--beta B|rational] [--human pedagogic|literal] [--selection payoff|literal|uniform] [--prior p1,p2,...] [--discount G]";

fn parse_args(mut it: impl Iterator<Item = String>) -> std::result::Result<Args, String> {
    let mut a = Args {
        counts: false,
        cap_given: false,
        selection_given: false,
        recipes: None,
        cap: 2,
        horizon: None,
        beta: Rationality::boltzmann(5.0).expect("5 is a valid β"),
        human: HumanModel::Pedagogic,
        selection: Selection::PayoffDominant,
        prior: None,
        discount: 1.0,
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
            "--horizon" => {
                let h: usize = value.parse().map_err(|_| bad("a whole number of turns"))?;
                if h == 0 {
                    return Err(bad("a horizon of at least 1 turn"));
                }
                a.horizon = Some(h);
            }
            "--beta" => {
                a.beta = if value == "rational" {
                    Rationality::rational()
                } else {
                    let b: f64 = value.parse().map_err(|_| bad("a number > 0 or rational"))?;
                    Rationality::boltzmann(b).map_err(|e| e.to_string())?
                }
            }
            "--human" => {
                a.human = match value.as_str() {
                    "pedagogic" => HumanModel::Pedagogic,
                    "literal" => HumanModel::Literal,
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
            _ => return Err(format!("unknown flag {flag}\n{USAGE}")),
        }
    }
    if a.cap_given && !a.counts {
        return Err("--cap applies to --variant counts only".to_string());
    }
    if a.selection_given && a.human == HumanModel::Literal {
        return Err("--selection applies to --human pedagogic only (the literal human has no fixed point)".to_string());
    }
    Ok(a)
}

/// Solves a compiled game and prints the summary and the JSON line.
fn report<G: CirlGame>(game: &CompiledGame<G>, names: &[String], args: &Args) -> Result<()> {
    let solver = ExactSolver::new(args.human, args.beta).with_selection(args.selection);
    let sol = solver.solve(game)?;
    let t = game.tables();
    println!(
        "{} recipes, {} states, horizon {}, γ = {}, β = {}, human {:?}, selection {:?}",
        names.len(),
        t.num_states(),
        sol.horizon(),
        t.discount(),
        args.beta.beta(),
        args.human,
        args.selection
    );
    if let Some(root) = sol.root() {
        let node = sol.node(root);
        let a = &game.robot_actions(node.state)[node.robot_action];
        println!("first robot action: {a:?}");
    }
    for (name, v) in names.iter().zip(sol.values().iter()) {
        println!("value[{name}] = {v:.6}");
    }
    let s = sol.stats();
    println!(
        "expected {:.6}; {} nodes, {} fixed-point iterations, {} non-converged nodes",
        sol.expected_value(),
        s.nodes,
        s.fixed_point_iterations,
        s.nonconverged_nodes
    );
    let values: Vec<String> = names
        .iter()
        .zip(sol.values().iter())
        .map(|(n, v)| format!("{}: {}", json_string(n), json_number(*v)))
        .collect();
    println!(
        "{{\"values\": {{{}}}, \"expected\": {}, \"nodes\": {}, \"nonconverged\": {}}}",
        values.join(", "),
        json_number(sol.expected_value()),
        s.nodes,
        s.nonconverged_nodes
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
    // Values are finite (the game is validated); Rust's shortest round-trip form is JSON.
    format!("{v}")
}

fn run(args: &Args) -> std::result::Result<(), String> {
    let err = |e: Error| e.to_string();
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
        let game = CompiledGame::new(&w).map_err(err)?;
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
        let game = CompiledGame::new(&w).map_err(err)?;
        report(&game, &names, args).map_err(err)
    }
}

fn main() -> ExitCode {
    if std::env::args().skip(1).any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let result = parse_args(std::env::args().skip(1)).and_then(|a| run(&a));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("chefworld: {msg}");
            ExitCode::from(2)
        }
    }
}
