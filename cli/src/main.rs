//! `cirl`: solve, simulate, sweep and plot finite CIRL games without writing Rust.
//!
//! Bad input exits with code 2 and a message; an internal failure exits with code 1.

use std::ffi::OsStr;
use std::fmt::Write as _;
use std::io::{IsTerminal, Write};
use std::process::ExitCode;
use std::time::Instant;

use cirl::eval::{estimate_observed, seeded};
use cirl::game::{TabularGame, Views};
use cirl::human::HumanModel;
use cirl::pomdp::{Names, Pomdp};
use cirl::robot::BeliefRobot;
use cirl::solver::{Observer, Progress};
use cirl::spec::file as format;
use cirl::spec::solve::{
    self as run, Beta, DEFAULT_BETA, DEFAULT_GAMMA_H, MemoRule, ModelKind, SelectionRule, SimulatedKind, Solved,
    SolverKind, SolverOptions, Summary,
};
use cirl_cli::plot;
use cirl_cli::spec::{self, CliError, Loaded};
use cirl_cli::sweep::{self, RowFormat};
use clap::builder::{EnumValueParser, PossibleValue, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

#[derive(Parser)]
#[command(name = "cirl", version, about = "Solve, simulate, sweep and plot finite CIRL games (Fisac et al., Pragmatic-Pedagogic Value Alignment).", long_about = None)]
enum Command {
    /// Validate a game and print its sizes.
    Check {
        /// A game file (JSON, docs/game-format.md) or a built-in: table1,
        /// chefworld:seed?recipes=soup,salad&horizon=4, chefworld:counts?recipes=0,2,1;1,0,2&cap=2,
        /// buttons?salience=0.01, off-switch?utilities=-1,0.5,1, redblue,
        /// wormy-apples?two_phase=true&discount=0.9, meal-choice?feedback_time=3, wardrobe.
        game: String,
    },
    /// Solve a game and print the value per objective.
    Solve {
        #[command(flatten)]
        game: GameArgs,
        #[command(flatten)]
        model: ModelArgs,
        /// The solver.
        #[arg(long, value_enum, default_value_t = SolverKind::Tree)]
        solver: SolverKind,
        #[command(flatten)]
        settings: SolverSettings,
        /// The robot assumes the game's own human, given as data: a game file's
        /// `human_policy` section, or the human of the code a built-in comes from (redblue,
        /// wormy-apples, meal-choice, wardrobe). It is the default for such a game when
        /// none of --human, --beta, --selection and --gamma-h is given.
        #[arg(long, conflicts_with_all = ["human", "beta", "gamma_h", "selection"])]
        given: bool,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// The pedagogic human's equilibria at the root (turn 0, the initial state, the prior),
    /// per robot action: each with its value, its information about θ and the starts that
    /// reach it.
    Equilibria {
        #[command(flatten)]
        game: GameArgs,
        /// β: a positive number or `rational`.
        #[arg(long, default_value = "5", value_parser = beta_arg)]
        beta: Beta,
        /// Seeded random starts.
        #[arg(long, default_value_t = 16)]
        random_starts: usize,
        /// The random starts' seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The most deterministic signalling conventions tried (none when there are more).
        #[arg(long, default_value_t = 256)]
        max_conventions: usize,
        /// Runs that agree within this reach the same equilibrium.
        #[arg(long, default_value_t = 1e-6)]
        tolerance: f64,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Solve every game of the suite (docs/suite.md) with the exact solver and a POMCP
    /// robot, for the game's own human (where it has one) and the literal and the
    /// pedagogic human at β = 5: value, time and nodes (three cells of wardrobe are left
    /// out, docs/suite.md says why).
    Suite {
        /// POMCP: simulations a search.
        #[arg(long, default_value_t = 2000)]
        simulations: u64,
        /// POMCP: the seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write the rows as JSON here.
        #[arg(long)]
        json: Option<String>,
        /// Draw the values as an SVG here.
        #[arg(long)]
        svg: Option<String>,
    },
    /// Closed-loop episodes of the exact robot for one human model against a simulated human.
    Simulate(Simulation),
    /// A grid over β, prior, human model and solver, in parallel; rows are written as they
    /// finish, each with the game's fingerprint and every setting that made it. A rerun
    /// skips the rows already written with the same settings, and refuses a file with rows
    /// of other settings unless --append.
    Sweep(Sweep),
    /// Write a game as a game file (--json) or as a Cassandra .pomdp (--pomdp).
    Export {
        #[command(flatten)]
        game: GameArgs,
        /// The robot's POMDP with the literal human of --beta (`literal`), or the
        /// coordinator POMDP (`coordinator`, rational human).
        #[arg(long, value_name = "MODEL", value_enum)]
        pomdp: Option<PomdpModel>,
        /// The game file (cirl-game/2).
        #[arg(long)]
        json: bool,
        /// The literal human's β for --pomdp literal.
        #[arg(long, default_value = "5", value_parser = beta_arg)]
        beta: Beta,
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
    /// Value against β, one line per human model (and solver, prior and any other setting
    /// that differs), from a sweep's CSV or JSON lines: Table 1 as a figure.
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
        #[arg(long, default_value = "5", value_parser = beta_arg)]
        beta: Beta,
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
    #[arg(long, value_parser = prior_arg)]
    prior: Option<Prior>,
    /// Override the horizon.
    #[arg(long)]
    horizon: Option<usize>,
}

#[derive(Args)]
struct ModelArgs {
    /// The human model: pedagogic, literal (time-indexed) or irl (the authors' IRL baseline).
    /// Default: the game's own human if it has one (see --given), else pedagogic.
    #[arg(long, value_enum)]
    human: Option<ModelKind>,
    /// β: a positive number or `rational` (default 5).
    #[arg(long, value_parser = beta_arg)]
    beta: Option<Beta>,
    /// The pedagogic equilibrium selection (default: payoff).
    #[arg(long, value_enum)]
    selection: Option<SelectionRule>,
    /// γ_H of the irl model (default 0.95).
    #[arg(long)]
    gamma_h: Option<f64>,
}

/// `cirl simulate`: the robot, the acting human and the episodes.
#[derive(Args)]
struct Simulation {
    #[command(flatten)]
    game: GameArgs,
    /// The human model the robot assumes (default pedagogic; see --given).
    #[arg(long, value_enum)]
    robot: Option<ModelKind>,
    /// The β the robot assumes (a positive number or `rational`; default: --beta).
    #[arg(long, value_parser = beta_arg)]
    robot_beta: Option<Beta>,
    /// The human who acts: literal, pedagogic (the exact equilibrium's human) or uniform
    /// (default pedagogic; see --given).
    #[arg(long, value_enum)]
    human: Option<SimulatedKind>,
    /// The acting human's β (a positive number or `rational`; default 5).
    #[arg(long, value_parser = beta_arg)]
    beta: Option<Beta>,
    /// The game's own human (a game file's `human_policy` section, or the human of the
    /// code a built-in comes from) acts, and the robot assumes her. It is the default for
    /// such a game when no robot, human, β or γ_H is named.
    #[arg(long, conflicts_with_all = ["robot", "robot_beta", "human", "beta", "gamma_h"])]
    given: bool,
    /// γ_H of the irl robot model (default 0.95).
    #[arg(long)]
    gamma_h: Option<f64>,
    /// Episodes (each draws the objective from the prior).
    #[arg(long, default_value_t = 1000)]
    episodes: usize,
    /// The seed of the episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Rows on stdout, JSON lines or CSV: episode, objective, return, probability, turns,
    /// and who played (robot, robot_beta, human, beta). The mean and standard error go to
    /// stderr.
    #[arg(long, value_enum, default_value_t = RowFormat::Jsonl)]
    format: RowFormat,
}

/// `cirl sweep`: the game, the grid and the output.
#[derive(Args)]
struct Sweep {
    #[command(flatten)]
    game: GameArgs,
    #[command(flatten)]
    grid: Grid,
    /// The output file (appended to: a rerun resumes).
    #[arg(long, short)]
    out: String,
    /// CSV or JSON lines.
    #[arg(long, value_enum, default_value_t = RowFormat::Csv)]
    format: RowFormat,
    /// Add this sweep's rows to a file that has rows of other settings (another game,
    /// β, solver option, …) instead of refusing it.
    #[arg(long)]
    append: bool,
    /// Skip the cells whose solver does not take their human model (pomcp with irl; the
    /// coordinator with another human than the pedagogic one at β rational), each with a
    /// row that records why (the `skipped` column), instead of refusing the sweep.
    #[arg(long)]
    skip_unsupported: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// A sweep's grid (solvers × human models × βs × priors) and the settings of its cells.
#[derive(Args)]
struct Grid {
    /// βs, comma-separated (positive numbers or `rational`).
    #[arg(long, value_delimiter = ',', default_value = "1,2.5,5,rational", value_parser = beta_arg)]
    betas: Vec<Beta>,
    /// Human models, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "literal,pedagogic", value_parser = listed::<ModelKind>())]
    humans: Vec<ModelKind>,
    /// Solvers, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "tree", value_parser = listed::<SolverKind>())]
    solvers: Vec<SolverKind>,
    /// Priors, `;`-separated, each comma-separated (default: the game's, or --prior's; not
    /// with --prior).
    #[arg(long, value_delimiter = ';', value_parser = prior_arg, conflicts_with = "prior")]
    priors: Vec<Prior>,
    /// γ_H of the irl model.
    #[arg(long, default_value_t = 0.95)]
    gamma_h: f64,
    /// The pedagogic cells' equilibrium selection (default: payoff).
    #[arg(long, value_enum)]
    selection: Option<SelectionRule>,
    #[command(flatten)]
    settings: SolverSettings,
}

/// The solvers' own settings (`cirl solve` picks the solver with --solver, `cirl sweep`
/// with --solvers).
#[derive(Args)]
struct SolverSettings {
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

impl SolverSettings {
    fn options(&self, solver: SolverKind, selection: Option<SelectionRule>) -> SolverOptions {
        let SolverSettings { resolution, points, simulations, seed, memo_belief } = *self;
        let (selection, memo_belief) = (selection.map(Into::into), memo_belief.into());
        SolverOptions { solver, resolution, points, simulations, seed, selection, memo_belief }
    }
}

/// The POMDP that `cirl export --pomdp` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PomdpModel {
    /// The robot's POMDP with the literal human of --beta.
    Literal,
    /// The coordinator POMDP (rational human).
    Coordinator,
}

/// A prior: one probability per objective.
#[derive(Debug, Clone, PartialEq)]
struct Prior(Vec<f64>);

/// `--prior` and each of `--priors`: comma-separated numbers.
fn prior_arg(text: &str) -> Result<Prior, String> {
    cirl::spec::game::floats(text, "prior").map(Prior).map_err(|e| e.to_string())
}

/// `--beta` and its kin: a positive number, or `rational`.
fn beta_arg(text: &str) -> Result<Beta, String> {
    let expected = || "expected a positive number or `rational`".to_string();
    match text.parse::<Beta>().map_err(|_| expected())? {
        Beta::Boltzmann(b) if b.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) => Err(expected()),
        beta => beta.rule().map(|_| beta).map_err(|e| e.to_string()),
    }
}

/// A [`ValueEnum`] in a comma-separated list, with the spaces around it ignored.
#[derive(Clone)]
struct Listed<T: ValueEnum + Clone + Send + Sync + 'static>(EnumValueParser<T>);

fn listed<T: ValueEnum + Clone + Send + Sync + 'static>() -> Listed<T> {
    Listed(EnumValueParser::new())
}

impl<T: ValueEnum + Clone + Send + Sync + 'static> TypedValueParser for Listed<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &clap::Command, arg: Option<&clap::Arg>, value: &OsStr) -> Result<T, clap::Error> {
        let trimmed = value.to_str().map_or(value, |s| OsStr::new(s.trim()));
        self.0.parse_ref(cmd, arg, trimmed)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        self.0.possible_values()
    }
}

fn main() -> ExitCode {
    // A panic is a bug of cirl: the user sees one line that says so, not Rust's panic text,
    // and the exit code of an internal failure.
    std::panic::set_hook(Box::new(|info| {
        let p = info.payload();
        let what = p.downcast_ref::<&str>().copied().or_else(|| p.downcast_ref::<String>().map(String::as_str));
        let what = what.unwrap_or("an unexpected failure");
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        let _ =
            writeln!(std::io::stderr(), "cirl: internal failure{at}: {what}; this is a bug of cirl, please report it");
    }));
    let command = Command::parse();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(command))) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) if e.closed => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            let _ = writeln!(std::io::stderr(), "cirl: {e}");
            ExitCode::from(e.code())
        }
        Err(_) => ExitCode::from(1),
    }
}

