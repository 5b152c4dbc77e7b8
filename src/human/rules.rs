//! Choice rules: how the human turns action values into a policy (eq. 1 and others).

use std::fmt;
use std::sync::Arc;

use crate::error::{Error, Result, check_param};
use crate::game::{ObjectiveId, StateId};
use crate::tol;

/// Where a choice is made: the objective θ the human holds and the state. A rule that
/// does not depend on them ignores them.
///
/// # Example
/// ```
/// use cirl::game::{ObjectiveId, StateId};
/// use cirl::human::ChoiceContext;
/// let ctx = ChoiceContext::new(ObjectiveId::new(1), StateId::new(0));
/// assert_eq!(ctx.objective.index(), 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct ChoiceContext {
    /// The objective θ the human holds.
    pub objective: ObjectiveId,
    /// The state `s` she acts in (after seeing the robot's action).
    pub state: StateId,
}

impl ChoiceContext {
    /// The context of a choice by the human of `objective` at `state`.
    pub fn new(objective: ObjectiveId, state: StateId) -> Self {
        Self { objective, state }
    }
}

/// The human's choice rule: `π(· | s, a_R; θ) = rule(Q(s, ·, a_R; θ))`, a distribution over
/// her actions from their values.
///
/// Every solver applies the rule through this trait: the literal human
/// ([`LiteralHuman`](super::LiteralHuman)), the pedagogic fixed point of eq. 4
/// ([`crate::pedagogic`]), the answer to a conditional plan ([`crate::solver::PlanSolver`])
/// and POMCP's simulated human. A rule is written once, outside the crate, and runs
/// through all of them.
///
/// # Contract
/// - `policy` receives `q` with at least one entry, every entry finite, and writes into
///   `out` (the same length) a distribution: finite, non-negative entries summing to 1.
///   The solvers check this and report a rule that breaks it with a typed error
///   ([`Error::NotADistribution`] or [`Error::InvalidProbability`]).
/// - It must be a pure function of `(context, q)`: the same input, the same output, bit
///   for bit (determinism).
/// - [`is_rational`](Self::is_rational) is true only for the argmax rule (uniform over the
///   best actions); the coordinator baseline needs it, and POMCP's simulated human then
///   explores with UCB1 instead of sampling.
///
/// # Example
/// A human whose rationality β depends on her objective, written with the crate's stable
/// [`softmax`]:
/// ```
/// use cirl::human::{ChoiceContext, ChoiceRule, softmax};
///
/// #[derive(Debug)]
/// struct PerObjectiveBeta(Vec<f64>);
///
/// impl ChoiceRule for PerObjectiveBeta {
///     fn policy(&self, ctx: &ChoiceContext, q: &[f64], out: &mut [f64]) {
///         softmax(self.0[ctx.objective.index()], q, out);
///     }
/// }
///
/// let rule = PerObjectiveBeta(vec![1.0, 10.0]);
/// let mut out = [0.0; 2];
/// let ctx = |k| ChoiceContext::new(cirl::game::ObjectiveId::new(k), cirl::game::StateId::new(0));
/// rule.policy(&ctx(0), &[0.0, 1.0], &mut out);
/// assert!((out[1] - 1.0 / (1.0 + (-1.0f64).exp())).abs() < 1e-15);
/// rule.policy(&ctx(1), &[0.0, 1.0], &mut out);
/// assert!(out[1] > 0.9999);
/// ```
pub trait ChoiceRule: fmt::Debug + Send + Sync {
    /// Writes `π(a_H)` for every action into `out`, from the action values `q`.
    fn policy(&self, context: &ChoiceContext, q: &[f64], out: &mut [f64]);

    /// Whether this is the rational rule: uniform over the actions whose value is within
    /// [`tol::RATIONAL_TIE`] of the maximum. Default `false`.
    fn is_rational(&self) -> bool {
        false
    }

    /// The rule as a [`RuleSpec`], if it is one of the built-in rules; `None` for a
    /// user's rule (default). Serialization of the solutions that keep their rule (the
    /// grid solution) needs it.
    fn spec(&self) -> Option<RuleSpec> {
        None
    }
}

