//! A reader of Cassandra's `.pomdp` format that stays in proportion to its input.
//!
//! Tokens are read one at a time (no token list), numbers go straight into the tables,
//! every table is sparse, and the model's size is checked against the memory budget before
//! it is allocated: a preamble count, a `uniform` matrix or a wildcard line is sized first.
//! Wildcards are applied once, to the rows they select; the expected rewards are computed
//! in one pass over the transition entries. Work past the budget (a file that is small but
//! asks for many entries) is [`Error::BudgetExceeded`].

use std::collections::{HashMap, HashSet, VecDeque};

use super::Pomdp;
use crate::error::{Error, Result};
use crate::limits::{Limits, Meter};

/// One token: `:`, or a run of characters without white space, `:` or `#`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

/// The tokens of a text, one at a time; comments (`#` to the end of the line, trimmed)
/// are collected as they pass.
struct Lexer<'a> {
    rest: &'a str,
    line: usize,
    comments: Vec<String>,
}

impl<'a> Lexer<'a> {
    fn next_token(&mut self) -> Option<Token<'a>> {
        loop {
            let c = self.rest.chars().next()?;
            if c == '\n' {
                self.line += 1;
                self.rest = &self.rest[1..];
            } else if c.is_whitespace() {
                self.rest = &self.rest[c.len_utf8()..];
            } else if c == '#' {
                let end = self.rest.find('\n').unwrap_or(self.rest.len());
                self.comments.push(self.rest[1..end].trim().to_string());
                self.rest = &self.rest[end..];
            } else if c == ':' {
                self.rest = &self.rest[1..];
                return Some(Token { text: ":", line: self.line });
            } else {
                let end =
                    self.rest.find(|c: char| c.is_whitespace() || c == ':' || c == '#').unwrap_or(self.rest.len());
                let text = &self.rest[..end];
                self.rest = &self.rest[end..];
                return Some(Token { text, line: self.line });
            }
        }
    }
}

/// Words with a meaning in the grammar, which no name may be.
const RESERVED: &str =
    "discount values states actions observations start T O R reward cost uniform identity reset include exclude *";

/// Whether `name` is a name of the format: `[A-Za-z][A-Za-z0-9_-]*` and not reserved.
pub(crate) fn is_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && !RESERVED.split(' ').any(|w| w == name)
}

/// A parser with two tokens of lookahead.
struct Parser<'a> {
    lexer: Lexer<'a>,
    ahead: VecDeque<Token<'a>>,
    /// The line of the last token taken, for errors at the end of the input.
    last_line: usize,
}

