//! `cirl sweep`'s rows: what identifies each one (the game's fingerprint and every setting
//! that can change its numbers), how they are written as CSV or JSON lines and read back,
//! and which cells a rerun into an existing file skips, writes or refuses.

use std::collections::HashSet;

use cirl::game::{ActionPair, CompiledGame, HumanActionId, ObjectiveId, RobotActionId, TabularGame, Views};
use cirl::spec::solve::Summary;
use clap::ValueEnum;
use serde_json::Value;

use crate::spec::CliError;

/// How rows are written: CSV (with a header) or JSON lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RowFormat {
    /// Comma-separated values, one header line.
    Csv,
    /// One JSON object per line.
    Jsonl,
}

/// A setting that identifies a row: its CSV column and JSON key, and how the tool's flags
/// name it in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// The column (CSV) and key (JSON lines).
    pub name: &'static str,
    /// The flag that sets it, for messages.
    pub flag: &'static str,
}

/// Every setting that identifies a row, in the order of the CSV columns. A row leaves out
/// (an empty CSV cell, no JSON key) the settings its solver or human model does not read.
pub const KEYS: [Key; 13] = [
    Key { name: "game", flag: "the game (its fingerprint)" },
    Key { name: "solver", flag: "--solvers" },
    Key { name: "human", flag: "--humans" },
    Key { name: "beta", flag: "--betas" },
    Key { name: "prior", flag: "--prior/--priors" },
    Key { name: "horizon", flag: "--horizon" },
    Key { name: "selection", flag: "--selection" },
    Key { name: "gamma_h", flag: "--gamma-h" },
    Key { name: "memo_belief", flag: "--memo-belief" },
    Key { name: "resolution", flag: "--resolution" },
    Key { name: "points", flag: "--points" },
    Key { name: "simulations", flag: "--simulations" },
    Key { name: "seed", flag: "--seed" },
];

/// A row's identity: one value per [`KEYS`] entry, `None` where the row does not use it.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub struct Spec(pub [Option<String>; KEYS.len()]);

impl Spec {
    /// The value of the setting `name`.
    pub fn get(&self, name: &str) -> Option<&str> {
        KEYS.iter().position(|k| k.name == name).and_then(|i| self.0[i].as_deref())
    }

    /// Sets the setting `name` (one of [`KEYS`]).
    ///
    /// # Panics
    /// For a name that is not one of [`KEYS`].
    pub fn set(&mut self, name: &str, value: impl Into<String>) {
        let i = KEYS.iter().position(|k| k.name == name).expect("a key of KEYS");
        self.0[i] = Some(value.into());
    }

    /// The indices of the settings in which `self` and `other` differ.
    fn differences(&self, other: &Spec) -> Vec<usize> {
        (0..KEYS.len()).filter(|&i| self.0[i] != other.0[i]).collect()
    }
}

/// A sweep's row as a rerun and a figure read it back: its identity and its expected value
/// (the values per objective and why a cell was skipped are written, not read).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// What made it.
    pub spec: Spec,
    /// `Σ_θ b0(θ)·V(θ)`; `None` for a cell that was skipped (`cirl sweep
    /// --skip-unsupported`).
    pub expected: Option<f64>,
}

/// The game's fingerprint: a 64-bit FNV-1a hash of a canonical serialisation of the
/// compiled game, its names (objectives, states, both players' actions) and its numbers
/// (terminal states, rewards, transitions, the start state, γ), so reformatting a game
/// file does not change it and renaming or changing any number does. The prior and the
/// horizon are left out: `--prior`, `--priors` and `--horizon` change them, and a row
/// records them as settings of their own. The same on every platform and run.
///
/// # Errors
/// None in practice: the ids walked are the game's own.
pub fn fingerprint(game: &CompiledGame<TabularGame>) -> Result<u64, CliError> {
    let t = game.tables();
    let mut h = Fnv::new();
    h.str("cirl-game/fingerprint/1");
    h.strs(game.objectives());
    h.u64(t.num_states() as u64);
    for s in t.states() {
        h.str(game.state(s)?);
        let terminal = t.is_terminal(s)?;
        h.u64(u64::from(terminal));
        if terminal {
            continue;
        }
        let (robot, human) = (game.robot_actions(s)?, game.human_actions(s)?);
        h.strs(robot);
        h.strs(human);
        for r in 0..robot.len() {
            for a in 0..human.len() {
                let pair = ActionPair::new(RobotActionId::new(r), HumanActionId::new(a));
                for o in 0..t.num_objectives() {
                    h.f64(t.reward(s, pair, ObjectiveId::new(o))?);
                }
                let (next, p) = t.transition(s, pair)?;
                h.u64(next.len() as u64);
                for (n, q) in next.iter().zip(p) {
                    h.u64(n.index() as u64);
                    h.f64(*q);
                }
            }
        }
    }
    h.u64(t.initial_state().index() as u64);
    h.f64(t.discount());
    Ok(h.0)
}

