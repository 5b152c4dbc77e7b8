//! `cirl suite`: every game of `docs/suite.md` solved by the exact solver and by POMCP,
//! for the game's own human and the literal and the pedagogic Boltzmann humans, as a table,
//! JSON and an SVG.

use std::fmt::Write as _;
use std::time::Instant;

use cirl::eval::{evaluate, evaluate_robot, humans};
use cirl::human::{Boltzmann, HumanModel, LiteralHuman};
use cirl::solver::{Budget, ExactSolver, Pomcp, PomcpRobot, Run, Solution, Solver};

use crate::plot::{self, Series};
use crate::spec::{self, CliError};

/// The suite's games, as `cirl` GAME arguments.
pub const GAMES: [&str; 8] =
    ["off-switch", "buttons", "table1", "chefworld", "redblue", "wormy-apples", "meal-choice", "wardrobe"];

/// The cells the suite leaves out, `(game, human, solver)`, and why (`docs/suite.md`).
pub const SKIPPED: [(&str, &str, &str, &str); 3] = [
    ("wardrobe", "pedagogic", "tree", "the pedagogic belief tree passes the 4 GiB memory budget"),
    ("wardrobe", "pedagogic", "pomcp", "the pedagogic human POMCP plays against is the exact equilibrium's"),
    ("wardrobe", "literal", "pomcp", "the exact value of a POMCP robot enumerates 4^9 histories of her noise"),
];

fn skipped(game: &str, human: &str, solver: &str) -> bool {
    SKIPPED.iter().any(|&(g, h, s, _)| (g, h, s) == (game, human, solver))
}

/// The β of the suite's Boltzmann humans.
pub const BETA: f64 = 5.0;

/// One cell of the suite: a game solved for a human model by a solver.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The game (a GAME argument).
    pub game: String,
    /// `given` (the game's own human, for the games that have one), or `literal` or
    /// `pedagogic` at β = [`BETA`].
    pub human: String,
    /// `tree` (the exact solver) or `pomcp`.
    pub solver: String,
    /// The expected value: the exact solution's; for POMCP the exact value of the deployed
    /// POMCP robot against the same human (`eval::evaluate_robot`), not a search statistic.
    pub value: f64,
    /// The exact value's second method, the forward evaluation of the solution
    /// (`eval::evaluate`), minus the value (`None` for POMCP).
    pub check: Option<f64>,
    /// Seconds of the solve (for POMCP, of every search of the enumeration).
    pub seconds: f64,
    /// The exact solution's nodes, or the nodes of POMCP's search at the root.
    pub nodes: usize,
}

/// Solves every game of [`GAMES`] with the exact solver and with a POMCP robot of
/// `simulations` a search, seeded `seed`, for the game's own human if it has one (a human
/// given as data, `BuiltIn::compile_with_human`) and for the literal and the pedagogic
/// human at β = [`BETA`]. The POMCP robot plays against the human the exact solver
/// assumes: the given or literal human, or the pedagogic equilibrium's human.
///
/// # Errors
/// The library's errors (budgets, a bad simulation count).
pub fn run(simulations: u64, seed: u64, mut progress: impl FnMut(&Row)) -> Result<Vec<Row>, CliError> {
    let beta = Boltzmann::new(BETA)?;
    let mut rows = Vec::new();
    for name in GAMES {
        let loaded = spec::load(name)?;
        let (game, own) = (loaded.game, loaded.human);
        let t = game.tables();
        let literal = LiteralHuman::new(t, &beta)?;
        let mut models = vec![("literal", HumanModel::literal(beta)), ("pedagogic", HumanModel::pedagogic(beta))];
        if let Some(own) = &own {
            models.insert(0, ("given", HumanModel::given(own.clone())));
        }
        for (human, model) in models {
            if skipped(name, human, "tree") {
                continue;
            }
            let start = Instant::now();
            let sol = ExactSolver::new(model.clone()).solve(&game, Run::default())?;
            let seconds = start.elapsed().as_secs_f64();
            let value = sol.expected_value();
            let check = Some(evaluate(&game, &sol)?.expected - value);
            let row = |solver: &str, value, check, seconds, nodes| {
                let (game, human, solver) = (name.into(), human.into(), solver.into());
                Row { game, human, solver, value, check, seconds, nodes }
            };
            rows.push(row("tree", value, check, seconds, sol.stats().nodes));
            progress(&rows[rows.len() - 1]);
            if skipped(name, human, "pomcp") {
                continue;
            }
            let planner = Pomcp::new(model).with_budget(Budget::Simulations(simulations))?.with_seed(seed);
            let nodes = planner.search(&**t, 0, t.initial_state(), t.prior(), Run::default())?.tree_nodes;
            let robot = PomcpRobot::new(planner, seed);
            let start = Instant::now();
            let value = match (human, &own) {
                ("given", Some(own)) => evaluate_robot(&game, &robot, &humans::Literal::new(own.clone()))?.expected,
                ("literal", _) => evaluate_robot(&game, &robot, &humans::Literal::new(literal.clone()))?.expected,
                _ => evaluate_robot(&game, &robot, &humans::Equilibrium::new(&sol, literal.clone()))?.expected,
            };
            rows.push(row("pomcp", value, None, start.elapsed().as_secs_f64(), nodes));
            progress(&rows[rows.len() - 1]);
        }
    }
    Ok(rows)
}

/// The rows as a JSON array of objects with the fields of [`Row`].
pub fn json(rows: &[Row]) -> String {
    let rows: Vec<_> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "game": r.game, "human": r.human, "solver": r.solver, "value": r.value,
                "check": r.check, "seconds": r.seconds, "nodes": r.nodes,
            })
        })
        .collect();
    format!("{}\n", serde_json::Value::Array(rows))
}

/// The rows as a table.
pub fn table(rows: &[Row]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<12} {:<10} {:<6} {:>9} {:>10} {:>9} {:>8}",
        "game", "human", "solver", "value", "check", "ms", "nodes"
    );
    for r in rows {
        let check = r.check.map_or_else(|| "-".to_string(), |c| format!("{c:.1e}"));
        let (game, human, solver, value, ms, nodes) = (&r.game, &r.human, &r.solver, r.value, r.seconds * 1e3, r.nodes);
        let _ = writeln!(o, "{game:<12} {human:<10} {solver:<6} {value:>9.4} {check:>10} {ms:>9.2} {nodes:>8}");
    }
    o
}

/// The rows' values by game as an SVG: the exact solver's as circles, POMCP's as triangles,
/// one colour per human.
///
/// # Errors
/// An internal error if drawing fails.
pub fn svg(rows: &[Row], path: &str) -> Result<(), CliError> {
    let games: Vec<String> = GAMES.iter().map(ToString::to_string).collect();
    let mut series = Vec::new();
    for (color, human) in ["literal", "pedagogic", "given"].into_iter().enumerate() {
        for (solver, dashed) in [("tree", false), ("pomcp", true)] {
            let points = rows
                .iter()
                .filter(|r| r.human == human && r.solver == solver)
                .filter_map(|r| Some((games.iter().position(|g| *g == r.game)? as f64, r.value)))
                .collect();
            let label = match human {
                "given" => format!("{solver}, the game's own human"),
                _ => format!("{solver}, {human} human (β = {BETA})"),
            };
            series.push(Series { label, points, dashed, color });
        }
    }
    let legend = plotters::prelude::SeriesLabelPosition::UpperLeft;
    plot::dots(path, "The suite: exact and POMCP values", "expected value", &games, &series, legend)
}
