//! Human models.
//!
//! - [`ChoiceRule`]: how the human turns action values into a policy. The crate ships
//!   [`Boltzmann`] (eq. 1, `π(a_H) ∝ exp(β·Q)`), [`Rational`] (its limit β = ∞) and
//!   [`EpsilonGreedy`]; a user writes another by implementing the trait.
//! - [`HumanModel`]: the one validated specification of the human that every solver takes:
//!   the choice rule, literal or pedagogic ([`HumanKind`]), and for the pedagogic human
//!   the equilibrium [`Selection`] and the [`FixedPointOptions`] of eq. 4.
//! - [`LiteralHuman`]: the human of the "standard IRL" baseline, who acts as if the robot
//!   already knew θ.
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

pub mod literal;
pub mod rules;

pub use literal::{LiteralHuman, LiteralModel};
pub use rules::{Boltzmann, ChoiceContext, ChoiceRule, EpsilonGreedy, Rational, RuleSpec, softmax};

use std::fmt;
use std::sync::Arc;

use nalgebra::{DMatrixView, DMatrixViewMut};

use crate::error::{Error, Result};
use crate::pedagogic::{Enumeration, FixedPointOptions, Selection};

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
    ///   by a [`Selection`];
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

/// The human, as every solver takes it: a choice rule, a [`HumanKind`], and for the
/// pedagogic human the equilibrium [`Selection`] and the [`FixedPointOptions`] of eq. 4.
///
/// It is validated when built: a selection for the literal human (who has no fixed point)
/// is an error. Solvers whose solution concept has no fixed point (conditional plans,
/// POMCP) ignore the selection and the fixed-point options; solvers that cannot use a
/// rule say so with [`Error::Unsupported`] (the coordinator baseline needs the
/// [`Rational`] rule).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let human = HumanModel::pedagogic(Boltzmann::new(2.5)?).with_selection(Selection::LiteralStart)?;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(human).solve(&game)?;
/// assert!((sol.expected_value() - 0.6954).abs() < 5e-5); // docs/semantics.md, Table 1
/// assert!(HumanModel::literal(Rational).with_selection(Selection::UniformStart).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Clone)]
pub struct HumanModel {
    kind: HumanKind,
    rule: Arc<dyn ChoiceRule>,
    selection: Selection,
    fixed_point: FixedPointOptions,
    literal: LiteralModel,
    enumeration: Enumeration,
}

impl HumanModel {
    /// The pedagogic human with choice rule `rule`, the default (payoff-dominant)
    /// selection and the default fixed-point options.
    pub fn pedagogic(rule: impl ChoiceRule + 'static) -> Self {
        Self::new(HumanKind::Pedagogic, Arc::new(rule))
    }

    /// The literal human with choice rule `rule`.
    pub fn literal(rule: impl ChoiceRule + 'static) -> Self {
        Self::new(HumanKind::Literal, Arc::new(rule))
    }

    /// A human of the given kind with a shared rule.
    pub fn new(kind: HumanKind, rule: Arc<dyn ChoiceRule>) -> Self {
        Self {
            kind,
            rule,
            selection: Selection::default(),
            fixed_point: FixedPointOptions::default(),
            literal: LiteralModel::default(),
            enumeration: Enumeration::default(),
        }
    }