/// FNV-1a, 64 bits, over little-endian integers, length-prefixed UTF-8 and the bits of
/// numbers (both zeros as one).
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }

    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.bytes(s.as_bytes());
    }

    fn strs(&mut self, items: &[String]) {
        self.u64(items.len() as u64);
        for s in items {
            self.str(s);
        }
    }

    fn f64(&mut self, x: f64) {
        self.u64(if x == 0.0 { 0 } else { x.to_bits() });
    }
}

/// The fingerprint as the rows write it: 16 hexadecimal digits.
pub fn hex(fingerprint: u64) -> String {
    format!("{fingerprint:016x}")
}

/// A number as JSON writes it: the shortest text that reads back to the same bits, with an
/// exponent for very small or large magnitudes.
pub fn number(x: f64) -> String {
    serde_json::Number::from_f64(x).map_or_else(|| x.to_string(), |n| n.to_string())
}

/// The CSV header of a sweep of a game with these objectives: the settings, the expected
/// value, the values per objective, and why a cell was skipped.
pub fn header(objectives: &[String]) -> Vec<String> {
    let mut h: Vec<String> = KEYS.iter().map(|k| k.name.to_string()).collect();
    h.push("expected".to_string());
    h.extend(objectives.iter().map(|o| format!("value:{o}")));
    h.push("skipped".to_string());
    h
}

/// One CSV record, as a line.
///
/// # Errors
/// An internal error if the CSV writer fails.
pub fn csv_record<T: AsRef<[u8]>>(fields: impl IntoIterator<Item = T>) -> Result<Vec<u8>, CliError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(fields).map_err(CliError::internal)?;
    w.into_inner().map_err(CliError::internal)
}

/// The row of the cell `spec` as one line of its format: the spec, then the cell's
/// summary `s` (the expected value and the values per objective) or, for a cell that was
/// skipped, why (with empty CSV cells for the values of the `objectives` game's columns).
///
/// # Errors
/// An internal error if the CSV writer fails.
pub fn line(spec: &Spec, s: Result<&Summary, &str>, objectives: usize, format: RowFormat) -> Result<Vec<u8>, CliError> {
    match format {
        RowFormat::Csv => {
            let (values, reason) = match s {
                Ok(s) => (std::iter::once(s.expected).chain(s.values.iter().map(|v| v.1)).map(number).collect(), ""),
                Err(reason) => (vec![String::new(); 1 + objectives], reason),
            };
            let settings = spec.0.iter().map(|v| v.as_deref().unwrap_or_default());
            csv_record(settings.chain(values.iter().map(String::as_str)).chain([reason]))
        }
        RowFormat::Jsonl => {
            let mut m: serde_json::Map<String, Value> =
                KEYS.iter().zip(&spec.0).filter_map(|(k, v)| Some((k.name.to_string(), v.clone()?.into()))).collect();
            match s {
                Ok(s) => {
                    m.insert("expected".to_string(), s.expected.into());
                    m.insert("values".to_string(), values_json(&s.values));
                }
                Err(reason) => _ = m.insert("skipped".to_string(), reason.into()),
            }
            Ok(format!("{}\n", Value::Object(m)).into_bytes())
        }
    }
}

/// `(objective, value)` pairs as a JSON object, in the game's order.
pub fn values_json(values: &[(String, f64)]) -> Value {
    Value::Object(values.iter().map(|(k, v)| (k.clone(), (*v).into())).collect())
}

/// The format of a sweep file's text: JSON lines if it starts with `{`, else CSV.
pub fn detect(text: &str) -> RowFormat {
    if text.trim_start().starts_with('{') { RowFormat::Jsonl } else { RowFormat::Csv }
}

