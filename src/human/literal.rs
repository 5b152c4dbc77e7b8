//! The literal human of the "standard IRL" baseline, in two variants ([`LiteralModel`]).

use nalgebra::{DMatrixView, DVectorView};

use super::rules::{self, ChoiceContext, ChoiceRule, RuleId};
use crate::error::{Error, Result, check_id, unsupported};
use crate::game::{ObjectiveId, RobotActionId, StateId, Tables};
use crate::limits::{Limits, bytes};
use crate::tol;

mod given;

/// Which Q table the literal human applies her choice rule to.
///
/// Both variants describe a human who acts as if the robot already knew θ; they differ in
/// how she values the future.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum LiteralModel {
    /// The time-indexed `Q_lit,t` of the game itself (its γ and horizon), the human
    /// following her own rule in later turns: the crate's literal human since 0.1
    /// ([`LiteralHuman::new`]).
    #[default]
    TimeIndexed,
    /// The authors' IRL baseline: one time-independent table, the infinite-horizon optimal
    /// Q of the full-information team game with the human's own discount γ_H
    /// ([`LiteralHuman::team_optimal`]):
    /// `Q*(s, a_H, a_R; θ) = r(s, a_H, a_R; θ) + γ_H·Σ_s' T(s' | s, a_H, a_R)·max_{a_R', a_H'} Q*(s', a_H', a_R'; θ)`,
    /// zero after a terminal state. With γ_H = 0.95 it gives the four IRL cells of the
    /// paper's Table 1.
    TeamOptimal {
        /// γ_H, in `[0, 1)`.
        discount: f64,
    },
}

impl LiteralModel {
    /// The authors' IRL baseline with discount γ_H.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`"literal discount"`) unless `0 ≤ γ_H < 1`: at γ_H = 1
    /// the infinite-horizon value need not exist.
    ///
    /// # Example
    /// ```
    /// use cirl::human::LiteralModel;
    /// assert_eq!(LiteralModel::team_optimal(0.95)?, LiteralModel::TeamOptimal { discount: 0.95 });
    /// assert!(LiteralModel::team_optimal(1.0).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn team_optimal(discount: f64) -> Result<Self> {
        let model = Self::TeamOptimal { discount };
        model.validate()?;
        Ok(model)
    }

    /// Checks the parameters (a `TeamOptimal` built by hand may hold any γ_H).
    ///
    /// # Errors
    /// As [`team_optimal`](Self::team_optimal).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Self::TimeIndexed => Ok(()),
            Self::TeamOptimal { discount } if (0.0..1.0).contains(&discount) => Ok(()),
            Self::TeamOptimal { discount } => {
                Err(Error::InvalidParameter { name: "literal discount", value: discount, expected: "0 ≤ γ_H < 1" })
            }
        }
    }
}

