//! The `human_policy` section of a game file: a human given as data, `π_H(a_H | s, a_R; θ)`
//! (optionally per turn), read by names into a [`LiteralHuman`]
//! ([`LiteralHuman::from_policy`]).

use std::collections::HashMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::{Fail, GameFile, Seg, check_distribution, fail, index_of, is_false, key, select};
use crate::game::{CompiledGame, TabularGame, Views};
use crate::human::LiteralHuman;

/// The `human_policy` section: the rows of a given human's policy.
///
/// Every reachable non-terminal state, each of its robot actions and each objective (and,
/// with `per_turn`, each turn before the horizon) must be given by some row; a row that
/// leaves out `robot`, `objective` or `turn` gives every one, and a later row overrides an
/// earlier one, as the file's `rewards` do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanPolicySection {
    /// Whether the policy depends on the turn (rows may then name a `turn`; the game needs
    /// a horizon). Default false: one stationary policy.
    #[serde(default, skip_serializing_if = "is_false")]
    pub per_turn: bool,
    /// The rows.
    pub rows: Vec<PolicyRow>,
}

/// One row of a [`HumanPolicySection`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyRow {
    /// The state's name (a non-terminal state).
    pub state: String,
    /// The robot action (default every one of the state's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// The objective (default every one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    /// The turn, `0 ≤ t < horizon`, only with `per_turn` (default every turn).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn: Option<usize>,
    /// `π_H(· | s, a_R; θ)`: an array over the state's human actions in their order, or an
    /// object of `name: probability` (the actions it does not name have probability 0).
    pub policy: Value,
}

/// The given human of a parsed file's section, for the file's compiled `game`.
pub(super) fn read(
    f: &GameFile,
    section: &HumanPolicySection,
    game: &CompiledGame<TabularGame>,
) -> Result<LiteralHuman, Fail> {
    let root = || vec![key("human_policy")];
    let turns = match (section.per_turn, f.horizon) {
        (false, _) => 1,
        (true, Some(h)) => h,
        (true, None) => {
            return fail([root(), vec![key("per_turn")]].concat(), "a policy per turn needs the game's horizon");
        }
    };
    // The rows are expanded to one entry per (t, s, a_R, θ) before they are checked: their
    // size, from the file's horizon, is checked against the memory budget first (about
    // 64 bytes an entry, its key and its row).
    let tables = game.tables();
    let entries = turns as f64 * (tables.num_pairs() * tables.num_objectives()) as f64;
    game.limits()
        .check_memory("bytes of the human_policy section's rows", 64.0 * entries)
        .map_err(|e| (root(), e.to_string()))?;
    let names: Vec<String> = f.states.iter().map(|s| s.name.clone()).collect();
    let states = index_of(&names);
    let objectives = index_of(&f.objectives);
    // (turn, file state, robot action, objective) → the row's probabilities.
    let mut given: HashMap<(usize, usize, usize, usize), Vec<f64>> = HashMap::new();
    for (i, row) in section.rows.iter().enumerate() {
        let at = |field: &str| [root(), vec![key("rows"), Seg::Index(i), key(field)]].concat();
        let s = *states.get(row.state.as_str()).ok_or((at("state"), format!("no state is named {:?}", row.state)))?;
        let st = &f.states[s];
        if st.terminal {
            return fail(at("state"), format!("state {:?} is terminal: the human does not act there", row.state));
        }
        let robots = select(&st.robot_actions, &index_of(&st.robot_actions), &row.robot, at("robot"), "robot action")?;
        let thetas = select(&f.objectives, &objectives, &row.objective, at("objective"), "objective")?;
        let ts: Vec<usize> = match (row.turn, section.per_turn) {
            (Some(_), false) => return fail(at("turn"), "a row names a turn, but the section's per_turn is false"),
            (Some(t), true) if t >= turns => {
                return fail(at("turn"), format!("turn {t} is at or past the horizon {turns}"));
            }
            (Some(t), true) => vec![t],
            (None, _) => (0..turns).collect(),
        };
        let p = probabilities(&row.policy, &st.human_actions, at("policy"))?;
        for &t in &ts {
            for &r in &robots {
                for &th in &thetas {
                    given.insert((t, s, r, th), p.clone());
                }
            }
        }
    }
    // Every (t, s, a_R, θ) the compiled game reaches must be given.
    let tables = game.tables();
    for s in tables.states() {
        let name = game.state(s).map_err(|e| (root(), e.to_string()))?;
        let fs = states[name.as_str()];
        for (r, robot) in f.states[fs].robot_actions.iter().enumerate() {
            for (th, objective) in f.objectives.iter().enumerate() {
                for t in 0..turns {
                    if !given.contains_key(&(t, fs, r, th)) {
                        let turn = if section.per_turn { format!(" at turn {t}") } else { String::new() };
                        return fail(
                            [root(), vec![key("rows")]].concat(),
                            format!(
                                "no row gives the human's policy at state {name:?}, robot action {robot:?}, objective \
                                 {objective:?}{turn}"
                            ),
                        );
                    }
                }
            }
        }
    }
    let robot_index: Vec<HashMap<&str, usize>> = f.states.iter().map(|st| index_of(&st.robot_actions)).collect();
    LiteralHuman::from_policy(game, section.per_turn, |t, s, r, th| {
        let fs = states[s.as_str()];
        given[&(t, fs, robot_index[fs][r.as_str()], objectives[th.as_str()])].clone()
    })
    .map_err(|e| (root(), e.to_string()))
}