/// The numerically stable soft-max of eq. 1: `out[i] = exp(β·(q_i − max q)) / Σ_j exp(β·(q_j − max q))`,
/// one `exp` per entry.
///
/// `q` and `out` must have the same, non-zero length; `β` should be finite and positive
/// (the solvers' built-in [`Boltzmann`] rule checks this once, in its constructor).
///
/// # Example
/// ```
/// let mut out = [0.0; 2];
/// cirl::human::softmax(1.0, &[0.0, 2f64.ln()], &mut out);
/// assert!((out[1] - 2.0 / 3.0).abs() < 1e-15);
/// ```
pub fn softmax(beta: f64, q: &[f64], out: &mut [f64]) {
    let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // exp(β·0) = 1 exactly for a finite β: the maximum's entry needs no call to `exp`.
    let finite = beta.is_finite();
    let mut z = 0.0;
    for (o, &v) in out.iter_mut().zip(q) {
        let d = v - max;
        *o = if d == 0.0 && finite { 1.0 } else { (beta * d).exp() };
        z += *o;
    }
    for o in out.iter_mut() {
        *o /= z;
    }
}

/// The logarithm of eq. 1 at one action, `ln softmax(β, q)[a] = β·(q_a − max q) − ln Σ_j exp(β·(q_j − max q))`,
/// computed in the log domain: finite for every finite β, where the soft-max itself
/// underflows to 0 once `β·(max q − q_a)` passes about 745. The likelihood of a fit of β
/// reads it ([`super::fit`]). `q` must be non-empty and `a` one of its indices.
pub(crate) fn log_softmax_at(beta: f64, q: &[f64], a: usize) -> f64 {
    let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // exp(β·0) = 1 exactly, as in `softmax`.
    let z: f64 = q.iter().map(|&v| if v - max == 0.0 { 1.0 } else { (beta * (v - max)).exp() }).sum();
    beta * (q[a] - max) - z.ln()
}

/// The rational choice: uniform over `{a : q_a ≥ max q − tol::RATIONAL_TIE}`.
fn argmax_uniform(q: &[f64], out: &mut [f64]) {
    let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let best = q.iter().filter(|&&v| v >= max - tol::RATIONAL_TIE).count() as f64;
    for (o, &v) in out.iter_mut().zip(q) {
        *o = if v >= max - tol::RATIONAL_TIE { 1.0 / best } else { 0.0 };
    }
}

/// The Boltzmann (soft-max) noisily rational human of eq. 1: `π(a_H) ∝ exp(β·Q(a_H))`.
///
/// # Example
/// ```
/// use cirl::human::Boltzmann;
/// let b = Boltzmann::new(2.5)?;
/// assert_eq!(b.beta(), 2.5);
/// assert!(Boltzmann::new(0.0).is_err());
/// assert!(Boltzmann::new(f64::INFINITY).is_err()); // that is `Rational`
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "f64", into = "f64"))]
pub struct Boltzmann {
    beta: f64,
}

impl Boltzmann {
    /// The Boltzmann human with rationality coefficient β.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`name: "beta"`) unless β is finite and `> 0`; the
    /// rational limit β = ∞ is [`Rational`].
    pub fn new(beta: f64) -> Result<Self> {
        let expected = "a finite rationality coefficient β > 0 (the rational human is `Rational`)";
        check_param(beta.is_finite() && beta > 0.0, "beta", beta, expected)?;
        Ok(Self { beta })
    }

    /// β.
    pub fn beta(&self) -> f64 {
        self.beta
    }
}

impl TryFrom<f64> for Boltzmann {
    type Error = Error;
    fn try_from(beta: f64) -> Result<Self> {
        Self::new(beta)
    }
}

impl From<Boltzmann> for f64 {
    fn from(b: Boltzmann) -> f64 {
        b.beta
    }
}

impl ChoiceRule for Boltzmann {
    fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) {
        softmax(self.beta, q, out);
    }
    fn spec(&self) -> Option<RuleSpec> {
        Some(RuleSpec::Boltzmann { beta: self.beta })
    }
}

/// The rational human, the limit β = ∞ of eq. 1: uniform over the actions whose Q is
/// within [`tol::RATIONAL_TIE`] of the maximum.
///
/// # Example
/// ```
/// use cirl::game::{ObjectiveId, StateId};
/// use cirl::human::{ChoiceContext, ChoiceRule, Rational};
/// let mut out = [0.0; 3];
/// Rational.policy(&ChoiceContext::new(ObjectiveId::new(0), StateId::new(0)), &[1.0, 3.0, 3.0], &mut out);
/// assert_eq!(out, [0.0, 0.5, 0.5]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Rational;

