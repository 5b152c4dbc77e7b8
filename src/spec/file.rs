//! The game file format `cirl-game/2` (JSON; `docs/game-format.md`,
//! `docs/game-format.schema.json`): loading with errors that name the file, the JSON path
//! and the line, and writing any tabular game.
//!
//! Version 2 orders the action axes of its dense `reward_table` as every table of the
//! crate does, human action first (`[a_H][a_R][θ]`, as `r(s, a_H, a_R; θ)`). Files of
//! version 1 (0.2), whose `reward_table` was `[a_R][a_H][θ]`, still read to the same game;
//! a file that names no `format` is one of them. See [`Version`].
//!
//! ```no_run
//! use cirl::game::Views;
//! let game = cirl::spec::file::load("games/table1.json")?;
//! assert_eq!(game.objectives().len(), 4);
//! # Ok::<(), cirl::spec::file::FileError>(())
//! ```

use std::collections::HashMap;
use std::fmt;

use crate::game::{CirlGame, CompiledGame, Label, TabularGame, TabularState, transpose};
use crate::human::LiteralHuman;
use serde::{Deserialize, Serialize};
use serde_json::Value;

mod human_policy;
mod locate;
pub use human_policy::{HumanPolicySection, PolicyRow};
pub use locate::locate;

/// The format's name and version, the value of the `format` field that [`to_file`] writes.
pub const FORMAT: &str = "cirl-game/2";

/// The versions of the format that [`parse`] reads, by the `format` field.
///
/// ```
/// use cirl::spec::file::Version;
/// assert_eq!(Version::of(Some("cirl-game/2")), Some(Version::V2));
/// assert_eq!(Version::of(None), Some(Version::V1)); // a file that names no format
/// assert_eq!(Version::of(Some("cirl-game/3")), None);
/// assert_eq!(Version::V2.name(), cirl::spec::file::FORMAT);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Version {
    /// `cirl-game/1`, which 0.2 read and wrote: `reward_table[a_R][a_H][θ]`. A file with
    /// no `format` field is of this version, as 0.2 took it.
    V1,
    /// `cirl-game/2`: `reward_table[a_H][a_R][θ]`, the order of `r(s, a_H, a_R; θ)`, of
    /// [`CirlGame`], of Python's arrays and callables. Everything else is as in version 1.
    V2,
}

impl Version {
    /// The version a `format` field names (`None`: the field is left out, version 1), or
    /// `None` for a format this crate does not read.
    pub fn of(format: Option<&str>) -> Option<Self> {
        match format {
            None | Some("cirl-game/1") => Some(Self::V1),
            Some("cirl-game/2") => Some(Self::V2),
            Some(_) => None,
        }
    }

    /// The value of the `format` field, `"cirl-game/1"` or `"cirl-game/2"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::V1 => "cirl-game/1",
            Self::V2 => FORMAT,
        }
    }
}

/// The largest game file read (64 MiB): a size from input, checked before parsing.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// A game file as written on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GameFile {
    /// The format and its version, [`FORMAT`] in what [`to_file`] writes; left out, the
    /// file is `cirl-game/1` ([`Version::of`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
    /// The objectives' names, in order.
    pub objectives: Vec<String>,
    /// The prior over objectives (default uniform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior: Option<Vec<f64>>,
    /// γ (default 1).
    #[serde(default = "one")]
    pub discount: f64,
    /// The horizon (default none; required when γ = 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
    /// The initial state's name (default the first state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<String>,
    /// The states.
    pub states: Vec<StateEntry>,
    /// A human given as data, `π_H(a_H | s, a_R; θ)` by names ([`HumanPolicySection`]),
    /// which [`parse`] reads into [`FileGame::human`]. Optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human_policy: Option<HumanPolicySection>,
}

