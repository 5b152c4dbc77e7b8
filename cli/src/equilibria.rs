//! `cirl equilibria`: the pedagogic human's equilibria at the root of a game, as
//! `ExactSolver::root_equilibria` lists them.

use std::fmt::Write as _;

use cirl::game::{RobotActionId, Views};
use cirl::human::HumanModel;
use cirl::pedagogic::{Enumeration, Equilibria, Start};
use cirl::solver::ExactSolver;
use cirl::spec::solve::Beta;
use serde_json::json;

use crate::spec::{CliError, Loaded};

/// How the root's equilibria are enumerated (`Enumeration`'s settings).
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Seeded random starts.
    pub random_starts: usize,
    /// Their seed.
    pub seed: u64,
    /// The most deterministic conventions tried (none when there are more).
    pub max_conventions: usize,
    /// Runs that agree within this reach the same equilibrium.
    pub tolerance: f64,
}

/// The root's equilibria of `loaded` for the pedagogic human with `beta`'s rule, one
/// entry per robot action of the initial state, as a table or as one JSON object.
///
/// # Errors
/// The library's errors for a β or a setting out of range and for the enumeration.
pub fn report(loaded: &Loaded, beta: &Beta, settings: Settings, json: bool) -> Result<String, CliError> {
    let Settings { random_starts, seed, max_conventions, tolerance } = settings;
    let enumeration = Enumeration::default()
        .with_random_starts(random_starts)?
        .with_seed(seed)
        .with_max_conventions(max_conventions)?
        .with_tolerance(tolerance)?;
    let solver = ExactSolver::new(HumanModel::new(cirl::human::HumanKind::Pedagogic, beta.rule()?));
    let found = solver.root_equilibria(&loaded.game, &enumeration)?;
    let s0 = loaded.game.tables().initial_state();
    let robot = |r| loaded.game.robot_action(s0, RobotActionId::new(r)).cloned();
    let actions = (0..found.len()).map(robot).collect::<Result<Vec<_>, _>>()?;
    Ok(if json { as_json(loaded, beta, &actions, &found) } else { as_table(loaded, beta, &actions, &found) })
}

fn starts(v: &[Start]) -> Vec<String> {
    v.iter().map(ToString::to_string).collect()
}

fn as_json(loaded: &Loaded, beta: &Beta, actions: &[String], found: &[Equilibria]) -> String {
    let rows: Vec<_> = actions
        .iter()
        .zip(found)
        .map(|(a, at)| {
            let equilibria: Vec<_> = at
                .equilibria
                .iter()
                .map(|e| {
                    let policy: Vec<Vec<f64>> = e.policy.row_iter().map(|r| r.iter().copied().collect()).collect();
                    json!({
                        "expected": e.expected,
                        "values": e.value.as_slice(),
                        "information": e.information,
                        "entropy": e.entropy,
                        "signalling": e.signalling.to_string(),
                        "starts": starts(&e.starts),
                        "residual": e.residual,
                        "policy": policy,
                    })
                })
                .collect();
            json!({
                "robot_action": a,
                "equilibria": equilibria,
                "nonconverged": starts(&at.nonconverged),
                "runs": at.runs,
                "iterations": at.iterations,
            })
        })
        .collect();
    format!("{}\n", json!({ "game": loaded.name, "beta": beta.to_string(), "root": rows }))
}

/// Starts in a short form: `literal, uniform, 3 conventions, 5 random`.
fn short(v: &[Start]) -> String {
    let named = v.iter().filter(|s| matches!(s, Start::Literal | Start::Uniform)).map(ToString::to_string);
    let conventions = v.iter().filter(|s| matches!(s, Start::Convention(_))).count();
    let random = v.iter().filter(|s| matches!(s, Start::Random(_))).count();
    let mut parts: Vec<String> = named.collect();
    if conventions > 0 {
        parts.push(format!("{conventions} convention{}", if conventions == 1 { "" } else { "s" }));
    }
    if random > 0 {
        parts.push(format!("{random} random"));
    }
    parts.join(", ")
}

fn as_table(loaded: &Loaded, beta: &Beta, actions: &[String], found: &[Equilibria]) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{} — the pedagogic human's equilibria at the root, β = {beta}", loaded.name);
    for (a, at) in actions.iter().zip(found) {
        let (n, runs, evaluations) = (at.equilibria.len(), at.runs, at.iterations);
        let _ = writeln!(o, "robot action {a}: {n} equilibria from {runs} starts ({evaluations} evaluations of Q)");
        let _ = writeln!(o, "  {:>3}  {:>8}  {:>18}  {:<10}  starts", "#", "value", "information (bits)", "signalling");
        for (i, e) in at.equilibria.iter().enumerate() {
            let info = format!("{:.3} of {:.3}", e.information, e.entropy);
            let kind = e.signalling.to_string();
            let _ = writeln!(o, "  {:>3}  {:>8.4}  {info:>18}  {kind:<10}  {}", i + 1, e.expected, short(&e.starts));
        }
        if !at.nonconverged.is_empty() {
            let _ = writeln!(o, "  not converged: {}", short(&at.nonconverged));
        }
    }
    o
}