/// Writes `text` to stdout and flushes it; a reader that closed the pipe ends the run
/// cleanly ([`CliError::stdout`]).
fn emit(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).map_err(CliError::stdout)
}

impl GameArgs {
    /// The game of GAME with its --prior and --horizon.
    ///
    /// The game's own human follows a new horizon when her policy is stationary (it is
    /// rebuilt on the new game, its Q and V for the new horizon); one given per turn for
    /// another horizon is dropped.
    fn load(&self) -> Result<Loaded, CliError> {
        let mut loaded = spec::load(&self.game)?;
        loaded.game = if let Some(p) = &self.prior { loaded.game.with_prior(p.0.clone())? } else { loaded.game };
        if let Some(h) = self.horizon {
            loaded.game = loaded.game.with_horizon(Some(h))?;
            loaded.human = match loaded.human.take() {
                Some(own) if !own.depends_on_turn() => Some(own.given_on(&loaded.game)?),
                _ => None,
            };
        }
        Ok(loaded)
    }
}

/// The game's own human for a command: with `given`, hers or an error; else hers when
/// nothing about the human is `named` (a model, a β, a selection, a γ_H).
fn own_human(loaded: &Loaded, given: bool, named: bool) -> Result<Option<cirl::human::LiteralHuman>, CliError> {
    match (&loaded.human, given) {
        (Some(own), _) if given || !named => Ok(Some(own.clone())),
        (None, true) => Err(CliError::input(format!(
            "--given: {} has no human of its own (a built-in from Shah et al.'s code, or a game file's \
             human_policy section, docs/game-format.md), so it gives no human",
            loaded.name
        ))),
        _ => Ok(None),
    }
}

