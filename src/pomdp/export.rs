//! CIRL games as flat POMDPs, and the `.pomdp` writer.

use std::collections::HashMap;
use std::fmt::Write as _;

use super::Pomdp;
use crate::error::{Error, Result, check_len, unsupported};
use crate::game::{CirlGame, CompiledGame, StateId, Tables, Views};
use crate::human::{ChoiceRule, LiteralHuman};

/// The most table rows (actions × states) an exported coordinator POMDP may have.
const MAX_COORDINATOR_ROWS: u64 = 50_000_000;

/// The names an export gives a game's states, actions and objectives, each a name of the
/// `.pomdp` format: the game's own ([`Names::of`]) or indices ([`Names::indices`]).
///
/// The POMDP's names are built from them: `t1_<state>_<human action>_<objective>` and so
/// on (see [`Pomdp::literal`] and [`Pomdp::coordinator`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Names {
    states: Vec<String>,
    objectives: Vec<String>,
    human: Vec<Vec<String>>,
    robot: Vec<Vec<String>>,
}

impl Names {
    /// `s0, s1, …` for states, `th0, …` for objectives, `h0, …` and `r0, …` for the human's
    /// and the robot's actions at each state.
    pub fn indices(tables: &Tables) -> Self {
        let n = tables.num_states();
        let per = |k: fn(&Tables, usize) -> usize, p: &str| -> Vec<Vec<String>> {
            (0..n).map(|s| (0..k(tables, s)).map(|i| format!("{p}{i}")).collect()).collect()
        };
        Self {
            states: (0..n).map(|s| format!("s{s}")).collect(),
            objectives: (0..tables.num_objectives()).map(|t| format!("th{t}")).collect(),
            human: per(Tables::nh, "h"),
            robot: per(Tables::nr, "r"),
        }
    }

    /// The game's own names: the `Debug` form of each state, action and objective, with
    /// every run of characters outside `[A-Za-z0-9-]` turned into one `_`, a letter put in
    /// front where it does not start with one, and `-2`, `-3`, … after a name that two
    /// values share (`Counts([0, 2, 1])` becomes `Counts_0_2_1`, `"soup"` becomes `soup`).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::{Names, Pomdp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let p = Pomdp::coordinator(game.tables(), &Names::of(&game))?;
    /// assert!(p.states.contains(&"Counts_0_0_0_th0_2_1".to_string()));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn of<G: CirlGame>(game: &CompiledGame<G>) -> Self {
        let n = game.tables().num_states();
        let mut names = Self { states: Vec::with_capacity(n), objectives: Vec::new(), human: vec![], robot: vec![] };
        for s in 0..n {
            let id = StateId::new(s);
            let (h, r) = (game.human_actions(id).unwrap_or_default(), game.robot_actions(id).unwrap_or_default());
            names.states.push(game.state(id).map_or_else(|_| format!("s{s}"), |v| ident(&format!("{v:?}"), "s")));
            names.human.push(unique(h.iter().map(|a| ident(&format!("{a:?}"), "h")).collect()));
            names.robot.push(unique(r.iter().map(|a| ident(&format!("{a:?}"), "r")).collect()));
        }
        names.states = unique(names.states);
        names.objectives = unique(game.objectives().iter().map(|o| ident(&format!("{o:?}"), "th")).collect());
        names
    }

    /// The name of action index `i` across the live states: the one name they all give it,
    /// else `<prefix><i>`.
    fn shared(&self, tables: &Tables, per: &[Vec<String>], i: usize, prefix: &str) -> String {
        let mut found = (0..self.states.len()).filter(|&s| !tables.terminal_at(s)).filter_map(|s| per[s].get(i));
        match found.next() {
            Some(first) if found.all(|n| n == first) => first.clone(),
            _ => format!("{prefix}{i}"),
        }
    }
}