impl<'a> Parser<'a> {
    fn fill(&mut self, n: usize) {
        while self.ahead.len() < n {
            if let Some(t) = self.lexer.next_token() { self.ahead.push_back(t) } else { break }
        }
    }
    fn peek(&mut self) -> Option<&'a str> {
        self.fill(1);
        self.ahead.front().map(|t| t.text)
    }
    fn peek2(&mut self) -> Option<&'a str> {
        self.fill(2);
        self.ahead.get(1).map(|t| t.text)
    }
    fn line(&mut self) -> usize {
        self.fill(1);
        self.ahead.front().map_or(self.last_line, |t| t.line)
    }
    fn err<T>(&mut self, message: impl Into<String>) -> Result<T> {
        parse_error(self.line(), message)
    }
    /// `values:`'s word: whether the file gives costs.
    fn is_cost(&mut self) -> Result<bool> {
        match self.next()? {
            "reward" => Ok(false),
            "cost" => Ok(true),
            other => self.err(format!("values must be reward or cost, not {other:?}")),
        }
    }
    fn next(&mut self) -> Result<&'a str> {
        self.fill(1);
        let Some(t) = self.ahead.pop_front() else { return self.err("unexpected end of input") };
        self.last_line = t.line;
        Ok(t.text)
    }
    fn colon(&mut self) -> Result<()> {
        match self.peek() {
            Some(":") => self.next().map(|_| ()),
            Some(t) => self.err(format!("expected ':' but found {t:?}")),
            None => self.err("expected ':' but the input ended"),
        }
    }
    /// Whether the next tokens look like a section, known or not (`word :`).
    fn at_label(&mut self) -> bool {
        self.peek().is_some_and(|k| k != ":") && self.peek2() == Some(":")
    }
    fn number(&mut self) -> Result<f64> {
        let Some(t) = self.peek() else { return self.err("expected a number but the input ended") };
        let Some(v) = parse_number(t) else { return self.err(format!("expected a finite number but found {t:?}")) };
        self.next()?;
        Ok(v)
    }
    /// A name list (`N` or names) up to the next section.
    fn names(&mut self, what: &str, prefix: &str, limits: &Limits) -> Result<Vec<String>> {
        let first_line = self.line();
        if let Some(t) = self.peek()
            && t.bytes().all(|b| b.is_ascii_digit())
        {
            let Ok(count) = t.parse::<usize>() else {
                return self.err(format!("{what}: the count {t} is too large"));
            };
            self.next()?;
            if count == 0 {
                return parse_error(first_line, format!("{what}: a count of 0 (the set must not be empty)"));
            }
            if self.peek().is_some() && !self.at_label() {
                return self.err(format!("{what}: a count stands alone, but more follows"));
            }
            let digits = count.to_string().len() + prefix.len();
            limits.check_memory("bytes of a .pomdp name list", count as f64 * (24.0 + digits as f64))?;
            return Ok((0..count).map(|i| format!("{prefix}{i}")).collect());
        }
        let mut out = Vec::new();
        let mut seen: HashSet<&'a str> = HashSet::new();
        let mut bytes = 0.0;
        while self.peek().is_some() && !self.at_label() {
            let name = self.next()?;
            if !is_name(name) {
                let why = "a letter, then letters, digits, '_' or '-'; not a keyword";
                return parse_error(self.last_line, format!("{what}: {name:?} is not a name ({why})"));
            }
            if !seen.insert(name) {
                return parse_error(self.last_line, format!("{what}: the name {name:?} appears twice"));
            }
            bytes += 24.0 + name.len() as f64;
            limits.check_memory("bytes of a .pomdp name list", bytes)?;
            out.push(name.to_string());
        }
        if out.is_empty() {
            return parse_error(first_line, format!("{what}: an empty name list"));
        }
        Ok(out)
    }
    /// A name, an index or `*`, resolved against one of the model's name lists.
    fn select(&mut self, names: &HashMap<String, usize>, n: usize, what: &str) -> Result<Sel> {
        let Some(t) = self.peek() else { return self.err(format!("expected a {what} but the input ended")) };
        let sel = if t == "*" {
            Some(Sel::All)
        } else if let Some(&i) = names.get(t) {
            Some(Sel::One(i))
        } else {
            match t.parse::<usize>() {
                Ok(i) if i < n && t.bytes().all(|b| b.is_ascii_digit()) => Some(Sel::One(i)),
                _ => None,
            }
        };
        let Some(sel) = sel else { return self.err(format!("unknown {what} {t:?}")) };
        self.next()?;
        Ok(sel)
    }
}

/// [`Error::Parse`] at `line`.
fn parse_error<T>(line: usize, message: impl Into<String>) -> Result<T> {
    Err(Error::Parse { line, message: message.into() })
}

/// A finite number in the grammar's sense (digits, a point, an exponent; no `inf`/`NaN`).
fn parse_number(t: &str) -> Option<f64> {
    let ok = t.bytes().all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E'))
        && t.bytes().any(|b| b.is_ascii_digit());
    if ok { t.parse::<f64>().ok().filter(|v| v.is_finite()) } else { None }
}

/// A selector: `*` or one index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sel {
    All,
    One(usize),
}

