//! The robot: the rational choice of eq. 3, the [`Policy`] every solution implements, and
//! online robots that act through a policy while tracking their belief ([`online`]).
//!
//! Eq. 3: `a_R* = argmax_aR Σ_θ b(θ) Σ_aH π(a_H | θ)·Q(a_H, a_R; θ)`. Ties go to the first
//! robot action in the game's order unless another is better by more than
//! [`crate::tol::ROBOT_TIE`].

pub mod online;

pub use online::{BeliefRobot, Planned, Planner, PlanningRobot, Robot};

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use crate::belief::Belief;
use crate::error::{Error, Result, check_len};
use crate::game::{RobotActionId, StateId, Tables};
use crate::{prob, tol};

/// The robot's objective of eq. 3 for one robot action:
/// `Σ_θ b(θ) Σ_aH π(a_H | θ)·Q(a_H; θ) = b · V`, with `V(θ) = π(·|θ) · Q(·; θ)` (the
/// column dot products of two `|A_H| × |Θ|` tables).
///
/// # Errors
/// [`Error::LengthMismatch`] unless `policy` and `q` have the same shape with one column
/// per entry of `belief`.
///
/// # Example
/// ```
/// use cirl::belief::Belief;
/// use cirl::nalgebra::DMatrix;
/// // one human action, two objectives
/// let b = Belief::new(vec![0.25, 0.75])?;
/// let pi = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let q = DMatrix::from_row_slice(1, 2, &[4.0, 0.0]);
/// assert_eq!(cirl::robot::expected_value(&b, &pi, &q)?, 1.0);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn expected_value(belief: &Belief, policy: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<f64> {
    if policy.ncols() != belief.len() || policy.shape() != q.shape() {
        let (expected, found) = (belief.len(), policy.ncols());
        return Err(Error::LengthMismatch { what: "policy and Q tables (|A_H| × |Θ|)", expected, found });
    }
    Ok(belief.as_vector().dot(&column_values(policy, q)))
}

/// `V(θ) = Σ_aH π(a_H | θ)·Q(a_H; θ)` for every column of two tables of the same shape.
pub(crate) fn column_values(policy: &DMatrix<f64>, q: &DMatrix<f64>) -> DVector<f64> {
    DVector::from_iterator(policy.ncols(), policy.column_iter().zip(q.column_iter()).map(|(p, q)| p.dot(&q)))
}

/// The infallible core of [`choose`]: the first index of the maximum unless a later one is
/// better by more than `tol::ROBOT_TIE`. `values` must be non-empty and finite.
#[inline]
pub(crate) fn argmax_first(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if beats(v, values[best]) {
            best = i;
        }
    }
    best
}

/// The tie rule of [`argmax_first`]: whether a later value `v` replaces the best so far,
/// that is, exceeds it by more than `tol::ROBOT_TIE`.
#[inline]
pub(crate) fn beats(v: f64, best: f64) -> bool {
    v > best + tol::ROBOT_TIE
}

/// The rational robot's choice (eq. 3) among robot actions with expected values `values`.
///
/// # Errors
/// [`Error::EmptySet`] if `values` is empty; [`Error::NonFiniteValue`] for NaN or ±∞.
///
/// # Example
/// ```
/// use cirl::game::RobotActionId;
/// assert_eq!(cirl::robot::choose(&[1.0, 1.0 + 1e-13, 0.5])?, RobotActionId::new(0)); // a tie
/// assert_eq!(cirl::robot::choose(&[1.0, 1.1])?, RobotActionId::new(1));
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn choose(values: &[f64]) -> Result<RobotActionId> {
    if values.is_empty() {
        return Err(Error::EmptySet { what: "robot action values", context: None });
    }
    prob::check_finite("robot action values", values)?;
    Ok(RobotActionId::new(argmax_first(values)))
}

/// What a policy does at one `(turn, state, belief)`: the robot's action of eq. 3, and the
/// human's policy the robot assumes under it, which is its likelihood for eq. 2.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Decision {
    /// The belief the decision was computed at. A belief-tree solution answers from its
    /// node, whose stored belief is within [`tol::MEMO_ROUNDING`] of the one asked about.
    pub belief: Belief,
    /// `a_R*`.
    pub robot_action: RobotActionId,
    /// `Σ_θ b(θ) Σ_aH π·Q` for every robot action, in order (eq. 3's objective); `None`
    /// where the solution does not hold it (a plan solution all of whose plans for that
    /// action were pruned as dominated).
    pub robot_values: Vec<Option<f64>>,
    /// `π(a_H | θ)` under `a_R*`, an `|A_H| × |Θ|` table: row `a_H` is the likelihood the
    /// robot's belief update uses.
    pub human_policy: DMatrix<f64>,
    /// The value per true objective, `V(θ)`.
    pub values: DVector<f64>,
    /// `Σ_θ b(θ)·V(θ)`.
    pub expected: f64,
}