/// A row's probabilities over `actions`: an array in their order or an object by name.
fn probabilities(v: &Value, actions: &[String], path: Vec<Seg>) -> Result<Vec<f64>, Fail> {
    let number = |x: &Value, at: Vec<Seg>| x.as_f64().ok_or((at, format!("probability {x} is not a number")));
    let p = match v {
        Value::Array(xs) => {
            if xs.len() != actions.len() {
                let message =
                    format!("{} probabilities for the state's {} human actions {actions:?}", xs.len(), actions.len());
                return fail(path, message);
            }
            xs.iter()
                .enumerate()
                .map(|(i, x)| number(x, [path.clone(), vec![Seg::Index(i)]].concat()))
                .collect::<Result<_, _>>()?
        }
        Value::Object(map) => {
            let index = index_of(actions);
            let mut p = vec![0.0; actions.len()];
            for (n, x) in map {
                let at = [path.clone(), vec![key(n)]].concat();
                let i = *index
                    .get(n.as_str())
                    .ok_or((at.clone(), format!("no human action is named {n:?} (there are {actions:?})")))?;
                p[i] = number(x, at)?;
            }
            p
        }
        other => return fail(path, format!("expected an array or an object of probabilities, found {other}")),
    };
    check_distribution(&p, path)?;
    Ok(p)
}

/// The section that gives `human`'s policy on `game`, by the names of `table` (the game's
/// [`TabularGame::from_compiled`] form, state for state): per turn if the policy depends on
/// the turn, one row per state where every robot action and objective get the same row,
/// else one per objective or per (robot action, objective), each as an object of the
/// actions with positive probability.
pub(super) fn section(
    game: &CompiledGame<TabularGame>,
    table: &TabularGame,
    human: &LiteralHuman,
) -> crate::Result<HumanPolicySection> {
    let tables = game.tables();
    let per_turn = human.depends_on_turn();
    let turns = if per_turn { tables.horizon().unwrap_or(1) } else { 1 };
    let (states, objectives) = (table.states(), table.objective_names());
    let mut rows = Vec::new();
    for t in 0..turns {
        for s in tables.states() {
            let st = &states[s.index()];
            if st.terminal {
                continue;
            }
            // policy[r] is the (a_H × θ) block of robot action r, a column per θ.
            let policy = (0..st.robot_actions.len())
                .map(|r| human.policy(t, s, crate::game::RobotActionId::new(r)))
                .collect::<crate::Result<Vec<_>>>()?;
            let column = |r: usize, th: usize| policy[r].column(th);
            // Two rows that are the same to the bit.
            let same = |(r, th): (usize, usize), (r0, th0): (usize, usize)| {
                column(r, th).iter().zip(column(r0, th0).iter()).all(|(x, y)| x.to_bits() == y.to_bits())
            };
            let (nr, nt) = (policy.len(), objectives.len());
            let row = |robot: Option<usize>, objective: Option<usize>| {
                let p = column(robot.unwrap_or(0), objective.unwrap_or(0));
                let named = st.human_actions.iter().zip(p.iter()).filter(|(_, x)| **x > 0.0);
                PolicyRow {
                    state: st.name.clone(),
                    robot: robot.map(|r| st.robot_actions[r].clone()),
                    objective: objective.map(|th| objectives[th].clone()),
                    turn: per_turn.then_some(t),
                    policy: Value::Object(named.map(|(n, x)| (n.clone(), (*x).into())).collect()),
                }
            };
            if (0..nr).all(|r| (0..nt).all(|th| same((r, th), (0, 0)))) {
                rows.push(row(None, None));
                continue;
            }
            for th in 0..nt {
                if (0..nr).all(|r| same((r, th), (0, th))) {
                    rows.push(row(None, Some(th)));
                } else {
                    rows.extend((0..nr).map(|r| row(Some(r), Some(th))));
                }
            }
        }
    }
    Ok(HumanPolicySection { per_turn, rows })
}
