//! GAME arguments: a game file, or a built-in domain written
//! `NAME[?key=value&key=value…]` (`docs/game-format.md`).

use std::fmt;

use cirl::domains::{Buttons, ChefWorld, CountChefWorld, Recipe};
use cirl::game::{CirlGame, CompiledGame, Label, TabularGame};

use crate::format;

/// What went wrong, and whose fault it is: the input's (exit code 2) or the program's (1).
#[derive(Debug, Clone, PartialEq)]
pub struct CliError {
    /// Bad input: a file, a flag, a value.
    pub input: bool,
    /// The message.
    pub message: String,
    /// The typed error it came from, if it came from the library or the game file loader
    /// (the Python bindings raise the matching exception from it).
    pub cause: Option<Box<Cause>>,
}

/// The typed error behind a [`CliError`].
#[derive(Debug, Clone, PartialEq)]
pub enum Cause {
    /// The library's.
    Cirl(cirl::Error),
    /// The game file loader's.
    File(format::FileError),
}

impl CliError {
    /// An input error.
    pub fn input(message: impl Into<String>) -> Self {
        Self { input: true, message: message.into(), cause: None }
    }

    /// An internal failure.
    pub fn internal(message: impl Into<String>) -> Self {
        Self { input: false, message: message.into(), cause: None }
    }

    /// The exit code: 2 for bad input, 1 for an internal failure.
    pub fn code(&self) -> u8 {
        if self.input { 2 } else { 1 }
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
        Self { input, message: e.to_string(), cause: Some(Box::new(Cause::Cirl(e))) }
    }
}

impl From<format::FileError> for CliError {
    fn from(e: format::FileError) -> Self {
        Self { input: true, message: e.to_string(), cause: Some(Box::new(Cause::File(e))) }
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
}

/// The built-ins and their keys, for `--help` and errors.
pub const BUILTINS: &str = "table1 | chefworld:seed?recipes=soup,salad&horizon=4&prior=0.5,0.5&discount=1 | \
chefworld:counts?recipes=0,2,1;1,0,2&cap=2&horizon=2&prior=…&discount=1 | buttons?salience=0.01";

/// Loads a GAME argument: a built-in if it names one, else a game file.
///
/// # Errors
/// An input error for an unknown built-in or key, a bad value, or a bad file.
pub fn load(spec: &str) -> Result<Loaded, CliError> {
    let (head, query) = spec.split_once('?').unwrap_or((spec, ""));
    let keys = parse_query(query)?;
    let get = |k: &str| keys.iter().find(|(key, _)| key == k).map(|(_, v)| v.as_str());
    let allow = |allowed: &[&str]| -> Result<(), CliError> {
        match keys.iter().find(|(k, _)| !allowed.contains(&k.as_str())) {
            Some((k, _)) => Err(CliError::input(format!("{head}: unknown key {k:?} (keys: {})", allowed.join(", ")))),
            None => Ok(()),
        }
    };
    let game = match head {
        "table1" => {
            allow(&["prior"])?;
            let mut w = CountChefWorld::table1();
            if let Some(p) = get("prior") {
                w = w.with_prior(floats(p, "prior")?)?;
            }
            tabular(&CompiledGame::new(&w)?, count_label)?
        }
        "chefworld:seed" | "chefworld" => {
            allow(&["recipes", "horizon", "prior", "discount"])?;
            let mut w = match get("recipes") {
                Some(r) => ChefWorld::new(r.split(',').map(|x| Recipe::parse(x.trim())).collect::<Result<_, _>>()?)?,
                None => ChefWorld::paper(),
            };
            if let Some(h) = get("horizon") {
                w = w.with_horizon(integer(h, "horizon")?)?;
            }
            if let Some(d) = get("discount") {
                w = w.with_discount(float(d, "discount")?)?;
            }
            if let Some(p) = get("prior") {
                w = w.with_prior(floats(p, "prior")?)?;
            }
            tabular(&CompiledGame::new(&w)?, chef_label)?
        }
        "chefworld:counts" => {
            allow(&["recipes", "cap", "horizon", "prior", "discount"])?;
            let recipes: Vec<Vec<u8>> = match get("recipes") {
                Some(r) => r
                    .split(';')
                    .map(|v| v.split(',').map(|x| byte(x, "recipe count")).collect())
                    .collect::<Result<_, _>>()?,
                None => CountChefWorld::table1().recipes().to_vec(),
            };
            let n = recipes.first().map_or(0, Vec::len);
            let cap = get("cap").map(|c| byte(c, "cap")).transpose()?.unwrap_or(2);
            let horizon = get("horizon").map(|h| integer(h, "horizon")).transpose()?.unwrap_or(2);
            let mut w = CountChefWorld::new(n, cap, recipes, horizon)?;
            if let Some(d) = get("discount") {
                w = w.with_discount(float(d, "discount")?, Some(horizon))?;
            }
            if let Some(p) = get("prior") {
                w = w.with_prior(floats(p, "prior")?)?;
            }
            tabular(&CompiledGame::new(&w)?, count_label)?
        }
        "buttons" => {
            allow(&["salience"])?;
            let salience = get("salience").map(|s| float(s, "salience")).transpose()?.unwrap_or(0.0);
            tabular(&CompiledGame::new(&Buttons::new(salience)?)?, |l: Label<'_, Buttons>| match l {
                Label::State(_, s) => format!("{s:?}").to_lowercase(),
                Label::Human(_, _, a) | Label::Robot(_, _, a) => a.to_string().to_lowercase(),
                Label::Objective(_, o) => format!("wants {o:?}").to_lowercase(),
            })?
        }
        _ if !query.is_empty() || head.contains(':') && !std::path::Path::new(head).exists() => {
            return Err(CliError::input(format!(
                "unknown built-in game {head:?}: expected a file or one of {BUILTINS}"
            )));
        }
        _ => {
            let file = format::read(spec)?;
            return Ok(Loaded { name: spec.to_string(), game: file.game, declared_states: file.declared_states });
        }
    };
    let declared_states = game.tables().num_states();
    Ok(Loaded { name: spec.to_string(), game, declared_states })
}

