//! Human models.
//!
//! - [`ChoiceRule`]: how the human turns action values into a policy. The crate ships
//!   [`Boltzmann`] (eq. 1, `π(a_H) ∝ exp(β·Q)`), [`Rational`] (its limit β = ∞) and
//!   [`EpsilonGreedy`]; a user writes another by implementing the trait.
//! - [`HumanModel`]: the one validated specification of the human that every solver takes:
//!   the choice rule, literal or pedagogic ([`HumanKind`]), and her literal table's
//!   [`LiteralModel`].
//! - [`LiteralHuman`]: the human of the "standard IRL" baseline, who acts as if the robot
//!   already knew θ.
//! - [`fit_beta`]: the maximum-likelihood β of the literal Boltzmann human from logged
//!   play, with its 95 % likelihood-ratio interval ([`fit`]).
//!
//! # The policy table
//! Every human policy and Q table of the crate is an `|A_H(s)| × |Θ|` nalgebra
//! [`DMatrix`](nalgebra::DMatrix): one row per human action, one column per objective.
//! Column θ is the human's policy `π(· | θ)` (it sums to 1); row `a_H` is the likelihood
//! `π(a_H | ·)` the robot's belief update (eq. 2) reads. In memory (column-major) entry
//! `(a_H, θ)` is at `θ·|A_H| + a_H`.
//!
//! The pedagogic human (eq. 4) is a fixed point of the choice rule and the belief
//! transition; it lives in [`crate::pedagogic`].

pub mod fit;
pub mod literal;
pub mod rules;

pub use fit::{BetaFit, CHI2_1_95, FitData, FitOptions, LoggedEpisode, LoggedStep, fit_beta};
pub use literal::{LiteralHuman, LiteralModel};
pub use rules::{Boltzmann, ChoiceContext, ChoiceRule, EpsilonGreedy, Rational, RuleId, RuleSpec, softmax};

use std::sync::Arc;

use nalgebra::{DMatrixView, DMatrixViewMut};

use crate::error::Result;
use crate::game::Tables;
use crate::limits::Limits;

/// How the human chooses, and so how the robot reads her actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum HumanKind {
    /// The human who knows that the robot learns from her: her action values include the
    /// effect of her action on the robot's belief. What that means depends on the
    /// solver's solution concept ([`crate::solver::Concept`]):
    /// - belief tree and belief grid: the pragmatic-pedagogic **equilibrium** of eq. 4,
    ///   a fixed point of the choice rule and the belief transition at every node, chosen
    ///   as the solver's
    ///   [`EquilibriumOptions`](crate::pedagogic::EquilibriumOptions) say;
    /// - conditional plans (exact, point-based, coordinator): her **best reply to the
    ///   robot's committed plan**, the rule applied to the plan's Q per objective;
    /// - POMCP: a **sampled**, learning human who applies the rule to her own running
    ///   per-objective value estimates in the search tree.
    Pedagogic,
    /// The "standard IRL" baseline: she acts as if the robot knew θ
    /// ([`LiteralHuman`]), and the robot uses that policy as a fixed likelihood while still
    /// planning in belief space.
    Literal,
}

/// The human, as every solver takes it: a choice rule, a [`HumanKind`], and the
/// [`LiteralModel`] of her literal table.
///
/// It says who she is, not how a solver computes her policy: the equilibrium selection and
/// the fixed-point options are settings of the solvers that compute equilibria
/// ([`ExactSolver::with_selection`](crate::solver::ExactSolver::with_selection),
/// [`GridSolver::with_selection`](crate::solver::GridSolver::with_selection)). Solvers
/// that cannot use a rule say so with [`Error::Unsupported`](crate::Error::Unsupported) (the coordinator baseline
/// needs the [`Rational`] rule).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let human = HumanModel::pedagogic(Boltzmann::new(2.5)?);
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(human).with_selection(Selection::LiteralStart)?.solve(&game, Run::default())?;
/// assert!((sol.expected_value() - 0.6954).abs() < 5e-5); // docs/semantics.md, Table 1
/// assert!(ExactSolver::new(HumanModel::literal(Rational)).with_selection(Selection::UniformStart).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct HumanModel {
    kind: HumanKind,
    rule: Arc<dyn ChoiceRule>,
    literal: LiteralModel,
    /// The table of a given human ([`HumanModel::given`]), which replaces the rule's.
    given: Option<Arc<LiteralHuman>>,
}

impl HumanModel {
    /// The pedagogic human with choice rule `rule`.
    pub fn pedagogic(rule: impl ChoiceRule + 'static) -> Self {
        Self::new(HumanKind::Pedagogic, Arc::new(rule))
    }

    /// The literal human with choice rule `rule`.
    pub fn literal(rule: impl ChoiceRule + 'static) -> Self {
        Self::new(HumanKind::Literal, Arc::new(rule))
    }

    /// A human of the given kind with a shared rule.
    pub fn new(kind: HumanKind, rule: Arc<dyn ChoiceRule>) -> Self {
        Self { kind, rule, literal: LiteralModel::default(), given: None }
    }