/// The rows of a sweep file's text, by column or key name, with `None` for the settings a
/// row does not record; a file of 0.2, which records only solver, human, beta and prior,
/// reads too (see [`resumable`]).
///
/// # Errors
/// An input error naming `path` for a line that is not a row.
pub fn rows(path: &str, text: &str, format: RowFormat) -> Result<Vec<Row>, CliError> {
    let bad = |e: &dyn std::fmt::Display| CliError::file(path, e);
    let mut rows = Vec::new();
    match format {
        RowFormat::Jsonl => {
            for (i, l) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
                let v: Value = serde_json::from_str(l).map_err(|e| bad(&e))?;
                let text_of = |x: &Value| x.as_str().map_or_else(|| x.to_string(), str::to_string);
                let spec = Spec(KEYS.map(|k| v.get(k.name).filter(|x| !x.is_null()).map(text_of)));
                let expected = v.get("expected").and_then(Value::as_f64);
                if expected.is_none() && v.get("skipped").and_then(Value::as_str).is_none() {
                    return Err(bad(&format!("line {}: a row has no expected value", i + 1)));
                }
                rows.push(Row { spec, expected });
            }
        }
        RowFormat::Csv => {
            let mut r = csv::Reader::from_reader(text.as_bytes());
            let head: Vec<String> = r.headers().map_err(|e| bad(&e))?.iter().map(str::to_string).collect();
            let col = |name: &str| head.iter().position(|h| h == name);
            let cols = KEYS.map(|k| col(k.name));
            let expected = col("expected").ok_or_else(|| bad(&"no \"expected\" column"))?;
            let skipped = col("skipped");
            for rec in r.records() {
                let rec = rec.map_err(|e| bad(&e))?;
                let cell = |i: usize| rec.get(i).unwrap_or_default();
                let spec = Spec(cols.map(|c| c.map(cell).filter(|x| !x.is_empty()).map(str::to_string)));
                let skip = skipped.map(cell).is_some_and(|x| !x.is_empty());
                let expected =
                    if skip { None } else { Some(cirl::spec::game::float(cell(expected), "expected value")?) };
                rows.push(Row { spec, expected });
            }
        }
    }
    Ok(rows)
}

/// The rows of a sweep's existing output that this sweep may resume or add to: refused if
/// they are of the other format, if an older version (0.2) wrote them, whose rows do not
/// record the game and the settings that made them, or, in CSV, if their columns are not
/// this game's.
///
/// # Errors
/// An input error naming `path` for each of those, or as [`rows`].
pub fn resumable(path: &str, text: &str, format: RowFormat, objectives: &[String]) -> Result<Vec<Row>, CliError> {
    let found = detect(text);
    if found != format {
        let name = |f: RowFormat| f.to_possible_value().map(|p| p.get_name().to_string()).unwrap_or_default();
        let (found, format) = (name(found), name(format));
        return Err(CliError::input(format!(
            "{path}: it holds {found} rows, not {format}; give --format {found} or use another --out"
        )));
    }
    let rows = rows(path, text, format)?;
    let head: Option<Vec<String>> = match format {
        RowFormat::Csv => {
            let mut r = csv::Reader::from_reader(text.as_bytes());
            Some(r.headers().map_err(|e| CliError::file(path, e))?.iter().map(str::to_string).collect())
        }
        RowFormat::Jsonl => None,
    };
    let old = match &head {
        Some(head) => !head.iter().any(|c| c == "game"),
        None => rows.iter().any(|r| r.spec.get("game").is_none()),
    };
    if old {
        return Err(CliError::input(format!(
            "{path}: written by an older version of cirl (0.2), whose rows do not record the game and the \
             settings that made them, so they cannot be resumed or added to; use a new --out file"
        )));
    }
    let want = header(objectives);
    if let Some(head) = head.filter(|h| *h != want) {
        let (head, want) = (head.join(","), want.join(","));
        return Err(CliError::input(format!(
            "{path}: its columns are not this sweep's (the file: {head}; this game: {want}); use another --out"
        )));
    }
    Ok(rows)
}