/// The literal human: she acts as if the robot already knew θ.
///
/// Two variants ([`LiteralModel`]); this section describes the default, time-indexed one
/// ([`new`](Self::new)); [`team_optimal`](Self::team_optimal) describes the other. A table
/// can also hold a policy given as data, not derived from a rule
/// ([`from_policy`](Self::from_policy), [`from_table`](Self::from_table)), with `Q` and `V`
/// computed for it by the same equations.
///
/// `π_lit,t(· | s, a_R; θ) = rule(Q_lit,t(s, ·, a_R; θ))`, where `Q_lit` is the
/// time-indexed Q of the full-information team game for θ:
///
/// - `Q_lit,t(s, a_H, a_R; θ) = r(s, a_H, a_R; θ) + γ·Σ_s' T(s' | s, a_H, a_R)·V_lit,t+1(s'; θ)`,
/// - `V_lit,t(s; θ) = max_aR Σ_aH π_lit,t(a_H | s, a_R; θ)·Q_lit,t(s, a_H, a_R; θ)`,
///
/// with `V_lit = 0` at the horizon and in terminal states: the robot is optimal for θ and
/// the human follows the same rule in later turns. With a [`Boltzmann`](super::Boltzmann)
/// rule this is `π_lit ∝ exp(β·Q_lit)`. The policy does not depend on the robot's belief,
/// so under this model it is a fixed likelihood for eq. 2.
///
/// Tables are `|A_H(s)| × |Θ|` matrices, as everywhere in the crate (column θ is the
/// policy of θ).
///
/// # Example
/// ```
/// use cirl::game::{CompiledGame, HumanActionId, ObjectiveId, RobotActionId};
/// use cirl::{domains::CountChefWorld, human::{LiteralHuman, Rational}};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let lit = LiteralHuman::new(game.tables(), &Rational)?;
/// let s0 = game.tables().initial_state();
/// // Every recipe is reachable in two turns by a team that knows θ.
/// assert_eq!(lit.value(0, s0)?.as_slice(), &[1.0, 1.0, 1.0, 1.0]);
/// assert_eq!(lit.horizon(), Some(2));
/// // The robot adds ingredient 0: for recipe (2,0,2) the human adds 0 or 2 (uniform over
/// // the best), for (0,2,1) she cannot save the dish and is indifferent.
/// let pi = lit.policy(0, s0, RobotActionId::new(1))?;
/// assert_eq!(pi.shape(), (4, 4)); // |A_H| × |Θ|
/// assert_eq!((pi[(1, 3)], pi[(3, 3)]), (0.5, 0.5));
/// assert_eq!(lit.q(0, s0, RobotActionId::new(1))?[(1, 3)], 1.0);
/// assert!(lit.policy(2, s0, RobotActionId::new(0)).is_err()); // turn 2 is the horizon
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LiteralHuman {
    rule: RuleId,
    /// A user's rule this table was prepared for, kept alive so that its address, the
    /// rule's identity, stays its own while the table lives.
    #[cfg_attr(feature = "serde", serde(skip))]
    keep: KeepAlive,
    horizon: Option<usize>,
    num_objectives: usize,
    n_human: Vec<usize>,
    n_robot: Vec<usize>,
    pair_offset: Vec<usize>,
    /// `policy[t]`: every (s, a_R) block, laid out as the tables' rewards; one layer if
    /// stationary.
    policy: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    /// `value[t][s·|Θ| + θ]`, for `t ∈ 0..=horizon`; one layer if stationary.
    value: Vec<Vec<f64>>,
    /// Sweeps of value iteration for a stationary table (0 for a finite horizon).
    sweeps: usize,
    fingerprint: u64,
    #[cfg_attr(feature = "serde", serde(default))]
    model: LiteralModel,
    /// For a given policy ([`from_policy`](Self::from_policy)): whether it was given per
    /// turn (its policy layers are then the user's, else one layer repeated).
    #[cfg_attr(feature = "serde", serde(default))]
    given_per_turn: bool,
}