impl Sel {
    fn range(self, n: usize) -> std::ops::Range<usize> {
        match self {
            Sel::All => 0..n,
            Sel::One(i) => i..i + 1,
        }
    }
    fn count(self, n: usize) -> usize {
        self.range(n).len()
    }
    fn matches(self, i: usize) -> bool {
        match self {
            Sel::All => true,
            Sel::One(j) => i == j,
        }
    }
}

/// A sparse table `[a][s] → row of (column, value)` under construction, with its entries
/// counted against the memory budget. Rows are appended to; a whole-row write replaces the
/// row; [`Table::finish`] keeps the last value of each column and drops zeros.
struct Table {
    rows: Vec<Vec<(usize, f64)>>,
    ns: usize,
    entries: u64,
}

/// Bytes per stored entry.
const ENTRY_BYTES: f64 = 16.0;

impl Table {
    fn new(na: usize, ns: usize) -> Self {
        Self { rows: vec![Vec::new(); na * ns], ns, entries: 0 }
    }

    /// Checks that `added` more entries fit, with `base` bytes held elsewhere.
    fn reserve(&self, added: f64, limits: &Limits, base: f64) -> Result<()> {
        limits.check_memory("bytes of the .pomdp model", base + (self.entries as f64 + added) * ENTRY_BYTES)
    }

    /// Replaces the rows `(a, s)` with `row`.
    fn set_rows(&mut self, a: Sel, s: Sel, na: usize, row: &[(usize, f64)], work: &mut Meter) -> Result<()> {
        for ai in a.range(na) {
            for si in s.range(self.ns) {
                work.add(row.len() as u64 + 1)?;
                let r = &mut self.rows[ai * self.ns + si];
                self.entries = self.entries - r.len() as u64 + row.len() as u64;
                r.clear();
                r.extend_from_slice(row);
            }
        }
        Ok(())
    }

    /// Appends the entry `(column, p)` to the rows `(a, s)`.
    fn push(&mut self, a: Sel, s: Sel, na: usize, column: usize, p: f64, work: &mut Meter) -> Result<()> {
        for ai in a.range(na) {
            for si in s.range(self.ns) {
                work.add(1)?;
                self.rows[ai * self.ns + si].push((column, p));
                self.entries += 1;
            }
        }
        Ok(())
    }

    /// The rows as `[a][s]`, each sorted by column with the last value per column kept
    /// and zeros dropped.
    fn finish(self, na: usize) -> Vec<Vec<Vec<(usize, f64)>>> {
        let ns = self.ns;
        let mut rows = self.rows.into_iter().map(|mut row| {
            if !row.windows(2).all(|w| w[0].0 < w[1].0) {
                // Stable: equal columns keep file order, and the last one's value is kept.
                row.sort_by_key(|&(j, _)| j);
                row.dedup_by(|later, kept| {
                    let same = later.0 == kept.0;
                    if same {
                        kept.1 = later.1;
                    }
                    same
                });
            }
            row.retain(|&(_, p)| p != 0.0);
            row
        });
        (0..na).map(|_| rows.by_ref().take(ns).collect()).collect()
    }
}

/// One `R: a : s : s' : o v` line.
#[derive(Debug, Clone, Copy)]
struct RewardLine {
    s2: Sel,
    o: Sel,
    value: f64,
}

