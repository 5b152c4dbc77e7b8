//! `cirl.Human.given`: a human policy given as data, a numpy array or a Python callable,
//! read into the crate's `LiteralHuman::from_table` / `from_policy`, which validate it.

use std::cell::RefCell;
use std::sync::Arc;

use cirl::game::{ObjectiveId, RobotActionId, StateId, Views};
use cirl::human::LiteralHuman;
use pyo3::prelude::*;

use crate::errors::{OrRaise, cirl_error, parameter};
use crate::game::{Game, floats};

/// The layouts of a policy array, named in its errors.
const LAYOUT: &str = "policy[s, a_R, θ, a_H] (or policy[t, s, a_R, θ, a_H] per turn), padded with zeros";

/// The given human of `game`: its file's own (`policy` None), an array or a callable.
pub(crate) fn given(
    py: Python<'_>,
    game: &Game,
    policy: Option<&Bound<'_, PyAny>>,
    per_turn: bool,
) -> PyResult<Arc<LiteralHuman>> {
    match policy {
        None => game.own_human.clone().ok_or_else(|| {
            parameter(py, "Human.given(game) without a policy needs a game with a human of its own (a game file's human_policy section, or a built-in such as redblue)")
        }),
        Some(p) if p.is_callable() => Ok(Arc::new(from_callable(py, game, p, per_turn)?)),
        Some(p) => Ok(Arc::new(from_array(py, game, p)?)),
    }
}

/// A callable `policy(turn, state, robot_action, objective, human_actions)`.
fn from_callable(py: Python<'_>, game: &Game, policy: &Bound<'_, PyAny>, per_turn: bool) -> PyResult<LiteralHuman> {
    let g = &game.compiled;
    let failed: RefCell<Option<PyErr>> = RefCell::new(None);
    let call = |t: usize, s: &String, r: &String, th: &String| -> PyResult<Vec<f64>> {
        let unknown = || cirl_error(py, cirl::Error::Unknown { what: "state", label: s.clone() });
        let sid = g.state_id(s).ok_or_else(unknown)?;
        let rid = g.robot_action_id(sid, r).or_raise(py)?.unwrap_or(RobotActionId::new(0));
        let oid = g.objective_id(th).unwrap_or(ObjectiveId::new(0));
        let n = g.human_actions(sid).or_raise(py)?.len();
        let actions =
            (0..n).map(|h| game.human_obj(py, sid, cirl::game::HumanActionId::new(h))).collect::<PyResult<Vec<_>>>()?;
        let args = (t, game.state_obj(py, sid)?, game.robot_obj(py, sid, rid)?, game.objective_obj(py, oid)?, actions);
        let out = policy.call1(args)?;
        Ok(floats(&out, "the policy's probabilities")?.as_array().iter().copied().collect())
    };
    let made = LiteralHuman::from_policy(g, per_turn, |t, s, r, th| {
        if failed.borrow().is_some() {
            return Vec::new();
        }
        call(t, s, r, th).unwrap_or_else(|e| {
            *failed.borrow_mut() = Some(e);
            Vec::new()
        })
    });
    if let Some(e) = failed.into_inner() {
        return Err(e);
    }
    made.or_raise(py)
}

/// An array of shape `(S, A_R, Θ, A_H)` or `(T, S, A_R, Θ, A_H)`.
fn from_array(py: Python<'_>, game: &Game, policy: &Bound<'_, PyAny>) -> PyResult<LiteralHuman> {
    let g = &game.compiled;
    let t = g.tables();
    let arr = floats(policy, "the given human's policy")?;
    let a = arr.as_array();
    let per_turn = match a.ndim() {
        4 => false,
        5 => true,
        n => {
            let e =
                cirl::Error::LengthMismatch { what: "the axes of a given human's policy array", expected: 4, found: n };
            return Err(cirl_error(py, e));
        }
    };
    let horizon = || t.horizon().ok_or(cirl::Error::MissingHorizon { discount: t.discount() });
    let turns = if per_turn { horizon().or_raise(py)? } else { 1 };
    let states: Vec<StateId> = t.states().collect();
    // The most actions of a state.
    let count = |f: &dyn Fn(StateId) -> cirl::Result<usize>| -> PyResult<usize> {
        states.iter().try_fold(0, |most, &s| f(s).map(|n| most.max(n))).or_raise(py)
    };
    let nr = count(&|s| t.num_robot_actions(s))?;
    let nh = count(&|s| t.num_human_actions(s))?;
    let nt = t.num_objectives();
    let want = [turns, states.len(), nr, nt, nh];
    let names = ["turns", "states", "robot actions", "objectives", "human actions"];
    let skip = usize::from(!per_turn);
    for (axis, (&expected, &found)) in want[skip..].iter().zip(a.shape()).enumerate() {
        if expected != found {
            let (table, layout, axis_name) = ("a given human's policy array", LAYOUT, names[axis + skip]);
            let (context, swapped_with) = (None, None);
            let e =
                cirl::Error::AxisMismatch { table, context, layout, axis, axis_name, expected, found, swapped_with };
            return Err(cirl_error(py, e));
        }
    }
    let a = a.to_shape(want.to_vec()).map_err(|e| parameter(py, format!("the policy array: {e}")))?;
    let mut dense = Vec::new();
    for turn in 0..turns {
        for &s in &states {
            let (ns_r, ns_h) = (t.num_robot_actions(s).or_raise(py)?, t.num_human_actions(s).or_raise(py)?);
            for r in 0..nr {
                for th in 0..nt {
                    for h in 0..nh {
                        let p = a[[turn, s.index(), r, th, h]];
                        if r < ns_r && h < ns_h {
                            dense.push(p);
                        } else if p != 0.0 {
                            let context = format!(
                                "{}state {:?}, robot action {r}, objective {th}: the state has {ns_r} robot and {ns_h} \
                                 human actions",
                                if per_turn { format!("turn {turn}, ") } else { String::new() },
                                g.state(s).or_raise(py)?
                            );
                            let what =
                                "a given human's policy array padding (entries past a state's actions must be 0)";
                            let e =
                                cirl::Error::InvalidProbability { what, context: Some(context), index: h, value: p };
                            return Err(cirl_error(py, e));
                        }
                    }
                }
            }
        }
    }
    LiteralHuman::from_table(g, per_turn, &dense).or_raise(py)
}
