//! `cirl`: solve, simulate, sweep and plot finite CIRL games without writing Rust.
//!
//! Bad input exits with code 2 and a message; an internal failure exits with code 1.

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{IsTerminal, Read, Seek, SeekFrom, Write};
use std::process::ExitCode;
use std::sync::Mutex;

use cirl::eval::seeded;
use cirl::game::TabularGame;
use cirl::pomdp::Pomdp;
use cirl::solver::{MemoBelief, Observer, Progress};
use cirl_cli::format;
use cirl_cli::plot::{self, Series, SeriesLabelPosition};
use cirl_cli::run::{self, SolverOptions, Summary};
use cirl_cli::spec::{self, CliError, Loaded};
use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

#[derive(Parser)]
#[command(name = "cirl", version, about = "Solve, simulate, sweep and plot finite CIRL games (Fisac et al., Pragmatic-Pedagogic Value Alignment).", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a game and print its sizes.
    Check {
        /// A game file (JSON, docs/game-format.md) or a built-in: table1,
        /// chefworld:seed?recipes=soup,salad&horizon=4, chefworld:counts?recipes=0,2,1;1,0,2&cap=2,
        /// buttons?salience=0.01.
        game: String,
    },
    /// Solve a game and print the value per objective.
    Solve {
        #[command(flatten)]
        game: GameArgs,
        #[command(flatten)]
        model: ModelArgs,
        #[command(flatten)]
        solver: SolverArgs,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Closed-loop episodes of the exact robot for one human model against a simulated human.
    Simulate {
        #[command(flatten)]
        game: GameArgs,
        /// The human model the robot assumes: pedagogic, literal or irl.
        #[arg(long, default_value = "pedagogic")]
        robot: String,
        /// The β the robot assumes (a positive number or `rational`; default: --beta).
        #[arg(long)]
        robot_beta: Option<String>,
        /// The human who acts: literal, pedagogic (the exact equilibrium's human) or uniform.
        #[arg(long, default_value = "pedagogic")]
        human: String,
        /// The acting human's β (a positive number or `rational`).
        #[arg(long, default_value = "5")]
        beta: String,
        /// γ_H of the irl robot model.
        #[arg(long, default_value_t = 0.95)]
        gamma_h: f64,
        /// Episodes (each draws the objective from the prior).
        #[arg(long, default_value_t = 1000)]
        episodes: usize,
        /// The seed of the episodes.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Rows on stdout: JSON lines or CSV; the mean and standard error go to stderr.
        #[arg(long, value_enum, default_value_t = RowFormat::Jsonl)]
        format: RowFormat,
    },
    /// A grid over β, prior, human model and solver, in parallel; rows are written as they
    /// finish, and a rerun skips the rows already written.
    Sweep {
        #[command(flatten)]
        game: GameArgs,
        /// βs, comma-separated (positive numbers or `rational`).
        #[arg(long, default_value = "1,2.5,5,rational")]
        betas: String,
        /// Human models, comma-separated (pedagogic, literal, irl).
        #[arg(long, default_value = "literal,pedagogic")]
        humans: String,
        /// Solvers, comma-separated (tree, plans, pbvi, grid, pomcp, coordinator).
        #[arg(long, default_value = "tree")]
        solvers: String,
        /// Priors, `;`-separated, each comma-separated (default: the game's).
        #[arg(long)]
        priors: Option<String>,
        /// γ_H of the irl model.
        #[arg(long, default_value_t = 0.95)]
        gamma_h: f64,
        #[command(flatten)]
        solver: SolverArgs,
        /// The output file (appended to: a rerun resumes).
        #[arg(long, short)]
        out: String,
        /// CSV or JSON lines.
        #[arg(long, value_enum, default_value_t = RowFormat::Csv)]
        format: RowFormat,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write a game as a game file (--json) or as a Cassandra .pomdp (--pomdp).
    Export {
        #[command(flatten)]
        game: GameArgs,
        /// The robot's POMDP with the literal human of --beta (`literal`), or the
        /// coordinator POMDP (`coordinator`, rational human).
        #[arg(long, value_name = "MODEL")]
        pomdp: Option<String>,
        /// The game file (cirl-game/1).
        #[arg(long)]
        json: bool,
        /// The literal human's β for --pomdp literal.
        #[arg(long, default_value = "5")]
        beta: String,
        /// The output file (default stdout).
        #[arg(long, short)]
        out: Option<String>,
    },
    /// SVG figures.
    Plot {
        #[command(subcommand)]
        figure: Figure,
    },
}

#[derive(Subcommand)]
enum Figure {
    /// Value against β, one line per human model (and solver and prior), from a sweep's CSV
    /// or JSON lines: Table 1 as a figure.
    ValueVsBeta {
        /// The sweep's output file.
        sweep: String,
        /// The SVG to write.
        #[arg(long, short)]
        out: String,
        /// The figure's title.
        #[arg(long, default_value = "Expected value against β")]
        title: String,
    },
    /// The robot's belief in each objective along the most likely episode, literal against
    /// pedagogic (the paper's Figure 1 scenario).
    Belief {
        #[command(flatten)]
        game: GameArgs,
        /// The objective the human really has.
        #[arg(long)]
        objective: String,
        /// β of both human models.
        #[arg(long, default_value = "5")]
        beta: String,
        /// The SVG to write.
        #[arg(long, short)]
        out: String,
    },
    /// A histogram of returns from `cirl simulate` output (CSV or JSON lines).
    Histogram {
        /// The simulation's output file.
        simulation: String,
        /// Bins.
        #[arg(long, default_value_t = 20)]
        bins: usize,
        /// The SVG to write.
        #[arg(long, short)]
        out: String,
    },
}

#[derive(Args)]
struct GameArgs {
    /// A game file or a built-in (see `cirl check --help`).
    game: String,
    /// Override the prior (comma-separated, one per objective).
    #[arg(long)]
    prior: Option<String>,
    /// Override the horizon.
    #[arg(long)]
    horizon: Option<usize>,
}

#[derive(Args)]
struct ModelArgs {
    /// The human model: pedagogic, literal (time-indexed) or irl (the authors' IRL baseline).
    #[arg(long, default_value = "pedagogic")]
    human: String,
    /// β: a positive number or `rational`.
    #[arg(long, default_value = "5")]
    beta: String,
    /// The pedagogic equilibrium selection: payoff, literal, uniform or enumerated.
    #[arg(long)]
    selection: Option<String>,
    /// γ_H of the irl model.
    #[arg(long, default_value_t = 0.95)]
    gamma_h: f64,
}

#[derive(Args)]
struct SolverArgs {
    /// tree, plans, pbvi, grid, pomcp or coordinator.
    #[arg(long, default_value = "tree")]
    solver: String,
    /// pbvi and grid: the simplex grid's resolution.
    #[arg(long)]
    resolution: Option<usize>,
    /// pbvi: the belief set's size.
    #[arg(long)]
    points: Option<usize>,
    /// pomcp: simulations.
    #[arg(long, default_value_t = 100_000)]
    simulations: u64,
    /// pomcp: the seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// tree: the belief a memo entry's value is computed at: the first that reached its
    /// key, or its cell's centre (`MemoBelief`).
    #[arg(long, value_enum, default_value_t = MemoRule::First)]
    memo_belief: MemoRule,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MemoRule {
    First,
    Centre,
}

impl SolverArgs {
    fn options(&self, solver: &str) -> SolverOptions {
        SolverOptions {
            solver: solver.to_string(),
            resolution: self.resolution,
            points: self.points,
            simulations: self.simulations,
            seed: self.seed,
            memo_belief: match self.memo_belief {
                MemoRule::First => MemoBelief::First,
                MemoRule::Centre => MemoBelief::Centre,
            },
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RowFormat {
    Csv,
    Jsonl,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cirl: {e}");
            ExitCode::from(e.code())
        }
    }
}

fn load(g: &GameArgs) -> Result<Loaded, CliError> {
    let mut loaded = spec::load(&g.game)?;
    if let Some(p) = &g.prior {
        loaded.game = loaded.game.with_prior(spec::floats(p, "prior")?)?;
    }
    if let Some(h) = g.horizon {
        loaded.game = loaded.game.with_horizon(Some(h))?;
    }
    Ok(loaded)
}

fn internal(e: impl std::fmt::Display) -> CliError {
    CliError::internal(e.to_string())
}

fn output_error(path: &str, e: impl std::fmt::Display) -> CliError {
    CliError::input(format!("{path}: {e}"))
}

/// A progress bar on stderr, hidden when stderr is not a terminal or when quiet.
fn bar(quiet: bool, len: Option<u64>) -> ProgressBar {
    let b = match len {
        Some(n) => ProgressBar::new(n),
        None => ProgressBar::new_spinner(),
    };
    if quiet || !std::io::stderr().is_terminal() {
        b.set_draw_target(ProgressDrawTarget::hidden());
    }
    b.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

/// A solver observer that drives a progress bar.
struct BarObserver(ProgressBar);

impl Observer for BarObserver {
    fn progress(&mut self, p: &Progress) {
        if let Some(total) = p.total {
            self.0.set_length(total);
        }
        self.0.set_position(p.done);
        self.0.set_message(format!("{} {}", p.solver, p.unit));
    }
}

fn dispatch(command: Command) -> Result<(), CliError> {
    match command {
        Command::Check { game } => check(&game),
        Command::Solve { game, model, solver, json, quiet } => {
            let loaded = load(&game)?;
            let human = run::human(&model.human, &model.beta, model.selection.as_deref(), model.gamma_h)?;
            let mut obs = BarObserver(bar(quiet, None));
            let s = run::solve(&loaded.game, human, &solver.options(&solver.solver), &mut obs)?;
            obs.0.finish_and_clear();
            print_summary(&loaded, &model, &s, json)
        }
        Command::Simulate { game, robot, robot_beta, human, beta, gamma_h, episodes, seed, format } => simulate(
            &load(&game)?,
            &robot,
            robot_beta.as_deref().unwrap_or(&beta),
            &human,
            &beta,
            gamma_h,
            episodes,
            seed,
            format,
        ),
        Command::Sweep { game, betas, humans, solvers, priors, gamma_h, solver, out, format, quiet } => {
            sweep(&load(&game)?, &betas, &humans, &solvers, priors.as_deref(), gamma_h, &solver, &out, format, quiet)
        }
        Command::Export { game, pomdp, json, beta, out } => {
            let loaded = load(&game)?;
            let text = match (pomdp.as_deref(), json) {
                (Some(_), true) | (None, false) => {
                    return Err(CliError::input("give exactly one of --pomdp MODEL and --json"));
                }
                (None, true) => {
                    let file = format::to_file(&TabularGame::from_compiled(&loaded.game, label)?);
                    serde_json::to_string_pretty(&file).map_err(internal)? + "\n"
                }
                (Some("literal"), false) => {
                    Pomdp::literal(loaded.game.tables(), run::rule(&beta)?.as_ref())?.to_cassandra()?
                }
                (Some("coordinator"), false) => Pomdp::coordinator(loaded.game.tables())?.to_cassandra()?,
                (Some(m), false) => {
                    return Err(CliError::input(format!("unknown POMDP model {m:?}: expected literal or coordinator")));
                }
            };
            match out {
                Some(path) => std::fs::write(&path, text).map_err(|e| output_error(&path, e)),
                None => {
                    print!("{text}");
                    Ok(())
                }
            }
        }
        Command::Plot { figure } => plot_figure(figure),
    }
}

/// A tabular game's own names.
fn label(l: cirl::game::Label<'_, TabularGame>) -> String {
    use cirl::game::Label;
    match l {
        Label::State(_, s) | Label::Human(_, _, s) | Label::Robot(_, _, s) | Label::Objective(_, s) => s.clone(),
    }
}

fn check(game: &str) -> Result<(), CliError> {
    let loaded = spec::load(game)?;
    let t = loaded.game.tables();
    let (mut nh, mut nr, mut pairs, mut terminal) = (0, 0, 0, 0);
    for s in t.states() {
        let (h, r) = (t.num_human_actions(s)?, t.num_robot_actions(s)?);
        nh += h;
        nr += r;
        pairs += h * r;
        terminal += usize::from(t.is_terminal(s)?);
    }
    println!("{}: valid", loaded.name);
    println!("  states declared     {}", loaded.declared_states);
    println!("  reachable states    {} ({terminal} terminal)", t.num_states());
    println!("  human actions       {nh} (over all states)");
    println!("  robot actions       {nr} (over all states)");
    println!("  action pairs        {pairs}");
    println!("  objectives          {} ({})", t.num_objectives(), loaded.game.objectives().join(", "));
    println!(
        "  discount            {}, horizon {}",
        t.discount(),
        t.horizon().map_or("none".to_string(), |h| h.to_string())
    );
    Ok(())
}

fn print_summary(loaded: &Loaded, model: &ModelArgs, s: &Summary, json: bool) -> Result<(), CliError> {
    if json {
        let v = serde_json::json!({
            "game": loaded.name,
            "solver": s.solver,
            "human": model.human,
            "beta": model.beta,
            "values": values_json(&s.values),
            "expected": s.expected,
            "std_error": s.std_error,
            "termination": s.termination,
        });
        println!("{v}");
        return Ok(());
    }
    println!("{} — solver {}, {} human, β = {}", loaded.name, s.solver, model.human, model.beta);
    let width = s.values.iter().map(|(k, _)| k.chars().count()).max().unwrap_or(8).max(9);
    println!("  {:<width$}  value", "objective");
    for (k, v) in &s.values {
        println!("  {k:<width$}  {v:.4}");
    }
    match s.std_error {
        Some(se) => println!("  {:<width$}  {:.4} ± {se:.4}", "expected", s.expected),
        None => println!("  {:<width$}  {:.4}", "expected", s.expected),
    }
    println!("  ({})", s.termination);
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn simulate(
    loaded: &Loaded,
    robot: &str,
    robot_beta: &str,
    human: &str,
    beta: &str,
    gamma_h: f64,
    episodes: usize,
    seed: u64,
    format: RowFormat,
) -> Result<(), CliError> {
    let game = &loaded.game;
    let sol = run::tree(game, run::human(robot, robot_beta, None, gamma_h)?)?;
    let equilibrium =
        if human == "pedagogic" { Some(run::tree(game, run::human("pedagogic", beta, None, gamma_h)?)?) } else { None };
    let mut h = run::simulated(game, human, beta, equilibrium.as_ref())?;
    // Rows go to stdout as episodes end; the first write error stops the output and is
    // reported once the episodes are done.
    let mut csv = (format == RowFormat::Csv).then(|| csv::Writer::from_writer(std::io::stdout().lock()));
    let mut failed: Option<CliError> = None;
    if let Some(w) = csv.as_mut() {
        failed = w.write_record(["episode", "objective", "return", "probability", "turns"]).map_err(internal).err();
    }
    let mut row = |i: usize, ep: &cirl::game::Episode<TabularGame>| {
        if failed.is_some() {
            return;
        }
        let (g, turns) = (ep.discounted_return, ep.steps.len());
        let written = match csv.as_mut() {
            Some(w) => w
                .write_record([
                    i.to_string(),
                    ep.objective.clone(),
                    number(g),
                    number(ep.probability),
                    turns.to_string(),
                ])
                .map_err(internal),
            None => {
                let row = serde_json::json!({"episode": i, "objective": ep.objective, "return": g, "probability": ep.probability, "turns": turns});
                writeln!(std::io::stdout().lock(), "{row}").map_err(internal)
            }
        };
        failed = written.err();
    };
    let mut belief_robot = cirl::robot::BeliefRobot::new(&sol);
    let e = cirl::eval::estimate_observed(
        game,
        &mut belief_robot,
        h.as_dyn(),
        episodes,
        None,
        &mut seeded(seed),
        &mut row,
    )?;
    if let Some(w) = csv.as_mut() {
        failed = failed.or(w.flush().map_err(internal).err());
    }
    if let Some(err) = failed {
        return Err(err);
    }
    eprintln!(
        "mean return {:.4} ± {:.4} (standard error, {episodes} episodes; robot assumes {robot} β = {robot_beta}, human {human} β = {beta})",
        e.mean,
        e.std_error.unwrap_or(f64::NAN)
    );
    Ok(())
}

/// `(objective, value)` pairs as a JSON object, in the game's order.
fn values_json(values: &[(String, f64)]) -> serde_json::Value {
    serde_json::Value::Object(values.iter().map(|(k, v)| (k.clone(), serde_json::json!(v))).collect())
}

/// A number as JSON writes it: the shortest text that reads back to the same bits, with an
/// exponent for very small or large magnitudes.
fn number(x: f64) -> String {
    serde_json::Number::from_f64(x).map_or_else(|| x.to_string(), |n| n.to_string())
}

/// A sweep row's key: solver, human, β, prior.
type Key = (String, String, String, String);

/// A sweep row as read back: its key and its expected value.
type Row = (String, String, String, String, f64);

/// One line of a value-against-β figure: (human, solver, prior) and its points.
type Group = ((String, String, String), Vec<(f64, f64)>);

/// One cell of a sweep.
#[derive(Clone)]
struct Cell {
    solver: String,
    human: String,
    beta: String,
    prior: Option<Vec<f64>>,
}

impl Cell {
    fn prior_text(&self) -> String {
        self.prior
            .as_ref()
            .map_or("game".to_string(), |p| p.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(" "))
    }
    fn key(&self) -> Key {
        (self.solver.clone(), self.human.clone(), self.beta.clone(), self.prior_text())
    }
}

fn list(text: &str) -> Vec<String> {
    text.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()
}

/// Keeps the complete rows of an existing output (a trailing line without its newline is
/// a row cut short by an interrupted run: it is removed) and returns their keys.
fn resume(path: &str, format: RowFormat, objectives: &[String]) -> Result<(File, HashSet<Key>, bool), CliError> {
    let mut file =
        OpenOptions::new().create(true).read(true).append(true).open(path).map_err(|e| output_error(path, e))?;
    let mut text = String::new();
    file.read_to_string(&mut text).map_err(|e| output_error(path, e))?;
    let complete = match text.rfind('\n') {
        Some(i) => i + 1,
        None => 0,
    };
    if complete < text.len() {
        file.set_len(complete as u64).map_err(|e| output_error(path, e))?;
        file.seek(SeekFrom::End(0)).map_err(|e| output_error(path, e))?;
        text.truncate(complete);
    }
    if format == RowFormat::Csv && !text.is_empty() {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header = r.headers().map_err(|e| output_error(path, e))?;
        let want = sweep_header(objectives);
        if header.iter().ne(want.iter().map(String::as_str)) {
            return Err(CliError::input(format!(
                "{path}: its header is not this sweep's ({want:?}); use another --out"
            )));
        }
    }
    let keys = sweep_rows(path, &text, format)?.into_iter().map(|(a, b, c, d, _)| (a, b, c, d)).collect();
    Ok((file, keys, text.is_empty()))
}

fn sweep_header(objectives: &[String]) -> Vec<String> {
    let mut h: Vec<String> = ["solver", "human", "beta", "prior", "expected"].iter().map(|s| s.to_string()).collect();
    h.extend(objectives.iter().map(|o| format!("value:{o}")));
    h
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    loaded: &Loaded,
    betas: &str,
    humans: &str,
    solvers: &str,
    priors: Option<&str>,
    gamma_h: f64,
    solver_args: &SolverArgs,
    out: &str,
    format: RowFormat,
    quiet: bool,
) -> Result<(), CliError> {
    let priors: Vec<Option<Vec<f64>>> = match priors {
        Some(p) => p.split(';').map(|x| spec::floats(x, "prior").map(Some)).collect::<Result<_, _>>()?,
        None => vec![None],
    };
    let mut cells = Vec::new();
    for solver in list(solvers) {
        for human in list(humans) {
            for beta in list(betas) {
                for prior in &priors {
                    // Check every cell's model before any work.
                    run::human(&human, &beta, None, gamma_h)?;
                    cells.push(Cell {
                        solver: solver.clone(),
                        human: human.clone(),
                        beta: beta.clone(),
                        prior: prior.clone(),
                    });
                }
            }
        }
    }
    for p in priors.iter().flatten() {
        loaded.game.with_prior(p.clone())?;
    }
    let objectives = loaded.game.objectives().to_vec();
    let (mut file, done, empty) = resume(out, format, &objectives)?;
    if empty && format == RowFormat::Csv {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(sweep_header(&objectives)).map_err(internal)?;
        file.write_all(&w.into_inner().map_err(internal)?).map_err(|e| output_error(out, e))?;
    }
    let pending: Vec<Cell> = cells.into_iter().filter(|c| !done.contains(&c.key())).collect();
    let progress = bar(quiet, Some(pending.len() as u64));
    progress.set_message("cells");
    let file = Mutex::new(file);
    let results: Vec<Result<(), CliError>> = pending
        .par_iter()
        .map(|cell| {
            let game = match &cell.prior {
                Some(p) => loaded.game.with_prior(p.clone())?,
                None => loaded.game.clone(),
            };
            let human = run::human(&cell.human, &cell.beta, None, gamma_h)?;
            let s = run::solve(&game, human, &solver_args.options(&cell.solver), &mut ())?;
            let line = match format {
                RowFormat::Csv => {
                    let mut w = csv::Writer::from_writer(Vec::new());
                    let mut rec = vec![
                        cell.solver.clone(),
                        cell.human.clone(),
                        cell.beta.clone(),
                        cell.prior_text(),
                        number(s.expected),
                    ];
                    rec.extend(s.values.iter().map(|(_, v)| number(*v)));
                    w.write_record(&rec).map_err(internal)?;
                    w.into_inner().map_err(internal)?
                }
                RowFormat::Jsonl => {
                    let v = serde_json::json!({
                        "solver": cell.solver, "human": cell.human, "beta": cell.beta, "prior": cell.prior_text(),
                        "expected": s.expected,
                        "values": values_json(&s.values),
                    });
                    format!("{v}\n").into_bytes()
                }
            };
            // One write per row, under the lock: an interrupted run leaves whole rows and at
            // most one cut-short last line, which the next run removes.
            let mut f = file.lock().map_err(|_| internal("the output lock was poisoned"))?;
            f.write_all(&line).and_then(|()| f.flush()).map_err(|e| output_error(out, e))?;
            progress.inc(1);
            Ok(())
        })
        .collect();
    progress.finish_and_clear();
    results.into_iter().collect::<Result<Vec<()>, _>>()?;
    if !quiet {
        eprintln!("{out}: {} rows written, {} already there", pending.len(), done.len());
    }
    Ok(())
}

/// Reads a sweep's rows: (solver, human, beta, prior, expected); JSON lines if the file
/// starts with `{`, else CSV.
fn read_sweep(path: &str) -> Result<Vec<Row>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| output_error(path, e))?;
    let format = if text.trim_start().starts_with('{') { RowFormat::Jsonl } else { RowFormat::Csv };
    sweep_rows(path, &text, format)
}

/// The rows of a sweep's output text.
fn sweep_rows(path: &str, text: &str, format: RowFormat) -> Result<Vec<Row>, CliError> {
    let mut rows = Vec::new();
    match format {
        RowFormat::Jsonl => {
            for line in text.lines().filter(|l| !l.trim().is_empty()) {
                let v: serde_json::Value = serde_json::from_str(line).map_err(|e| output_error(path, e))?;
                let g = |k: &str| v.get(k).and_then(|x| x.as_str()).unwrap_or_default().to_string();
                let e = v
                    .get("expected")
                    .and_then(serde_json::Value::as_f64)
                    .ok_or_else(|| CliError::input(format!("{path}: a row has no expected value")))?;
                rows.push((g("solver"), g("human"), g("beta"), g("prior"), e));
            }
        }
        RowFormat::Csv => {
            let mut r = csv::Reader::from_reader(text.as_bytes());
            for rec in r.records() {
                let rec = rec.map_err(|e| output_error(path, e))?;
                let g = |i: usize| rec.get(i).unwrap_or_default().to_string();
                let e = spec::float(&g(4), "expected value")?;
                rows.push((g(0), g(1), g(2), g(3), e));
            }
        }
    }
    Ok(rows)
}

/// Reads the returns of `cirl simulate` output.
fn read_returns(path: &str) -> Result<Vec<f64>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| output_error(path, e))?;
    if text.trim_start().starts_with('{') {
        text.lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).map_err(|e| output_error(path, e))?;
                v.get("return")
                    .and_then(serde_json::Value::as_f64)
                    .ok_or_else(|| CliError::input(format!("{path}: a row has no return")))
            })
            .collect()
    } else {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let col = r.headers().map_err(|e| output_error(path, e))?.iter().position(|h| h == "return");
        let col = col.ok_or_else(|| CliError::input(format!("{path}: no \"return\" column")))?;
        r.records()
            .map(|rec| {
                let rec = rec.map_err(|e| output_error(path, e))?;
                spec::float(rec.get(col).unwrap_or_default(), "return")
            })
            .collect()
    }
}