/// A progress bar on stderr, hidden when stderr is not a terminal or when quiet.
fn bar(quiet: bool, len: Option<u64>) -> ProgressBar {
    let b = len.map_or_else(ProgressBar::new_spinner, ProgressBar::new);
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

mod sweep_run;

fn dispatch(command: Command) -> Result<(), CliError> {
    match command {
        Command::Check { game } => check(&game),
        Command::Solve { game, model, solver, settings, given, json, quiet } => {
            let loaded = game.load()?;
            let named =
                model.human.is_some() || model.beta.is_some() || model.selection.is_some() || model.gamma_h.is_some();
            let (human, label) = match own_human(&loaded, given, named)? {
                Some(own) => (HumanModel::given(own), ("given".to_string(), None)),
                None => {
                    let (kind, beta) =
                        (model.human.unwrap_or(ModelKind::Pedagogic), model.beta.unwrap_or(DEFAULT_BETA));
                    let label = (kind.to_string(), Some(beta.to_string()));
                    (run::human(kind, &beta, model.gamma_h.unwrap_or(DEFAULT_GAMMA_H))?, label)
                }
            };
            let t = loaded.game.tables();
            let mut obs = BarObserver(bar(quiet, None));
            let start = Instant::now();
            let solved = run::solve_tables(t, human, &settings.options(solver, model.selection), &mut obs)?;
            let seconds = start.elapsed().as_secs_f64();
            obs.0.finish_and_clear();
            let search = match &solved {
                Solved::Pomcp(s) => Some((loaded.game.robot_action(t.initial_state(), s.robot_action)?, seconds)),
                _ => None,
            };
            print_summary(&loaded, &label, &solved.summary(&loaded.game, &solver.to_string()), search, json)
        }
        Command::Equilibria { game, beta, random_starts, seed, max_conventions, tolerance, json } => {
            let settings = cirl_cli::equilibria::Settings { random_starts, seed, max_conventions, tolerance };
            emit(&cirl_cli::equilibria::report(&game.load()?, &beta, settings, json)?)
        }
        Command::Suite { simulations, seed, json, svg } => {
            let rows = cirl_cli::suite::run(simulations, seed, |r| {
                eprintln!("{} {} {}: {:.4}", r.game, r.human, r.solver, r.value)
            })?;
            if let Some(path) = json {
                std::fs::write(&path, cirl_cli::suite::json(&rows)).map_err(|e| CliError::file(&path, e))?;
            }
            if let Some(path) = svg {
                cirl_cli::suite::svg(&rows, &path)?;
            }
            emit(&cirl_cli::suite::table(&rows))
        }
        Command::Simulate(simulation) => simulation.run(),
        Command::Sweep(sweep) => sweep.run(),
        Command::Export { game, pomdp, json, beta, out } => {
            let loaded = game.load()?;
            let (t, names) = (loaded.game.tables(), || Names::of(&loaded.game));
            let text = match (pomdp, json) {
                (Some(_), true) | (None, false) => {
                    return Err(CliError::input("give exactly one of --pomdp MODEL and --json"));
                }
                (None, true) => format::write(&loaded.game, loaded.human.as_ref())? + "\n",
                (Some(PomdpModel::Literal), false) => {
                    Pomdp::literal(t, beta.rule()?.as_ref(), &names())?.to_cassandra()?
                }
                (Some(PomdpModel::Coordinator), false) => Pomdp::coordinator(t, &names())?.to_cassandra()?,
            };
            match out {
                Some(path) => std::fs::write(&path, text).map_err(|e| CliError::file(&path, e)),
                None => emit(&text),
            }
        }
        Command::Plot { figure: Figure::ValueVsBeta { sweep, out, title } } => {
            plot::value_vs_beta(&sweep, &out, &title)
        }
        Command::Plot { figure: Figure::Belief { game, objective, beta, out } } => {
            eprintln!("{}", plot::belief(&game.load()?.game, &objective, &beta, &out)?);
            Ok(())
        }
        Command::Plot { figure: Figure::Histogram { simulation, bins, out } } => {
            let (returns, who) = plot::returns(&simulation)?;
            let title = match who {
                Some(w) => format!("Returns: a robot that assumes {w}"),
                None => "Returns of the simulated episodes".to_string(),
            };
            plot::histogram(&out, &title, "discounted return", &returns, bins)
        }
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
    let mut o = String::new();
    let _ = writeln!(o, "{}: valid", loaded.name);
    let _ = writeln!(o, "  states declared     {}", loaded.declared_states);
    let _ = writeln!(o, "  reachable states    {} ({terminal} terminal)", t.num_states());
    let _ = writeln!(o, "  human actions       {nh} (over all states)");
    let _ = writeln!(o, "  robot actions       {nr} (over all states)");
    let _ = writeln!(o, "  action pairs        {pairs}");
    let _ = writeln!(o, "  objectives          {} ({})", t.num_objectives(), loaded.game.objectives().join(", "));
    let horizon = t.horizon().map_or("none".to_string(), |h| h.to_string());
    let _ = writeln!(o, "  discount            {}, horizon {horizon}", t.discount());
    if let Some(own) = &loaded.human {
        let per = if own.depends_on_turn() { "per turn" } else { "stationary" };
        let _ = writeln!(o, "  own human           given as data ({per}): the default of solve and simulate");
    }
    emit(&o)
}

/// Prints the summary `s` of a solve, as a table or as JSON; `search` is what a POMCP
/// search adds to it: the robot's first action, by name, and the search's wall-clock time
/// in seconds.
/// `human` is the human's name and her β (none for a given human).
fn print_summary(
    loaded: &Loaded,
    (human, beta): &(String, Option<String>),
    s: &Summary,
    search: Option<(&String, f64)>,
    json: bool,
) -> Result<(), CliError> {
    if json {
        let mut v = serde_json::json!({
            "game": loaded.name,
            "solver": s.solver,
            "human": human,
            "beta": beta,
            "values": sweep::values_json(&s.values),
            "expected": s.expected,
            "std_error": s.std_error,
            "termination": s.termination,
            "converged": s.converged,
        });
        if let Some((action, seconds)) = search {
            v["robot_action"] = action.as_str().into();
            v["search_seconds"] = seconds.into();
        }
        return emit(&format!("{v}\n"));
    }
    let mut o = String::new();
    let beta = beta.as_ref().map_or_else(String::new, |b| format!(", β = {b}"));
    let _ = writeln!(o, "{} — solver {}, {human} human{beta}", loaded.name, s.solver);
    let width = s.values.iter().map(|(k, _)| k.chars().count()).max().unwrap_or(8).max(9);
    let _ = writeln!(o, "  {:<width$}  value", "objective");
    for (k, v) in &s.values {
        let _ = writeln!(o, "  {k:<width$}  {v:.4}");
    }
    let se = s.std_error.map_or_else(String::new, |se| format!(" ± {se:.4}"));
    let _ = writeln!(o, "  {:<width$}  {:.4}{se}", "expected", s.expected);
    if let Some((action, seconds)) = search {
        let took = if seconds < 1.0 { format!("{:.2} ms", seconds * 1e3) } else { format!("{seconds:.2} s") };
        let _ = writeln!(o, "  robot's first action: {action} (searched in {took})");
    }
    let _ = writeln!(o, "  ({})", s.termination);
    emit(&o)
}

impl Simulation {
    fn run(&self) -> Result<(), CliError> {
        let Simulation { ref game, robot, robot_beta, human, beta, given, gamma_h, episodes, seed, format } = *self;
        let loaded = game.load()?;
        let game = &loaded.game;
        let named = robot.is_some() || robot_beta.is_some() || human.is_some() || beta.is_some() || gamma_h.is_some();
        let (human, beta) = (human.unwrap_or(SimulatedKind::Pedagogic), beta.unwrap_or(DEFAULT_BETA));
        // The robot's solution, the acting human and who they are, for the rows.
        let (sol, equilibrium, own, who) = match own_human(&loaded, given, named)? {
            Some(own) => {
                let sol = run::tree(game, HumanModel::given(own.clone()))?;
                (sol, None, Some(own), ["given", "", "given", ""].map(String::from))
            }
            None => {
                let (robot, robot_beta) = (robot.unwrap_or(ModelKind::Pedagogic), robot_beta.unwrap_or(beta));
                let gamma_h = gamma_h.unwrap_or(DEFAULT_GAMMA_H);
                let sol = run::tree(game, run::human(robot, &robot_beta, gamma_h)?)?;
                let pedagogic = || run::tree(game, run::human(ModelKind::Pedagogic, &beta, gamma_h)?);
                let equilibrium = (human == SimulatedKind::Pedagogic).then(pedagogic).transpose()?;
                let who = [robot.to_string(), robot_beta.to_string(), human.to_string(), beta.to_string()];
                (sol, equilibrium, None, who)
            }
        };
        let mut h = match own {
            Some(own) => run::Simulated::Literal(cirl::eval::humans::Literal::new(own)),
            None => run::simulated(game, human, &beta, equilibrium.as_ref())?,
        };
        // Rows go to stdout as episodes end; the first write error stops the output and is
        // reported once the episodes are done.
        let mut stdout = std::io::stdout().lock();
        let mut written = Ok(());
        let mut write = |line: Result<Vec<u8>, CliError>| {
            if written.is_ok() {
                written = line.and_then(|l| stdout.write_all(&l).map_err(CliError::stdout));
            }
        };
        if format == RowFormat::Csv {
            let columns =
                ["episode", "objective", "return", "probability", "turns", "robot", "robot_beta", "human", "beta"];
            write(sweep::csv_record(columns));
        }
        // Each row says who played: the model the robot assumes and the human it faced (a
        // given human has no β: an empty CSV field, a JSON null).
        let known = |b: &String| (!b.is_empty()).then(|| b.clone());
        let mut row = |i: usize, ep: &cirl::game::Episode<TabularGame>| {
            let (g, turns) = (ep.discounted_return, ep.steps.len());
            write(match format {
                RowFormat::Csv => {
                    let p = ep.probability.map_or_else(String::new, sweep::number);
                    let fields = [i.to_string(), ep.objective.clone(), sweep::number(g), p, turns.to_string()];
                    sweep::csv_record(fields.iter().chain(&who))
                }
                RowFormat::Jsonl => {
                    let row = serde_json::json!({"episode": i, "objective": ep.objective, "return": g,
                        "probability": ep.probability, "turns": turns, "robot": who[0], "robot_beta": known(&who[1]),
                        "human": who[2], "beta": known(&who[3])});
                    Ok(format!("{row}\n").into_bytes())
                }
            });
        };
        let mut belief_robot = BeliefRobot::new(&sol);
        let e = estimate_observed(game, &mut belief_robot, h.as_dyn(), episodes, None, &mut seeded(seed), &mut row)?;
        written?;
        stdout.flush().map_err(CliError::stdout)?;
        let (mean, se) = (e.mean, e.std_error.unwrap_or(f64::NAN));
        let beta = |b: &str| if b.is_empty() { String::new() } else { format!(" β = {b}") };
        let (robot, human) = (format!("{}{}", who[0], beta(&who[1])), format!("{}{}", who[2], beta(&who[3])));
        eprintln!(
            "mean return {mean:.4} ± {se:.4} (standard error, {episodes} episodes; robot assumes {robot}, human {human})"
        );
        Ok(())
    }
}