/// One state of a game file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateEntry {
    /// Its name, unique in the file.
    pub name: String,
    /// Terminal: no actions, no rewards.
    #[serde(default, skip_serializing_if = "is_false")]
    pub terminal: bool,
    /// `A_H(s)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub human_actions: Vec<String>,
    /// `A_R(s)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robot_actions: Vec<String>,
    /// The successor of every action pair no `transitions` entry names: a state's name
    /// (probability 1) or an object of `name: probability`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub next: Option<Value>,
    /// Transitions of some pairs; `robot` or `human` left out means every action. Later
    /// entries override earlier ones.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub transitions: Vec<TransitionEntry>,
    /// The reward of every pair, action and objective no `rewards` entry names (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub default_reward: f64,
    /// Rewards of some pairs and objectives; a left-out field means every one. Later
    /// entries override earlier ones.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rewards: Vec<RewardEntry>,
    /// The dense alternative to `rewards`: `reward_table[a_H][a_R][θ]` in `cirl-game/2`
    /// (`[a_R][a_H][θ]` in `cirl-game/1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reward_table: Option<Vec<Vec<Vec<f64>>>>,
}

/// A transition entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionEntry {
    /// The human action (default every one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human: Option<String>,
    /// The robot action (default every one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// The successor: a state's name or an object of `name: probability`.
    pub next: Value,
}

/// A reward entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardEntry {
    /// The human action (default every one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human: Option<String>,
    /// The robot action (default every one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// The objective (default every one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    /// `r(s, a_H, a_R; θ)`.
    pub reward: f64,
}

fn one() -> f64 {
    1.0
}
fn is_false(b: &bool) -> bool {
    !*b
}
#[allow(clippy::float_cmp)] // exact: a default of 0 is left out
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// A step of a JSON path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// An object member.
    Key(String),
    /// An array element.
    Index(usize),
}

/// An error in a game file: where it is and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileError {
    /// The file, as given.
    pub file: String,
    /// The JSON path of the offending value (`$` for the whole file).
    pub path: String,
    /// 1-based line and column of that value, when it can be found.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: at {}: {}", self.file, self.line, self.column, self.path, self.message)
    }
}

impl std::error::Error for FileError {}

/// Renders a path as `$.states[2].next`.
pub fn render(path: &[Seg]) -> String {
    path.iter().fold(String::from("$"), |s, seg| match seg {
        Seg::Key(k) => s + "." + k,
        Seg::Index(i) => format!("{s}[{i}]"),
    })
}

/// A game file, compiled.
pub struct FileGame {
    /// The compiled game (unreachable states dropped).
    pub game: CompiledGame<TabularGame>,
    /// The states the file declares.
    pub declared_states: usize,
    /// The file's own human, from its `human_policy` section
    /// ([`LiteralHuman::from_policy`](crate::human::LiteralHuman::from_policy)), if it has
    /// one: [`HumanModel::given`](crate::human::HumanModel::given) makes it the human of a
    /// solve.
    pub human: Option<crate::human::LiteralHuman>,
}

/// Reads and checks a game file, then compiles it with the same validation as
/// [`CompiledGame::new`].
///
/// # Errors
/// A [`FileError`] naming the file, the JSON path and the line: the file cannot be read or
/// is larger than [`MAX_FILE_BYTES`], it is not JSON of the format, a name is unknown or
/// repeated, a probability or reward is not a finite number, a distribution does not sum
/// to 1 (within [`crate::tol::DISTRIBUTION_SUM`]), an action pair has no transition, or the
/// compiled game is invalid.
pub fn load(file: &str) -> Result<CompiledGame<TabularGame>, FileError> {
    read(file).map(|f| f.game)
}

/// [`load`], with the number of states the file declares.
///
/// # Errors
/// As [`load`].
pub fn read(file: &str) -> Result<FileGame, FileError> {
    let at_start = |message| FileError { file: file.to_string(), path: "$".into(), line: 1, column: 1, message };
    let text = read_text(file, MAX_FILE_BYTES).map_err(at_start)?;
    parse(file, &text)
}