impl ChoiceRule for Rational {
    fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) {
        argmax_uniform(q, out);
    }
    fn is_rational(&self) -> bool {
        true
    }
    fn spec(&self) -> Option<RuleSpec> {
        Some(RuleSpec::Rational)
    }
}

/// The ε-greedy human: with probability `1 − ε` the rational choice (uniform over the best
/// actions, within [`tol::RATIONAL_TIE`]), with probability ε uniform over all actions:
/// `π(a) = ε/|A_H| + (1 − ε)·[a best]/|best|`.
///
/// # Example
/// ```
/// use cirl::game::{ObjectiveId, StateId};
/// use cirl::human::{ChoiceContext, ChoiceRule, EpsilonGreedy};
/// let rule = EpsilonGreedy::new(0.2)?;
/// let mut out = [0.0; 2];
/// rule.policy(&ChoiceContext::new(ObjectiveId::new(0), StateId::new(0)), &[0.0, 1.0], &mut out);
/// assert!((out[0] - 0.1).abs() < 1e-15 && (out[1] - 0.9).abs() < 1e-15);
/// assert!(EpsilonGreedy::new(1.5).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "f64", into = "f64"))]
pub struct EpsilonGreedy {
    epsilon: f64,
}

impl EpsilonGreedy {
    /// The ε-greedy human.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`name: "epsilon"`) unless `ε ∈ [0, 1]`.
    pub fn new(epsilon: f64) -> Result<Self> {
        check_param((0.0..=1.0).contains(&epsilon), "epsilon", epsilon, "an exploration probability ε in [0, 1]")?;
        Ok(Self { epsilon })
    }

    /// ε.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }
}

impl TryFrom<f64> for EpsilonGreedy {
    type Error = Error;
    fn try_from(epsilon: f64) -> Result<Self> {
        Self::new(epsilon)
    }
}

impl From<EpsilonGreedy> for f64 {
    fn from(e: EpsilonGreedy) -> f64 {
        e.epsilon
    }
}

impl ChoiceRule for EpsilonGreedy {
    fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) {
        argmax_uniform(q, out);
        let floor = self.epsilon / q.len() as f64;
        for o in out.iter_mut() {
            *o = floor + (1.0 - self.epsilon) * *o;
        }
    }
    fn spec(&self) -> Option<RuleSpec> {
        Some(RuleSpec::EpsilonGreedy { epsilon: self.epsilon })
    }
}

/// A built-in choice rule as data: what front ends parse and serialization stores.
///
/// # Example
/// ```
/// use cirl::human::RuleSpec;
/// assert_eq!("rational".parse::<RuleSpec>()?, RuleSpec::Rational);
/// assert_eq!("5".parse::<RuleSpec>()?, RuleSpec::Boltzmann { beta: 5.0 });
/// assert_eq!("epsilon-greedy:0.1".parse::<RuleSpec>()?, RuleSpec::EpsilonGreedy { epsilon: 0.1 });
/// assert!("0".parse::<RuleSpec>().is_err());
/// assert!("1e400".parse::<RuleSpec>().is_err()); // overflows to ∞: say `rational`
/// let rule = RuleSpec::Boltzmann { beta: 2.5 }.build()?;
/// assert_eq!(rule.spec(), Some(RuleSpec::Boltzmann { beta: 2.5 }));
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(tag = "rule", rename_all = "kebab-case")
)]
#[non_exhaustive]
pub enum RuleSpec {
    /// [`Boltzmann`] with this β.
    Boltzmann {
        /// β.
        beta: f64,
    },
    /// [`Rational`].
    Rational,
    /// [`EpsilonGreedy`] with this ε.
    EpsilonGreedy {
        /// ε.
        epsilon: f64,
    },
}

impl RuleSpec {
    /// The rule this spec describes.
    ///
    /// # Errors
    /// The constructors' [`Error::InvalidParameter`] for a β or ε out of range.
    pub fn build(&self) -> Result<Arc<dyn ChoiceRule>> {
        Ok(match *self {
            RuleSpec::Boltzmann { beta } => Arc::new(Boltzmann::new(beta)?),
            RuleSpec::Rational => Arc::new(Rational),
            RuleSpec::EpsilonGreedy { epsilon } => Arc::new(EpsilonGreedy::new(epsilon)?),
        })
    }
}

