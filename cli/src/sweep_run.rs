//! `cirl sweep`: the grid's cells, checked before any work, and the run that solves the
//! pending ones in parallel and appends their rows (a module of the binary; the rows' keys
//! and format are the library's `cirl_cli::sweep`).

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::sync::Mutex;

use cirl::game::{CompiledGame, Tables, TabularGame, Views};
use cirl::human::HumanModel;
use cirl::spec::solve::{self as run, Beta, MemoRule, ModelKind, SelectionRule, SolverKind, SolverOptions};
use cirl_cli::spec::{self, CliError, Loaded};
use cirl_cli::sweep::{self, RowFormat, Spec};
use rayon::prelude::*;

use super::{Grid, Sweep, bar};

/// One cell of a sweep: its game (with the cell's prior), human model and solver options,
/// and the spec its row records.
struct Cell {
    game: CompiledGame<TabularGame>,
    human: HumanModel,
    options: SolverOptions,
    spec: Spec,
}

/// A cell of a sweep that is not solved: its spec and why.
struct Skipped {
    spec: Spec,
    reason: String,
}

/// A cell's coordinates, for messages.
fn describe(spec: &Spec) -> String {
    let get = |k: &str| spec.get(k).unwrap_or("unset").to_string();
    format!("solver {}, human {}, β {}, prior {}", get("solver"), get("human"), get("beta"), get("prior"))
}

impl Grid {
    /// Every cell in order (solver, human model, β, prior), each once, and the cells that
    /// `skip_unsupported` leaves out. Every cell's model and solver are checked before any
    /// work: a cell whose solver does not take its human model is refused with its
    /// coordinates, or skipped with the reason when `skip_unsupported`.
    fn cells(&self, loaded: &Loaded, skip_unsupported: bool) -> Result<(Vec<Cell>, Vec<Skipped>), CliError> {
        let fingerprint = sweep::hex(sweep::fingerprint(&loaded.game)?);
        let games: Vec<CompiledGame<TabularGame>> = if self.priors.is_empty() {
            vec![loaded.game.clone()]
        } else {
            self.priors.iter().map(|p| loaded.game.with_prior(p.0.clone())).collect::<Result<_, _>>()?
        };
        let mut seen = HashSet::new();
        let (mut cells, mut skipped) = (Vec::new(), Vec::new());
        for &solver in &self.solvers {
            // The memo rule reaches only the tree solver.
            let memo_belief = if solver == SolverKind::Tree { self.settings.memo_belief } else { MemoRule::First };
            for &human in &self.humans {
                let selection = self.selection(solver, human);
                let options =
                    SolverOptions { memo_belief: memo_belief.into(), ..self.settings.options(solver, selection) };
                for beta in &self.betas {
                    for game in &games {
                        let model = run::human(human, beta, self.gamma_h)?;
                        let spec = self.spec(&fingerprint, solver, human, beta, game.tables());
                        if !seen.insert(spec.clone()) {
                            continue;
                        }
                        match run::check(&model, &options) {
                            Ok(()) => {
                                cells.push(Cell { game: game.clone(), human: model, options: options.clone(), spec })
                            }
                            Err(e) => match spec::unsupported(&e) {
                                Some(reason) if skip_unsupported => skipped.push(Skipped { spec, reason }),
                                Some(reason) => {
                                    return Err(CliError::input(format!(
                                        "the cell ({}) is not supported: {reason}; leave it out of the grid, or add \
                                         --skip-unsupported to skip such cells with a row that records why",
                                        describe(&spec)
                                    )));
                                }
                                None => {
                                    let (cell, e) = (describe(&spec), CliError::from(e));
                                    return Err(CliError { message: format!("the cell ({cell}): {e}"), ..e });
                                }
                            },
                        }
                    }
                }
            }
        }
        Ok((cells, skipped))
    }

    /// The selection of the pedagogic cells whose solver computes an equilibrium (tree and
    /// grid), or none for the others.
    fn selection(&self, solver: SolverKind, human: ModelKind) -> Option<SelectionRule> {
        let equilibrium = matches!(solver, SolverKind::Tree | SolverKind::Grid);
        (human == ModelKind::Pedagogic && equilibrium).then(|| self.selection.unwrap_or(SelectionRule::Payoff))
    }