    /// The human whose policy is the fixed table `table`, typically one given as data
    /// ([`LiteralHuman::from_policy`], [`LiteralHuman::from_table`]): a literal human
    /// ([`HumanKind::Literal`]) whose likelihood in eq. 2 is `table`'s policy instead of a
    /// rule's.
    ///
    /// Every solver that takes a literal human reads the table: the exact, grid, plan and
    /// point-based solvers and POMCP (its simulated human, literal rollout and prior). A
    /// given human has no choice rule, so what needs one refuses it with
    /// [`Error::Unsupported`](crate::Error::Unsupported): the pedagogic human and its
    /// equilibria, the coordinator baseline (which needs the rational rule), another
    /// literal model ([`with_literal_model`](Self::with_literal_model)). A solve checks the
    /// table against its game: [`Error::WrongGame`](crate::Error::WrongGame) for another
    /// game's table, [`Error::Unsupported`](crate::Error::Unsupported) for another horizon
    /// (so a table given per turn is refused by a solve of the game without a horizon, the
    /// stationary sweeps of the grid, plan and point-based solvers). Two given humans are
    /// equal when their tables are the same numbers for the same game
    /// ([`RuleId::Given`]). A given human has no serialized form.
    ///
    /// # Example
    /// The literal Boltzmann human's own table, given as data, is that human:
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::human::LiteralHuman;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let beta = Boltzmann::new(5.0)?;
    /// let table = LiteralHuman::new(game.tables(), &beta)?;
    /// let human = HumanModel::given(table.clone());
    /// let a = ExactSolver::new(human).solve(&game, Run::default())?;
    /// let b = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
    /// assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
    /// assert!(ExactSolver::new(HumanModel::given(table)).with_selection(Selection::UniformStart).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn given(table: LiteralHuman) -> Self {
        let rule: Arc<dyn ChoiceRule> = Arc::new(GivenRule(table.rule()));
        Self { kind: HumanKind::Literal, rule, literal: LiteralModel::default(), given: Some(Arc::new(table)) }
    }

    /// The table of a given human ([`given`](Self::given)), `None` for a human of a rule.
    pub fn given_table(&self) -> Option<&LiteralHuman> {
        self.given.as_deref()
    }

    /// Whether this human's policy is a given table ([`given`](Self::given)).
    pub fn is_given(&self) -> bool {
        self.given.is_some()
    }

    /// The identity of the human's policy: the given table's ([`RuleId::Given`]), else the
    /// rule's.
    pub(crate) fn rule_id(&self) -> RuleId {
        match &self.given {
            Some(table) => table.rule(),
            None => RuleId::of(self.rule.as_ref()),
        }
    }

    /// [`Error::Unsupported`](crate::Error::Unsupported) naming `what` if this is a given
    /// human, who has no choice rule.
    pub(crate) fn check_has_rule(&self, what: &'static str) -> Result<()> {
        match self.given {
            Some(_) => Err(crate::error::unsupported(
                what,
                "a given human's policy is a table, not a choice rule; use a human of a rule (HumanModel::literal, \
                 HumanModel::pedagogic)",
            )),
            None => Ok(()),
        }
    }

    /// The authors' IRL baseline of Table 1: the literal human whose rule is applied to
    /// the time-independent team-optimal `Q*` with discount γ_H
    /// ([`LiteralModel::TeamOptimal`], [`LiteralHuman::team_optimal`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) unless `0 ≤ γ_H < 1`.
    ///
    /// # Example
    /// The paper's IRL cell at β = 5, to four decimals, with γ_H = 0.95:
    /// ```
    /// use cirl::prelude::*;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let irl = ExactSolver::new(HumanModel::irl_baseline(Boltzmann::new(5.0)?, 0.95)?).solve(&game, Run::default())?;
    /// assert!((irl.expected_value() - 0.4555).abs() < 5e-5);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn irl_baseline(rule: impl ChoiceRule + 'static, discount: f64) -> Result<Self> {
        Self::literal(rule).with_literal_model(LiteralModel::team_optimal(discount)?)
    }

    /// The same human with another literal table: the literal human's policy, and the
    /// literal start of the pedagogic human's fixed point
    /// ([`Selection::LiteralStart`](crate::pedagogic::Selection::LiteralStart) and the
    /// payoff-dominant selection).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) for a [`LiteralModel::TeamOptimal`] with γ_H outside
    /// `[0, 1)`; [`Error::Unsupported`](crate::Error::Unsupported) for another model of a
    /// given human ([`given`](Self::given)), whose table is fixed.
    pub fn with_literal_model(self, model: LiteralModel) -> Result<Self> {
        model.validate()?;
        if model != self.literal {
            self.check_has_rule("another literal model for a given human")?;
        }
        Ok(Self { literal: model, ..self })
    }

    /// The literal table's variant.
    pub fn literal_model(&self) -> LiteralModel {
        self.literal
    }

    /// Literal or pedagogic.
    pub fn kind(&self) -> HumanKind {
        self.kind
    }

    /// Whether this is the pedagogic human.
    pub fn is_pedagogic(&self) -> bool {
        self.kind == HumanKind::Pedagogic
    }

    /// The choice rule.
    pub fn rule(&self) -> &Arc<dyn ChoiceRule> {
        &self.rule
    }

    /// This human's literal table ([`LiteralHuman::with_model`] with its rule and model, or
    /// the given table, checked against `tables`), within a solve's `limits`.
    pub(crate) fn literal_table(&self, tables: &Tables, limits: &Limits) -> Result<LiteralHuman> {
        match &self.given {
            Some(table) => {
                check_given(table, tables)?;
                let floats = table.stored_floats();
                limits.check_memory("bytes of the given human's tables", crate::limits::bytes::<f64>(floats))?;
                Ok(LiteralHuman::clone(table))
            }
            None => LiteralHuman::with_model_in(tables, self.rule.as_ref(), self.literal, limits),
        }
    }
}

