//! GAME arguments: a game file, or a built-in domain written
//! `NAME[?key=value&key=value…]` (`docs/game-format.md`), read into `cirl::spec`'s typed
//! specs; and the tool's error, with its exit code.

use std::fmt;

use cirl::game::{CompiledGame, TabularGame};
use cirl::spec::{BuiltIn, Setting, SpecError};

/// What went wrong, and whose fault it is: the input's (exit code 2) or the program's (1);
/// or nothing went wrong but the reader of stdout went away (exit code 0, no message).
#[derive(Debug, Clone, PartialEq)]
pub struct CliError {
    /// Bad input: a file, a flag, a value.
    pub input: bool,
    /// The message.
    pub message: String,
    /// Stdout was closed by its reader (`cirl export … | head -1`): the run stops, and
    /// ends cleanly.
    pub closed: bool,
}

impl CliError {
    /// An input error.
    pub fn input(message: impl fmt::Display) -> Self {
        Self { input: true, message: message.to_string(), closed: false }
    }

    /// An internal failure.
    pub fn internal(message: impl fmt::Display) -> Self {
        Self { input: false, message: message.to_string(), closed: false }
    }

    /// A failed write to stdout: a closed pipe ends the run cleanly, any other error is an
    /// internal failure.
    pub fn stdout(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            Self { input: false, message: String::new(), closed: true }
        } else {
            Self::internal(format!("writing to stdout: {e}"))
        }
    }

    /// An input error about the file `path`.
    pub fn file(path: &str, e: impl fmt::Display) -> Self {
        Self::input(format!("{path}: {e}"))
    }

    /// The exit code: 2 for bad input, 1 for an internal failure, 0 for a closed stdout.
    pub fn code(&self) -> u8 {
        match (self.closed, self.input) {
            (true, _) => 0,
            (false, true) => 2,
            (false, false) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

impl From<cirl::Error> for CliError {
    /// Errors about what was asked (parameters, sets, distributions, budgets, unsupported
    /// combinations, labels) are input errors; the others (a value that overflowed, a
    /// fixed point that did not converge under strict options) are failures.
    fn from(e: cirl::Error) -> Self {
        use cirl::Error as E;
        let input = !matches!(e, E::NonFinite { .. } | E::NotConverged { .. });
        Self { input, message: in_the_tools_words(&e).unwrap_or_else(|| e.to_string()), closed: false }
    }
}

/// The library's messages that name its Rust API (a type to use instead, a setting that
/// raises a budget), in the tool's words: its flags and docs/limits.md.
fn in_the_tools_words(e: &cirl::Error) -> Option<String> {
    use cirl::Error as E;
    Some(match e {
        E::BudgetExceeded { what, needed, limit, setting } => {
            let how = match *setting {
                _ if what.starts_with("POMCP simulations") => "the work budget of docs/limits.md: lower --simulations",
                "Limits::with_work" => "the work budget of docs/limits.md, which the cirl tool does not raise",
                "Limits::with_memory" => "the memory budget of docs/limits.md, which the cirl tool does not raise",
                _ => "a budget of docs/limits.md, which the cirl tool does not raise",
            };
            format!("{what}: {needed:e} needed, limit {limit} (past {how})")
        }
        E::Unsupported { what, .. } if what.starts_with("the coordinator POMDP with") => {
            "--solver coordinator takes the pedagogic human at --beta rational only (the coordinator's human is \
             rational); use --solver plans for other human models"
                .to_string()
        }
        E::Unsupported { what, .. } if what.starts_with("POMCP with the team-optimal literal model") => {
            "--solver pomcp does not take the irl human model (its rollout and prior read the literal table's Q as \
             the game's value); use --solver tree or plans for it"
                .to_string()
        }
        E::InvalidParameter { name, value, expected } => {
            let (flag, expected) = match *name {
                "beta" => ("--beta", "a positive number or `rational`"),
                "budget" => ("--simulations", *expected),
                "literal discount" => ("--gamma-h", *expected),
                "resolution" => ("--resolution", *expected),
                "points" => ("--points", *expected),
                _ => return None,
            };
            format!("{flag} {value} is out of range: expected {expected}")
        }
        _ => return None,
    })
}

/// Why a solver does not take a human model, in words that name neither a flag of
/// `cirl solve` nor a Rust type: what a sweep says about a cell. `None` for an error that is
/// not an unsupported combination.
pub fn unsupported(e: &SpecError) -> Option<String> {
    let SpecError::Cirl(cirl::Error::Unsupported { what, reason }) = e else { return None };
    Some(if what.starts_with("the coordinator POMDP with") {
        "the coordinator solver takes only the pedagogic human at β = rational (the coordinator's human is \
         rational); plans takes the others"
            .to_string()
    } else if what.starts_with("POMCP with the team-optimal literal model") {
        "the pomcp solver does not take the irl human model (its rollout and prior read the literal table's Q as \
         the game's value); tree and plans take it"
            .to_string()
    } else {
        format!("{what}: {reason}")
    })
}

impl From<SpecError> for CliError {
    /// The library's errors as above; a setting given to a solver that does not read it in
    /// the tool's flags; the other spec errors (a game file, a name, a key, a value) are
    /// input errors, and a missing equilibrium an internal one.
    fn from(e: SpecError) -> Self {
        match e {
            SpecError::Cirl(e) => e.into(),
            SpecError::NotApplicable { setting, solver } => CliError::input(match setting {
                Setting::MemoBelief => format!("--memo-belief applies to --solver tree only, not {solver}"),
                Setting::Selection => format!("--selection applies to --solver tree and grid only, not {solver}"),
            }),
            e => Self { input: e.is_input(), message: e.to_string(), closed: false },
        }
    }
}

/// A game ready to solve: its tabular form, compiled, and how it was named.
pub struct Loaded {
    /// The GAME argument as given.
    pub name: String,
    /// The compiled tabular game.
    pub game: CompiledGame<TabularGame>,
    /// States declared (a file's states; a built-in's compiled states), before unreachable
    /// states were dropped.
    pub declared_states: usize,
    /// The game's own human: a file's `human_policy` section, or the human of the code a
    /// built-in comes from ([`BuiltIn::compile_with_human`]); the human of `cirl solve` and
    /// `cirl simulate` when no human is named, or with `--given`.
    pub human: Option<cirl::human::LiteralHuman>,
}

/// The built-ins and their keys, for `--help` and errors.
pub const BUILTINS: &str = "table1 | chefworld:seed?recipes=soup,salad&horizon=4&prior=0.5,0.5&discount=1 | \
chefworld:counts?recipes=0,2,1;1,0,2&cap=2&horizon=2&prior=…&discount=1 | buttons?salience=0.01 | \
off-switch?utilities=-1,0.5,1&prior=… | redblue | wormy-apples?two_phase=false&discount=0.99 | \
meal-choice?feedback_time=3 | wardrobe";

/// The built-in a GAME argument names, with its keys set: `None` if it names no built-in
/// (it is then a game file).
///
/// # Errors
/// An input error for a malformed query, an unknown built-in or key, or a bad value.
pub fn builtin(spec: &str) -> Result<Option<BuiltIn>, CliError> {
    let (head, query) = spec.split_once('?').unwrap_or((spec, ""));
    let keys: Vec<(&str, &str)> = match query {
        "" => Vec::new(),
        _ => query
            .split('&')
            .map(|kv| kv.split_once('=').ok_or_else(|| CliError::input(format!("expected key=value, found {kv:?}"))))
            .collect::<Result<_, _>>()?,
    };
    let Ok(mut game) = BuiltIn::named(head) else {
        if !query.is_empty() || head.contains(':') && !std::path::Path::new(head).exists() {
            return Err(CliError::input(format!(
                "unknown built-in game {head:?}: expected a file or one of {BUILTINS}"
            )));
        }
        return Ok(None);
    };
    let mut seen = std::collections::HashSet::with_capacity(keys.len());
    for (k, _) in &keys {
        game.check_key(head, k)?;
        if !seen.insert(*k) {
            return Err(CliError::input(format!("{k:?} is given twice in {spec:?}: give each setting once")));
        }
    }
    for (k, v) in &keys {
        game.set_text(k, v)?;
    }
    Ok(Some(game))
}

/// Loads a GAME argument: a built-in if it names one, else a game file.
///
/// # Errors
/// An input error for an unknown built-in or key, a bad value, or a bad file.
pub fn load(spec: &str) -> Result<Loaded, CliError> {
    let name = spec.to_string();
    Ok(match builtin(spec)? {
        Some(b) => {
            let (game, human) = b.compile_with_human()?;
            Loaded { name, declared_states: game.tables().num_states(), game, human }
        }
        None => {
            let file = cirl::spec::file::read(spec).map_err(SpecError::File)?;
            Loaded { name, game: file.game, declared_states: file.declared_states, human: file.human }
        }
    })
}