/// A choice rule's identity: a built-in rule by its [`RuleSpec`] (two rules of equal
/// specs are the same rule), a user's rule by its instance (the same shared rule). What a
/// table computed with a rule remembers of it, to refuse a search or solve with another
/// rule ([`LiteralHuman::rule`](super::LiteralHuman::rule)).
///
/// A user's rule is known by its address. A table a planner prepares
/// ([`Pomcp::prepare`](crate::solver::Pomcp::prepare)) keeps the planner's rule alive, so
/// no other rule can take that address while the table lives; a table built from a bare
/// reference ([`LiteralHuman::new`](super::LiteralHuman::new)) holds the address only, so
/// keep that rule alive as long as the table is compared against planners.
///
/// # Example
/// ```
/// use std::sync::Arc;
/// use cirl::human::{Boltzmann, ChoiceContext, ChoiceRule, RuleId, RuleSpec, softmax};
/// assert_eq!(RuleId::of(&Boltzmann::new(2.5)?), RuleId::of(&Boltzmann::new(2.5)?));
/// assert_eq!(RuleId::of(&Boltzmann::new(2.5)?), RuleId::Spec(RuleSpec::Boltzmann { beta: 2.5 }));
/// #[derive(Debug)]
/// struct Mine;
/// impl ChoiceRule for Mine {
///     fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) { softmax(1.0, q, out) }
/// }
/// let (a, b): (Arc<dyn ChoiceRule>, Arc<dyn ChoiceRule>) = (Arc::new(Mine), Arc::new(Mine));
/// assert_eq!(RuleId::of(a.as_ref()), RuleId::of(a.clone().as_ref()));
/// assert_ne!(RuleId::of(a.as_ref()), RuleId::of(b.as_ref())); // two instances, one type
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum RuleId {
    /// A built-in rule, by its spec.
    Spec(RuleSpec),
    /// A user's rule, by the address of its instance. It has no serialized form: a table
    /// of a user's rule is a serialization error.
    #[cfg_attr(feature = "serde", serde(skip))]
    Instance(usize),
    /// No rule: a policy given as data ([`LiteralHuman::from_policy`](super::LiteralHuman::from_policy)),
    /// by a fingerprint of its game, its turns and the bits of every probability, so two
    /// given tables are the same human exactly when their numbers are.
    Given(u64),
}

impl RuleId {
    /// The identity of `rule`.
    pub fn of(rule: &dyn ChoiceRule) -> Self {
        match rule.spec() {
            Some(spec) => RuleId::Spec(spec),
            None => RuleId::Instance(std::ptr::from_ref(rule).cast::<()>() as usize),
        }
    }
}

impl fmt::Display for RuleId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RuleId::Spec(spec) => spec.fmt(f),
            RuleId::Instance(_) => f.write_str("an instance of a user's rule"),
            RuleId::Given(hash) => write!(f, "a given policy table ({hash:016x})"),
        }
    }
}

impl fmt::Display for RuleSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RuleSpec::Boltzmann { beta } => write!(f, "boltzmann:{beta}"),
            RuleSpec::Rational => write!(f, "rational"),
            RuleSpec::EpsilonGreedy { epsilon } => write!(f, "epsilon-greedy:{epsilon}"),
        }
    }
}

impl std::str::FromStr for RuleSpec {
    type Err = Error;
    /// `rational`, a β (`5` or `boltzmann:5`), or `epsilon-greedy:ε`.
    fn from_str(text: &str) -> Result<Self> {
        let number = |what: &'static str, s: &str| {
            s.trim().parse::<f64>().map_err(|_| Error::Unknown { what, label: text.to_string() })
        };
        let spec = match text.trim() {
            "rational" => RuleSpec::Rational,
            t => match t.split_once(':') {
                Some(("boltzmann", b)) => RuleSpec::Boltzmann { beta: number("choice rule", b)? },
                Some(("epsilon-greedy", e)) => RuleSpec::EpsilonGreedy { epsilon: number("choice rule", e)? },
                Some(_) => return Err(Error::Unknown { what: "choice rule", label: text.to_string() }),
                None => RuleSpec::Boltzmann { beta: number("choice rule", t)? },
            },
        };
        spec.build()?;
        Ok(spec)
    }
}