impl LiteralHuman {
    /// Computes `π_lit`, `Q_lit` and `V_lit` by backward induction over the game's horizon.
    ///
    /// A game without a horizon (γ < 1) gets the stationary table: `V_lit` by value
    /// iteration until `max |ΔV| ≤` [`tol::LITERAL_RESIDUAL`], and then the same `π_lit`
    /// at every turn.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] if the tables (`H + 1` value layers and `H` policy and Q
    /// layers) would not fit in the default memory budget ([`crate::limits`]; a game's
    /// own with [`new_in`](Self::new_in)`(tables, rule, game.limits())`), or a
    /// stationary table's value iteration passes the work budget (`|pairs|·|Θ|` steps a
    /// sweep);
    /// [`Error::NonFinite`] if a value overflows (rewards near `f64::MAX` summed over
    /// turns), at any turn and state of the table, including pairs of turn and state the
    /// game never reaches (the table covers them all); [`Error::NotConverged`] if the stationary iteration has not converged after
    /// [`tol::LITERAL_MAX_SWEEPS`] sweeps (the soft-max operator is not always a
    /// contraction); the errors of a rule whose output is not a distribution.
    ///
    /// # Example
    /// ```
    /// use cirl::game::{CompiledGame, RobotActionId, StateId};
    /// use cirl::{domains::CountChefWorld, human::{Boltzmann, LiteralHuman}};
    /// let w = CountChefWorld::table1().with_discount(0.9, None)?;
    /// let g = CompiledGame::new(&w)?;
    /// let lit = LiteralHuman::new(g.tables(), &Boltzmann::new(2.0)?)?;
    /// assert_eq!(lit.horizon(), None);
    /// assert!(lit.sweeps() > 0);
    /// // A stationary table is the same at every turn.
    /// let (s, r) = (StateId::new(0), RobotActionId::new(0));
    /// assert_eq!(lit.policy(0, s, r)?, lit.policy(7, s, r)?);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn new(tables: &Tables, rule: &dyn ChoiceRule) -> Result<Self> {
        Self::new_in(tables, rule, &Limits::default())
    }

    /// [`new`](Self::new) within `limits`, for instance a game's
    /// ([`CompiledGame::limits`](crate::game::CompiledGame::limits)).
    ///
    /// # Errors
    /// As [`new`](Self::new), against `limits`.
    pub fn new_in(tables: &Tables, rule: &dyn ChoiceRule, limits: &Limits) -> Result<Self> {
        let nt = tables.num_objectives();
        let ns = tables.num_states();
        let entries = tables.num_pairs() * nt;
        let mut out = Self::empty(tables, RuleId::of(rule), LiteralModel::TimeIndexed);
        // The tables' size, before they are allocated: (H + 1) value layers and H policy
        // and Q layers (one of each for a stationary table).
        let layers = tables.horizon().map_or(1.0, |h| h as f64);
        let floats = (layers + 1.0) * (ns * nt) as f64 + 2.0 * layers * entries as f64;
        limits.check_memory("bytes of the literal human's tables", bytes::<f64>(floats) + 72.0 * layers)?;
        match tables.horizon() {
            Some(horizon) => {
                out.value = vec![vec![0.0; ns * nt]; horizon + 1];
                out.policy = vec![vec![0.0; entries]; horizon];
                out.q = vec![vec![0.0; entries]; horizon];
                for t in (0..horizon).rev() {
                    let (now, later) = out.value.split_at_mut(t + 1);
                    sweep(tables, rule, &later[0], &mut out.q[t], &mut out.policy[t], &mut now[t])?;
                }
            }
            None => {
                let (mut q, mut pi) = (vec![0.0; entries], vec![0.0; entries]);
                let (v, sweeps) =
                    iterate(tables, limits, "the stationary literal human's value iteration", |v, next| {
                        sweep(tables, rule, v, &mut q, &mut pi, next)
                    })?;
                out = Self { policy: vec![pi], q: vec![q], value: vec![v], sweeps, ..out };
            }
        }
        Ok(out)
    }

    /// The authors' IRL baseline ([`LiteralModel::TeamOptimal`]): one time-independent
    /// table, used at every turn of the game.
    ///
    /// - `V*(s; θ) = max_{a_R, a_H} Q*(s, a_H, a_R; θ)`, zero at terminal states, by value
    ///   iteration over every state until `max |ΔV*| ≤` [`tol::LITERAL_RESIDUAL`];
    /// - `Q*(s, a_H, a_R; θ) = r(s, a_H, a_R; θ) + γ_H·Σ_s' T(s' | s, a_H, a_R)·V*(s'; θ)`:
    ///   both agents act optimally for θ from the next step on;
    /// - `π(· | s, a_R; θ) = rule(Q*(s, ·, a_R; θ))`, with a [`Boltzmann`](super::Boltzmann)
    ///   rule `π ∝ exp(β·Q*)`; the rational rule is uniform over the argmax set.
    ///
    /// The policy ignores the game's horizon and discount; the game is still scored, and the
    /// robot still plans, with them. [`q`](Self::q) and [`value`](Self::value) return `Q*`
    /// and `V*` at every turn (`V*` also at the horizon); [`horizon`](Self::horizon) is the
    /// game's, so the turns the table answers for are the game's.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `0 ≤ γ_H < 1`; [`Error::BudgetExceeded`] if the
    /// tables would not fit in the game's memory budget, or the value iteration passes its
    /// work budget (`|pairs|·|Θ|` steps a sweep); [`Error::NonFinite`] for a value
    /// that overflows; [`Error::NotConverged`] after [`tol::LITERAL_MAX_SWEEPS`] sweeps;
    /// the errors of a rule whose output is not a distribution.
    ///
    /// # Example
    /// The rational IRL cell of Table 1: after the robot adds ingredient 0, a human who
    /// wants (2,0,2) is indifferent between adding 0 and adding 2, as in the time-indexed
    /// model; both lead to the recipe in one more step.
    /// ```
    /// use cirl::game::{CompiledGame, RobotActionId};
    /// use cirl::{domains::CountChefWorld, human::{LiteralHuman, Rational}};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let lit = LiteralHuman::team_optimal(game.tables(), &Rational, 0.95)?;
    /// let s0 = game.tables().initial_state();
    /// // Two additions make each recipe, paid +1 on entering it: V* = γ_H·1.
    /// assert!((lit.value(0, s0)?[0] - 0.95).abs() < 1e-15);
    /// let pi = lit.policy(0, s0, RobotActionId::new(1))?;
    /// assert_eq!((pi[(1, 3)], pi[(3, 3)]), (0.5, 0.5));
    /// assert_eq!(lit.policy(1, s0, RobotActionId::new(1))?, pi); // one table for every turn
    /// assert!(lit.policy(2, s0, RobotActionId::new(1)).is_err()); // the game's horizon is 2
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn team_optimal(tables: &Tables, rule: &dyn ChoiceRule, discount: f64) -> Result<Self> {
        Self::team_optimal_in(tables, rule, discount, &Limits::default())
    }

    /// [`team_optimal`](Self::team_optimal) within `limits`, for instance a game's
    /// ([`CompiledGame::limits`](crate::game::CompiledGame::limits)).
    ///
    /// # Errors
    /// As [`team_optimal`](Self::team_optimal), against `limits`.
    pub fn team_optimal_in(tables: &Tables, rule: &dyn ChoiceRule, discount: f64, limits: &Limits) -> Result<Self> {
        let model = LiteralModel::team_optimal(discount)?;
        let nt = tables.num_objectives();
        let ns = tables.num_states();
        let entries = tables.num_pairs() * nt;
        let floats = 2.0 * (ns * nt) as f64 + 2.0 * entries as f64;
        limits.check_memory("bytes of the literal human's tables", bytes::<f64>(floats) + 72.0)?;
        let mut q = vec![0.0; entries];
        let (v, sweeps) = iterate(tables, limits, "the team-optimal literal human's value iteration", |v, next| {
            optimal_sweep(tables, discount, v, &mut q, next)
        })?;
        // Q* from the converged V*, then the rule per (s, a_R, θ) column.
        let mut next = vec![0.0; ns * nt];
        optimal_sweep(tables, discount, &v, &mut q, &mut next)?;
        let mut policy = vec![0.0; entries];
        for s in 0..ns {
            if tables.terminal_at(s) {
                continue;
            }
            let nh = tables.nh(s);
            for th in 0..nt {
                let ctx = ChoiceContext::new(ObjectiveId::new(th), StateId::new(s));
                for r in 0..tables.nr(s) {
                    let col = (tables.pair_offset[s] + r * nh) * nt + th * nh;
                    rules::apply(rule, &ctx, &q[col..col + nh], &mut policy[col..col + nh])?;
                }
            }
        }
        let (policy, q, value) = (vec![policy], vec![q], vec![v]);
        Ok(Self { policy, q, value, sweeps, ..Self::empty(tables, RuleId::of(rule), model) })
    }

    /// A table of `tables`' shape with no layers yet.
    fn empty(tables: &Tables, rule: RuleId, model: LiteralModel) -> Self {
        Self {
            rule,
            keep: KeepAlive(None),
            horizon: tables.horizon(),
            num_objectives: tables.num_objectives(),
            n_human: tables.n_human.clone(),
            n_robot: tables.n_robot.clone(),
            pair_offset: tables.pair_offset.clone(),
            policy: Vec::new(),
            q: Vec::new(),
            value: Vec::new(),
            sweeps: 0,
            fingerprint: tables.fingerprint(),
            model,
            given_per_turn: false,
        }
    }

    /// The table of `model`: [`new`](Self::new) or [`team_optimal`](Self::team_optimal).
    ///
    /// # Errors
    /// Those of the constructor called.
    pub fn with_model(tables: &Tables, rule: &dyn ChoiceRule, model: LiteralModel) -> Result<Self> {
        Self::with_model_in(tables, rule, model, &Limits::default())
    }

    /// [`with_model`](Self::with_model) within `limits`, for instance a game's
    /// ([`CompiledGame::limits`](crate::game::CompiledGame::limits)).
    ///
    /// # Errors
    /// As [`with_model`](Self::with_model), against `limits`.
    pub fn with_model_in(tables: &Tables, rule: &dyn ChoiceRule, model: LiteralModel, limits: &Limits) -> Result<Self> {
        match model {
            LiteralModel::TimeIndexed => Self::new_in(tables, rule, limits),
            LiteralModel::TeamOptimal { discount } => Self::team_optimal_in(tables, rule, discount, limits),
        }
    }

    /// The layer of turn `t` in the policy and Q tables.
    fn layer(&self, t: usize) -> Result<usize> {
        match self.horizon {
            Some(h) if t >= h => Err(Error::IdOutOfRange { what: "turn", index: t, len: h }),
            _ => Ok(self.layer_of(t)),
        }
    }

    /// The layer of a valid turn: `t`, or 0 for a stationary table.
    fn layer_of(&self, t: usize) -> usize {
        if self.policy.len() > 1 { t } else { 0 }
    }

    fn block(&self, s: usize, r: usize) -> std::ops::Range<usize> {
        let nt = self.num_objectives;
        let base = (self.pair_offset[s] + r * self.n_human[s]) * nt;
        base..base + self.n_human[s] * nt
    }

    /// The block of `(s, a_R)`, checked.
    fn checked_block(&self, t: usize, s: StateId, r: RobotActionId) -> Result<(usize, std::ops::Range<usize>)> {
        let layer = self.layer(t)?;
        let s = check_id("state", s.index(), self.n_human.len())?;
        let r = check_id("robot action", r.index(), self.n_robot[s])?;
        Ok((layer, self.block(s, r)))
    }

    /// `π_lit,t(· | s, a_R; ·)` as an `|A_H(s)| × |Θ|` matrix.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a turn at or past the horizon, or a state or robot
    /// action out of range.
    pub fn policy(&self, t: usize, s: StateId, r: RobotActionId) -> Result<DMatrixView<'_, f64>> {
        let (layer, range) = self.checked_block(t, s, r)?;
        Ok(DMatrixView::from_slice(&self.policy[layer][range], self.n_human[s.index()], self.num_objectives))
    }

    /// `Q_lit,t(s, ·, a_R; ·)`, laid out as [`policy`](Self::policy).
    ///
    /// # Errors
    /// As [`policy`](Self::policy).
    pub fn q(&self, t: usize, s: StateId, r: RobotActionId) -> Result<DMatrixView<'_, f64>> {
        let (layer, range) = self.checked_block(t, s, r)?;
        Ok(DMatrixView::from_slice(&self.q[layer][range], self.n_human[s.index()], self.num_objectives))
    }

    /// `V_lit,t(s; ·)`, one entry per objective (zero at the horizon and at terminal
    /// states).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a turn past the horizon or a state out of range.
    pub fn value(&self, t: usize, s: StateId) -> Result<DVectorView<'_, f64>> {
        let layer = match self.horizon {
            Some(h) if t > h => return Err(Error::IdOutOfRange { what: "turn", index: t, len: h + 1 }),
            Some(_) if self.value.len() > 1 => t,
            _ => 0,
        };
        let s = check_id("state", s.index(), self.n_human.len())?;
        let nt = self.num_objectives;
        Ok(DVectorView::from_slice(&self.value[layer][s * nt..(s + 1) * nt], nt))
    }

    /// `V_lit,t(s; θ)` for one objective.
    ///
    /// # Errors
    /// As [`value`](Self::value), and [`Error::IdOutOfRange`] for an objective out of range.
    pub fn value_of(&self, t: usize, s: StateId, objective: ObjectiveId) -> Result<f64> {
        Ok(self.value(t, s)?[check_id("objective", objective.index(), self.num_objectives)?])
    }

    /// The block `π_lit,t(· | s, a_R = r; ·)` for valid indices (`t` before the horizon).
    pub(crate) fn policy_block(&self, t: usize, s: usize, r: usize) -> &[f64] {
        &self.policy[self.layer_of(t)][self.block(s, r)]
    }

    /// The block `Q_lit,t(s, ·, a_R = r; ·)` for valid indices.
    pub(crate) fn q_block(&self, t: usize, s: usize, r: usize) -> &[f64] {
        &self.q[self.layer_of(t)][self.block(s, r)]
    }

    /// This table with `rule`, the rule it was computed with, kept alive (a planner's
    /// shared rule): see [`RuleId`].
    pub(crate) fn keeping(mut self, rule: &std::sync::Arc<dyn ChoiceRule>) -> Self {
        if matches!(self.rule, RuleId::Instance(_)) && self.rule == RuleId::of(rule.as_ref()) {
            self.keep = KeepAlive(Some(std::sync::Arc::clone(rule)));
        }
        self
    }

    /// The identity of the choice rule the table was computed with.
    pub fn rule(&self) -> RuleId {
        self.rule
    }

    /// The horizon this table covers, `None` for a stationary table.
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// The value-iteration sweeps a stationary table took (0 for a finite-horizon,
    /// time-indexed one).
    pub fn sweeps(&self) -> usize {
        self.sweeps
    }

    /// The variant this table is ([`LiteralModel`]).
    pub fn model(&self) -> LiteralModel {
        self.model
    }

    /// The fingerprint of the game the table was computed for.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }
}

