//! A human policy given as data: [`LiteralHuman::from_policy`] and
//! [`LiteralHuman::from_table`].
//!
//! The given human plays the role the literal human's table plays for a rule: a fixed
//! likelihood `π_H(a_H | t, s, a_R; θ)` that does not depend on the robot's belief. Only
//! the policy is the user's; `Q` and `V` are computed for it, as [`LiteralHuman::new`]
//! computes them for a rule's policy, so that every getter of the table stays meaningful.

use std::hash::Hasher;

use nalgebra::DVectorView;

use super::{LiteralHuman, LiteralModel, iterate, q_value};
use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, ObjectiveId, RobotActionId, StateId, Tables, Views};
use crate::hash::FxHasher;
use crate::human::rules::RuleId;
use crate::limits::{Limits, bytes};

/// The layout of a dense given policy, named in its errors.
const LAYOUT: &str = "policy[t][s][a_R][θ][a_H] (t only if per turn; a state's own actions, terminal states omitted)";

impl LiteralHuman {
    /// The human whose policy is given: `policy(t, s, a_R, θ)` is the distribution
    /// `π_H(· | t, s, a_R; θ)` over the human actions of `s`, in the game's order
    /// ([`CirlGame::human_actions`]).
    ///
    /// With `per_turn = false` the policy is stationary and is asked once per
    /// `(s, a_R, θ)` with `t = 0`; with `per_turn = true` it is asked at every turn
    /// `t < H` of the game's horizon. Terminal states are not asked. Each answer is checked
    /// once, here: a distribution, with zeros (and point masses) allowed.
    ///
    /// `Q` and `V` are those of the given policy with the robot best-responding for the
    /// true θ (the definition of `Q_lit` and `V_lit` with the rule replaced by the given
    /// policy):
    ///
    /// - `Q_t(s, a_H, a_R; θ) = r(s, a_H, a_R; θ) + γ·Σ_s' T(s' | s, a_H, a_R)·V_t+1(s'; θ)`,
    /// - `V_t(s; θ) = max_aR Σ_aH π_H,t(a_H | s, a_R; θ)·Q_t(s, a_H, a_R; θ)`,
    ///
    /// zero at the horizon and in terminal states, by backward induction; a game without a
    /// horizon takes the stationary `V` by value iteration until `max |ΔV| ≤`
    /// [`tol::LITERAL_RESIDUAL`](crate::tol::LITERAL_RESIDUAL). Its
    /// [`rule`](Self::rule) is [`RuleId::Given`], a fingerprint of the game and of every
    /// probability, so that two given humans are the same exactly when their numbers are.
    /// [`HumanModel::given`](crate::human::HumanModel::given) makes it the human of a
    /// solve; [`humans::Literal::new`](crate::eval::humans::Literal::new) plays it.
    ///
    /// # Errors
    /// For the first bad row, named in the context by its turn, state, robot action and
    /// objective in the game's own labels (`Debug`):
    /// [`Error::AxisMismatch`] for a row whose length is not `|A_H(s)|`;
    /// [`Error::InvalidProbability`] for a NaN, infinite or negative entry;
    /// [`Error::NotADistribution`] for a row that does not sum to 1 within
    /// [`tol::DISTRIBUTION_SUM`](crate::tol::DISTRIBUTION_SUM).
    /// Also [`Error::MissingHorizon`] for `per_turn` in a game without a horizon;
    /// [`Error::BudgetExceeded`] if the tables would not fit in the game's memory budget
    /// (checked before they are allocated) or the value iteration passes its work budget;
    /// [`Error::NonFinite`] for a value that overflows; [`Error::NotConverged`] after
    /// [`tol::LITERAL_MAX_SWEEPS`](crate::tol::LITERAL_MAX_SWEEPS) sweeps.
    ///
    /// # Example
    /// A deterministic human on Table 1 who always adds the first ingredient her recipe
    /// needs. The robot, who knows her rule, reads her first answer.
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::human::LiteralHuman;
    /// use cirl::game::RobotActionId;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let lit = LiteralHuman::from_policy(&game, false, |_, _, _, _| vec![1.0, 0.0, 0.0, 0.0])?;
    /// assert!(lit.is_given() && !lit.depends_on_turn());
    /// let s0 = game.tables().initial_state();
    /// assert_eq!(lit.policy(1, s0, RobotActionId::new(0))?[(0, 2)], 1.0);
    /// // A row that is not a distribution is refused, and named.
    /// let bad = LiteralHuman::from_policy(&game, false, |_, _, _, _| vec![0.5, 0.0, 0.0, 0.0]);
    /// assert!(matches!(bad, Err(cirl::Error::NotADistribution { .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn from_policy<G: CirlGame>(
        game: &CompiledGame<G>,
        per_turn: bool,
        mut policy: impl FnMut(usize, &G::State, &G::RobotAction, &G::Objective) -> Vec<f64>,
    ) -> Result<Self> {
        let tables = game.tables();
        let label = |t, s, r, th| row_label(game, per_turn, t, s, r, th);
        build(tables, game.limits(), per_turn, &label, |t, s, r, th, out| {
            let state = StateId::new(s);
            let row = policy(
                t,
                game.state(state)?,
                game.robot_action(state, RobotActionId::new(r))?,
                game.objective(ObjectiveId::new(th))?,
            );
            if row.len() != out.len() {
                return Err(Error::AxisMismatch {
                    table: "a given human's policy",
                    context: Some(label(t, s, r, th)),
                    layout: LAYOUT,
                    axis: if per_turn { 4 } else { 3 },
                    axis_name: "human actions",
                    expected: out.len(),
                    found: row.len(),
                    swapped_with: None,
                });
            }
            out.copy_from_slice(&row);
            Ok(())
        })
    }

    /// [`from_policy`](Self::from_policy) from a dense table, in the layout of the crate's
    /// tables: for each turn (if `per_turn`, `t < H`), each non-terminal state in id order,
    /// each of its robot actions, each objective, the `|A_H(s)|` probabilities of the
    /// state's human actions. Its length is `layers·Σ_s |A_R(s)|·|A_H(s)|·|Θ|`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] (`"a given human's policy table"`) for a table of another
    /// length (checked before anything is allocated); then those of
    /// [`from_policy`](Self::from_policy).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::human::LiteralHuman;
    /// use cirl::game::RobotActionId;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let literal = LiteralHuman::new(game.tables(), &Boltzmann::new(5.0)?)?;
    /// // The Boltzmann table's own numbers, given back as data, at every turn.
    /// let (t, mut dense) = (game.tables(), Vec::new());
    /// for turn in 0..2 {
    ///     for s in t.states() {
    ///         for r in 0..t.num_robot_actions(s)? {
    ///             dense.extend(literal.policy(turn, s, RobotActionId::new(r))?.iter());
    ///         }
    ///     }
    /// }
    /// let given = LiteralHuman::from_table(&game, true, &dense)?;
    /// let s0 = game.tables().initial_state();
    /// assert_eq!(given.policy(1, s0, RobotActionId::new(2))?, literal.policy(1, s0, RobotActionId::new(2))?);
    /// assert!(LiteralHuman::from_table(&game, true, &dense[1..]).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn from_table<G: CirlGame>(game: &CompiledGame<G>, per_turn: bool, table: &[f64]) -> Result<Self> {
        let tables = game.tables();
        let per_layer = tables.num_pairs() * tables.num_objectives();
        let layers =
            if per_turn { tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })? } else { 1 };
        let expected = layers.checked_mul(per_layer).ok_or(Error::LengthMismatch {
            what: "a given human's policy table",
            expected: usize::MAX,
            found: table.len(),
        })?;
        crate::error::check_len("a given human's policy table", expected, table.len())?;
        let label = |t, s, r, th| row_label(game, per_turn, t, s, r, th);
        build(tables, game.limits(), per_turn, &label, |t, s, r, th, out| {
            let nh = out.len();
            let at = t * per_layer + (tables.pair_offset[s] + r * nh) * tables.num_objectives() + th * nh;
            out.copy_from_slice(&table[at..at + nh]);
            Ok(())
        })
    }

    /// The same stationary policy `π(a_H | s, a_R; θ)` as a given human of `game`, a game
    /// of the same states and actions (the game it was given for, with another horizon
    /// or prior, say): its Q and V are computed again for `game`. A rule's stationary
    /// table becomes the given policy of its numbers.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for a policy that depends on the turn (it was given for its
    /// game's turns); [`Error::LengthMismatch`] for a game of other states or actions
    /// (checked state by state, before its rows are read); then those of
    /// [`from_table`](Self::from_table).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::human::LiteralHuman;
    /// use cirl::game::RobotActionId;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let own = LiteralHuman::from_policy(&game, false, |_, _, _, _| vec![1.0, 0.0, 0.0, 0.0])?;
    /// let longer = game.with_horizon(Some(3))?;
    /// let moved = own.given_on(&longer)?;
    /// let (s0, r) = (game.tables().initial_state(), RobotActionId::new(1));
    /// assert_eq!(moved.horizon(), Some(3));
    /// assert_eq!(moved.policy(2, s0, r)?, own.policy(0, s0, r)?);
    /// // Given per turn, it was given for two turns only.
    /// let per_turn = LiteralHuman::from_policy(&game, true, |_, _, _, _| vec![1.0, 0.0, 0.0, 0.0])?;
    /// assert!(matches!(per_turn.given_on(&longer), Err(cirl::Error::Unsupported { .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn given_on<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<Self> {
        if self.depends_on_turn() {
            return Err(Error::Unsupported {
                what: "moving a policy that depends on the turn to another game",
                reason: "it was given for its own game's turns".into(),
            });
        }
        let t = game.tables();
        crate::error::check_len("states of the game the policy moves to", self.n_human.len(), t.num_states())?;
        let mut dense = Vec::new();
        for s in t.states() {
            let (i, nh) = (s.index(), t.num_human_actions(s)?);
            crate::error::check_len("robot actions of a state", self.n_robot[i], t.num_robot_actions(s)?)?;
            crate::error::check_len("human actions of a state", self.n_human[i], nh)?;
            for r in 0..self.n_robot[i] {
                // (a_H × θ), column-major: θ by θ, as `from_table` reads it.
                dense.extend(self.policy(0, s, RobotActionId::new(r))?.iter());
            }
        }
        LiteralHuman::from_table(game, false, &dense)
    }

    /// The numbers the table holds (its policy, Q and value layers), for a memory check.
    pub(crate) fn stored_floats(&self) -> f64 {
        let sum = |layers: &[Vec<f64>]| layers.iter().map(Vec::len).sum::<usize>() as f64;
        sum(&self.policy) + sum(&self.q) + sum(&self.value)
    }

    /// Whether the policy was given as data ([`from_policy`](Self::from_policy)) rather
    /// than computed from a choice rule.
    pub fn is_given(&self) -> bool {
        matches!(self.rule, RuleId::Given(_))
    }

    /// Whether the policy may differ between turns: a given policy given per turn, or a
    /// rule's time-indexed table with more than one turn.
    pub fn depends_on_turn(&self) -> bool {
        if self.is_given() { self.given_per_turn } else { self.policy.len() > 1 }
    }
}