    /// The authors' IRL baseline of Table 1: the literal human whose rule is applied to
    /// the time-independent team-optimal `Q*` with discount γ_H
    /// ([`LiteralModel::TeamOptimal`], [`LiteralHuman::team_optimal`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `0 ≤ γ_H < 1`.
    ///
    /// # Example
    /// The paper's IRL cell at β = 5, to four decimals, with γ_H = 0.95:
    /// ```
    /// use cirl::prelude::*;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let irl = ExactSolver::new(HumanModel::irl_baseline(Boltzmann::new(5.0)?, 0.95)?).solve(&game)?;
    /// assert!((irl.expected_value() - 0.4555).abs() < 5e-5);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn irl_baseline(rule: impl ChoiceRule + 'static, discount: f64) -> Result<Self> {
        Self::literal(rule).with_literal_model(LiteralModel::team_optimal(discount)?)
    }

    /// The same pedagogic human with another equilibrium selection.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for the literal human, whose policy is not a fixed point.
    pub fn with_selection(mut self, selection: Selection) -> Result<Self> {
        if self.kind == HumanKind::Literal {
            return Err(Error::Unsupported {
                what: "an equilibrium selection for the literal human",
                reason: "the literal human's policy is fixed (π_lit), not a fixed point of eq. 4".to_string(),
            });
        }
        self.selection = selection;
        Ok(self)
    }

    /// The same human with another literal table: the literal human's policy, and the
    /// literal start of the pedagogic human's fixed point ([`Selection::LiteralStart`] and
    /// the payoff-dominant selection).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a [`LiteralModel::TeamOptimal`] with γ_H outside
    /// `[0, 1)`.
    pub fn with_literal_model(mut self, model: LiteralModel) -> Result<Self> {
        model.validate()?;
        self.literal = model;
        Ok(self)
    }

    /// The literal table's variant.
    pub fn literal_model(&self) -> LiteralModel {
        self.literal
    }

    /// The same human with another start set for [`Selection::Enumerated`] (validated
    /// when it was built; other selections do not use it).
    pub fn with_enumeration(mut self, enumeration: Enumeration) -> Self {
        self.enumeration = enumeration;
        self
    }

    /// The start set of [`Selection::Enumerated`].
    pub fn enumeration(&self) -> &Enumeration {
        &self.enumeration
    }

    /// The same human with other fixed-point options (used by the pedagogic equilibrium
    /// solvers; validated when the options were built).
    pub fn with_fixed_point(mut self, options: FixedPointOptions) -> Self {
        self.fixed_point = options;
        self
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

    /// The equilibrium selection (pedagogic human).
    pub fn selection(&self) -> Selection {
        self.selection
    }

    /// The fixed-point options of eq. 4.
    pub fn fixed_point(&self) -> &FixedPointOptions {
        &self.fixed_point
    }

    /// Whether the solvers need the literal human's table: for the literal human, and for
    /// a selection that starts from the literal policy.
    pub(crate) fn needs_literal(&self) -> bool {
        self.kind == HumanKind::Literal || self.selection != Selection::UniformStart
    }

    /// This human's literal table ([`LiteralHuman::with_model`] with its rule and model).
    pub(crate) fn literal_table(&self, tables: &crate::game::Tables) -> Result<LiteralHuman> {
        LiteralHuman::with_model(tables, self.rule.as_ref(), self.literal)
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

impl fmt::Debug for HumanModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("HumanModel")
            .field("kind", &self.kind)
            .field("rule", &self.rule)
            .field("selection", &self.selection)
            .field("fixed_point", &self.fixed_point)
            .field("literal", &self.literal)
            .field("enumeration", &self.enumeration)
            .finish()
    }
}

impl PartialEq for HumanModel {
    /// Equal kinds, selections and options, and the same rule: equal specs for built-in
    /// rules, the same shared instance for a user's rule.
    fn eq(&self, other: &Self) -> bool {
        let same_rule = match (self.rule.spec(), other.rule.spec()) {
            (Some(a), Some(b)) => a == b,
            _ => Arc::ptr_eq(&self.rule, &other.rule),
        };
        same_rule
            && self.kind == other.kind
            && self.selection == other.selection
            && self.fixed_point == other.fixed_point
            && self.literal == other.literal
            && self.enumeration == other.enumeration
    }
}

/// The serialized form of a [`HumanModel`]: its rule as a [`RuleSpec`].
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct HumanModelData {
    kind: HumanKind,
    rule: RuleSpec,
    selection: Selection,
    fixed_point: FixedPointOptions,
    #[serde(default)]
    literal: LiteralModel,
    #[serde(default)]
    enumeration: Enumeration,
}

/// A human model with a built-in rule serializes to its kind, rule, selection and
/// fixed-point options; a user's rule has no serialized form and is a serialization
/// error.
#[cfg(feature = "serde")]
impl serde::Serialize for HumanModel {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::Error as _;
        let rule = self.rule.spec().ok_or_else(|| {
            S::Error::custom(format!(
                "the choice rule {:?} is a user's rule, which has no serialized form (ChoiceRule::spec is None)",
                self.rule
            ))
        })?;
        HumanModelData {
            kind: self.kind,
            rule,
            selection: self.selection,
            fixed_point: self.fixed_point,
            literal: self.literal,
            enumeration: self.enumeration,
        }
        .serialize(serializer)
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for HumanModel {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let d = HumanModelData::deserialize(deserializer)?;
        let mut human = HumanModel::new(d.kind, d.rule.build().map_err(D::Error::custom)?)
            .with_fixed_point(d.fixed_point)
            .with_literal_model(d.literal)
            .map_err(D::Error::custom)?;
        if d.kind == HumanKind::Pedagogic || d.selection != Selection::default() {
            human = human.with_selection(d.selection).map_err(D::Error::custom)?;
        }
        Ok(human)
    }
}
