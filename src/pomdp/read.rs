//! A small reader of Cassandra's `.pomdp` format.

use std::collections::HashMap;

use super::Pomdp;
use crate::error::{Error, Result};

#[derive(Debug, Clone, PartialEq)]
struct Token {
    text: String,
    line: usize,
}

fn tokenize(text: &str) -> (Vec<Token>, Vec<String>) {
    let mut tokens = Vec::new();
    let mut comments = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let (body, comment) = match raw.find('#') {
            Some(k) => (&raw[..k], Some(raw[k + 1..].trim())),
            None => (raw, None),
        };
        if let Some(c) = comment {
            comments.push(c.to_string());
        }
        for word in body.split_whitespace() {
            let mut rest = word;
            while let Some(k) = rest.find(':') {
                if k > 0 {
                    tokens.push(Token { text: rest[..k].to_string(), line: i + 1 });
                }
                tokens.push(Token { text: ":".to_string(), line: i + 1 });
                rest = &rest[k + 1..];
            }
            if !rest.is_empty() {
                tokens.push(Token { text: rest.to_string(), line: i + 1 });
            }
        }
    }
    (tokens, comments)
}

const KEYWORDS: [&str; 9] = ["discount", "values", "states", "actions", "observations", "start", "T", "O", "R"];

struct Parser {
    tokens: Vec<Token>,
    pos: usize,
}

/// A name, an index or `*`, resolved against one of the model's name lists.
#[derive(Clone, Copy)]
enum Sel {
    All,
    One(usize),
}

impl Sel {
    fn iter(self, n: usize) -> Box<dyn Iterator<Item = usize>> {
        match self {
            Sel::All => Box::new(0..n),
            Sel::One(i) => Box::new(std::iter::once(i)),
        }
    }
}

impl Parser {
    fn line(&self) -> usize {
        self.tokens.get(self.pos).or(self.tokens.last()).map_or(0, |t| t.line)
    }
    fn err<T>(&self, message: impl Into<String>) -> Result<T> {
        Err(Error::Parse { line: self.line(), message: message.into() })
    }
    fn peek(&self) -> Option<&str> {
        self.tokens.get(self.pos).map(|t| t.text.as_str())
    }
    fn next(&mut self) -> Result<String> {
        match self.tokens.get(self.pos) {
            Some(t) => {
                self.pos += 1;
                Ok(t.text.clone())
            }
            None => self.err("unexpected end of input"),
        }
    }
    fn colon(&mut self) -> Result<()> {
        let t = self.next()?;
        if t == ":" { Ok(()) } else { self.err(format!("expected ':' but found {t:?}")) }
    }
    /// Whether the token at `pos` starts a new section (a keyword followed by ':').
    fn at_section(&self) -> bool {
        matches!(self.peek(), Some(k) if KEYWORDS.contains(&k))
            && self.tokens.get(self.pos + 1).is_some_and(|t| t.text == ":")
    }
    fn number(&mut self) -> Result<f64> {
        let t = self.next()?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => {
                self.pos -= 1;
                self.err(format!("expected a number but found {t:?}"))
            }
        }
    }
    fn numbers(&mut self, n: usize) -> Result<Vec<f64>> {
        (0..n).map(|_| self.number()).collect()
    }
    /// A name list (`N` or names) up to the next section.
    fn names(&mut self, prefix: &str) -> Result<Vec<String>> {
        let mut out = Vec::new();
        while self.peek().is_some() && !self.at_section() {
            out.push(self.next()?);
        }
        if out.len() == 1
            && let Ok(n) = out[0].parse::<usize>()
        {
            return Ok((0..n).map(|i| format!("{prefix}{i}")).collect());
        }
        if out.is_empty() {
            return self.err("an empty name list");
        }
        Ok(out)
    }
    fn select(&mut self, names: &HashMap<String, usize>, n: usize, what: &str) -> Result<Sel> {
        let t = self.next()?;
        if t == "*" {
            return Ok(Sel::All);
        }
        if let Some(&i) = names.get(&t) {
            return Ok(Sel::One(i));
        }
        match t.parse::<usize>() {
            Ok(i) if i < n => Ok(Sel::One(i)),
            _ => {
                self.pos -= 1;
                self.err(format!("unknown {what} {t:?}"))
            }
        }
    }
}

fn set(row: &mut Vec<(usize, f64)>, j: usize, p: f64) {
    match row.iter_mut().find(|(k, _)| *k == j) {
        Some(e) => e.1 = p,
        None => row.push((j, p)),
    }
}