/// The name of a row of a given policy in the game's labels.
fn row_label<G: CirlGame>(game: &CompiledGame<G>, per_turn: bool, t: usize, s: usize, r: usize, th: usize) -> String {
    let state = StateId::new(s);
    let show = |x: Result<String>| x.unwrap_or_else(|_| "?".into());
    let s_label = show(game.state(state).map(|x| format!("{x:?}")));
    let r_label = show(game.robot_action(state, RobotActionId::new(r)).map(|x| format!("{x:?}")));
    let o_label = show(game.objective(ObjectiveId::new(th)).map(|x| format!("{x:?}")));
    let turn = if per_turn { format!("turn {t}, ") } else { String::new() };
    format!("{turn}state {s_label}, robot action {r_label}, objective {o_label}")
}

/// The given human's table: the policy from `row` (one `(t, s, a_R, θ)` at a time, each
/// checked), then `Q` and `V` for it.
fn build(
    tables: &Tables,
    limits: &Limits,
    per_turn: bool,
    label: &dyn Fn(usize, usize, usize, usize) -> String,
    mut row: impl FnMut(usize, usize, usize, usize, &mut [f64]) -> Result<()>,
) -> Result<LiteralHuman> {
    let horizon = tables.horizon();
    if per_turn && horizon.is_none() {
        return Err(Error::MissingHorizon { discount: tables.discount() });
    }
    let (ns, nt) = (tables.num_states(), tables.num_objectives());
    let entries = tables.num_pairs() * nt;
    // The tables' size before they are allocated, as the rule's table counts it: (H + 1)
    // value layers and H policy and Q layers (one of each without a horizon).
    let layers = horizon.map_or(1.0, |h| h as f64);
    let floats = (layers + 1.0) * (ns * nt) as f64 + 2.0 * layers * entries as f64;
    limits.check_memory("bytes of the given human's tables", bytes::<f64>(floats) + 72.0 * layers)?;
    let given_layers = if per_turn { horizon.unwrap_or(1) } else { 1 };
    let mut policy = vec![vec![0.0; entries]; given_layers];
    let mut hash = FxHasher::default();
    hash.write_u64(tables.fingerprint());
    hash.write_u64(u64::from(per_turn));
    hash.write_u64(horizon.map_or(u64::MAX, |h| h as u64));
    for (t, layer) in policy.iter_mut().enumerate() {
        for s in (0..ns).filter(|&s| !tables.terminal_at(s)) {
            let nh = tables.nh(s);
            for r in 0..tables.nr(s) {
                for th in 0..nt {
                    let at = (tables.pair_offset[s] + r * nh) * nt + th * nh;
                    let out = &mut layer[at..at + nh];
                    row(t, s, r, th, out)?;
                    crate::prob::check_distribution("a given human's policy", Some(&|| label(t, s, r, th)), out)?;
                }
            }
        }
        for p in layer.iter() {
            hash.write_u64(p.to_bits());
        }
    }
    let mut out = LiteralHuman::empty(tables, RuleId::Given(hash.finish()), LiteralModel::TimeIndexed);
    out.given_per_turn = per_turn;
    match horizon {
        Some(h) => {
            if !per_turn {
                let layer = policy.pop().unwrap_or_default();
                policy = vec![layer; h];
            }
            out.value = vec![vec![0.0; ns * nt]; h + 1];
            out.q = vec![vec![0.0; entries]; h];
            for t in (0..h).rev() {
                let (now, later) = out.value.split_at_mut(t + 1);
                given_sweep(tables, &policy[t], &later[0], &mut out.q[t], &mut now[t])?;
            }
        }
        None => {
            let mut q = vec![0.0; entries];
            let pi = &policy[0];
            let (v, sweeps) = iterate(tables, limits, "the given human's value iteration", |v, next| {
                given_sweep(tables, pi, v, &mut q, next)
            })?;
            out.q = vec![q];
            out.value = vec![v];
            out.sweeps = sweeps;
        }
    }
    out.policy = policy;
    Ok(out)
}