/// The text of the regular file `path`, if it has at most `max_bytes` bytes. Anything else
/// is refused by name before it is opened: a FIFO (whose open would wait for a writer), a
/// directory or a device (`/dev/zero` never ends); and no more than `max_bytes + 1` bytes
/// are ever read, so a file that grows as it is read cannot pass the cap.
///
/// # Errors
/// The message of why the file was not read.
///
/// # Example
/// ```
/// use cirl::spec::file::read_text;
/// let e = read_text("/dev/null", 100).unwrap_err();
/// assert!(e.contains("not a regular file"), "{e}");
/// assert!(read_text("Cargo.toml", 10).unwrap_err().contains("more than the 10 bytes"));
/// ```
pub fn read_text(path: &str, max_bytes: u64) -> Result<String, String> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read the file: {e}"))?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a directory" } else { "not a regular file (a FIFO, socket or device)" };
        return Err(format!("{path} is {kind}: give a regular file"));
    }
    let too_big = |n: u64| format!("the file has {n} bytes or more, more than the {max_bytes} bytes it may have");
    if meta.len() > max_bytes {
        return Err(too_big(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read the file: {e}"))?;
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1)).read_to_end(&mut bytes).map_err(|e| format!("cannot read the file: {e}"))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| format!("cannot read the file: it is not UTF-8 ({e})"))
}

/// [`read`] from text; `file` names it in errors.
///
/// # Errors
/// As [`load`].
pub fn parse(file: &str, text: &str) -> Result<FileGame, FileError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let parsed: GameFile = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let inner = e.inner();
        FileError {
            file: file.to_string(),
            path: render(&known_path(e.path())),
            line: inner.line(),
            column: inner.column(),
            message: in_json_words(inner.to_string().split(" at line ").next().unwrap_or_default()),
        }
    })?;
    let at = |path: Vec<Seg>, message: String| {
        let (line, column) = locate(text, &path).unwrap_or((1, 1));
        FileError { file: file.to_string(), path: render(&path), line, column, message }
    };
    let tabular = build(&parsed).map_err(|(path, message)| at(path, message))?;
    let game = CompiledGame::new(&tabular).map_err(|e| at(Vec::new(), e.to_string()))?;
    let human = parsed.human_policy.as_ref().map(|section| human_policy::read(&parsed, section, &game));
    let human = human.transpose().map_err(|(path, message)| at(path, message))?;
    Ok(FileGame { game, declared_states: parsed.states.len(), human })
}

/// The part of a deserializer's path that exists in the file: up to the first step it could
/// not name (a key not read yet, as after a trailing comma), which is left out.
fn known_path(path: &serde_path_to_error::Path) -> Vec<Seg> {
    use serde_path_to_error::Segment;
    path.iter()
        .map_while(|seg| match seg {
            Segment::Seq { index } => Some(Seg::Index(*index)),
            Segment::Map { key } | Segment::Enum { variant: key } => Some(Seg::Key(key.clone())),
            Segment::Unknown => None,
        })
        .collect()
}

/// A JSON reader's message in the words of JSON, not of the Rust types it reads into:
/// `expected usize` becomes `expected a non-negative integer`, `a sequence` `an array`,
/// `a map` or `struct StateFile` `an object`, `f64` `a number`.
fn in_json_words(message: &str) -> String {
    let mut words: Vec<String> = Vec::new();
    let mut it = message.split(' ').peekable();
    while let Some(w) = it.next() {
        let (core, tail) = w.find([',', ';', ')']).map_or((w, ""), |i| w.split_at(i));
        let plain = match core {
            "usize" | "u8" | "u16" | "u32" | "u64" | "u128" => Some("a non-negative integer"),
            "isize" | "i8" | "i16" | "i32" | "i64" | "i128" => Some("an integer"),
            "f32" | "f64" => Some("a number"),
            "sequence" => Some("array"),
            "map" => Some("object"),
            "unit" if it.peek().is_some_and(|n| n.starts_with("value")) => {
                let next = it.next().unwrap_or_default();
                words.push(format!("null{}", &next["value".len()..]));
                continue;
            }
            "floating" if it.peek() == Some(&"point") => {
                it.next();
                Some("number")
            }
            "struct" | "enum" if it.peek().is_some() => {
                // `struct StateFile`: the Rust type's name.
                let name = it.next().unwrap_or_default();
                let tail = name.find([',', ';', ')']).map_or("", |i| &name[i..]);
                words.push(format!("{}{tail}", if core == "struct" { "an object" } else { "one of its names" }));
                continue;
            }
            _ => None,
        };
        match plain {
            Some(p) => {
                // `a sequence` -> `an array`, `a map` -> `an object`.
                if words.last().is_some_and(|l| l == "a") && p.starts_with(['a', 'o']) && !p.starts_with("a ") {
                    words.pop();
                    words.push(format!("an {p}{tail}"));
                } else {
                    words.push(format!("{p}{tail}"));
                }
            }
            None => words.push(w.to_string()),
        }
    }
    words.join(" ")
}