    /// A cell's spec: the game's fingerprint, the cell's coordinates, the horizon, and the
    /// settings its solver and human model read.
    fn spec(&self, fingerprint: &str, solver: SolverKind, human: ModelKind, beta: &Beta, t: &Tables) -> Spec {
        let s = &self.settings;
        let reads = |solvers: &[SolverKind]| solvers.contains(&solver);
        let or_default = |x: Option<usize>| x.map_or_else(|| "default".to_string(), |k| k.to_string());
        let recorded = [
            ("game", Some(fingerprint.to_string())),
            ("solver", Some(solver.to_string())),
            ("human", Some(human.to_string())),
            ("beta", Some(beta.to_string())),
            ("prior", Some(t.prior().as_slice().iter().map(f64::to_string).collect::<Vec<_>>().join(" "))),
            ("horizon", Some(t.horizon().map_or_else(|| "none".to_string(), |h| h.to_string()))),
            ("selection", self.selection(solver, human).map(|x| x.to_string())),
            ("gamma_h", (human == ModelKind::Irl).then(|| self.gamma_h.to_string())),
            ("memo_belief", reads(&[SolverKind::Tree]).then(|| s.memo_belief.to_string())),
            ("resolution", reads(&[SolverKind::Pbvi, SolverKind::Grid]).then(|| or_default(s.resolution))),
            ("points", reads(&[SolverKind::Pbvi]).then(|| or_default(s.points))),
            ("simulations", reads(&[SolverKind::Pomcp]).then(|| s.simulations.to_string())),
            ("seed", reads(&[SolverKind::Pomcp]).then(|| s.seed.to_string())),
        ];
        debug_assert!(recorded.iter().zip(&sweep::KEYS).all(|((name, _), key)| *name == key.name));
        Spec(recorded.map(|(_, value)| value))
    }
}

/// Opens a sweep's output and reads its complete rows' text: a trailing line without its
/// newline is a row cut short by an interrupted run, which [`Sweep::run`] removes once
/// the file is accepted.
fn open_output(path: &str) -> std::io::Result<(File, String, usize)> {
    let mut file = OpenOptions::new().create(true).read(true).append(true).open(path)?;
    let mut text = String::new();
    file.read_to_string(&mut text)?;
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let whole = text.len();
    text.truncate(complete);
    Ok((file, text, whole))
}

impl Sweep {
    pub(crate) fn run(&self) -> Result<(), CliError> {
        let Sweep { ref game, ref grid, ref out, format, append, skip_unsupported, quiet } = *self;
        let loaded = game.load()?;
        let (cells, skipped) = grid.cells(&loaded, skip_unsupported)?;
        let objectives = loaded.game.objectives().to_vec();
        let io = |e: std::io::Error| CliError::file(out, e);
        let (mut file, text, whole) = open_output(out).map_err(io)?;
        let rows = if text.is_empty() { Vec::new() } else { sweep::resumable(out, &text, format, &objectives)? };
        let specs: Vec<Spec> =
            cells.iter().map(|c| c.spec.clone()).chain(skipped.iter().map(|k| k.spec.clone())).collect();
        let todo = sweep::pending(out, &rows, &specs, append)?;
        let (todo, skip_todo) = todo.split_at(cells.len());
        if text.len() < whole {
            file.set_len(text.len() as u64).map_err(io)?;
            file.seek(SeekFrom::End(0)).map_err(io)?;
        }
        if text.is_empty() && format == RowFormat::Csv {
            file.write_all(&sweep::csv_record(sweep::header(&objectives))?).map_err(io)?;
        }
        // The skipped cells' rows first, at once: each records why its cell has no value.
        for k in skipped.iter().zip(skip_todo).filter(|(_, t)| **t).map(|(k, _)| k) {
            file.write_all(&sweep::line(&k.spec, Err(&k.reason), objectives.len(), format)?).map_err(io)?;
            if !quiet {
                eprintln!("{out}: skipped the cell ({}): {}", describe(&k.spec), k.reason);
            }
        }
        let pending: Vec<&Cell> = cells.iter().zip(todo).filter(|(_, t)| **t).map(|(c, _)| c).collect();
        let there = cells.len() - pending.len();
        let progress = bar(quiet, Some(pending.len() as u64));
        progress.set_message("cells");
        let file = Mutex::new(file);
        let results: Vec<Result<(), CliError>> = pending
            .par_iter()
            .map(|cell| {
                let s = run::solve(&cell.game, cell.human.clone(), &cell.options, &mut ())?;
                let line = sweep::line(&cell.spec, Ok(&s), objectives.len(), format)?;
                // One write per row, under the lock: an interrupted run leaves whole rows and at
                // most one cut-short last line, which the next run removes.
                let mut f = file.lock().map_err(|_| CliError::internal("the output lock was poisoned"))?;
                f.write_all(&line).and_then(|()| f.flush()).map_err(io)?;
                progress.inc(1);
                Ok(())
            })
            .collect();
        progress.finish_and_clear();
        results.into_iter().collect::<Result<Vec<()>, _>>()?;
        if !quiet {
            let skips = if skipped.is_empty() { String::new() } else { format!(", {} cells skipped", skipped.len()) };
            eprintln!("{out}: {} rows written, {there} already there{skips}", pending.len());
        }
        Ok(())
    }
}