/// The time-indexed literal table computed lazily, one `(t, s)` at a time when a search
/// first asks for it (with every state it depends on at later turns): what POMCP uses, so
/// that a search that touches a few hundred states of a large game does not pay for the
/// whole table. Each state's numbers come from the same [`backup_state`] as the eager
/// [`LiteralHuman::new`], so they agree bit for bit.
pub(crate) struct LazyLiteral {
    rule: std::sync::Arc<dyn ChoiceRule>,
    horizon: usize,
    num_states: usize,
    fingerprint: u64,
    /// `cells[t·|S| + s]` for `t < horizon`.
    cells: Vec<std::sync::OnceLock<StateBlock>>,
}

/// One `(t, s)` of a [`LazyLiteral`]: the state's Q and policy blocks and its values.
struct StateBlock {
    q: Vec<f64>,
    policy: Vec<f64>,
    value: Vec<f64>,
}

impl std::fmt::Debug for LazyLiteral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let done = self.cells.iter().filter(|c| c.get().is_some()).count();
        let (rule, horizon, cells) = (&self.rule, self.horizon, self.cells.len());
        write!(f, "LazyLiteral {{ rule: {rule:?}, horizon: {horizon}, computed: {done}/{cells} }}")
    }
}

impl LazyLiteral {
    /// An empty lazy table for `tables` (which must have a horizon) and `rule`.
    ///
    /// # Errors
    /// [`Error::MissingHorizon`] for a game without one; [`Error::BudgetExceeded`] if the
    /// whole table would not fit in the game's memory budget (what the eager table
    /// checks: the lazy one never holds more).
    pub(crate) fn new(tables: &Tables, rule: std::sync::Arc<dyn ChoiceRule>, limits: &Limits) -> Result<Self> {
        let horizon = tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })?;
        let (ns, nt) = (tables.num_states(), tables.num_objectives());
        let entries = tables.num_pairs() * nt;
        let floats = (horizon as f64) * ((ns * nt) as f64 + 2.0 * entries as f64);
        let cells =
            (horizon as f64) * (ns as f64) * (std::mem::size_of::<std::sync::OnceLock<StateBlock>>() as f64 + 72.0);
        limits.check_memory("bytes of the literal human's lazy tables", bytes::<f64>(floats) + cells)?;
        let expected = "a horizon whose turns times states fit in memory";
        let bad = Error::InvalidParameter { name: "horizon", value: horizon as f64, expected };
        let n = horizon.checked_mul(ns).ok_or(bad)?;
        let cells = (0..n).map(|_| std::sync::OnceLock::new()).collect();
        Ok(Self { rule, horizon, num_states: ns, fingerprint: tables.fingerprint(), cells })
    }

    /// The fingerprint of the game the table is for.
    pub(crate) fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// The entries (one per `(a_R, a_H, θ)` of a state) of the blocks computed so far: the
    /// work spent on the table, which a fit of β counts on its work budget.
    pub(crate) fn computed_entries(&self) -> u64 {
        self.cells.iter().filter_map(std::sync::OnceLock::get).map(|b| b.q.len() as u64).sum()
    }

    /// The block of `(t, s)`: a lookup once it is computed (the hot path of a search, kept
    /// small enough to inline), else [`block`](Self::block).
    #[inline]
    fn computed(&self, tables: &Tables, t: usize, s: usize) -> Result<&StateBlock> {
        match self.cells.get(t * self.num_states + s).and_then(std::sync::OnceLock::get) {
            Some(block) => Ok(block),
            None => self.block(tables, t, s),
        }
    }

    /// The block of `(t, s)`, computed first if needed, with every `(t' > t, s')` it depends
    /// on (an explicit stack: no recursion, whatever the horizon).
    fn block(&self, tables: &Tables, t: usize, s: usize) -> Result<&StateBlock> {
        let ns = self.num_states;
        let cell = |t: usize, s: usize| &self.cells[t * ns + s];
        let mut stack = vec![(t, s)];
        while let Some(&(t, s)) = stack.last() {
            if cell(t, s).get().is_some() {
                stack.pop();
                continue;
            }
            // The next turn's states this one needs, not computed yet (terminal states and
            // the horizon have value 0).
            let depth = stack.len();
            if t + 1 < self.horizon && !tables.terminal_at(s) {
                for r in 0..tables.nr(s) {
                    for h in 0..tables.nh(s) {
                        for &sn in tables.trans(s, r, h).0 {
                            let sn = sn.index();
                            if !tables.terminal_at(sn) && cell(t + 1, sn).get().is_none() {
                                stack.push((t + 1, sn));
                            }
                        }
                    }
                }
            }
            if stack.len() > depth {
                continue;
            }
            let nt = tables.num_objectives();
            let n = tables.nr(s) * tables.nh(s) * nt;
            let (mut q, mut policy, mut value) = (vec![0.0; n], vec![0.0; n], vec![0.0; nt]);
            // Zero at the horizon and at terminal states; every other state was computed
            // above (a NaN here would surface as the Q value's NonFinite error).
            let v_next = |sn: usize, th: usize| {
                let zero = t + 1 >= self.horizon || tables.terminal_at(sn);
                if zero { 0.0 } else { cell(t + 1, sn).get().map_or(f64::NAN, |b| b.value[th]) }
            };
            backup_state(tables, self.rule.as_ref(), s, v_next, &mut q, &mut policy, &mut value)?;
            let _ = cell(t, s).set(StateBlock { q, policy, value });
            stack.pop();
        }
        let reason = "a block was not computed; this is a bug of the crate, please report it";
        cell(t, s).get().ok_or_else(|| unsupported("the lazy literal table", reason))
    }
}