/// Sets a sparse matrix entry table[a][s] row from a `T`/`O` entry's selectors and values.
fn fill(table: &mut [Vec<Vec<(usize, f64)>>], a: Sel, s: Option<Sel>, cols: usize, values: &Values) {
    let (na, rows) = (table.len(), table.first().map_or(0, Vec::len));
    for ai in a.iter(na) {
        match (s, values) {
            (Some(si), Values::Entry(j, p)) => {
                for s in si.iter(rows) {
                    for c in j.iter(cols) {
                        set(&mut table[ai][s], c, *p);
                    }
                }
            }
            (Some(si), Values::Row(v)) => {
                for s in si.iter(rows) {
                    table[ai][s] = v.iter().copied().enumerate().collect();
                }
            }
            (None, Values::Matrix(m)) => {
                for (s, row) in m.chunks(cols).enumerate() {
                    table[ai][s] = row.iter().copied().enumerate().collect();
                }
            }
            _ => unreachable!("the parser pairs selectors and values"),
        }
    }
}

enum Values {
    Entry(Sel, f64),
    Row(Vec<f64>),
    Matrix(Vec<f64>),
}

impl Pomdp {
    /// Reads a model in Cassandra's `.pomdp` format.
    ///
    /// Supported: the preamble (`discount`, `values: reward|cost`, `states`, `actions`,
    /// `observations` as a count or names, `start` as probabilities, `uniform` or one
    /// state name); `T` and `O` entries as single entries `T: a : s : s' p`, rows
    /// `T: a : s` + `|S|` numbers, or matrices `T: a` + `|S|²` numbers / `identity` /
    /// `uniform`; `R: a : s : s' : o r` entries. Names, indices and `*` select. Later
    /// entries overwrite earlier ones. A comment `# horizon: H` sets
    /// [`Pomdp::horizon`]. The model is validated.
    ///
    /// # Errors
    /// [`Error::Parse`] with the line number for anything outside that grammar, and the
    /// errors of [`Pomdp::validate`].
    ///
    /// # Example
    /// ```
    /// use cirl::pomdp::Pomdp;
    /// let text = "discount: 0.95\nvalues: reward\nstates: 2\nactions: stay go\nobservations: 1\n\
    ///             start: 1.0 0.0\nT: stay identity\nT: go : * : 1 1.0\nO: * uniform\nR: go : 0 : * : * 1.0\n";
    /// let p = Pomdp::parse(text)?;
    /// assert_eq!((p.states.len(), p.actions[1].as_str()), (2, "go"));
    /// assert_eq!(p.value(1)?, 1.0);
    /// assert!(matches!(Pomdp::parse("discount: x"), Err(cirl::Error::Parse { line: 1, .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn parse(text: &str) -> Result<Self> {
        let (tokens, comments) = tokenize(text);
        let horizon = comments.iter().find_map(|c| c.strip_prefix("horizon:").and_then(|h| h.trim().parse().ok()));
        let mut p = Parser { tokens, pos: 0 };
        let mut discount = None;
        let mut cost = false;
        let (mut states, mut actions, mut observations) = (None, None, None);
        let mut start_tokens: Option<(usize, Vec<String>)> = None;
        // Preamble.
        while p.at_section() && !matches!(p.peek(), Some("T" | "O" | "R")) {
            let key = p.next()?;
            p.colon()?;
            match key.as_str() {
                "discount" => discount = Some(p.number()?),
                "values" => {
                    cost = match p.next()?.as_str() {
                        "reward" => false,
                        "cost" => true,
                        other => return p.err(format!("values must be reward or cost, not {other:?}")),
                    }
                }
                "states" => states = Some(p.names("s")?),
                "actions" => actions = Some(p.names("a")?),
                "observations" => observations = Some(p.names("o")?),
                "start" => {
                    let line = p.line();
                    let mut v = Vec::new();
                    while p.peek().is_some() && !p.at_section() {
                        v.push(p.next()?);
                    }
                    start_tokens = Some((line, v));
                }
                _ => unreachable!("at_section only matches keywords"),
            }
        }
        let need = |x: Option<Vec<String>>, what: &str, p: &Parser| match x {
            Some(v) => Ok(v),
            None => p.err(format!("the preamble has no {what}")),
        };
        let states = need(states, "states", &p)?;
        let actions = need(actions, "actions", &p)?;
        let observations = need(observations, "observations", &p)?;
        let discount = match discount {
            Some(d) => d,
            None => return p.err("the preamble has no discount"),
        };
        let (ns, na, no) = (states.len(), actions.len(), observations.len());
        let index = |names: &[String]| -> HashMap<String, usize> {
            names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect()
        };
        let (si, ai, oi) = (index(&states), index(&actions), index(&observations));
        let start = match start_tokens {
            None => vec![1.0 / ns as f64; ns],
            Some((line, v)) => {
                if v.len() == 1 && v[0] == "uniform" {
                    vec![1.0 / ns as f64; ns]
                } else if v.len() == 1 && si.contains_key(&v[0]) {
                    let mut b = vec![0.0; ns];
                    b[si[&v[0]]] = 1.0;
                    b
                } else if v.len() == ns {
                    v.iter()
                        .map(|x| x.parse::<f64>())
                        .collect::<std::result::Result<Vec<_>, _>>()
                        .map_err(|_| Error::Parse { line, message: "start: expected probabilities".to_string() })?
                } else {
                    return Err(Error::Parse {
                        line,
                        message: format!("start: expected {ns} probabilities, uniform or a state name"),
                    });
                }
            }
        };
        let mut transitions = vec![vec![Vec::new(); ns]; na];
        let mut observation = vec![vec![Vec::new(); ns]; na];
        // Reward entries per (a, s), in file order: (s', o, value).
        type RewardEntry = (Sel, Sel, f64);
        let mut rewards: Vec<Vec<Vec<RewardEntry>>> = vec![vec![Vec::new(); ns]; na];
        while let Some(key) = p.peek().map(str::to_string) {
            if !p.at_section() {
                return p.err(format!("expected T:, O: or R: but found {key:?}"));
            }
            p.next()?;
            p.colon()?;
            match key.as_str() {
                "T" | "O" => {
                    let (cols, names, what) = if key == "T" { (ns, &si, "state") } else { (no, &oi, "observation") };
                    let a = p.select(&ai, na, "action")?;
                    let values;
                    let mut s = None;
                    if p.peek() == Some(":") {
                        p.colon()?;
                        s = Some(p.select(&si, ns, "state")?);
                        if p.peek() == Some(":") {
                            p.colon()?;
                            let j = p.select(names, cols, what)?;
                            values = Values::Entry(j, p.number()?);
                        } else {
                            values = Values::Row(p.numbers(cols)?);
                        }
                    } else {
                        values = match p.peek() {
                            Some("identity") if key == "T" => {
                                p.next()?;
                                Values::Matrix((0..ns * ns).map(|k| if k / ns == k % ns { 1.0 } else { 0.0 }).collect())
                            }
                            Some("uniform") => {
                                p.next()?;
                                Values::Matrix(vec![1.0 / cols as f64; ns * cols])
                            }
                            _ => Values::Matrix(p.numbers(ns * cols)?),
                        };
                    }
                    let table = if key == "T" { &mut transitions } else { &mut observation };
                    fill(table, a, s, cols, &values);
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
                    let v = if cost { -v } else { v };
                    for a in a.iter(na) {
                        for s in s.iter(ns) {
                            rewards[a][s].push((s2, o, v));
                        }
                    }
                }
                _ => return p.err(format!("{key}: is only allowed in the preamble")),
            }
        }
        for row in transitions.iter_mut().chain(observation.iter_mut()).flatten() {
            row.retain(|&(_, q)| q != 0.0);
            row.sort_by_key(|&(j, _)| j);
        }
        // R(s, a) = Σ_s' T(s' | s, a) Σ_o O(o | s', a)·r(s, a, s', o), the last matching entry.
        let mut reward = vec![vec![0.0; ns]; na];
        for a in 0..na {
            for s in 0..ns {
                let entries = &rewards[a][s];
                match entries.last() {
                    None => continue,
                    // `R: a : s : * : * r` overrides everything before it: R(s, a) = r exactly.
                    Some(&(Sel::All, Sel::All, v)) => {
                        reward[a][s] = v;
                        continue;
                    }
                    Some(_) => {}
                }
                let r_of = |s2: usize, o: usize| {
                    entries
                        .iter()
                        .rev()
                        .find(|(es2, eo, _)| {
                            matches!(es2, Sel::All) || matches!(es2, Sel::One(x) if *x == s2)
                        } && (matches!(eo, Sel::All) || matches!(eo, Sel::One(x) if *x == o)))
                        .map_or(0.0, |e| e.2)
                };
                let mut v = 0.0;
                for &(s2, t) in &transitions[a][s] {
                    for &(o, q) in &observation[a][s2] {
                        v += t * q * r_of(s2, o);
                    }
                }
                reward[a][s] = v;
            }
        }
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
            comments,
        };
        model.validate()?;
        Ok(model)
    }
}