impl Pomdp {
    /// Reads a model in Cassandra's `.pomdp` format, within the default
    /// [`Limits`].
    ///
    /// Supported: the preamble (`discount`, `values: reward|cost`, `states`, `actions`,
    /// `observations` as a count or names, `start` as probabilities, `uniform` or one
    /// state name); `T` and `O` entries as single entries `T: a : s : s' p`, rows
    /// `T: a : s` + `|S|` numbers or `uniform`, or matrices `T: a` + `|S|²` numbers /
    /// `identity` / `uniform`; `R: a : s : s' : o r` entries. Names, indices and `*`
    /// select. Later entries overwrite earlier ones. A comment `# horizon: H` sets
    /// [`Pomdp::horizon`]; every comment is kept in [`Pomdp::comments`]. A count `N` names
    /// the members `s0 … s(N−1)` (`a…`, `o…` for actions and observations). Names are
    /// `[A-Za-z][A-Za-z0-9_-]*`, distinct, and not a word of the grammar. The model is
    /// validated.
    ///
    /// Every model this reader returns is written back by [`Pomdp::to_cassandra`] to a
    /// text that reads back to the same model.
    ///
    /// # Errors
    /// [`Error::Parse`] with the line number for anything outside that grammar (an
    /// unknown keyword, a bad or repeated name, a count of 0, a missing number, …);
    /// [`Error::BudgetExceeded`] if the model would need more memory than `limits` allow
    /// (checked before it is allocated) or more work than their work budget. The work is
    /// counted as the lines are read, in entries written: one per number of a row or
    /// matrix, `1 + k` per row a `T` or `O` line sets to `k` entries (1 per row a single entry is
    /// added to), `1 + |a| × |s|` per
    /// `R` line (a wildcard selects every action or state), and, for the expected rewards,
    /// `1 + l` per transition entry that `l` reward lines apply to;
    /// and the errors of [`Pomdp::validate`].
    ///
    /// # Example
    /// ```
    /// use cirl::{Error, limits::Limits, pomdp::Pomdp};
    /// let limits = Limits::default();
    /// let text = "discount: 0.95\nvalues: reward\nstates: 2\nactions: stay go\nobservations: 1\n\
    ///             start: 1.0 0.0\nT: stay identity\nT: go : * : 1 1.0\nO: * uniform\nR: go : 0 : * : * 1.0\n";
    /// let p = Pomdp::parse(text, &limits)?;
    /// assert_eq!((p.states.len(), p.actions[1].as_str()), (2, "go"));
    /// assert_eq!(p.value(1, &limits)?, 1.0);
    /// assert!(matches!(Pomdp::parse("discount: x", &limits), Err(Error::Parse { line: 1, .. })));
    /// // A misspelt keyword is an error with its line, not a name.
    /// let typo = text.replace("start:", "strat:");
    /// assert!(matches!(Pomdp::parse(&typo, &limits), Err(Error::Parse { line: 6, .. })));
    /// // What it reads, it writes back.
    /// assert_eq!(Pomdp::parse(&p.to_cassandra()?, &limits)?, p);
    /// // 51 bytes that ask for a billion states.
    /// let big = "discount: 0.9\nstates: 1000000000\nactions: 1\nobservations: 1\n";
    /// assert!(matches!(Pomdp::parse(big, &limits), Err(Error::BudgetExceeded { .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn parse(text: &str, limits: &Limits) -> Result<Self> {
        let mut work = limits.work_meter("entries of the .pomdp model (reader)");
        let mut p =
            Parser { lexer: Lexer { rest: text, line: 1, comments: Vec::new() }, ahead: VecDeque::new(), last_line: 1 };
        let mut discount = None;
        let mut cost = false;
        let (mut states, mut actions, mut observations) = (None, None, None);
        let mut start_line = None;
        // Preamble: every section but T, O and R, in any order, each at most once.
        while p.at_label() && !matches!(p.peek(), Some("T" | "O" | "R")) {
            let line = p.line();
            let key = p.next()?;
            p.colon()?;
            let repeated = match key {
                "discount" => discount.replace(p.number()?).is_some(),
                "values" => {
                    cost = p.is_cost()?;
                    false
                }
                "states" => states.replace(p.names("states", "s", limits)?).is_some(),
                "actions" => actions.replace(p.names("actions", "a", limits)?).is_some(),
                "observations" => observations.replace(p.names("observations", "o", limits)?).is_some(),
                "start" => {
                    // Read after the state names are known; it must follow them.
                    start_line = Some(line);
                    break;
                }
                other => return parse_error(line, format!("unknown keyword {other:?}")),
            };
            if repeated {
                return parse_error(line, format!("{key}: appears twice"));
            }
        }
        let Some(states) = states else { return p.err("the preamble has no states (or they come after start)") };
        let Some(actions) = actions else { return p.err("the preamble has no actions (or they come after start)") };
        let Some(observations) = observations else {
            return p.err("the preamble has no observations (or they come after start)");
        };
        let (ns, na, no) = (states.len(), actions.len(), observations.len());
        // The dense parts of the model: a row header per (a, s) in T and O, a reward per
        // (a, s), and the start belief.
        let base = (na as f64 * ns as f64) * (2.0 * 24.0 + 8.0 + 24.0) + ns as f64 * 8.0;
        limits.check_memory("bytes of the .pomdp model", base)?;
        let index = |names: &[String]| -> HashMap<String, usize> {
            names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect()
        };
        let (si, ai, oi) = (index(&states), index(&actions), index(&observations));
        let start = match start_line {
            None => vec![1.0 / ns as f64; ns],
            Some(line) => read_start(&mut p, &si, ns, line)?,
        };
        // The rest of the preamble, after start.
        while p.at_label() && !matches!(p.peek(), Some("T" | "O" | "R")) {
            let line = p.line();
            let key = p.next()?;
            p.colon()?;
            match key {
                "discount" if discount.is_none() => discount = Some(p.number()?),
                "values" => cost = p.is_cost()?,
                "discount" | "states" | "actions" | "observations" | "start" => {
                    return parse_error(line, format!("{key}: appears twice or after start"));
                }
                other => return parse_error(line, format!("unknown keyword {other:?}")),
            }
        }
        let Some(discount) = discount else { return p.err("the preamble has no discount") };
        let horizon_comment = |comments: &[String]| {
            comments.iter().find_map(|c| c.strip_prefix("horizon:").and_then(|h| h.trim().parse::<usize>().ok()))
        };
        let mut transitions = Table::new(na, ns);
        let mut observation = Table::new(na, ns);
        // Reward lines per (a, s) selector pattern, in file order.
        let mut reward_lines: Vec<(Sel, Sel, RewardLine)> = Vec::new();
        let mut rows_scratch: Vec<(usize, f64)> = Vec::new();
        while let Some(key) = p.peek() {
            let line = p.line();
            if !p.at_label() {
                return p.err(format!("expected T:, O: or R: but found {key:?}"));
            }
            p.next()?;
            p.colon()?;
            match key {
                "T" | "O" => {
                    let is_t = key == "T";
                    let (cols, names, what) = if is_t { (ns, &si, "state") } else { (no, &oi, "observation") };
                    let a = p.select(&ai, na, "action")?;
                    // The other table's entries count against the same budget.
                    let base = base + (transitions.entries + observation.entries) as f64 * ENTRY_BYTES;
                    let table = if is_t { &mut transitions } else { &mut observation };
                    let base = base - table.entries as f64 * ENTRY_BYTES;
                    let rows = a.count(na) as f64;
                    if p.peek() == Some(":") {
                        p.colon()?;
                        let s = p.select(&si, ns, "state")?;
                        let rows = rows * s.count(ns) as f64;
                        if p.peek() == Some(":") {
                            // T: a : s : s' p
                            p.colon()?;
                            let j = p.select(names, cols, what)?;
                            let v = p.number()?;
                            match j {
                                Sel::One(j) => {
                                    table.reserve(rows, limits, base)?;
                                    table.push(a, s, na, j, v, &mut work)?;
                                }
                                Sel::All => {
                                    rows_scratch.clear();
                                    if v != 0.0 {
                                        table.reserve(rows * cols as f64, limits, base)?;
                                        rows_scratch.extend((0..cols).map(|j| (j, v)));
                                    }
                                    table.set_rows(a, s, na, &rows_scratch, &mut work)?;
                                }
                            }
                        } else {
                            // T: a : s  followed by a row, or `uniform`
                            rows_scratch.clear();
                            if p.peek() == Some("uniform") {
                                p.next()?;
                                table.reserve(rows * cols as f64, limits, base)?;
                                rows_scratch.extend((0..cols).map(|j| (j, 1.0 / cols as f64)));
                            } else {
                                read_row(&mut p, cols, &mut work, &mut rows_scratch)?;
                                table.reserve(rows * rows_scratch.len() as f64, limits, base)?;
                            }
                            table.set_rows(a, s, na, &rows_scratch, &mut work)?;
                        }
                    } else {
                        // T: a  followed by a matrix, `identity` or `uniform`
                        match p.peek() {
                            Some("identity") if is_t => {
                                p.next()?;
                                table.reserve(rows * ns as f64, limits, base)?;
                                for s in 0..ns {
                                    table.set_rows(a, Sel::One(s), na, &[(s, 1.0)], &mut work)?;
                                }
                            }
                            Some("uniform") => {
                                p.next()?;
                                table.reserve(rows * (ns * cols) as f64, limits, base)?;
                                rows_scratch.clear();
                                rows_scratch.extend((0..cols).map(|j| (j, 1.0 / cols as f64)));
                                table.set_rows(a, Sel::All, na, &rows_scratch, &mut work)?;
                            }
                            _ => {
                                for s in 0..ns {
                                    rows_scratch.clear();
                                    read_row(&mut p, cols, &mut work, &mut rows_scratch)?;
                                    table.reserve(rows * rows_scratch.len() as f64, limits, base)?;
                                    table.set_rows(a, Sel::One(s), na, &rows_scratch, &mut work)?;
                                }
                            }
                        }
                    }
                }
                "R" => {
                    let a = p.select(&ai, na, "action")?;
                    p.colon()?;
                    let s = p.select(&si, ns, "state")?;
                    p.colon()?;
                    let s2 = p.select(&si, ns, "state")?;
                    p.colon()?;
                    let o = p.select(&oi, no, "observation")?;
                    let v = p.number()?;
                    // The line sets the reward of every (a, s) it selects: a wildcard is
                    // charged for each of them, as a T or O wildcard is for its rows.
                    work.add(1 + (a.count(na) as u64).saturating_mul(s.count(ns) as u64))?;
                    limits.check_memory(
                        "bytes of the .pomdp model",
                        base + (transitions.entries + observation.entries) as f64 * ENTRY_BYTES
                            + (reward_lines.len() + 1) as f64 * 48.0,
                    )?;
                    reward_lines.push((a, s, RewardLine { s2, o, value: if cost { -v } else { v } }));
                }
                "discount" | "values" | "states" | "actions" | "observations" | "start" => {
                    return parse_error(line, format!("{key}: is only allowed in the preamble"));
                }
                other => return parse_error(line, format!("unknown keyword {other:?}")),
            }
        }
        let comments = std::mem::take(&mut p.lexer.comments);
        let horizon = horizon_comment(&comments);
        let transitions = transitions.finish(na);
        let observation = observation.finish(na);
        let (reward, outcome_reward) = expected_rewards(&reward_lines, &transitions, &observation, ns, &mut work)?;
        let model = Self {
            states,
            actions,
            observations,
            discount,
            horizon,
            start,
            transitions,
            observation,
            reward,
            outcome_reward,
            comments,
        };
        model.validate()?;
        Ok(model)
    }
}

