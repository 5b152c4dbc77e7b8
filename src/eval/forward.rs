//! Exact forward evaluation by branch enumeration.

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, StateId};
use crate::robot::Policy;

/// The exact value of a policy's episodes, per objective.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Evaluation {
    /// `E[Σ_t γ^t r_t | θ]` for every objective.
    pub values: DVector<f64>,
    /// `Σ_θ b0(θ)·values[θ]`.
    pub expected: f64,
    /// Branches (full episodes with positive probability) enumerated.
    pub episodes: usize,
}

/// The exact expected return of a policy, with the human the policy assumes.
///
/// For each θ it enumerates every episode from `(s0, b0)`, with `b0` the policy's prior:
/// at turn `t` in state `s` with belief `b` it asks the policy for its decision
/// ([`Policy::decide`]), plays its robot action, branches over every human action with
/// `π(a_H | θ) > 0` under the decision's human policy and every next state with `T > 0`,
/// and moves the belief by eq. 2 with the off-path rule. It sums
/// `P(episode | θ)·Σ_t γ^t r_t`. It never reads a solver's values, so it checks them: the
/// two agree to rounding. Its cost is the number of episodes
/// ([`Evaluation::episodes`]), exponential in the horizon: it is a check for games small
/// enough to enumerate. The enumeration uses an explicit stack, not recursion.
///
/// # Errors
/// [`Error::WrongGame`] if the policy belongs to another game; [`Error::MissingHorizon`]
/// if neither the policy nor the game has a horizon; the policy's errors at a point it
/// does not cover; [`Error::BudgetExceeded`] past the game's work budget (one step per
/// decision) or memory budget (the stack), see [`crate::limits`]; [`Error::NonFinite`]
/// if a value overflows.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(2.5)?)).solve(&game)?;
/// let ev = evaluate(&game, &sol)?;
/// assert!((ev.expected - sol.expected_value()).abs() < 1e-9);
/// // A solution of another game is an error, not a number.
/// let other = CompiledGame::new(&ChefWorld::paper())?;
/// assert!(matches!(evaluate(&other, &sol), Err(Error::WrongGame { .. })));
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn evaluate<G: CirlGame, P: Policy + ?Sized>(game: &CompiledGame<G>, policy: &P) -> Result<Evaluation> {
    game.check("policy", policy.tables())?;
    let tables = policy.tables();
    let horizon =
        policy.horizon().or(game.tables().horizon()).ok_or(Error::MissingHorizon { discount: tables.discount() })?;
    let nt = tables.num_objectives();
    let b0 = policy.prior().clone();
    let mut values = DVector::zeros(nt);
    let mut episodes = 0;
    let limits = tables.limits();
    let mut work = limits.work_meter("decisions of the forward evaluation");
    // The stack holds (turn, state, belief, probability, discount) entries.
    let entry_bytes = (std::mem::size_of::<(usize, StateId, DVector<f64>, f64, f64)>() + nt * 8 + 16) as f64;
    for theta in 0..nt {
        // (turn, state, belief, P(prefix), γ^t)
        let mut stack: Vec<(usize, StateId, DVector<f64>, f64, f64)> =
            vec![(0, tables.initial_state(), b0.clone(), 1.0, 1.0)];
        let mut total = 0.0;
        while let Some((t, s, b, p_prefix, disc)) = stack.pop() {
            if t >= horizon || tables.terminal_at(s.index()) {
                episodes += 1;
                continue;
            }
            work.add(1)?;
            let d = policy.decide(t, s, &b)?;
            crate::robot::check_decision(tables, s, &d)?;
            let r = d.robot_action;
            for h in 0..tables.nh(s.index()) {
                let p_h = d.human_policy[(h, theta)];
                if p_h <= 0.0 {
                    continue;
                }
                let post =
                    crate::robot::online::observe(&d.belief, &d.human_policy, crate::game::HumanActionId::new(h))?;
                let reward = tables.reward_at(s.index(), r.index(), h, theta);
                let (next, prob) = tables.trans(s.index(), r.index(), h);
                for (&sn, &p_s) in next.iter().zip(prob) {
                    let p = p_prefix * p_h * p_s;
                    total += p * disc * reward;
                    stack.push((t + 1, sn, post.clone(), p, disc * tables.discount()));
                }
            }
            limits.check_memory("bytes of the forward evaluation's stack", stack.len() as f64 * entry_bytes)?;
        }
        values[theta] = super::check_return("an objective's expected return (forward evaluation)", total)?;
    }
    let expected = b0.dot(&values);
    Ok(Evaluation { values, expected, episodes })
}