type Fail = (Vec<Seg>, String);

/// A successor distribution: `(state index, probability)` pairs.
type Support = Vec<(usize, f64)>;

fn key(k: &str) -> Seg {
    Seg::Key(k.to_string())
}

/// The tabular game of a parsed file, with every check that has a place in the file.
fn build(f: &GameFile) -> Result<TabularGame, Fail> {
    let Some(version) = Version::of(f.format.as_deref()) else {
        let expected = format!("expected {FORMAT:?} (or {:?}, which this crate also reads)", Version::V1.name());
        let found = f.format.as_deref().unwrap_or("");
        return fail(vec![key("format")], format!("unknown format {found:?}: {expected}"));
    };
    let nt = f.objectives.len();
    if nt == 0 {
        return Err((vec![key("objectives")], "no objectives".into()));
    }
    if let Some(i) = first_repeat(&f.objectives) {
        return fail(vec![key("objectives"), Seg::Index(i)], format!("objective {:?} is named twice", f.objectives[i]));
    }
    let prior = match &f.prior {
        Some(p) => {
            check_distribution(p, vec![key("prior")])?;
            if p.len() != nt {
                return Err((vec![key("prior")], format!("{} entries for {nt} objectives", p.len())));
            }
            p.clone()
        }
        None => vec![1.0 / nt as f64; nt],
    };
    if !(0.0..=1.0).contains(&f.discount) {
        return Err((vec![key("discount")], format!("discount {} is outside [0, 1]", f.discount)));
    }
    match f.horizon {
        Some(0) => return Err((vec![key("horizon")], "the horizon must be at least 1".into())),
        None if f.discount >= 1.0 => return fail(vec![key("discount")], "γ = 1 needs a horizon (give \"horizon\")"),
        _ => {}
    }
    if f.states.is_empty() {
        return Err((vec![key("states")], "no states".into()));
    }
    let names: Vec<String> = f.states.iter().map(|s| s.name.clone()).collect();
    if let Some(i) = first_repeat(&names) {
        return Err((state_path(i, "name"), format!("state {:?} is named twice", names[i])));
    }
    let index = index_of(&names);
    let initial = match &f.initial {
        Some(n) => *index.get(n.as_str()).ok_or((vec![key("initial")], format!("no state is named {n:?}")))?,
        None => 0,
    };
    let objective_index = index_of(&f.objectives);
    // The tables a state's entries expand to (a reward per pair and objective, a support
    // per pair), counted on the default memory budget before any is built: a short file
    // can ask for more than the machine has.
    let budget = crate::limits::Limits::default().memory() as f64;
    let mut bytes = 0.0;
    for (i, st) in f.states.iter().enumerate() {
        let pairs = st.robot_actions.len() as f64 * st.human_actions.len() as f64;
        bytes += pairs * (8.0 * nt as f64 + 64.0);
        if bytes > budget {
            let need = format!("{bytes:.4e} bytes by this state, more than the {budget} bytes budget");
            return fail(state_path(i, "robot_actions"), format!("the game's tables would need {need}"));
        }
    }
    let layout = Layout { version, named: f.format.is_some() };
    let states = (f.states.iter().enumerate())
        .map(|(i, st)| build_state(i, st, &index, (&f.objectives, &objective_index), layout))
        .collect::<Result<_, _>>()?;
    TabularGame::new(f.objectives.clone(), states, initial, prior, f.discount, f.horizon)
        .map_err(|e| (Vec::new(), e.to_string()))
}