/// Which of a sweep's cells (their specs, without repeats) to write into a file that
/// already has `rows`: `true` for a cell to solve, `false` for one whose row is there with
/// the same spec.
///
/// A rerun resumes the same sweep, or a wider one: every row already in the file must be
/// one that this sweep would write. Otherwise (another game, another setting, a cell that
/// this sweep does not have) it refuses with the settings that differ, the file's value and
/// this sweep's, unless `append` asks to add this sweep's rows beside the others.
///
/// # Errors
/// An input error naming `path` and the settings that differ.
pub fn pending(path: &str, rows: &[Row], cells: &[Spec], append: bool) -> Result<Vec<bool>, CliError> {
    let have: HashSet<&Spec> = rows.iter().map(|r| &r.spec).collect();
    let want: HashSet<&Spec> = cells.iter().collect();
    if !append {
        let strangers: Vec<&Spec> = rows.iter().map(|r| &r.spec).filter(|s| !want.contains(s)).collect();
        if !strangers.is_empty() {
            let (n, why) = (strangers.len(), explain(&strangers, cells));
            return Err(CliError::input(format!(
                "{path}: {n} of its {} rows were made with other settings than this sweep's: {why}; rerun with the \
                 file's settings to resume it, add --append to write this sweep's rows beside them, or use another \
                 --out",
                rows.len()
            )));
        }
    }
    Ok(cells.iter().map(|c| !have.contains(c)).collect())
}

/// The settings in which rows differ from the nearest cells of this sweep, each with the
/// file's value and this sweep's values.
fn explain(rows: &[&Spec], cells: &[Spec]) -> String {
    let mut seen = unique(rows.iter().flat_map(|&r| {
        let nearest = cells.iter().min_by_key(|c| r.differences(c).len());
        nearest.map(|c| r.differences(c)).unwrap_or_default().into_iter().map(move |i| (i, r.0[i].as_deref()))
    }));
    seen.sort_by_key(|d| d.0);
    let ours = |i: usize| {
        let v = unique(cells.iter().filter_map(|c| c.0[i].as_deref()));
        if v.is_empty() { "unset".to_string() } else { v.join(", ") }
    };
    const SHOWN: usize = 6;
    let mut parts: Vec<String> = seen
        .iter()
        .take(SHOWN)
        .map(|(i, old)| {
            format!("{} is {} in the file, {} in this sweep", KEYS[*i].flag, old.unwrap_or("unset"), ours(*i))
        })
        .collect();
    if seen.len() > SHOWN {
        parts.push(format!("and {} more", seen.len() - SHOWN));
    }
    if parts.is_empty() {
        parts.push("this sweep has no cells".to_string());
    }
    parts.join("; ")
}

/// The items in their first order, each once.
fn unique<T: PartialEq>(items: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut v = Vec::new();
    for x in items {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_1a_is_the_reference_function() {
        // The published FNV-1a 64 test vectors.
        for (input, hash) in
            [("", 0xcbf2_9ce4_8422_2325), ("a", 0xaf63_dc4c_8601_ec8c), ("foobar", 0x8594_4171_f739_67e8)]
        {
            let mut h = Fnv::new();
            h.bytes(input.as_bytes());
            assert_eq!(h.0, hash, "{input:?}");
        }
    }

    #[test]
    fn a_rerun_skips_resumes_and_refuses() {
        let spec = |beta: &str, sims: Option<&str>| {
            let mut s = Spec::default();
            s.set("game", "00000000000000ab");
            s.set("solver", "pomcp");
            s.set("beta", beta);
            if let Some(n) = sims {
                s.set("simulations", n);
            }
            s
        };
        let row = |s: Spec| Row { spec: s, expected: Some(0.5) };
        let file = vec![row(spec("1", Some("10")))];
        // The same cells: nothing to do; a wider sweep: the new cell only.
        assert_eq!(pending("f", &file, &[spec("1", Some("10"))], false).unwrap(), vec![false]);
        assert_eq!(
            pending("f", &file, &[spec("1", Some("10")), spec("5", Some("10"))], false).unwrap(),
            vec![false, true]
        );
        // Another setting: refused, naming it with both values, unless appended.
        let e = pending("f", &file, &[spec("1", Some("20"))], false).unwrap_err();
        assert!(e.input && e.message.contains("--simulations is 10 in the file, 20 in this sweep"), "{}", e.message);
        assert_eq!(pending("f", &file, &[spec("1", Some("20"))], true).unwrap(), vec![true]);
    }
}