/// One backward step for a fixed policy layer `pi`: `q` and `v_now` from `v_next`, for
/// every state, with the numbers of the rule's backward step (`backup_state`) when `pi`
/// is the rule's policy.
fn given_sweep(tables: &Tables, pi: &[f64], v_next: &[f64], q: &mut [f64], v_now: &mut [f64]) -> Result<()> {
    let nt = tables.num_objectives();
    let gamma = tables.discount();
    for s in 0..tables.num_states() {
        let now = &mut v_now[s * nt..(s + 1) * nt];
        if tables.terminal_at(s) {
            now.fill(0.0);
            continue;
        }
        let (nr, nh) = (tables.nr(s), tables.nh(s));
        let base = tables.pair_offset[s] * nt;
        for (th, v) in now.iter_mut().enumerate() {
            let mut best = f64::NEG_INFINITY;
            for r in 0..nr {
                let col = base + r * nh * nt + th * nh;
                for h in 0..nh {
                    q[col + h] =
                        q_value(tables, (s, r, h, th), gamma, |sn| v_next[sn * nt + th], "a given human's Q value")?;
                }
                let val = DVectorView::from_slice(&pi[col..col + nh], nh)
                    .dot(&DVectorView::from_slice(&q[col..col + nh], nh));
                best = best.max(val);
            }
            *v = best;
        }
    }
    Ok(())
}
