//! Checkers of the laws of eq. 2 and of choice rules, for functions a user passes in.

use std::fmt;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestError, TestRng, TestRunner};

use super::strategies::{belief, likelihood, q_values};
use crate::belief::Belief;
use crate::error::{Error, Result};
use crate::game::{ObjectiveId, StateId};
use crate::human::{ChoiceContext, ChoiceRule};

/// A law a checked function broke: which law, on which (shrunk) input, and how.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub struct LawViolation {
    /// The law that failed, as stated in the checker's docs.
    pub law: &'static str,
    /// The smallest failing input proptest found, each part named as in the law
    /// (`b = [0.5, 0.5], ℓ = [0.1, 0.2]`).
    pub input: String,
    /// What went wrong.
    pub detail: String,
}

impl fmt::Display for LawViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.input.is_empty() {
            write!(f, "law violated: {}: {}", self.law, self.detail)
        } else {
            write!(f, "law violated: {}: {} (on {})", self.law, self.detail, self.input)
        }
    }
}

impl std::error::Error for LawViolation {}

/// A deterministic runner with `cases` cases and no failure files.
fn runner(cases: u32) -> TestRunner {
    let config = Config { cases: cases.max(1), failure_persistence: None, ..Config::with_cases(cases.max(1)) };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// Runs one law; the test returns `Err(detail)` when the law fails, and `describe` names
/// the parts of a failing input.
fn law<S: Strategy>(
    name: &'static str,
    cases: u32,
    strategy: S,
    describe: impl Fn(&S::Value) -> String,
    test: impl Fn(S::Value) -> std::result::Result<(), String>,
) -> std::result::Result<(), LawViolation> {
    match runner(cases).run(&strategy, |v| test(v).map_err(TestCaseError::fail)) {
        Ok(()) => Ok(()),
        Err(TestError::Fail(reason, input)) => {
            Err(LawViolation { law: name, input: describe(&input), detail: reason.to_string() })
        }
        Err(TestError::Abort(reason)) => {
            Err(LawViolation { law: name, input: String::new(), detail: format!("aborted: {reason}") })
        }
    }
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

/// A belief, a likelihood of its length, and a second likelihood, for 1 to 6 objectives.
fn triples() -> impl Strategy<Value = (Belief, Vec<f64>, Vec<f64>)> {
    (1usize..=6).prop_flat_map(|k| (belief(k), likelihood(k), likelihood(k)))
}

/// Checks the laws of eq. 2 for a belief-update function `update(b, ℓ)`, which should
/// compute `b'(θ) = ℓ(θ)·b(θ) / Σ ℓ·b` like [`Belief::update`], on `cases` generated
/// cases per law (deterministic: the same cases every run). The laws, with the
/// tolerance 1e-12:
///
/// 1. **Bayes:** `b'(θ)·Σ_k ℓ(k)·b(k) = ℓ(θ)·b(θ)` whenever the evidence is positive
///    (so `b'` is a distribution, and zero prior or zero likelihood stays zero);
/// 2. **uninformative evidence:** a constant likelihood `ℓ = c > 0` leaves `b` unchanged;
/// 3. **scale invariance:** `update(b, c·ℓ) = update(b, ℓ)` for `c > 0`;
/// 4. **sequential = joint:** `update(update(b, ℓ1), ℓ2) = update(b, ℓ1 ⊙ ℓ2)`, and so the
///    order of two observations does not matter;
/// 5. **zero evidence:** a likelihood that vanishes on the support of `b` gives
///    [`Error::ZeroEvidence`];
/// 6. **bad input:** a likelihood of the wrong length, or with a negative or NaN entry,
///    is an error, not a belief.
///
/// # Errors
/// The first [`LawViolation`], with proptest's shrunk input.
///
/// # Example
/// ```
/// use cirl::belief::Belief;
/// use cirl::testing::check_belief_laws;
/// // The crate's own update obeys every law …
/// check_belief_laws(|b: &Belief, l: &[f64]| b.update(l), 128).unwrap();
/// // … and an update that forgets the prior does not.
/// let forgetful = |_: &Belief, l: &[f64]| {
///     let z: f64 = l.iter().sum();
///     if z > 0.0 { Belief::new(l.iter().map(|x| x / z).collect()) } else { Err(cirl::Error::ZeroEvidence) }
/// };
/// let v = check_belief_laws(forgetful, 128).unwrap_err();
/// assert_eq!(v.law, "Bayes");
/// ```
pub fn check_belief_laws<F>(update: F, cases: u32) -> std::result::Result<(), LawViolation>
where
    F: Fn(&Belief, &[f64]) -> Result<Belief>,
{
    let describe = |r: &Result<Belief>| match r {
        Ok(b) => format!("the belief {b}"),
        Err(e) => format!("the error \"{e}\""),
    };
    let pair = |(b, l, _): &(Belief, Vec<f64>, Vec<f64>)| format!("b = {b}, ℓ = {l:?}");
    law("Bayes", cases, triples(), pair, |(b, l, _)| {
        let z: f64 = b.iter().zip(&l).map(|(p, x)| p * x).sum();
        if z <= 0.0 {
            return Ok(());
        }
        let post = update(&b, &l).map_err(|e| format!("an error for positive evidence {z}: {e}"))?;
        if post.len() != b.len() {
            return Err(format!("{} entries for {} objectives", post.len(), b.len()));
        }
        for (k, (p, (bk, lk))) in post.iter().zip(b.iter().zip(&l)).enumerate() {
            if (p * z - lk * bk).abs() > 1e-12 {
                return Err(format!("b'({k}) = {p}, but ℓ·b / Σ ℓ·b = {}", lk * bk / z));
            }
        }
        Ok(())
    })?;
    let constant = (1usize..=6).prop_flat_map(|k| (belief(k), 1e-6f64..10.0));
    let everywhere = |(b, c): &(Belief, f64)| format!("b = {b}, ℓ = {c} everywhere");
    law("uninformative evidence", cases, constant, everywhere, |(b, c)| {
        let l = vec![c; b.len()];
        let post = update(&b, &l).map_err(|e| e.to_string())?;
        if close(post.as_slice(), b.as_slice(), 1e-12) { Ok(()) } else { Err(format!("b' = {post}")) }
    })?;
    let scaled = |((b, l, _), c): &((Belief, Vec<f64>, Vec<f64>), f64)| format!("b = {b}, ℓ = {l:?}, c = {c}");
    law("scale invariance", cases, (triples(), 1e-3f64..1e3), scaled, |((b, l, _), c)| {
        let scaled: Vec<f64> = l.iter().map(|x| c * x).collect();
        let (a, s) = (update(&b, &l), update(&b, &scaled));
        match (&a, &s) {
            (Ok(a), Ok(s)) if close(a.as_slice(), s.as_slice(), 1e-12) => Ok(()),
            (Err(_), Err(_)) => Ok(()),
            _ => Err(format!("update(b, ℓ) = {}, update(b, {c}·ℓ) = {}", describe(&a), describe(&s))),
        }
    })?;
    let triple = |(b, l1, l2): &(Belief, Vec<f64>, Vec<f64>)| format!("b = {b}, ℓ1 = {l1:?}, ℓ2 = {l2:?}");
    law("sequential = joint", cases, triples(), triple, |(b, l1, l2)| {
        let joint: Vec<f64> = l1.iter().zip(&l2).map(|(x, y)| x * y).collect();
        let z: f64 = b.iter().zip(&joint).map(|(p, x)| p * x).sum();
        if z <= 0.0 {
            return Ok(());
        }
        let seq = update(&b, &l1).and_then(|m| update(&m, &l2)).map_err(|e| e.to_string())?;
        let swapped = update(&b, &l2).and_then(|m| update(&m, &l1)).map_err(|e| e.to_string())?;
        let once = update(&b, &joint).map_err(|e| e.to_string())?;
        if close(seq.as_slice(), once.as_slice(), 1e-12) && close(swapped.as_slice(), once.as_slice(), 1e-12) {
            Ok(())
        } else {
            Err(format!("in sequence {seq}, swapped {swapped}, at once {once}"))
        }
    })?;
    let shown = |b: &Belief| format!("b = {b}");
    law("zero evidence", cases, (1usize..=6).prop_flat_map(belief), shown, |b| {
        // A likelihood that vanishes exactly on the support of b.
        let l: Vec<f64> = b.iter().map(|p| if p > 0.0 { 0.0 } else { 1.0 }).collect();
        match update(&b, &l) {
            Err(Error::ZeroEvidence) => Ok(()),
            other => Err(format!("{} instead of the zero-evidence error", describe(&other))),
        }
    })?;
    let bad = (2usize..=6).prop_flat_map(|k| (belief(k), likelihood(k), 0..k));
    let at = |(b, l, at): &(Belief, Vec<f64>, usize)| format!("b = {b}, ℓ = {l:?}, spoilt at entry {at}");
    law("bad input", cases, bad, at, |(b, l, at)| {
        let mut negative = l.clone();
        negative[at] = -0.5;
        let mut nan = l.clone();
        nan[at] = f64::NAN;
        for (what, bad) in [("short", &l[1..]), ("negative", &negative[..]), ("NaN", &nan[..])] {
            if let Ok(p) = update(&b, bad) {
                return Err(format!("a {what} likelihood {bad:?} gave the belief {p}"));
            }
        }
        Ok(())
    })
}

/// Checks the laws every sensible choice rule obeys, on `cases` generated cases per law
/// (deterministic). For action values `q` (1 to 8 actions, multiples of 1/8, so ties are
/// exact) and any context:
///
/// 1. **distribution:** `rule(q)` is finite, non-negative, and sums to 1 within 1e-12;
/// 2. **monotone:** `q_i > q_j ⇒ π_i ≥ π_j`, and `q_i = q_j ⇒ π_i = π_j`;
/// 3. **translation invariance:** `rule(q + c) = rule(q)` within 1e-9 (a shift of every
///    value changes nothing: eq. 1 depends on value differences only);
/// 4. **permutation equivariance:** relabelling the actions relabels the policy;
/// 5. **determinism:** the same input gives the same output, bit for bit.
///
/// The crate's [`Boltzmann`](crate::human::Boltzmann), [`Rational`](crate::human::Rational)
/// and [`EpsilonGreedy`](crate::human::EpsilonGreedy) rules obey them; a rule that breaks
/// one (a bias for the first action, say) gets a [`LawViolation`].
///
/// # Errors
/// The first [`LawViolation`], with proptest's shrunk input.
///
/// # Example
/// ```
/// use cirl::human::{Boltzmann, ChoiceContext, ChoiceRule, Rational};
/// use cirl::testing::check_choice_rule_laws;
/// check_choice_rule_laws(&Boltzmann::new(2.0)?, 128).unwrap();
/// check_choice_rule_laws(&Rational, 128).unwrap();
///
/// /// Favours the first action: not permutation-equivariant.
/// #[derive(Debug)]
/// struct FirstBias;
/// impl ChoiceRule for FirstBias {
///     fn policy(&self, _: &ChoiceContext, q: &[f64], out: &mut [f64]) {
///         cirl::human::softmax(1.0, q, out);
///         if out.len() > 1 {
///             let shift = out[1] / 2.0;
///             out[0] += shift;
///             out[1] -= shift;
///         }
///     }
/// }
/// assert!(check_choice_rule_laws(&FirstBias, 128).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn check_choice_rule_laws(rule: &dyn ChoiceRule, cases: u32) -> std::result::Result<(), LawViolation> {
    let contexts = (0usize..4, 0usize..4).prop_map(|(o, s)| ChoiceContext::new(ObjectiveId::new(o), StateId::new(s)));
    let at = |ctx: &ChoiceContext| format!("objective {}, state {}", ctx.objective.index(), ctx.state.index());
    let plain = |(ctx, q): &(ChoiceContext, Vec<f64>)| format!("q = {q:?}, {}", at(ctx));
    let run = |ctx: &ChoiceContext, q: &[f64]| {
        let mut out = vec![0.0; q.len()];
        rule.policy(ctx, q, &mut out);
        out
    };
    law("distribution", cases, (contexts.clone(), q_values(8)), plain, |(ctx, q)| {
        let p = run(&ctx, &q);
        let sum: f64 = p.iter().sum();
        if p.iter().all(|x| x.is_finite() && *x >= 0.0) && (sum - 1.0).abs() <= 1e-12 {
            Ok(())
        } else {
            Err(format!("π = {p:?} (sum {sum})"))
        }
    })?;
    law("monotone", cases, (contexts.clone(), q_values(8)), plain, |(ctx, q)| {
        let p = run(&ctx, &q);
        for i in 0..q.len() {
            for j in 0..q.len() {
                #[allow(clippy::float_cmp)] // the values are exact multiples of 1/8: a tie is a tie
                let broken = (q[i] > q[j] && p[i] < p[j]) || (q[i] == q[j] && p[i].to_bits() != p[j].to_bits());
                if broken {
                    return Err(format!("π = {p:?}: actions {i} and {j} are out of order"));
                }
            }
        }
        Ok(())
    })?;
    let shift =
        |(ctx, q, c): &(ChoiceContext, Vec<f64>, i32)| format!("q = {q:?}, c = {}, {}", f64::from(*c) / 8.0, at(ctx));
    law("translation invariance", cases, (contexts.clone(), q_values(8), -80i32..=80), shift, |(ctx, q, c)| {
        let c = f64::from(c) / 8.0;
        let shifted: Vec<f64> = q.iter().map(|x| x + c).collect();
        let (a, b) = (run(&ctx, &q), run(&ctx, &shifted));
        if close(&a, &b, 1e-9) { Ok(()) } else { Err(format!("rule(q) = {a:?}, rule(q + {c}) = {b:?}")) }
    })?;
    let permuted = (contexts.clone(), q_values(8)).prop_flat_map(|(ctx, q)| {
        let n = q.len();
        (Just(ctx), Just(q), Just((0..n).collect::<Vec<usize>>()).prop_shuffle())
    });
    let perm = |(ctx, q, perm): &(ChoiceContext, Vec<f64>, Vec<usize>)| {
        format!("q = {q:?}, permutation {perm:?}, {}", at(ctx))
    };
    law("permutation equivariance", cases, permuted, perm, |(ctx, q, perm)| {
        let qp: Vec<f64> = perm.iter().map(|&i| q[i]).collect();
        let (p, pp) = (run(&ctx, &q), run(&ctx, &qp));
        let want: Vec<f64> = perm.iter().map(|&i| p[i]).collect();
        if close(&pp, &want, 1e-12) {
            Ok(())
        } else {
            Err(format!("π of the permuted q = {pp:?}, permuted π = {want:?}"))
        }
    })?;
    law("determinism", cases, (contexts, q_values(8)), plain, |(ctx, q)| {
        let (a, b) = (run(&ctx, &q), run(&ctx, &q));
        if a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()) {
            Ok(())
        } else {
            Err(format!("π = {a:?}, then π = {b:?}"))
        }
    })
}