/// `raw` as a name of the format: runs outside `[A-Za-z0-9-]` become `_`, and `lead` goes
/// in front of a name that does not start with a letter.
fn ident(raw: &str, lead: &str) -> String {
    let parts = raw.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-')).filter(|p| !p.is_empty());
    let mut out = parts.collect::<Vec<_>>().join("_");
    if !out.starts_with(|c: char| c.is_ascii_alphabetic()) || !super::read::is_name(&out) {
        out.insert_str(0, lead);
    }
    out
}

/// `names` with `-2`, `-3`, … after each repeat of an earlier name.
fn unique(names: Vec<String>) -> Vec<String> {
    let mut taken: std::collections::HashSet<String> = std::collections::HashSet::with_capacity(names.len());
    let mut next: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::with_capacity(names.len());
    for n in names {
        let mut name = n.clone();
        while !taken.insert(name.clone()) {
            let i = next.entry(n.clone()).or_insert(2);
            name = format!("{n}-{i}");
            *i += 1;
        }
        out.push(name);
    }
    out
}

/// Interns observation names in order of first use.
#[derive(Default)]
struct Interner {
    index: HashMap<String, usize>,
    names: Vec<String>,
}

impl Interner {
    fn id(&mut self, name: String) -> usize {
        let next = self.names.len();
        *self.index.entry(name).or_insert_with_key(|k| {
            self.names.push(k.clone());
            next
        })
    }
}

/// Adds `(j, p)` to a sparse row, merging a repeated `j`.
pub(super) fn add(row: &mut Vec<(usize, f64)>, j: usize, p: f64) {
    if let Some(e) = row.iter_mut().find(|(k, _)| *k == j) { e.1 += p } else { row.push((j, p)) }
}

/// The robot action index `r` as it acts at `s`: itself, or `s`'s last robot action.
fn clamp(tables: &Tables, s: usize, r: usize) -> usize {
    r.min(tables.nr(s) - 1)
}

/// Sparse rows in index order, as the reader gives them back.
fn sort_rows(table: &mut [Vec<Vec<(usize, f64)>>]) {
    for row in table.iter_mut().flatten() {
        row.sort_by_key(|&(j, _)| j);
    }
}

fn max_robot_actions(tables: &Tables) -> usize {
    (0..tables.num_states()).map(|s| tables.nr(s)).max().unwrap_or(0)
}

fn horizon_comments(tables: &Tables, out: &mut Vec<String>) {
    match tables.horizon() {
        Some(h) => {
            out.push(format!("horizon: {h}"));
            if tables.discount() >= 1.0 {
                out.push(format!(
                    "discount 1: solve with a finite horizon of {h} steps (many solvers need discount < 1)"
                ));
            }
        }
        None => out.push("infinite horizon".to_string()),
    }
}