fn tabular<G: CirlGame>(
    game: &CompiledGame<G>,
    label: impl Fn(Label<'_, G>) -> String,
) -> Result<CompiledGame<TabularGame>, CliError> {
    Ok(CompiledGame::new(&TabularGame::from_compiled(game, label)?)?)
}

fn count_label(l: Label<'_, CountChefWorld>) -> String {
    match l {
        Label::State(_, s) => s.to_string(),
        Label::Human(_, _, a) | Label::Robot(_, _, a) => a.to_string(),
        Label::Objective(_, o) => CountChefWorld::recipe_name(o),
    }
}

fn chef_label(l: Label<'_, ChefWorld>) -> String {
    match l {
        Label::State(_, s) => s.to_string(),
        Label::Human(_, _, a) => format!("{a:?}").to_lowercase(),
        Label::Robot(_, _, a) => format!("{a:?}").to_lowercase(),
        Label::Objective(_, o) => o.name().to_string(),
    }
}

fn parse_query(query: &str) -> Result<Vec<(String, String)>, CliError> {
    if query.is_empty() {
        return Ok(Vec::new());
    }
    query
        .split('&')
        .map(|kv| {
            kv.split_once('=')
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .ok_or_else(|| CliError::input(format!("expected key=value, found {kv:?}")))
        })
        .collect()
}

/// A number from text.
///
/// # Errors
/// An input error naming `what` unless it is a finite number.
pub fn float(text: &str, what: &str) -> Result<f64, CliError> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(CliError::input(format!("invalid {what} {text:?}: expected a finite number"))),
    }
}

/// A comma-separated list of numbers.
///
/// # Errors
/// As [`float`].
pub fn floats(text: &str, what: &str) -> Result<Vec<f64>, CliError> {
    text.split(',').map(|x| float(x, what)).collect()
}

/// A count from 0 to 255 (the count encoding's cells).
fn byte(text: &str, what: &str) -> Result<u8, CliError> {
    text.trim()
        .parse::<u8>()
        .map_err(|_| CliError::input(format!("invalid {what} {text:?}: expected an integer from 0 to 255")))
}

fn integer(text: &str, what: &str) -> Result<usize, CliError> {
    text.trim()
        .parse::<usize>()
        .map_err(|_| CliError::input(format!("invalid {what} {text:?}: expected an integer ≥ 0")))
}