/// `Err` of `message` at `path`.
fn fail<T>(path: Vec<Seg>, message: impl Into<String>) -> Result<T, Fail> {
    Err((path, message.into()))
}

fn state_path(i: usize, field: &str) -> Vec<Seg> {
    vec![key("states"), Seg::Index(i), key(field)]
}

/// The first name that repeats an earlier one, in one pass.
fn first_repeat(names: &[String]) -> Option<usize> {
    let mut seen = std::collections::HashSet::with_capacity(names.len());
    names.iter().position(|n| !seen.insert(n.as_str()))
}

/// Each name's index: names are looked up in a map, not by a scan, so that a file is
/// read in time linear in its size.
fn index_of(names: &[String]) -> HashMap<&str, usize> {
    names.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect()
}

fn check_distribution(p: &[f64], path: Vec<Seg>) -> Result<(), Fail> {
    if let Some(i) = p.iter().position(|x| !x.is_finite() || *x < 0.0) {
        return Err(([path, vec![Seg::Index(i)]].concat(), format!("probability {} is not a finite number ≥ 0", p[i])));
    }
    let sum: f64 = p.iter().sum();
    if p.is_empty() || (sum - 1.0).abs() > crate::tol::DISTRIBUTION_SUM {
        return Err((path, format!("the probabilities sum to {sum}, not 1")));
    }
    Ok(())
}

/// The actions an entry's field selects: one by name, or all.
fn select(
    names: &[String],
    index: &HashMap<&str, usize>,
    name: &Option<String>,
    path: Vec<Seg>,
    what: &str,
) -> Result<Vec<usize>, Fail> {
    match name {
        None => Ok((0..names.len()).collect()),
        Some(n) => match index.get(n.as_str()) {
            Some(&i) => Ok(vec![i]),
            None => Err((path, format!("no {what} is named {n:?} (there are {names:?})"))),
        },
    }
}

/// A successor value: a state's name or an object of name → probability.
fn successor(v: &Value, states: &HashMap<&str, usize>, path: Vec<Seg>) -> Result<Support, Fail> {
    let find = |n: &str, at: Vec<Seg>| states.get(n).copied().ok_or((at, format!("no state is named {n:?}")));
    match v {
        Value::String(n) => Ok(vec![(find(n, path)?, 1.0)]),
        Value::Object(map) => {
            let mut out = Vec::with_capacity(map.len());
            for (n, p) in map {
                let at = [path.clone(), vec![key(n)]].concat();
                let j = find(n, at.clone())?;
                let p = p.as_f64().ok_or((at.clone(), format!("probability {p} is not a number")))?;
                if !p.is_finite() || p < 0.0 {
                    return Err((at, format!("probability {p} is not a finite number ≥ 0")));
                }
                out.push((j, p));
            }
            // Each is finite and ≥ 0 by now: what is left to check is their sum.
            check_distribution(&out.iter().map(|&(_, p)| p).collect::<Vec<_>>(), path)?;
            Ok(out)
        }
        other => Err((path, format!("expected a state's name or an object of probabilities, found {other}"))),
    }
}

/// How a file lays out its `reward_table`: its version, and whether the file named it
/// (an error in a file that did not says how the format decides the order).
#[derive(Debug, Clone, Copy)]
struct Layout {
    version: Version,
    named: bool,
}

impl Layout {
    /// The names of the axes of a `reward_table`, outermost first.
    fn axes(self) -> [&'static str; 3] {
        match self.version {
            Version::V1 => ["robot actions", "human actions", "objectives"],
            Version::V2 => ["human actions", "robot actions", "objectives"],
        }
    }