impl Pomdp {
    /// The coordinator POMDP of the game, for the rational human (see the [module](super)
    /// docs): states `<s>_<θ>`, actions `<a_R>_<δ(θ0)>_<δ(θ1)>…`, observations
    /// `<a_H>_<s'>`, in the given [`Names`] (the robot's and the human's action names are
    /// the ones every state shares, else indices `r<i>`, `h<i>`). There is one observation
    /// per human action and state, since every state of `S × Θ` has its row of `O`.
    ///
    /// `T((s', θ) | (s, θ), (δ, a_R)) = T(s' | s, δ(θ), a_R)`,
    /// `O((a_H, s') | (s', θ), (δ, a_R)) = [a_H = δ(θ)]`,
    /// `R((s, θ), (δ, a_R)) = r(s, δ(θ), a_R; θ)`; terminal states absorb with reward 0.
    ///
    /// # Errors
    /// [`Error::Unsupported`] if `|A_H(s)|` is not the same at every non-terminal state
    /// (the observation could then not be read from the end state);
    /// [`Error::BudgetExceeded`] if actions × states exceeds 5·10^7 (the tables would not
    /// fit in memory; count ChefWorld with 6 objectives and 5 ingredients has
    /// 279 936 × 1 464); [`Error::LengthMismatch`] for names of another game.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::{Names, Pomdp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let p = Pomdp::coordinator(game.tables(), &Names::indices(game.tables()))?;
    /// // One POMDP state per (state, objective); terminal ones absorb.
    /// let (ns, nt) = (game.tables().num_states(), game.tables().num_objectives());
    /// assert_eq!(p.states.len(), ns * nt);
    /// // The rational CIRL cell of Table 1: the human's signal reveals the recipe.
    /// assert!((p.value(2, &cirl::limits::Limits::default())? - 1.0).abs() < 1e-12);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn coordinator(tables: &Tables, names: &Names) -> Result<Self> {
        check_names(tables, names)?;
        let (ns, nt) = (tables.num_states(), tables.num_objectives());
        let live: Vec<usize> = (0..ns).filter(|&s| !tables.terminal_at(s)).collect();
        let nh = live.first().map_or(1, |&s| tables.nh(s));
        if let Some(&s) = live.iter().find(|&&s| tables.nh(s) != nh) {
            let (found, first) = (tables.nh(s), live[0]);
            let reason = format!(
                "state {s} has {found} human actions and state {first} has {nh}; the observation is read from the end \
                 state, so every non-terminal state needs the same number"
            );
            return Err(Error::Unsupported { what: "the coordinator POMDP export", reason });
        }
        let nr = max_robot_actions(tables).max(1);
        let rules = (nh as f64).powi(nt as i32);
        crate::limits::check_budget(
            "coordinator POMDP rows (actions × states)",
            rules * nr as f64 * (ns * nt) as f64,
            MAX_COORDINATOR_ROWS,
            "a fixed limit of the export (MAX_COORDINATOR_ROWS)",
        )?;
        let rules = rules as usize;
        let states: Vec<String> =
            names.states.iter().flat_map(|s| names.objectives.iter().map(move |th| format!("{s}_{th}"))).collect();
        let human: Vec<String> = (0..nh).map(|h| names.shared(tables, &names.human, h, "h")).collect();
        let mut observations = Interner::default();
        let rule_of = |mut k: usize| -> Vec<usize> {
            (0..nt)
                .map(|_| {
                    let h = k % nh;
                    k /= nh;
                    h
                })
                .collect()
        };
        // The observation of (a_H, s), named once.
        let mut seen: Vec<Option<usize>> = vec![None; nh * ns];
        let mut actions = Vec::with_capacity(rules * nr);
        let mut transitions = Vec::with_capacity(rules * nr);
        let mut observation = Vec::with_capacity(rules * nr);
        let mut reward = Vec::with_capacity(rules * nr);
        for k in 0..rules {
            let rule = rule_of(k);
            let hs: Vec<&str> = rule.iter().map(|&h| human[h].as_str()).collect();
            for r in 0..nr {
                actions.push(format!("{}_{}", names.shared(tables, &names.robot, r, "r"), hs.join("_")));
                let mut t_a = vec![Vec::new(); ns * nt];
                let mut o_a = vec![Vec::new(); ns * nt];
                let mut r_a = vec![0.0; ns * nt];
                for s in 0..ns {
                    for (th, &h) in rule.iter().enumerate() {
                        let i = s * nt + th;
                        let o = *seen[h * ns + s]
                            .get_or_insert_with(|| observations.id(format!("{}_{}", human[h], names.states[s])));
                        o_a[i] = vec![(o, 1.0)];
                        if tables.terminal_at(s) {
                            t_a[i] = vec![(i, 1.0)];
                            continue;
                        }
                        let ra = clamp(tables, s, r);
                        let (next, prob) = tables.trans(s, ra, h);
                        for (&sn, &p) in next.iter().zip(prob) {
                            add(&mut t_a[i], sn.index() * nt + th, p);
                        }
                        r_a[i] = tables.reward_at(s, ra, h, th);
                    }
                }
                transitions.push(t_a);
                observation.push(o_a);
                reward.push(r_a);
            }
        }
        let mut start = vec![0.0; ns * nt];
        let s0 = tables.initial_state().index();
        start[s0 * nt..(s0 + 1) * nt].copy_from_slice(tables.prior().as_slice());
        let mut comments = vec![
            "cirl: the coordinator POMDP (Hadfield-Menell et al. 2016) of a CIRL game, rational human".to_string(),
            "states <state>_<objective>; actions <robot action>_<human action for each objective>;".to_string(),
            "observations <human action>_<next state>; terminal states absorb with reward 0".to_string(),
        ];
        horizon_comments(tables, &mut comments);
        sort_rows(&mut transitions);
        Ok(Self {
            states,
            outcome_reward: vec![vec![Vec::new(); ns * nt]; actions.len()],
            actions,
            observations: observations.names,
            discount: tables.discount(),
            horizon: tables.horizon(),
            start,
            transitions,
            observation,
            reward,
            comments,
        })
    }

    /// The POMDP the robot faces with the literal human of the given choice rule (see the
    /// [module](super) docs), in the given [`Names`]: states `t<t>_<a_H>_<s>_<θ>` at turn
    /// `t` in state `s`, reached by the human's action `a_H` (`t0_start_<s0>_<θ>` at the
    /// start); `end_<a_H>_<s>` once the game is over (a terminal state, or the horizon);
    /// actions `<a_R>` (the name every state shares, else `r<i>`); observations
    /// `<a_H>_<s'>`, only those that some transition produces.
    ///
    /// `T((t+1, s', a_H, θ) | (t, s, ·, θ), a_R) = π_lit,t(a_H | s, a_R; θ)·T(s' | s, a_H, a_R)`,
    /// `R((t, s, ·, θ), a_R) = Σ_aH π_lit,t(a_H | s, a_R; θ)·r(s, a_H, a_R; θ)`; the states
    /// `end_…` absorb with reward 0. Without a horizon (γ < 1) the stationary π_lit is used
    /// and `t` is always 0. A state that no transition enters (the start) observes the
    /// first listed observation.
    ///
    /// # Errors
    /// The errors of [`LiteralHuman::new`]; [`Error::LengthMismatch`] for names of another
    /// game.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::{Names, Pomdp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let beta = Boltzmann::new(2.5)?;
    /// let p = Pomdp::literal(game.tables(), &beta, &Names::of(&game))?;
    /// assert_eq!(p.states[0], "t0_start_Counts_0_0_0_th0_2_1");
    /// assert!(p.states.contains(&"t1_Add_0_Counts_1_0_0_th0_2_1".to_string()));
    /// let tree = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
    /// assert!((p.value(2, &cirl::limits::Limits::default())? - tree.expected_value()).abs() < 1e-12);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn literal(tables: &Tables, rule: &dyn ChoiceRule, names: &Names) -> Result<Self> {
        check_names(tables, names)?;
        let lit = LiteralHuman::new(tables, rule)?;
        let nt = tables.num_objectives();
        let layers = tables.horizon().unwrap_or(1);
        let nr = max_robot_actions(tables).max(1);
        // States (t, s, o_in, θ), o_in = START for the start, and (END, o) once the game is
        // over; discovered breadth first. An observation o names (a_H, s').
        const START: usize = usize::MAX;
        const END: usize = usize::MAX;
        type Key = (usize, usize, usize, usize);
        let mut observations = Interner::default();
        // The observation of (s, a_H, s'), named once.
        let mut seen: HashMap<(usize, usize, usize), usize> = HashMap::new();
        let mut index: HashMap<Key, usize> = HashMap::new();
        let mut keys: Vec<Key> = Vec::new();
        let mut at = |key: Key, keys: &mut Vec<Key>| {
            *index.entry(key).or_insert_with(|| {
                keys.push(key);
                keys.len() - 1
            })
        };
        let s0 = tables.initial_state().index();
        if !tables.terminal_at(s0) {
            for th in 0..nt {
                at((0, s0, START, th), &mut keys);
            }
        } else {
            at((END, s0, START, 0), &mut keys);
        }
        let mut rows: Vec<Vec<Vec<(usize, f64, f64)>>> = Vec::new(); // [state][a]: (s', T, r)
        let mut rewards: Vec<Vec<f64>> = Vec::new();
        let mut i = 0;
        while i < keys.len() {
            let (t, s, _, th) = keys[i];
            i += 1;
            if t == END {
                rows.push(vec![vec![(i - 1, 1.0, 0.0)]; nr]);
                rewards.push(vec![0.0; nr]);
                continue;
            }
            let mut per_action = Vec::with_capacity(nr);
            let mut r_row = Vec::with_capacity(nr);
            for r in 0..nr {
                let rr = clamp(tables, s, r);
                let nh_s = tables.nh(s);
                let pi = crate::human::table(lit.policy_block(t, s, rr), nh_s);
                let mut row = Vec::new();
                let mut rew = 0.0;
                for h in 0..nh_s {
                    let p_h = pi[(h, th)];
                    if p_h <= 0.0 {
                        continue;
                    }
                    let r_h = tables.reward_at(s, rr, h, th);
                    rew += p_h * r_h;
                    let (next, prob) = tables.trans(s, rr, h);
                    for (&sn, &p) in next.iter().zip(prob) {
                        let t2 = if tables.horizon().is_some() { t + 1 } else { 0 };
                        let sn = sn.index();
                        let o = *seen
                            .entry((s, h, sn))
                            .or_insert_with(|| observations.id(format!("{}_{}", names.human[s][h], names.states[sn])));
                        let over = tables.terminal_at(sn) || t2 >= layers && tables.horizon().is_some();
                        let key = if over { (END, o, o, 0) } else { (t2, sn, o, th) };
                        // The outcome names a_H, so one outcome has one reward.
                        let j = at(key, &mut keys);
                        match row.iter_mut().find(|e: &&mut (usize, f64, f64)| e.0 == j) {
                            Some(e) => e.1 += p_h * p,
                            None => row.push((j, p_h * p, r_h)),
                        }
                    }
                }
                per_action.push(row);
                r_row.push(rew);
            }
            rows.push(per_action);
            rewards.push(r_row);
        }
        let n = keys.len();
        let obs = observations.names;
        let states: Vec<String> = keys
            .iter()
            .map(|&(t, s, o, th)| match (t, o) {
                (END, START) => "end".to_string(),
                (END, o) => format!("end_{}", obs[o]),
                (t, START) => format!("t{t}_start_{}_{}", names.states[s], names.objectives[th]),
                (t, o) => format!("t{t}_{}_{}", obs[o], names.objectives[th]),
            })
            .collect();
        // The start is never entered: it observes the first observation.
        let observed = |k: usize| if keys[k].2 == START { 0 } else { keys[k].2 };
        let mut transitions = vec![vec![Vec::new(); n]; nr];
        let mut observation = vec![vec![Vec::new(); n]; nr];
        let mut reward = vec![vec![0.0; n]; nr];
        let mut outcome_reward = vec![vec![Vec::new(); n]; nr];
        for a in 0..nr {
            for k in 0..n {
                observation[a][k] = vec![(observed(k), 1.0)];
                let mut row = std::mem::take(&mut rows[k][a]);
                row.sort_by_key(|e| e.0);
                transitions[a][k] = row.iter().map(|&(j, p, _)| (j, p)).collect();
                if row.iter().any(|e| e.2.to_bits() != row[0].2.to_bits()) {
                    outcome_reward[a][k] = row.iter().map(|e| e.2).collect();
                }
                reward[a][k] = rewards[k][a];
            }
        }
        let mut start = vec![0.0; n];
        if tables.terminal_at(s0) {
            start[0] = 1.0;
        } else {
            start[..nt].copy_from_slice(tables.prior().as_slice());
        }
        let mut comments = vec![
            format!("cirl: the literal-human POMDP of a CIRL game, rule {}", crate::human::RuleId::of(rule)),
            "states t<turn>_<human action>_<state>_<objective> (t0_start_<state>_<objective> at the start), and"
                .to_string(),
            "end_<human action>_<state> once the game is over; actions <robot action>; observations".to_string(),
            "<human action>_<next state>".to_string(),
        ];
        horizon_comments(tables, &mut comments);
        Ok(Self {
            states,
            outcome_reward,
            actions: (0..nr).map(|r| names.shared(tables, &names.robot, r, "r")).collect(),
            observations: if obs.is_empty() { vec!["none".to_string()] } else { obs },
            discount: tables.discount(),
            horizon: tables.horizon(),
            start,
            transitions,
            observation,
            reward,
            comments,
        })
    }

    /// The model in Cassandra's `.pomdp` format: the comments, the preamble (`discount`,
    /// `values: reward`, `states`, `actions`, `observations`, `start`), then one
    /// `T: a : s : s' p` and `O: a : s' : o p` line per non-zero entry, and the rewards:
    /// `R: a : s : s' : * r` per non-zero outcome reward where `(a, s)` has
    /// [outcome rewards](Pomdp::outcome_reward), else `R: a : s : * : * r`. Floats are
    /// written in their shortest form that reads back exactly, with digits on both sides
    /// of the point (`0.25`, `2.4e-220`).
    ///
    /// The model is validated first, so that no NaN, infinity or malformed table is
    /// ever written, and every name must be a name of the format
    /// (`[A-Za-z][A-Za-z0-9_-]*`, distinct, not a keyword): what this writes,
    /// [`Pomdp::parse`] reads back to the same model.
    ///
    /// # Errors
    /// The errors of [`Pomdp::validate`]; [`Error::Unsupported`] for a name the format
    /// cannot hold, or a comment with a line break.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::{Names, Pomdp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let mut p = Pomdp::literal(game.tables(), &Boltzmann::new(5.0)?, &Names::of(&game))?;
    /// let text = p.to_cassandra()?;
    /// assert!(text.lines().any(|l| l == "values: reward"));
    /// assert!(text.lines().any(|l| l.starts_with("T: Wait : t0_start_Counts_0_0_0_th0_2_1 : ")));
    /// // Ruin costs 100 on the outcome that ruins, however unlikely the human makes it.
    /// assert!(text.lines().any(|l| l.starts_with("R: Wait : ") && l.ends_with(" : end_Add_0_Ruined : * -100.0")));
    /// p.reward[0][0] = f64::NAN;
    /// assert!(p.to_cassandra().is_err()); // never written
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn to_cassandra(&self) -> Result<String> {
        self.validate()?;
        for (what, names) in [("state", &self.states), ("action", &self.actions), ("observation", &self.observations)] {
            let mut seen = std::collections::HashSet::new();
            for n in names {
                if !super::read::is_name(n) || !seen.insert(n.as_str()) {
                    let why = "is repeated or not a name of the format ([A-Za-z][A-Za-z0-9_-]*, not a keyword)";
                    return Err(unsupported("writing a .pomdp file", format!("the {what} name {n:?} {why}")));
                }
            }
        }
        if let Some(c) = self.comments.iter().find(|c| c.contains('\n')) {
            return Err(unsupported("writing a .pomdp file", format!("the comment {c:?} has a line break")));
        }
        let mut out = String::new();
        for c in &self.comments {
            let _ = writeln!(out, "# {c}");
        }
        let _ = writeln!(out, "discount: {}", float(self.discount));
        let _ = writeln!(out, "values: reward");
        let _ = writeln!(out, "states: {}", self.states.join(" "));
        let _ = writeln!(out, "actions: {}", self.actions.join(" "));
        let _ = writeln!(out, "observations: {}", self.observations.join(" "));
        let start: Vec<String> = self.start.iter().map(|&p| float(p)).collect();
        let _ = writeln!(out, "start: {}", start.join(" "));
        out.push('\n');
        for (key, table, columns) in
            [("T", &self.transitions, &self.states), ("O", &self.observation, &self.observations)]
        {
            for (a, per) in table.iter().enumerate() {
                for (s, row) in per.iter().enumerate() {
                    for &(j, p) in row {
                        let (a, s, j) = (&self.actions[a], &self.states[s], &columns[j]);
                        let _ = writeln!(out, "{key}: {a} : {s} : {j} {}", float(p));
                    }
                }
            }
        }
        for (a, per) in self.reward.iter().enumerate() {
            for (s, &r) in per.iter().enumerate() {
                let outcomes = &self.outcome_reward[a][s];
                if outcomes.is_empty() {
                    if r != 0.0 {
                        let _ = writeln!(out, "R: {} : {} : * : * {}", self.actions[a], self.states[s], float(r));
                    }
                    continue;
                }
                for (&(s2, _), &r) in self.transitions[a][s].iter().zip(outcomes) {
                    if r != 0.0 {
                        let (a, s, s2) = (&self.actions[a], &self.states[s], &self.states[s2]);
                        let _ = writeln!(out, "R: {a} : {s} : {s2} : * {}", float(r));
                    }
                }
            }
        }
        Ok(out)
    }
}