/// Applies `rule` and checks its output is a distribution (the [`ChoiceRule`] contract).
pub(crate) fn apply(rule: &dyn ChoiceRule, ctx: &ChoiceContext, q: &[f64], out: &mut [f64]) -> Result<()> {
    rule.policy(ctx, q, out);
    // One branch-free pass on the hot path (POMCP calls this for every simulated human
    // choice); the first bad entry is looked for only if there is one.
    // A probability is finite and non-negative (−0.0 included); NaN fails both bounds.
    let probability = |p: f64| (0.0..=f64::MAX).contains(&p);
    let (mut sum, mut bad) = (0.0, false);
    for &p in out.iter() {
        bad |= !probability(p);
        sum += p;
    }
    let (what, context) = ("choice rule output", || Some(rule_context(rule, ctx)));
    if bad && let Some((index, &value)) = out.iter().enumerate().find(|(_, p)| !probability(**p)) {
        return Err(Error::InvalidProbability { what, context: context(), index, value });
    }
    if (sum - 1.0).abs() > tol::DISTRIBUTION_SUM {
        return Err(Error::NotADistribution { what, context: context(), sum, tolerance: tol::DISTRIBUTION_SUM });
    }
    Ok(())
}

fn rule_context(rule: &dyn ChoiceRule, ctx: &ChoiceContext) -> String {
    format!("rule {rule:?}, {}, {}", ctx.objective, ctx.state)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: point masses and dyadic sums
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn ctx() -> ChoiceContext {
        ChoiceContext::new(ObjectiveId::new(0), StateId::new(0))
    }

    fn run(rule: &dyn ChoiceRule, q: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; q.len()];
        apply(rule, &ctx(), q, &mut out).unwrap();
        out
    }

    #[test]
    fn boltzmann_matches_the_closed_form_and_does_not_overflow() {
        let p = run(&Boltzmann::new(2.0).unwrap(), &[0.0, 1.0]);
        let e = 2f64.exp();
        assert_relative_eq!(p[1], e / (1.0 + e), epsilon = 1e-15);
        let p = run(&Boltzmann::new(50.0).unwrap(), &[1e6, 1e6 - 1.0]);
        assert_relative_eq!(p[0], 1.0 / (1.0 + (-50.0f64).exp()), epsilon = 1e-15);
        let p = run(&Boltzmann::new(1e-9).unwrap(), &[0.0, 5.0]);
        assert!((p[0] - 0.5).abs() < 1e-8, "β → 0: uniform");
    }

    #[test]
    fn log_softmax_is_the_log_of_eq_1_and_stays_finite() {
        let q = [0.3, -1.0, 2.5, 2.5];
        for beta in [1e-3, 0.7, 4.0, 30.0] {
            let p = run(&Boltzmann::new(beta).unwrap(), &q);
            for (a, pa) in p.iter().enumerate() {
                assert_relative_eq!(log_softmax_at(beta, &q, a), pa.ln(), epsilon = 1e-13, max_relative = 1e-13);
            }
        }
        // Where the soft-max underflows to 0, its log is still β·(q_a − max) − ln 2.
        let p = run(&Boltzmann::new(1000.0).unwrap(), &q);
        assert_eq!(p[1], 0.0);
        assert_relative_eq!(log_softmax_at(1000.0, &q, 1), -3500.0 - 2f64.ln(), max_relative = 1e-15);
    }

    #[test]
    fn rational_ties_within_tolerance() {
        assert_eq!(run(&Rational, &[1.0, 1.0 - 5e-10, 0.5]), vec![0.5, 0.5, 0.0]);
        assert_eq!(run(&Rational, &[1.0, 1.0 - 2e-9]), vec![1.0, 0.0]);
        assert!(Rational.is_rational() && !Boltzmann::new(1.0).unwrap().is_rational());
    }

    #[test]
    fn epsilon_greedy_mixes_uniform_and_argmax() {
        let p = run(&EpsilonGreedy::new(0.3).unwrap(), &[2.0, 2.0, 0.0]);
        assert_relative_eq!(p[0], 0.1 + 0.35, epsilon = 1e-15);
        assert_relative_eq!(p[2], 0.1, epsilon = 1e-15);
        assert_eq!(run(&EpsilonGreedy::new(0.0).unwrap(), &[0.0, 1.0]), vec![0.0, 1.0]);
        assert_eq!(run(&EpsilonGreedy::new(1.0).unwrap(), &[0.0, 1.0]), vec![0.5, 0.5]);
    }

    #[test]
    fn bad_parameters_and_bad_rules_are_errors() {
        for beta in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(matches!(Boltzmann::new(beta), Err(Error::InvalidParameter { name: "beta", .. })));
        }
        for e in [-0.1, 1.1, f64::NAN] {
            assert!(matches!(EpsilonGreedy::new(e), Err(Error::InvalidParameter { name: "epsilon", .. })));
        }
        #[derive(Debug)]
        struct Broken(f64);
        impl ChoiceRule for Broken {
            fn policy(&self, _: &ChoiceContext, _: &[f64], out: &mut [f64]) {
                out.fill(self.0);
            }
        }
        let mut out = [0.0; 2];
        let e = apply(&Broken(0.7), &ctx(), &[0.0, 0.0], &mut out).unwrap_err();
        assert!(matches!(e, Error::NotADistribution { what: "choice rule output", .. }), "{e}");
        let e = apply(&Broken(f64::NAN), &ctx(), &[0.0, 0.0], &mut out).unwrap_err();
        assert!(matches!(e, Error::InvalidProbability { index: 0, .. }), "{e}");
    }

    /// The first bad entry is reported, whichever kind it is, after good ones.
    #[test]
    fn the_first_bad_output_entry_is_the_one_reported() {
        #[derive(Debug)]
        struct Fixed(Vec<f64>);
        impl ChoiceRule for Fixed {
            fn policy(&self, _: &ChoiceContext, _: &[f64], out: &mut [f64]) {
                out.copy_from_slice(&self.0);
            }
        }
        for (output, index) in [
            (vec![0.5, -0.0, f64::INFINITY, 0.5], 2),
            (vec![0.25, 0.25, -1e-300, f64::NAN], 2),
            (vec![0.5, 0.5, f64::NEG_INFINITY], 2),
            (vec![f64::NAN, -1.0], 0),
        ] {
            let mut out = vec![0.0; output.len()];
            let e = apply(&Fixed(output.clone()), &ctx(), &vec![0.0; output.len()], &mut out).unwrap_err();
            assert!(matches!(e, Error::InvalidProbability { index: i, .. } if i == index), "{output:?}: {e}");
        }
        // −0.0 is a probability (0), not a bad entry.
        let mut out = [0.0; 2];
        apply(&Fixed(vec![-0.0, 1.0]), &ctx(), &[0.0, 0.0], &mut out).unwrap();
    }

    /// Soft-max skips `exp` at the maximum (exp(β·0) = 1 exactly); the output is the one
    /// of the plain formula `exp(β·(q − max)) / Σ`, bit for bit, on ties, signed zeros,
    /// huge gaps and a single entry.
    #[test]
    fn softmax_is_the_plain_formula_bit_for_bit() {
        let plain = |beta: f64, q: &[f64]| {
            let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let e: Vec<f64> = q.iter().map(|&v| (beta * (v - max)).exp()).collect();
            let z: f64 = e.iter().fold(0.0, |a, &b| a + b);
            e.iter().map(|&x| x / z).collect::<Vec<f64>>()
        };
        let cases: [&[f64]; 6] = [
            &[0.0, 1.0, 1.0],
            &[-0.0, 0.0],
            &[3.5],
            &[1e6, 1e6 - 1.0, -1e6],
            &[0.1, 0.2, 0.30000000000000004],
            &[-2.5, 7.25, 7.25, 0.0],
        ];
        for beta in [1e-9, 0.5, 5.0, 50.0, 1e300] {
            for q in cases {
                let mut out = vec![0.0; q.len()];
                softmax(beta, q, &mut out);
                let want = plain(beta, q);
                assert_eq!(
                    out.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    want.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    "β = {beta}, q = {q:?}"
                );
            }
        }
    }

    #[test]
    fn specs_round_trip() {
        for spec in [RuleSpec::Rational, RuleSpec::Boltzmann { beta: 2.5 }, RuleSpec::EpsilonGreedy { epsilon: 0.25 }] {
            assert_eq!(spec.to_string().parse::<RuleSpec>().unwrap(), spec);
            assert_eq!(spec.build().unwrap().spec(), Some(spec));
        }
        assert!("boltzmann:-1".parse::<RuleSpec>().is_err());
        assert!("pizza".parse::<RuleSpec>().is_err());
        assert!("softmax:1".parse::<RuleSpec>().is_err());
    }
}