/// The literal table a POMCP search reads: the eager [`LiteralHuman`] or a
/// [`LazyLiteral`] (with the tables it is computed from).
#[derive(Debug, Clone, Copy)]
pub(crate) enum LiteralSource<'a> {
    /// Every `(t, s)` computed up front.
    Table(&'a LiteralHuman),
    /// Computed on first use.
    Lazy(&'a LazyLiteral, &'a Tables),
}

impl<'a> LiteralSource<'a> {
    /// `π_lit,t(· | s, a_R = r; ·)`, laid out as [`LiteralHuman::policy`] (valid indices).
    pub(crate) fn policy_block(self, t: usize, s: usize, r: usize) -> Result<&'a [f64]> {
        match self {
            Self::Table(l) => Ok(l.policy_block(t, s, r)),
            Self::Lazy(l, tables) => {
                let n = tables.nh(s) * tables.num_objectives();
                Ok(&l.computed(tables, t, s)?.policy[r * n..(r + 1) * n])
            }
        }
    }

    /// `Q_lit,t(s, ·, a_R = r; ·)`, laid out as the policy (valid indices).
    pub(crate) fn q_block(self, t: usize, s: usize, r: usize) -> Result<&'a [f64]> {
        match self {
            Self::Table(l) => Ok(l.q_block(t, s, r)),
            Self::Lazy(l, tables) => {
                let n = tables.nh(s) * tables.num_objectives();
                Ok(&l.computed(tables, t, s)?.q[r * n..(r + 1) * n])
            }
        }
    }
}