/// Whether `names` are of the game of `tables`.
fn check_names(tables: &Tables, names: &Names) -> Result<()> {
    let n = tables.num_states();
    check_len("export names: states", n, names.states.len())?;
    check_len("export names: objectives", tables.num_objectives(), names.objectives.len())?;
    for s in 0..n {
        check_len("export names: human actions", tables.nh(s), names.human[s].len())?;
        check_len("export names: robot actions", tables.nr(s), names.robot[s].len())?;
    }
    Ok(())
}

/// A float as the format wants it, in the shortest form that reads back to the same
/// value: plain (`0.25`) or with an exponent (`2.4e-220`), whichever is shorter, with
/// digits on both sides of the point (`1.0`, `1.0e-7`).
pub(crate) fn float(x: f64) -> String {
    let point = |s: String| -> String {
        let (mantissa, exp) = s.split_once('e').map_or((s.as_str(), None), |(m, e)| (m, Some(e)));
        let mantissa = if mantissa.contains('.') { mantissa.to_string() } else { format!("{mantissa}.0") };
        exp.map_or(mantissa.clone(), |e| format!("{mantissa}e{e}"))
    };
    let (plain, exp) = (point(format!("{x}")), point(format!("{x:e}")));
    if exp.len() < plain.len() { exp } else { plain }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // a round trip must be exact
mod tests {
    use super::float;

    #[test]
    fn floats_have_digits_on_both_sides_of_the_point() {
        assert_eq!(float(1.0), "1.0");
        assert_eq!(float(-100.0), "-100.0");
        assert_eq!(float(0.25), "0.25");
        assert_eq!(float(1e-7), "1.0e-7");
        assert_eq!(float(1234.5), "1234.5");
        assert_eq!(float(1e21), "1.0e21");
        assert_eq!(float(-2.4e-220), "-2.4e-220");
        for x in [0.1 + 0.2, 1e-300, f64::MIN_POSITIVE, 5e-324, f64::MAX, -1.7053415211512995e-216, 123456789.0] {
            assert_eq!(float(x).parse::<f64>().unwrap(), x, "{x:e}");
            assert!(float(x).len() <= 24, "{}", float(x));
        }
    }
}