    /// The layout, in words, for an error.
    fn words(self) -> String {
        let (v1, v2) = ("[robot action][human action][objective]", "[human action][robot action][objective]");
        match (self.version, self.named) {
            (Version::V2, _) => format!("a {FORMAT} reward_table is {v2}"),
            (Version::V1, true) => format!("a cirl-game/1 reward_table is {v1} ({FORMAT} puts the human action first)"),
            (Version::V1, false) => format!(
                "the file names no format, so it is read as cirl-game/1, whose reward_table is {v1} \
                 (\"format\": \"{FORMAT}\" makes it {v2})"
            ),
        }
    }
}

fn build_state(
    i: usize,
    st: &StateEntry,
    names: &HashMap<&str, usize>,
    objectives: (&[String], &HashMap<&str, usize>),
    layout: Layout,
) -> Result<TabularState, Fail> {
    let (objectives, objective_index) = objectives;
    let at = |field: &str| state_path(i, field);
    // The path of field `field` of entry `k` of the list `list`.
    let entry = |list: &str, k: usize, field: &str| [at(list), vec![Seg::Index(k), key(field)]].concat();
    if st.terminal {
        let extra = [
            (!st.human_actions.is_empty(), "human_actions"),
            (!st.robot_actions.is_empty(), "robot_actions"),
            (st.next.is_some(), "next"),
            (!st.transitions.is_empty(), "transitions"),
            (!st.rewards.is_empty(), "rewards"),
            (st.reward_table.is_some(), "reward_table"),
        ];
        if let Some((_, field)) = extra.iter().find(|(bad, _)| *bad) {
            return Err((at(field), "a terminal state has no actions, transitions or rewards".into()));
        }
        return Ok(TabularState::terminal(st.name.clone()));
    }
    for (list, field) in [(&st.human_actions, "human_actions"), (&st.robot_actions, "robot_actions")] {
        if list.is_empty() {
            return Err((at(field), format!("state {:?} has no {}", st.name, field.replace('_', " "))));
        }
        if let Some(k) = first_repeat(list) {
            return Err(([at(field), vec![Seg::Index(k)]].concat(), format!("action {:?} is named twice", list[k])));
        }
    }
    let (nh, nr, nt) = (st.human_actions.len(), st.robot_actions.len(), objectives.len());
    let (robot_index, human_index) = (index_of(&st.robot_actions), index_of(&st.human_actions));
    let default = st.next.as_ref().map(|v| successor(v, names, at("next"))).transpose()?;
    // `[a_H][a_R]`, as the tabular game holds it.
    let mut transitions: Vec<Vec<Option<Support>>> = vec![vec![default; nr]; nh];
    for (k, e) in st.transitions.iter().enumerate() {
        let entry = |field: &str| entry("transitions", k, field);
        let rs = select(&st.robot_actions, &robot_index, &e.robot, entry("robot"), "robot action")?;
        let hs = select(&st.human_actions, &human_index, &e.human, entry("human"), "human action")?;
        let next = successor(&e.next, names, entry("next"))?;
        for &h in &hs {
            for &r in &rs {
                transitions[h][r] = Some(next.clone());
            }
        }
    }
    let table = (transitions.into_iter().zip(&st.human_actions))
        .map(|(row, h)| {
            (row.into_iter().zip(&st.robot_actions))
                .map(|(t, r)| {
                    t.ok_or_else(|| {
                        let what = format!("the pair (human {h:?}, robot {r:?}) has no transition");
                        (at("transitions"), format!("{what}: give \"next\" or a transitions entry"))
                    })
                })
                .collect::<Result<_, _>>()
        })
        .collect::<Result<_, _>>()?;
    if !st.default_reward.is_finite() {
        return Err((at("default_reward"), format!("reward {} is not finite", st.default_reward)));
    }
    let rewards = match &st.reward_table {
        Some(dense) => {
            if !st.rewards.is_empty() {
                return Err((at("reward_table"), "give rewards or reward_table, not both".into()));
            }
            let names = layout.axes();
            let lengths = match layout.version {
                Version::V1 => [nr, nh, nt],
                Version::V2 => [nh, nr, nt],
            };
            // The other action axis of axis 0 and 1, whose length a swapped table has.
            let axis = |p: Vec<Seg>, k: usize, found: usize| -> Result<(), Fail> {
                if found == lengths[k] {
                    return Ok(());
                }
                let swapped = match k {
                    0 | 1 if found == lengths[1 - k] => {
                        format!("; {found} is the number of {}: are the action axes swapped?", names[1 - k])
                    }
                    _ => String::new(),
                };
                let (what, want, words) = (names[k], lengths[k], layout.words());
                fail(p, format!("reward_table axis {k} ({what}) has length {found}, expected {want}: {words}{swapped}"))
            };
            axis(at("reward_table"), 0, dense.len())?;
            for (j, row) in dense.iter().enumerate() {
                let p = [at("reward_table"), vec![Seg::Index(j)]].concat();
                axis(p.clone(), 1, row.len())?;
                for (k, cell) in row.iter().enumerate() {
                    let q = [p.clone(), vec![Seg::Index(k)]].concat();
                    axis(q.clone(), 2, cell.len())?;
                    if let Some(o) = cell.iter().position(|x| !x.is_finite()) {
                        return Err(([q, vec![Seg::Index(o)]].concat(), format!("reward {} is not finite", cell[o])));
                    }
                }
            }
            match layout.version {
                Version::V1 => transpose(dense.clone()),
                Version::V2 => dense.clone(),
            }
        }
        None => {
            let mut table = vec![vec![vec![st.default_reward; nt]; nr]; nh];
            for (k, e) in st.rewards.iter().enumerate() {
                let entry = |field: &str| entry("rewards", k, field);
                let rs = select(&st.robot_actions, &robot_index, &e.robot, entry("robot"), "robot action")?;
                let hs = select(&st.human_actions, &human_index, &e.human, entry("human"), "human action")?;
                let os = select(objectives, objective_index, &e.objective, entry("objective"), "objective")?;
                if !e.reward.is_finite() {
                    return Err((entry("reward"), format!("reward {} is not finite", e.reward)));
                }
                for &h in &hs {
                    for &r in &rs {
                        for &o in &os {
                            table[h][r][o] = e.reward;
                        }
                    }
                }
            }
            table
        }
    };
    let (name, human_actions, robot_actions) = (st.name.clone(), st.human_actions.clone(), st.robot_actions.clone());
    Ok(TabularState { name, terminal: false, human_actions, robot_actions, transitions: table, rewards })
}