fn plot_figure(figure: Figure) -> Result<(), CliError> {
    match figure {
        Figure::ValueVsBeta { sweep, out, title } => {
            let rows = read_sweep(&sweep)?;
            // x positions: the finite βs in order, then `rational` one step further.
            let mut finite: Vec<f64> = rows.iter().filter_map(|r| r.2.parse::<f64>().ok()).collect();
            finite.sort_by(f64::total_cmp);
            finite.dedup();
            let x_of = |b: &str| -> f64 {
                match b.parse::<f64>() {
                    Ok(v) => finite.iter().position(|x| *x == v).map_or(0.0, |i| i as f64),
                    Err(_) => finite.len() as f64,
                }
            };
            let mut labels: Vec<(f64, String)> =
                finite.iter().enumerate().map(|(i, b)| (i as f64, format!("{b}"))).collect();
            if rows.iter().any(|r| r.2.parse::<f64>().is_err()) {
                labels.push((finite.len() as f64, "rational".to_string()));
            }
            let mut groups: Vec<Group> = Vec::new();
            for (solver, human, beta, prior, e) in &rows {
                let key = (human.clone(), solver.clone(), prior.clone());
                match groups.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, pts)) => pts.push((x_of(beta), *e)),
                    None => groups.push((key, vec![(x_of(beta), *e)])),
                }
            }
            groups.sort_by(|a, b| a.0.cmp(&b.0));
            let several = |f: fn(&(String, String, String)) -> &String| {
                groups.iter().map(|(k, _)| f(k)).collect::<HashSet<_>>().len() > 1
            };
            let (show_solver, show_prior) = (several(|k| &k.1), several(|k| &k.2));
            let series: Vec<Series> = groups
                .into_iter()
                .enumerate()
                .map(|(color, ((human, solver, prior), mut pts))| {
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    let mut label = match human.as_str() {
                        "pedagogic" => "pedagogic (CIRL)".to_string(),
                        "literal" => "literal, time-indexed (IRL)".to_string(),
                        "irl" => "authors' IRL baseline".to_string(),
                        h => h.to_string(),
                    };
                    if show_solver {
                        label += &format!(", {solver}");
                    }
                    if show_prior {
                        label += &format!(", prior {prior}");
                    }
                    Series { label, points: pts, dashed: human != "pedagogic", color }
                })
                .collect();
            plot::lines(
                &out,
                &title,
                "β",
                "expected value",
                &series,
                Some(&labels),
                None,
                SeriesLabelPosition::LowerRight,
            )
        }
        Figure::Belief { game, objective, beta, out } => {
            let loaded = load(&game)?;
            let g = &loaded.game;
            let Some(truth) = g.objective_id(&objective) else {
                return Err(CliError::input(format!(
                    "unknown objective {objective:?}: expected one of {:?}",
                    g.objectives()
                )));
            };
            let mut series = Vec::new();
            let mut summary = Vec::new();
            for (m, kind) in ["pedagogic", "literal"].iter().enumerate() {
                let sol = run::tree(g, run::human(kind, &beta, None, 0.95)?)?;
                let ep = cirl::eval::most_likely_episode(g, &sol, &objective)?;
                let mut beliefs: Vec<Vec<(String, f64)>> = ep.steps.iter().map(|s| s.belief.clone()).collect();
                beliefs.push(ep.final_belief.clone());
                for (o, name) in g.objectives().iter().enumerate() {
                    let points = beliefs.iter().enumerate().map(|(t, b)| (t as f64, b[o].1)).collect();
                    series.push(Series { label: format!("{kind}: P({name})"), points, dashed: m == 1, color: o });
                }
                summary.push(format!("{kind}: final P({objective}) = {:.3}", ep.final_belief[truth.index()].1));
            }
            let turns = series.iter().map(|s| s.points.len()).max().unwrap_or(1);
            let labels: Vec<(f64, String)> = (0..turns).map(|t| (t as f64, format!("{t}"))).collect();
            plot::lines(
                &out,
                &format!("Belief along the most likely episode, she wants {objective} (β = {beta})"),
                "turn",
                "P(objective)",
                &series,
                Some(&labels),
                Some((0.0, 1.0)),
                SeriesLabelPosition::MiddleRight,
            )?;
            eprintln!("{}", summary.join("; "));
            Ok(())
        }
        Figure::Histogram { simulation, bins, out } => {
            let returns = read_returns(&simulation)?;
            plot::histogram(&out, "Returns of the simulated episodes", "discounted return", &returns, bins)
        }
    }
}
