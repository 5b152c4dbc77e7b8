//! CIRL games as flat POMDPs, and the `.pomdp` writer.

use std::collections::HashMap;
use std::fmt::Write as _;

use super::Pomdp;
use crate::error::{Error, Result};
use crate::game::Tables;
use crate::human::{ChoiceRule, LiteralHuman};

/// The most table rows (actions × states) an exported coordinator POMDP may have.
const MAX_COORDINATOR_ROWS: u64 = 50_000_000;

/// Adds `(j, p)` to a sparse row, merging a repeated `j`.
fn add(row: &mut Vec<(usize, f64)>, j: usize, p: f64) {
    match row.iter_mut().find(|(k, _)| *k == j) {
        Some(e) => e.1 += p,
        None => row.push((j, p)),
    }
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
    /// docs): states `s<s>_th<θ>`, actions `r<a_R>_h<δ(θ0)>_<δ(θ1)>…`, observations
    /// `h<a_H>_s<s'>`.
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
    /// 279 936 × 1 464).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::Pomdp;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let p = Pomdp::coordinator(game.tables())?;
    /// // One POMDP state per (state, objective); terminal ones absorb.
    /// let (ns, nt) = (game.tables().num_states(), game.tables().num_objectives());
    /// assert_eq!(p.states.len(), ns * nt);
    /// // The rational CIRL cell of Table 1: the human's signal reveals the recipe.
    /// assert!((p.value(2, &cirl::limits::Limits::default())? - 1.0).abs() < 1e-12);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn coordinator(tables: &Tables) -> Result<Self> {
        let (ns, nt) = (tables.num_states(), tables.num_objectives());
        let live: Vec<usize> = (0..ns).filter(|&s| !tables.terminal_at(s)).collect();
        let nh = live.first().map_or(1, |&s| tables.nh(s));
        if let Some(&s) = live.iter().find(|&&s| tables.nh(s) != nh) {
            return Err(Error::Unsupported {
                what: "the coordinator POMDP export",
                reason: format!(
                    "state {s} has {} human actions and state {} has {nh}; the observation is read from the end state, \
                     so every non-terminal state needs the same number",
                    tables.nh(s),
                    live[0]
                ),
            });
        }
        let nr = max_robot_actions(tables).max(1);
        let rules = (nh as f64).powi(nt as i32);
        crate::solver::plans::check_budget(
            "coordinator POMDP rows (actions × states)",
            rules * nr as f64 * (ns * nt) as f64,
            MAX_COORDINATOR_ROWS,
            "a fixed limit of the export (MAX_COORDINATOR_ROWS)",
        )?;
        let rules = rules as usize;
        let states: Vec<String> = (0..ns).flat_map(|s| (0..nt).map(move |th| format!("s{s}_th{th}"))).collect();
        let observations: Vec<String> = (0..nh).flat_map(|h| (0..ns).map(move |s| format!("h{h}_s{s}"))).collect();
        let rule_of = |mut k: usize| -> Vec<usize> {
            (0..nt)
                .map(|_| {
                    let h = k % nh;
                    k /= nh;
                    h
                })
                .collect()
        };
        let mut actions = Vec::with_capacity(rules * nr);
        let mut transitions = Vec::with_capacity(rules * nr);
        let mut observation = Vec::with_capacity(rules * nr);
        let mut reward = Vec::with_capacity(rules * nr);
        for k in 0..rules {
            let rule = rule_of(k);
            let hs: Vec<String> = rule.iter().map(|h| h.to_string()).collect();
            for r in 0..nr {
                actions.push(format!("r{r}_h{}", hs.join("_")));
                let mut t_a = vec![Vec::new(); ns * nt];
                let mut o_a = vec![Vec::new(); ns * nt];
                let mut r_a = vec![0.0; ns * nt];
                for s in 0..ns {
                    for (th, &h) in rule.iter().enumerate() {
                        let i = s * nt + th;
                        o_a[i] = vec![(h * ns + s, 1.0)];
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
            "states s<s>_th<objective>; actions r<robot action>_h<human action for each objective>;".to_string(),
            "observations h<human action>_s<next state>; terminal states absorb with reward 0".to_string(),
        ];
        horizon_comments(tables, &mut comments);
        sort_rows(&mut transitions);
        Ok(Self {
            states,
            actions,
            observations,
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
    /// [module](super) docs): states `t<t>_s<s>_h<a_H>_th<θ>` (`h` is `x` at the start)
    /// and `end`; actions `r<a_R>`; observations `h<a_H>_s<s'>` and `none`.
    ///
    /// `T((t+1, s', a_H, θ) | (t, s, ·, θ), a_R) = π_lit,t(a_H | s, a_R; θ)·T(s' | s, a_H, a_R)`,
    /// `R((t, s, ·, θ), a_R) = Σ_aH π_lit,t(a_H | s, a_R; θ)·r(s, a_H, a_R; θ)`; a terminal
    /// next state or the horizon leads to `end`. Without a horizon (γ < 1) the stationary
    /// π_lit is used and `t` is always 0.
    ///
    /// # Errors
    /// The errors of [`LiteralHuman::new`].
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::Pomdp;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let beta = Boltzmann::new(2.5)?;
    /// let p = Pomdp::literal(game.tables(), &beta)?;
    /// let tree = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
    /// assert!((p.value(2, &cirl::limits::Limits::default())? - tree.expected_value()).abs() < 1e-12);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn literal(tables: &Tables, rule: &dyn ChoiceRule) -> Result<Self> {
        let lit = LiteralHuman::new(tables, rule)?;
        let (ns, nt) = (tables.num_states(), tables.num_objectives());
        let layers = tables.horizon().unwrap_or(1);
        let nh = (0..ns).map(|s| tables.nh(s)).max().unwrap_or(0);
        let nr = max_robot_actions(tables).max(1);
        // States (t, s, h_in, θ), h_in = nh for the start; discovered breadth first.
        type Key = (usize, usize, usize, usize);
        let mut index: HashMap<Key, usize> = HashMap::new();
        let mut keys: Vec<Key> = Vec::new();
        let end = usize::MAX;
        let s0 = tables.initial_state().index();
        if !tables.terminal_at(s0) {
            for th in 0..nt {
                index.insert((0, s0, nh, th), keys.len());
                keys.push((0, s0, nh, th));
            }
        }
        let mut rows: Vec<Vec<Vec<(usize, f64)>>> = Vec::new(); // [state][a] with `end` unresolved
        let mut rewards: Vec<Vec<f64>> = Vec::new();
        let mut i = 0;
        while i < keys.len() {
            let (t, s, _, th) = keys[i];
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
                    rew += p_h * tables.reward_at(s, rr, h, th);
                    let (next, prob) = tables.trans(s, rr, h);
                    for (&sn, &p) in next.iter().zip(prob) {
                        let t2 = if tables.horizon().is_some() { t + 1 } else { 0 };
                        let sn = sn.index();
                        let dest = if tables.terminal_at(sn) || t2 >= layers && tables.horizon().is_some() {
                            end
                        } else {
                            let key = (t2, sn, h, th);
                            *index.entry(key).or_insert_with(|| {
                                keys.push(key);
                                keys.len() - 1
                            })
                        };
                        add(&mut row, dest, p_h * p);
                    }
                }
                per_action.push(row);
                r_row.push(rew);
            }
            rows.push(per_action);
            rewards.push(r_row);
            i += 1;
        }
        let n = keys.len() + 1; // + end
        let end_i = keys.len();
        let mut states: Vec<String> = keys
            .iter()
            .map(|&(t, s, h, th)| {
                let h = if h == nh { "x".to_string() } else { h.to_string() };
                format!("t{t}_s{s}_h{h}_th{th}")
            })
            .collect();
        states.push("end".to_string());
        let mut observations: Vec<String> = (0..nh).flat_map(|h| (0..ns).map(move |s| format!("h{h}_s{s}"))).collect();
        observations.push("none".to_string());
        let none = nh * ns;
        let obs_of = |k: usize| -> usize {
            if k == end_i {
                return none;
            }
            let (_, s, h, _) = keys[k];
            if h == nh { none } else { h * ns + s }
        };
        let mut transitions = vec![vec![Vec::new(); n]; nr];
        let mut observation = vec![vec![Vec::new(); n]; nr];
        let mut reward = vec![vec![0.0; n]; nr];
        for a in 0..nr {
            for k in 0..n {
                observation[a][k] = vec![(obs_of(k), 1.0)];
                if k == end_i {
                    transitions[a][k] = vec![(end_i, 1.0)];
                    continue;
                }
                transitions[a][k] = rows[k][a].iter().map(|&(d, p)| (if d == end { end_i } else { d }, p)).collect();
                reward[a][k] = rewards[k][a];
            }
        }
        let mut start = vec![0.0; n];
        if tables.terminal_at(s0) {
            start[end_i] = 1.0;
        } else {
            start[..nt].copy_from_slice(tables.prior().as_slice());
        }
        let mut comments = vec![
            format!("cirl: the literal-human POMDP of a CIRL game, rule {}", crate::human::RuleId::of(rule)),
            "states t<turn>_s<s>_h<human action that led here, x at the start>_th<objective>, and end;".to_string(),
            "actions r<robot action>; observations h<human action>_s<next state>, and none".to_string(),
        ];
        horizon_comments(tables, &mut comments);
        sort_rows(&mut transitions);
        Ok(Self {
            states,
            actions: (0..nr).map(|r| format!("r{r}")).collect(),
            observations,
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
    /// `T: a : s : s' p`, `O: a : s' : o p` and `R: a : s : * : * r` line per non-zero
    /// entry. Floats always have digits on both sides of the point.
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
    /// use cirl::pomdp::Pomdp;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let mut p = Pomdp::literal(game.tables(), &Rational)?;
    /// let text = p.to_cassandra()?;
    /// assert!(text.lines().any(|l| l == "values: reward"));
    /// assert!(text.lines().any(|l| l.starts_with("T: r0 : t0_s0_hx_th0 : ")));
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
                    return Err(Error::Unsupported {
                        what: "writing a .pomdp file",
                        reason: format!(
                            "the {what} name {n:?} is repeated or not a name of the format ([A-Za-z][A-Za-z0-9_-]*, not a keyword)"
                        ),
                    });
                }
            }
        }
        if let Some(c) = self.comments.iter().find(|c| c.contains('\n')) {
            return Err(Error::Unsupported {
                what: "writing a .pomdp file",
                reason: format!("the comment {c:?} has a line break"),
            });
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
        for (a, per) in self.transitions.iter().enumerate() {
            for (s, row) in per.iter().enumerate() {
                for &(s2, p) in row {
                    let _ =
                        writeln!(out, "T: {} : {} : {} {}", self.actions[a], self.states[s], self.states[s2], float(p));
                }
            }
        }
        for (a, per) in self.observation.iter().enumerate() {
            for (s, row) in per.iter().enumerate() {
                for &(o, p) in row {
                    let _ = writeln!(
                        out,
                        "O: {} : {} : {} {}",
                        self.actions[a],
                        self.states[s],
                        self.observations[o],
                        float(p)
                    );
                }
            }
        }
        for (a, per) in self.reward.iter().enumerate() {
            for (s, &r) in per.iter().enumerate() {
                if r != 0.0 {
                    let _ = writeln!(out, "R: {} : {} : * : * {}", self.actions[a], self.states[s], float(r));
                }
            }
        }
        Ok(out)
    }
}

/// A float as the format wants it: digits on both sides of the point, no exponent
/// (Rust's `Display` never writes one and round-trips exactly).
pub(crate) fn float(x: f64) -> String {
    let s = format!("{x}");
    if s.contains('.') { s } else { format!("{s}.0") }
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
        assert_eq!(float(1e-7), "0.0000001");
        assert_eq!(float(0.1 + 0.2).parse::<f64>().unwrap(), 0.1 + 0.2);
    }
}