/// The game file of a tabular game, in the format [`FORMAT`]: every pair's transition as an
/// entry (a name when it is certain), and the rewards that differ from 0 as entries (one
/// per pair when every objective gets the same), pair by pair, human action first.
#[allow(clippy::float_cmp)] // exact: a certain successor and rewards of 0 are written short
pub fn to_file(game: &TabularGame) -> GameFile {
    let states = game.states();
    let names: Vec<&str> = states.iter().map(|s| s.name.as_str()).collect();
    let objectives = game.objective_names().to_vec();
    let mut out = Vec::with_capacity(states.len());
    for st in states {
        if st.terminal {
            out.push(StateEntry { name: st.name.clone(), terminal: true, ..StateEntry::default() });
            continue;
        }
        let (mut transitions, mut rewards) = (Vec::new(), Vec::new());
        for (h, ha) in st.human_actions.iter().enumerate() {
            for (r, ra) in st.robot_actions.iter().enumerate() {
                let support = &st.transitions[h][r];
                let next = match support.as_slice() {
                    [(j, p)] if *p == 1.0 => Value::String(names[*j].to_string()),
                    _ => Value::Object(support.iter().map(|&(j, p)| (names[j].to_string(), Value::from(p))).collect()),
                };
                transitions.push(TransitionEntry { human: Some(ha.clone()), robot: Some(ra.clone()), next });
                let cell = &st.rewards[h][r];
                // One entry for every objective when they all get the same, else one each.
                let same = cell.iter().all(|x| x.to_bits() == cell[0].to_bits());
                let per: Vec<_> = if same {
                    vec![(None, cell[0])]
                } else {
                    objectives.iter().map(Some).zip(cell.iter().copied()).collect()
                };
                rewards.extend(per.into_iter().filter(|&(_, x)| x != 0.0).map(|(o, reward)| RewardEntry {
                    human: Some(ha.clone()),
                    robot: Some(ra.clone()),
                    objective: o.cloned(),
                    reward,
                }));
            }
        }
        let (name, human_actions, robot_actions) =
            (st.name.clone(), st.human_actions.clone(), st.robot_actions.clone());
        out.push(StateEntry { name, human_actions, robot_actions, transitions, rewards, ..StateEntry::default() });
    }
    let (format, prior, initial) = (Some(FORMAT.to_string()), Some(game.prior()), Some(game.initial_state()));
    let (discount, horizon, human_policy) = (game.discount(), game.horizon(), None);
    GameFile { format, prior, discount, horizon, initial, objectives, states: out, human_policy }
}