/// A robot policy: the robot's decision at any `(turn, state, belief)` of its game. Every
/// solution implements it: the belief-tree solution by looking its node up, the grid
/// solution by a lookahead backup, the plan solutions by their best plan.
///
/// [`BeliefRobot`] acts through any policy online; [`crate::eval::evaluate`] enumerates
/// a policy's episodes exactly; [`crate::eval::rollout`] samples them.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default())?;
/// let t = game.tables();
/// let d = sol.decide(0, t.initial_state(), t.prior())?;
/// assert_eq!(game.robot_action(t.initial_state(), d.robot_action)?, &cirl::domains::CountAction::Add(2));
/// assert!((d.expected - 0.9727).abs() < 5e-5);
/// assert_eq!(d.human_policy.shape(), (4, 4)); // |A_H| × |Θ|
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Policy {
    /// The tables of the game the policy was computed for.
    fn tables(&self) -> &Arc<Tables>;

    /// The robot's belief at the start of an episode (the prior the policy was computed
    /// with). Default: the prior of its tables.
    fn prior(&self) -> &Belief {
        self.tables().prior()
    }

    /// The number of turns the policy covers, or `None` for a stationary policy.
    fn horizon(&self) -> Option<usize>;

    /// The decision at `(turn, state, belief)`.
    ///
    /// # Errors
    /// The policy's own: a point it does not cover (a terminal or unknown state, a turn at
    /// or past the horizon, a belief its solution never reached), and a belief over
    /// another number of objectives.
    fn decide(&self, turn: usize, state: StateId, belief: &Belief) -> Result<Decision>;
}

/// Checks that a decision fits state `s` of `tables`: a robot action the state has, a
/// human policy of `|A_H(s)| × |Θ|` and a belief of `|Θ|` entries (a policy of another
/// game, or a user's policy, could break either).
pub(crate) fn check_decision(tables: &Tables, s: StateId, d: &Decision) -> Result<()> {
    let si = tables.check_state(s)?;
    let (nr, nh, nt) = (tables.nr(si), tables.nh(si), tables.num_objectives());
    crate::error::check_id("robot action", d.robot_action.index(), nr)?;
    if d.human_policy.shape() != (nh, nt) {
        let (expected, found) = (nh * nt, d.human_policy.len());
        return Err(Error::LengthMismatch { what: "decision's human policy (|A_H| × |Θ| entries)", expected, found });
    }
    check_len("decision's belief", nt, d.belief.len())?;
    for column in d.human_policy.as_slice().chunks(nh.max(1)) {
        prob::check_distribution("decision's human policy", None, column)?;
    }
    Ok(())
}

impl<P: Policy + ?Sized> Policy for &P {
    forward! {
        fn tables(&self) -> &Arc<Tables>;
        fn prior(&self) -> &Belief;
        fn horizon(&self) -> Option<usize>;
        fn decide(&self, turn: usize, state: StateId, belief: &Belief) -> Result<Decision>;
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_the_first_action() {
        let c = |v: &[f64]| choose(v).unwrap().index();
        assert_eq!(c(&[0.0, 0.0, 0.0]), 0);
        assert_eq!(c(&[0.0, 5e-13, 9e-13]), 0);
        assert_eq!(c(&[0.0, 0.5, 0.5 + 1e-13]), 1);
        assert_eq!(c(&[0.0, 0.5, 0.5 + 1e-11]), 2);
    }

    #[test]
    fn bad_values_are_errors() {
        assert!(matches!(choose(&[]), Err(Error::EmptySet { .. })));
        assert!(matches!(choose(&[0.0, f64::NAN]), Err(Error::NonFiniteValue { index: 1, .. })));
        let b = Belief::uniform(2).unwrap();
        let m = DMatrix::zeros(2, 3);
        assert!(matches!(expected_value(&b, &m, &m), Err(Error::LengthMismatch { .. })));
    }

    #[test]
    fn expected_value_weights_by_belief_and_policy() {
        // 2 actions × 2 objectives: column θ is π(·|θ).
        let b = Belief::uniform(2).unwrap();
        let pi = DMatrix::from_column_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let q = DMatrix::from_column_slice(2, 2, &[2.0, 9.0, 9.0, 4.0]);
        assert_eq!(expected_value(&b, &pi, &q).unwrap(), 0.5 * 2.0 + 0.5 * 4.0);
    }
}
