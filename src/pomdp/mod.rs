//! Flat POMDPs in Cassandra's `.pomdp` format: export of CIRL games, a small reader, and
//! an exact finite-horizon value for re-solving what was read.
//!
//! - [`Pomdp::coordinator`]: the coordinator POMDP of Hadfield-Menell et al. (2016) for
//!   the rational human. States `S × Θ`; actions `(δ_H: Θ → A_H, a_R)`; observations the
//!   human action and the next state.
//! - [`Pomdp::literal`]: the POMDP the robot faces with the literal human (π_lit is a
//!   fixed part of the dynamics). π_lit is time-indexed, and an observation in this format
//!   depends on the action and the end state only, so its states are
//!   `(t, s, a_H that led there, θ)`.
//!
//! Names come from [`Names`]: the game's own ([`Names::of`]) or indices. Terminal states,
//! and the horizon in the literal POMDP, become absorbing zero-reward states. The literal
//! POMDP lists only the observations that some transition produces, each reward is written for its
//! outcome where it depends on it ([`Pomdp::outcome_reward`]), and floats are written in
//! their shortest exact form with digits on both sides of the point. Many solvers need
//! γ < 1: for γ = 1 the file says `# horizon: H` in a comment, which [`Pomdp::parse`]
//! reads back. A robot action index that a state lacks (action sets may depend on the
//! state) acts as that state's last robot action.
//!
//! # Example
//! ```
//! use cirl::prelude::*;
//! use cirl::pomdp::{Names, Pomdp};
//! use cirl::solver::CoordinatorSolver;
//! let game = CompiledGame::new(&CountChefWorld::table1())?;
//! let pomdp = Pomdp::coordinator(game.tables(), &Names::of(&game))?;
//! let text = pomdp.to_cassandra()?;
//! assert!(text.contains("discount: 1.0") && text.contains("# horizon: 2"));
//! let back = Pomdp::parse(&text, &cirl::limits::Limits::default())?;
//! let coord = CoordinatorSolver::new(HumanModel::pedagogic(Rational))?.solve(&game, Run::default())?;
//! assert!((back.value(back.horizon().unwrap(), &cirl::limits::Limits::default())? - coord.expected_value()).abs() < 1e-12);
//! # Ok::<(), cirl::Error>(())
//! ```

mod export;
pub use export::Names;
mod read;

use std::collections::HashMap;

use crate::error::{Error, Result, check_len};
use crate::limits::Meter;
use crate::robot;

/// Values memoised on (steps to go, belief rounded to `tol::MEMO_ROUNDING`).
type Memo = HashMap<(usize, Vec<(usize, i64)>), f64>;

/// A finite POMDP ⟨S, A, Ω, T, O, R, γ, b0⟩ with named states, actions and observations
/// and sparse tables.
///
/// # Example
/// A one-state, one-action model written by hand, read, and solved:
/// ```
/// use cirl::pomdp::{Names, Pomdp};
/// let p = Pomdp::parse("discount: 0.5\nvalues: reward\nstates: 1\nactions: 1\nobservations: 1\n\
///                       T: * identity\nO: * uniform\nR: * : * : * : * 2.0\n", &cirl::limits::Limits::default())?;
/// assert_eq!((p.states.len(), p.actions.len(), p.reward[0][0]), (1, 1, 2.0));
/// // V_2 = 2 + 0.5·2: two steps of reward 2, the second discounted.
/// assert_eq!(p.value(2, &cirl::limits::Limits::default())?, 3.0);
/// assert_eq!(Pomdp::parse(&p.to_cassandra()?, &cirl::limits::Limits::default())?, p);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Pomdp {
    /// State names.
    pub states: Vec<String>,
    /// Action names.
    pub actions: Vec<String>,
    /// Observation names.
    pub observations: Vec<String>,
    /// γ.
    pub discount: f64,
    /// The horizon from a `# horizon: H` comment, if any.
    pub horizon: Option<usize>,
    /// The start belief over states.
    pub start: Vec<f64>,
    /// `transitions[a][s]`: the non-zero `(s', T(s' | s, a))`.
    pub transitions: Vec<Vec<Vec<(usize, f64)>>>,
    /// `observation[a][s']`: the non-zero `(o, O(o | s', a))`.
    pub observation: Vec<Vec<Vec<(usize, f64)>>>,
    /// `reward[a][s]`: the expected immediate reward `R(s, a)`.
    pub reward: Vec<Vec<f64>>,
    /// `outcome_reward[a][s][k]`: the reward of the outcome `transitions[a][s][k]`,
    /// `r(s, a, s') = Σ_o O(o | s', a)·r(s, a, s', o)`, so that a sampled step has the
    /// model's distribution of rewards and not only its mean. Empty where the reward of
    /// `(a, s)` is the same for every outcome (then it is `reward[a][s]`).
    pub outcome_reward: Vec<Vec<Vec<f64>>>,
    /// Comment lines written at the top (without `#`).
    pub comments: Vec<String>,
}