/// The text of a compiled tabular game's file, in the game's own names: [`to_file`] of
/// [`TabularGame::from_compiled`] as indented JSON, without a final newline, with
/// `human`'s policy as its `human_policy` section if a human is given (per turn if it
/// depends on the turn; a row per state where the robot's action and θ do not matter).
/// [`parse`] reads it back as the same game, and the section as a given human of the
/// same probabilities, to the bit (the same [`RuleId::Given`](crate::human::RuleId::Given)
/// for a given human; a rule's table reads back as the given policy of its numbers).
///
/// # Errors
/// [`TabularGame::from_compiled`]'s errors (none for a game compiled from its tables);
/// [`Error::WrongGame`](crate::Error::WrongGame) for a human of another game;
/// [`Error::IdOutOfRange`](crate::Error::IdOutOfRange) for a human given per turn for a
/// shorter horizon than the game's.
///
/// # Example
/// ```
/// use cirl::game::Views;
/// use cirl::spec::{BuiltIn, file};
/// let game = BuiltIn::named("table1")?.compile()?;
/// let text = file::write(&game, None)?;
/// let again = file::parse("table1.json", &text)?.game;
/// assert_eq!(again.tables().fingerprint(), game.tables().fingerprint());
/// assert_eq!(again.objectives(), game.objectives());
/// // RedBlue's own human goes into the file, and comes back.
/// let (game, human) = BuiltIn::named("redblue")?.compile_with_human()?;
/// let read = file::parse("redblue.json", &file::write(&game, human.as_ref())?)?;
/// assert_eq!(read.human.unwrap().rule(), human.unwrap().rule());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write(game: &CompiledGame<TabularGame>, human: Option<&LiteralHuman>) -> crate::Result<String> {
    let table = TabularGame::from_compiled(game, |l| match l {
        Label::State(_, s) | Label::Human(_, _, s) | Label::Robot(_, _, s) | Label::Objective(_, s) => s.clone(),
    })?;
    let mut file = to_file(&table);
    if let Some(human) = human {
        crate::error::check_fingerprint("the file's human", game.tables().fingerprint(), human.fingerprint())?;
        file.human_policy = Some(human_policy::section(game, &table, human)?);
    }
    // Strings, numbers (non-finite ones as null) and JSON values: nothing that fails.
    Ok(serde_json::to_string_pretty(&file).expect("a game file serialises"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readers_messages_are_in_json_words() {
        for (rust, json) in [
            (
                "invalid type: string \"3\", expected usize",
                "invalid type: string \"3\", expected a non-negative integer",
            ),
            ("invalid type: sequence, expected f64", "invalid type: array, expected a number"),
            ("invalid type: map, expected a sequence", "invalid type: object, expected an array"),
            (
                "invalid type: floating point `1.5`, expected u64",
                "invalid type: number `1.5`, expected a non-negative integer",
            ),
            ("invalid type: unit value, expected struct StateFile", "invalid type: null, expected an object"),
            ("missing field `objectives`", "missing field `objectives`"),
        ] {
            assert_eq!(in_json_words(rust), json);
        }
    }
}