/// `start:` after the state names: probabilities, `uniform` or one state name.
/// Reads one row of `cols` numbers into `row` as its non-zero `(column, value)` entries,
/// one step of work per number.
fn read_row(p: &mut Parser<'_>, cols: usize, work: &mut Meter, row: &mut Vec<(usize, f64)>) -> Result<()> {
    for j in 0..cols {
        work.add(1)?;
        let v = p.number()?;
        if v != 0.0 {
            row.push((j, v));
        }
    }
    Ok(())
}

fn read_start(p: &mut Parser<'_>, si: &HashMap<String, usize>, ns: usize, line: usize) -> Result<Vec<f64>> {
    match p.peek() {
        Some("uniform") => {
            p.next()?;
            return Ok(vec![1.0 / ns as f64; ns]);
        }
        Some(name) if si.contains_key(name) => {
            p.next()?;
            let mut b = vec![0.0; ns];
            b[si[name]] = 1.0;
            return Ok(b);
        }
        _ => {}
    }
    let mut b = Vec::new();
    while b.len() < ns {
        match p.peek() {
            Some(t) if parse_number(t).is_some() => b.push(p.number()?),
            _ => return parse_error(line, format!("start: expected {ns} probabilities, uniform or a state name")),
        }
    }
    if p.peek().is_some_and(|t| parse_number(t).is_some()) {
        return parse_error(line, format!("start: more than {ns} probabilities"));
    }
    Ok(b)
}