/// One backward step: `q`, `policy` and `v_now` from `v_next`, for every state.
fn sweep(
    tables: &Tables,
    rule: &dyn ChoiceRule,
    v_next: &[f64],
    q: &mut [f64],
    policy: &mut [f64],
    v_now: &mut [f64],
) -> Result<()> {
    let nt = tables.num_objectives();
    for s in 0..tables.num_states() {
        let block = tables.pair_offset[s] * nt..(tables.pair_offset[s] + tables.nr(s) * tables.nh(s)) * nt;
        let v = |sn: usize, th: usize| v_next[sn * nt + th];
        backup_state(tables, rule, s, v, &mut q[block.clone()], &mut policy[block], &mut v_now[s * nt..(s + 1) * nt])?;
    }
    Ok(())
}

/// One state's backward step: its `q` and `policy` blocks (laid out `r·|A_H|·|Θ| + θ·|A_H| +
/// a_H`, the state's part of the tables' layout) and its values `v_now[θ]`, from the next
/// turn's values `v_next(s', θ)`. The eager table ([`sweep`]) and the lazy one
/// ([`LazyLiteral`]) both run it, so their numbers agree bit for bit.
fn backup_state(
    tables: &Tables,
    rule: &dyn ChoiceRule,
    s: usize,
    v_next: impl Fn(usize, usize) -> f64,
    q: &mut [f64],
    policy: &mut [f64],
    v_now: &mut [f64],
) -> Result<()> {
    let nt = tables.num_objectives();
    let gamma = tables.discount();
    let (nr, nh) = (tables.nr(s), tables.nh(s));
    if tables.terminal_at(s) {
        v_now.fill(0.0);
        return Ok(());
    }
    for (th, v) in v_now.iter_mut().enumerate().take(nt) {
        let ctx = ChoiceContext::new(ObjectiveId::new(th), StateId::new(s));
        let mut best = f64::NEG_INFINITY;
        for r in 0..nr {
            let col = r * nh * nt + th * nh;
            for h in 0..nh {
                q[col + h] = q_value(tables, (s, r, h, th), gamma, |sn| v_next(sn, th), "a literal human's Q value")?;
            }
            let (qc, pc) = (&q[col..col + nh], &mut policy[col..col + nh]);
            rules::apply(rule, &ctx, qc, pc)?;
            let val = DVectorView::from_slice(pc, nh).dot(&DVectorView::from_slice(qc, nh));
            best = best.max(val);
        }
        *v = best;
    }
    Ok(())
}