/// A column-major `|A_H| × |Θ|` block (the crate's policy-table layout) as a matrix view.
pub(crate) fn table(block: &[f64], nh: usize) -> DMatrixView<'_, f64> {
    DMatrixView::from_slice(block, nh, block.len().checked_div(nh).unwrap_or(0))
}

/// [`table`], mutable.
pub(crate) fn table_mut(block: &mut [f64], nh: usize) -> DMatrixViewMut<'_, f64> {
    let nt = block.len().checked_div(nh).unwrap_or(0);
    DMatrixViewMut::from_slice(block, nh, nt)
}

impl PartialEq for HumanModel {
    /// Equal kinds and literal models, and the same rule: equal specs for built-in rules,
    /// the same shared instance for a user's rule, the same numbers for the same game for
    /// a given table.
    fn eq(&self, other: &Self) -> bool {
        let same_table = match (&self.given, &other.given) {
            (Some(a), Some(b)) => {
                a.rule() == b.rule() && a.fingerprint() == b.fingerprint() && a.horizon() == b.horizon()
            }
            (None, None) => true,
            _ => false,
        };
        same_table && self.rule_id() == other.rule_id() && self.kind == other.kind && self.literal == other.literal
    }
}

/// [`Error::WrongGame`](crate::Error::WrongGame) for a given table of another game,
/// [`Error::Unsupported`](crate::Error::Unsupported) for one of another horizon.
fn check_given(table: &LiteralHuman, tables: &crate::game::Tables) -> Result<()> {
    crate::error::check_fingerprint("the given human's table", tables.fingerprint(), table.fingerprint())?;
    if table.horizon() == tables.horizon() {
        return Ok(());
    }
    let show = |h: Option<usize>| h.map_or_else(|| "none".to_string(), |h| h.to_string());
    if table.depends_on_turn() && tables.horizon().is_none() {
        return Err(crate::error::unsupported(
            "a given human who depends on the turn, in a game without a horizon",
            format!(
                "the table gives a policy for each of {} turns, and a solve without a horizon sweeps one stationary \
                 layer (the grid, plan and point-based solvers); give a stationary policy (per_turn = false) built on \
                 this game",
                show(table.horizon())
            ),
        ));
    }
    let (built, game) = (show(table.horizon()), show(tables.horizon()));
    let reason = format!("the table was built for horizon {built}, the game's is {game}; build it on this game");
    Err(crate::error::unsupported("a given human's table of another horizon", reason))
}

/// The placeholder rule of a given human: she has none, and a solver that would apply it
/// refuses first ([`HumanModel::check_has_rule`]). Its output is NaN, so that a use that
/// was missed is a typed error ([`Error::InvalidProbability`](crate::Error::InvalidProbability)),
/// never a number.
#[derive(Debug)]
struct GivenRule(#[allow(dead_code)] RuleId); // shown by Debug

impl ChoiceRule for GivenRule {
    fn policy(&self, _: &ChoiceContext, _: &[f64], out: &mut [f64]) {
        out.fill(f64::NAN);
    }
}

/// The serialized form of a [`HumanModel`]: its rule as a [`RuleSpec`]. Unknown fields are
/// refused, so that 0.2's form, whose selection and fixed-point options are now the
/// solver's, is an error rather than a human whose selection is silently dropped.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanModelData {
    kind: HumanKind,
    rule: RuleSpec,
    #[serde(default)]
    literal: LiteralModel,
}

/// A human model with a built-in rule serializes to its kind, rule and literal model; a user's rule has no serialized form and is a serialization
/// error.
#[cfg(feature = "serde")]
impl serde::Serialize for HumanModel {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::Error as _;
        if self.given.is_some() {
            return Err(S::Error::custom("a given human (HumanModel::given) has no serialized form"));
        }
        let rule = self.rule.spec().ok_or_else(|| {
            S::Error::custom(format!(
                "the choice rule {:?} is a user's rule, which has no serialized form (ChoiceRule::spec is None)",
                self.rule
            ))
        })?;
        HumanModelData { kind: self.kind, rule, literal: self.literal }.serialize(serializer)
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for HumanModel {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let d = HumanModelData::deserialize(deserializer)?;
        HumanModel::new(d.kind, d.rule.build().map_err(D::Error::custom)?)
            .with_literal_model(d.literal)
            .map_err(D::Error::custom)
    }
}