/// `R(s, a) = Σ_s' T(s' | s, a)·g(s')` with `g(s') = Σ_o O(o | s', a)·r(s, a, s', o)`,
/// where `r` is the value of the last `R` line that matches; a last line
/// `R: a : s : * : * v` sets `R(s, a) = v` exactly, and a line `R: a : s : s' : * v` that
/// no later line refines sets `g(s') = v` exactly. Each transition entry is visited once
/// per line that can apply to it, and the observation sums are closed-form: a line with
/// `o = *` contributes its value times the mass of the observations that no later line
/// names. The `g` of each transition entry is kept (the outcome rewards) where they are
/// not all equal.
#[allow(clippy::type_complexity)] // the two tables of Pomdp, as they are
fn expected_rewards(
    lines: &[(Sel, Sel, RewardLine)],
    transitions: &[Vec<Vec<(usize, f64)>>],
    observation: &[Vec<Vec<(usize, f64)>>],
    ns: usize,
    work: &mut Meter,
) -> Result<(Vec<Vec<f64>>, Vec<Vec<Vec<f64>>>)> {
    let na = transitions.len();
    let mut reward = vec![vec![0.0; ns]; na];
    let mut outcome = vec![vec![Vec::new(); ns]; na];
    if lines.is_empty() {
        return Ok((reward, outcome));
    }
    // The lines of each (a, s), by selector pattern, as indices in file order.
    let mut all_all: Vec<usize> = Vec::new();
    let mut by_a: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut by_s: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut by_as: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (i, &(a, s, _)) in lines.iter().enumerate() {
        match (a, s) {
            (Sel::All, Sel::All) => all_all.push(i),
            (Sel::One(a), Sel::All) => by_a.entry(a).or_default().push(i),
            (Sel::All, Sel::One(s)) => by_s.entry(s).or_default().push(i),
            (Sel::One(a), Sel::One(s)) => by_as.entry((a, s)).or_default().push(i),
        }
    }
    let empty = Vec::new();
    let mut applicable: Vec<usize> = Vec::new();
    let mut named: Vec<(usize, f64)> = Vec::new();
    for a in 0..na {
        for s in 0..ns {
            applicable.clear();
            for list in [
                &all_all,
                by_a.get(&a).unwrap_or(&empty),
                by_s.get(&s).unwrap_or(&empty),
                by_as.get(&(a, s)).unwrap_or(&empty),
            ] {
                applicable.extend_from_slice(list);
            }
            if applicable.is_empty() {
                continue;
            }
            applicable.sort_unstable();
            // From the last full wildcard on: it overrides every line before it, and if it
            // is the last line, R(s, a) is its value exactly.
            let stop = applicable.iter().rposition(|&i| lines[i].2.s2 == Sel::All && lines[i].2.o == Sel::All);
            let live = &applicable[stop.unwrap_or(0)..];
            if stop.is_some() && live.len() == 1 {
                reward[a][s] = lines[live[0]].2.value;
                continue;
            }
            let mut v = 0.0;
            let mut gs = Vec::with_capacity(transitions[a][s].len());
            for &(s2, t) in &transitions[a][s] {
                work.add(live.len() as u64 + 1)?;
                // g(s') = Σ_o O(o | s')·r(s', o), walking the matching lines from the last.
                named.clear();
                let mut default = None;
                for &i in live.iter().rev() {
                    let l = lines[i].2;
                    if !l.s2.matches(s2) {
                        continue;
                    }
                    match l.o {
                        Sel::All => {
                            default = Some(l.value);
                            break;
                        }
                        Sel::One(o) if !named.iter().any(|&(n, _)| n == o) => named.push((o, l.value)),
                        Sel::One(_) => {}
                    }
                }
                let row = &observation[a][s2];
                let mass = |o: usize| row.binary_search_by_key(&o, |&(j, _)| j).map_or(0.0, |k| row[k].1);
                let g = match default {
                    // Every observation gets the default, exactly.
                    Some(d) if named.is_empty() => d,
                    // Every observation gets the default but the named ones.
                    Some(d) => {
                        let total: f64 = row.iter().map(|&(_, q)| q).sum();
                        let named_mass: f64 = named.iter().map(|&(o, _)| mass(o)).sum();
                        d * (total - named_mass) + named.iter().map(|&(o, r)| mass(o) * r).sum::<f64>()
                    }
                    None => named.iter().map(|&(o, r)| mass(o) * r).sum(),
                };
                v += t * g;
                gs.push(g);
            }
            reward[a][s] = v;
            if gs.iter().any(|g| g.to_bits() != gs[0].to_bits()) {
                outcome[a][s] = gs;
            }
        }
    }
    Ok((reward, outcome))
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values read from text
mod tests {
    use super::*;

    fn model(body: &str) -> Result<Pomdp> {
        let head = "discount: 0.9\nvalues: reward\nstates: a b\nactions: x y\nobservations: p q\nstart: 0.5 0.5\n";
        Pomdp::parse(&format!("{head}{body}"), &Limits::default())
    }

    #[test]
    fn later_entries_overwrite_and_wildcards_apply_once() {
        let p =
            model("T: * uniform\nT: x : a : b 0.0\nT: x : a : a 1.0\nO: * : * : p 1.0\nO: y : b 0.25 0.75\n").unwrap();
        assert_eq!(p.transitions[0][0], vec![(0, 1.0)]);
        assert_eq!(p.transitions[0][1], vec![(0, 0.5), (1, 0.5)]);
        assert_eq!(p.observation[1][1], vec![(0, 0.25), (1, 0.75)]);
        assert_eq!(p.observation[0][0], vec![(0, 1.0)]);
    }

    #[test]
    fn expected_rewards_follow_the_last_matching_line() {
        // From a: T(x) = (0.5, 0.5); O(y | ·) = (0.25, 0.75) everywhere.
        let body = "T: * uniform\nO: * : * 0.25 0.75\n\
                    R: x : a : * : * 1.0\nR: x : a : b : q 5.0\nR: y : * : * : p 2.0\nR: y : b : * : * 7.0\n";
        let p = model(body).unwrap();
        // (x, a): 1 everywhere but (s' = b, o = q) = 5: 1 + 0.5·0.75·4 = 2.5.
        assert_eq!(p.reward[0][0], 2.5);
        // (y, a): only o = p pays 2: 0.25·2.
        assert_eq!(p.reward[1][0], 0.5);
        // (y, b): the last line is a full wildcard: exactly 7.
        assert_eq!(p.reward[1][1], 7.0);
        assert_eq!(p.reward[0][1], 0.0);
    }

    #[test]
    fn names_are_checked() {
        let bad = |names: &str| {
            let text =
                format!("discount: 0.9\nstates: {names}\nactions: 1\nobservations: 1\nT: * identity\nO: * uniform\n");
            Pomdp::parse(&text, &Limits::default())
        };
        for names in ["a a", "a 1", "a uniform", "a T", "a *", "a b:c"] {
            assert!(matches!(bad(names), Err(Error::Parse { line: 2, .. })), "{names}: {:?}", bad(names));
        }
        assert!(bad("a b-c d_e").is_ok());
        assert!(matches!(bad("0"), Err(Error::Parse { line: 2, .. })));
        assert!(is_name("s0") && !is_name("0s") && !is_name("identity") && !is_name(""));
    }
}