/// Value iteration `v ← sweep(v)` from `v = 0` until `max |Δv| ≤` [`tol::LITERAL_RESIDUAL`]:
/// the converged values and the sweeps taken. Each sweep counts `|pairs|·|Θ|` steps on the
/// game's work budget.
///
/// # Errors
/// [`Error::NotConverged`] (`what`) after [`tol::LITERAL_MAX_SWEEPS`] sweeps;
/// [`Error::BudgetExceeded`] past the work budget; the sweep's errors.
fn iterate(
    tables: &Tables,
    limits: &Limits,
    what: &'static str,
    mut sweep: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<(Vec<f64>, usize)> {
    let n = tables.num_states() * tables.num_objectives();
    let (mut v, mut next) = (vec![0.0; n], vec![0.0; n]);
    let mut work = limits.work_meter("steps of a literal human's value iteration");
    let per_sweep = (tables.num_pairs() * tables.num_objectives()).max(1) as u64;
    let (mut sweeps, mut residual) = (0, f64::INFINITY);
    while residual > tol::LITERAL_RESIDUAL {
        if sweeps == tol::LITERAL_MAX_SWEEPS {
            return Err(Error::NotConverged { what, context: None, iterations: sweeps, residual });
        }
        work.add(per_sweep)?;
        sweep(&v, &mut next)?;
        residual = v.iter().zip(&next).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        std::mem::swap(&mut v, &mut next);
        sweeps += 1;
    }
    Ok((v, sweeps))
}

/// `r(s, a_H, a_R; θ) + γ·Σ_s' T(s' | s, a_H, a_R)·v(s')` for `(s, a_R, a_H, θ)`, with
/// `v(s') = v(s'; θ)`; [`Error::NonFinite`] (`what`) if it overflows.
fn q_value(
    tables: &Tables,
    (s, r, h, th): (usize, usize, usize, usize),
    gamma: f64,
    v: impl Fn(usize) -> f64,
    what: &'static str,
) -> Result<f64> {
    let (next, prob) = tables.trans(s, r, h);
    let cont: f64 = next.iter().zip(prob).map(|(&sn, p)| p * v(sn.index())).sum();
    let value = tables.reward_at(s, r, h, th) + gamma * cont;
    let at = || format!("{}, robot action {r}, human action {h}, objective {th}", StateId::new(s));
    crate::error::check_finite(what, [value], at)?;
    Ok(value)
}

/// One value-iteration sweep of the team-optimal table: `q = r + γ_H·T·v` for every
/// non-terminal state, and `v_new(s; θ) = max` over its `(a_R, a_H)` (zero at terminal
/// states).
fn optimal_sweep(tables: &Tables, discount: f64, v: &[f64], q: &mut [f64], v_new: &mut [f64]) -> Result<()> {
    let nt = tables.num_objectives();
    for s in 0..tables.num_states() {
        let out = &mut v_new[s * nt..(s + 1) * nt];
        out.fill(0.0);
        if tables.terminal_at(s) {
            continue;
        }
        out.fill(f64::NEG_INFINITY);
        let (nr, nh) = (tables.nr(s), tables.nh(s));
        for r in 0..nr {
            for h in 0..nh {
                for th in 0..nt {
                    let vt = |sn: usize| v[sn * nt + th];
                    let value = q_value(tables, (s, r, h, th), discount, vt, "a team-optimal literal human's Q value")?;
                    q[(tables.pair_offset[s] + r * nh) * nt + th * nh + h] = value;
                    out[th] = out[th].max(value);
                }
            }
        }
    }
    Ok(())
}

/// A user's rule kept alive by a table; no part of the table's value (equal always).
#[derive(Debug, Clone, Default)]
struct KeepAlive(#[allow(dead_code)] Option<std::sync::Arc<dyn ChoiceRule>>); // held, never read

impl PartialEq for KeepAlive {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests;