impl Pomdp {
    /// The horizon from the file's `# horizon: H` note.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::{Names, Pomdp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?; // γ = 1, horizon 2
    /// let text = Pomdp::literal(game.tables(), &Rational, &Names::indices(game.tables()))?.to_cassandra()?;
    /// assert_eq!(Pomdp::parse(&text, &cirl::limits::Limits::default())?.horizon(), Some(2));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// Checks that every table is a distribution where it must be one and that all sizes
    /// agree.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`], [`Error::NotADistribution`], [`Error::InvalidProbability`],
    /// [`Error::NonFiniteValue`], [`Error::EmptySet`], [`Error::InvalidParameter`] (γ).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::pomdp::{Names, Pomdp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let mut p = Pomdp::literal(game.tables(), &Rational, &Names::indices(game.tables()))?;
    /// assert!(p.validate().is_ok());
    /// p.start[0] += 0.5;
    /// assert!(matches!(p.validate(), Err(Error::NotADistribution { .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn validate(&self) -> Result<()> {
        let (ns, na, no) = (self.states.len(), self.actions.len(), self.observations.len());
        for (what, n) in [("POMDP states", ns), ("POMDP actions", na), ("POMDP observations", no)] {
            if n == 0 {
                return Err(Error::EmptySet { what, context: None });
            }
        }
        crate::prob::check_discount(self.discount)?;
        check_len("start belief", ns, self.start.len())?;
        crate::prob::check_distribution("start belief", None, &self.start)?;
        for (what, table, cols) in
            [("transition table", &self.transitions, ns), ("observation table", &self.observation, no)]
        {
            check_len(what, na, table.len())?;
            for (a, per_action) in table.iter().enumerate() {
                check_len(what, ns, per_action.len())?;
                for (s, row) in per_action.iter().enumerate() {
                    if let Some(&(j, _)) = row.iter().find(|(j, _)| *j >= cols) {
                        return Err(Error::LengthMismatch { what, expected: cols, found: j + 1 });
                    }
                    let p: Vec<f64> = row.iter().map(|&(_, p)| p).collect();
                    let ctx = || format!("action {}, state {}", self.actions[a], self.states[s]);
                    crate::prob::check_distribution(what, Some(&ctx), &p)?;
                }
            }
        }
        if self.reward.len() != na || self.reward.iter().any(|r| r.len() != ns) {
            return Err(Error::LengthMismatch { what: "reward table", expected: na * ns, found: self.reward.len() });
        }
        for r in &self.reward {
            crate::prob::check_finite("reward table", r)?;
        }
        if self.outcome_reward.len() != na || self.outcome_reward.iter().any(|r| r.len() != ns) {
            let found = self.outcome_reward.len();
            return Err(Error::LengthMismatch { what: "outcome reward table", expected: na * ns, found });
        }
        for (per, rows) in self.outcome_reward.iter().zip(&self.transitions) {
            for (r, t) in per.iter().zip(rows) {
                if !r.is_empty() && r.len() != t.len() {
                    return Err(Error::LengthMismatch { what: "outcome rewards", expected: t.len(), found: r.len() });
                }
                crate::prob::check_finite("outcome reward table", r)?;
            }
        }
        Ok(())
    }

    /// The exact optimal value of the start belief over `horizon` steps, by expectimax
    /// over the beliefs reachable from it:
    /// `V_k(b) = max_a [Σ_s b(s)·R(s, a) + γ·Σ_o P(o | b, a)·V_k−1(b^{a,o})]`, `V_0 = 0`,
    /// memoised on beliefs rounded to [`crate::tol::MEMO_ROUNDING`]. Meant for re-solving
    /// small exported models; it is exponential in the horizon. It runs on an explicit
    /// stack (any horizon fits) within `limits`.
    ///
    /// # Errors
    /// The errors of [`Pomdp::validate`]; [`Error::BudgetExceeded`] past the work budget
    /// of `limits` (one step per belief node) or their memory budget (the memo);
    /// [`Error::NonFinite`] if the value overflows.
    ///
    /// # Example
    /// The literal POMDP of Table 1's game, re-solved: the rational IRL cell.
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::{limits::Limits, pomdp::{Names, Pomdp}};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let p = Pomdp::literal(game.tables(), &Rational, &Names::indices(game.tables()))?;
    /// let limits = Limits::default();
    /// assert!((p.value(2, &limits)? - 0.708333).abs() < 1e-6); // paper: 0.7083
    /// assert_eq!(p.value(0, &limits)?, 0.0);
    /// let tiny = Limits::default().with_work(3)?;
    /// assert!(matches!(p.value(2, &tiny), Err(Error::BudgetExceeded { .. })));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn value(&self, horizon: usize, limits: &crate::limits::Limits) -> Result<f64> {
        self.validate()?;
        let b0: Vec<(usize, f64)> = self.start.iter().copied().enumerate().filter(|&(_, p)| p > 0.0).collect();
        if horizon == 0 || b0.is_empty() {
            return Ok(0.0);
        }
        let mut memo: Memo = HashMap::new();
        let mut work = limits.work_meter("belief nodes of the POMDP expectimax");
        let mut memory = limits.memory_meter("bytes of the POMDP expectimax memo");
        let mut stack = vec![self.frame(b0, horizon, &mut work, &mut memory)?];
        loop {
            let Some(f) = stack.last_mut() else { return Ok(0.0) };
            if f.next.is_none() {
                let (v, next) = self.successors(&f.b, f.a);
                // The successors the frame holds while it waits for their values: counted
                // as they are made, so that a deep stack stays within the budget.
                let held: usize = next.iter().map(|(_, post)| size_of::<Successor>() + post.len() * 16).sum();
                memory.add(held as u64)?;
                (f.held, f.v, f.next, f.j) = (held as u64, v, Some(next), 0);
            }
            let next = f.next.as_ref().map_or(&[][..], Vec::as_slice);
            let mut child = None;
            while f.j < next.len() {
                let (z, post) = &next[f.j];
                // The value one step on: 0 at the last step, else the memo's, or its child's.
                let known = if f.k == 1 { Some(0.0) } else { memo.get(&memo_key(f.k - 1, post)).copied() };
                let Some(value) = known else {
                    child = Some(post.clone());
                    break;
                };
                f.v += self.discount * z * value;
                f.j += 1;
            }
            if let Some(post) = child {
                let k = f.k - 1;
                let frame = self.frame(post, k, &mut work, &mut memory)?;
                stack.push(frame);
                continue;
            }
            f.values.push(f.v);
            f.next = None;
            memory.release(std::mem::take(&mut f.held));
            f.a += 1;
            if f.a < self.actions.len() {
                continue;
            }
            let v = f.values[robot::argmax_first(&f.values)];
            crate::error::check_finite("a POMDP value", [v], || format!("{} steps to go", f.k))?;
            let key = std::mem::take(&mut f.key);
            stack.pop();
            memo.insert(key, v);
            if stack.is_empty() {
                return Ok(v);
            }
        }
    }

    /// A new expectimax frame for belief `b` with `k ≥ 1` steps to go, counted.
    fn frame(&self, b: Vec<(usize, f64)>, k: usize, work: &mut Meter, memory: &mut Meter) -> Result<Frame> {
        work.add(1)?;
        // The frame, its belief, its memo key (kept in the memo after it) and its values.
        let bytes = size_of::<Frame>() + 2 * b.len() * 16 + self.actions.len() * 8 + 64;
        memory.add(bytes as u64)?;
        let values = Vec::with_capacity(self.actions.len());
        Ok(Frame { key: memo_key(k, &b), b, k, a: 0, v: 0.0, next: None, held: 0, j: 0, values })
    }

    /// `Σ_s b(s)·R(s, a)` and the normalised next beliefs with their probabilities
    /// `P(o | b, a)`, by observation.
    fn successors(&self, b: &[(usize, f64)], a: usize) -> (f64, Vec<Successor>) {
        let v: f64 = b.iter().map(|&(s, p)| p * self.reward[a][s]).sum();
        // Unnormalised next beliefs per observation.
        let mut next: Vec<(usize, Vec<(usize, f64)>)> = Vec::new();
        for &(s, p) in b {
            for &(s2, t) in &self.transitions[a][s] {
                for &(o, q) in &self.observation[a][s2] {
                    let w = p * t * q;
                    if w <= 0.0 {
                        continue;
                    }
                    let i = next.iter().position(|(oo, _)| *oo == o).unwrap_or_else(|| {
                        next.push((o, Vec::new()));
                        next.len() - 1
                    });
                    export::add(&mut next[i].1, s2, w);
                }
            }
        }
        next.sort_by_key(|(o, _)| *o);
        let out = next
            .into_iter()
            .map(|(_, mut post)| {
                post.sort_by_key(|(s, _)| *s);
                let z: f64 = post.iter().map(|(_, w)| w).sum();
                for x in &mut post {
                    x.1 /= z;
                }
                (z, post)
            })
            .collect();
        (v, out)
    }
}

/// A next belief (sparse, normalised) and its probability `P(o | b, a)`.
type Successor = (f64, Vec<(usize, f64)>);

/// One belief node of [`Pomdp::value`] in progress: the action being backed up, its
/// successors and the value so far.
struct Frame {
    key: (usize, Vec<(usize, i64)>),
    b: Vec<(usize, f64)>,
    k: usize,
    a: usize,
    v: f64,
    next: Option<Vec<Successor>>,
    /// The bytes of `next`, counted on the memory meter until they are dropped.
    held: u64,
    j: usize,
    values: Vec<f64>,
}

/// The memo key of a belief with `k` steps to go.
fn memo_key(k: usize, b: &[(usize, f64)]) -> (usize, Vec<(usize, i64)>) {
    (k, b.iter().map(|&(s, p)| (s, (p / crate::tol::MEMO_ROUNDING).round() as i64)).collect())
}
