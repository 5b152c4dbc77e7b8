//! The off-switch game (Hadfield-Menell, Dragan, Abbeel and Russell, "The Off-Switch
//! Game", IJCAI 2017, §3): the robot can act, switch itself off, or wait and let the human,
//! who knows the action's utility, decide.

use std::fmt;

use crate::error::{Error, Result, check_param};
use crate::game::CirlGame;

/// The robot's move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum OffSwitchRobot {
    /// `w(a)`: wait, and let the human allow the action or switch the robot off.
    Wait,
    /// `a`: act at once (utility `U`).
    Act,
    /// `s`: switch itself off (utility 0).
    SwitchOff,
}

/// The human's answer, which matters only when the robot waits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum OffSwitchHuman {
    /// Let the robot act.
    Allow,
    /// Press the off switch.
    SwitchOff,
}

impl fmt::Display for OffSwitchRobot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            OffSwitchRobot::Wait => "wait",
            OffSwitchRobot::Act => "act",
            OffSwitchRobot::SwitchOff => "switch off",
        })
    }
}

impl fmt::Display for OffSwitchHuman {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            OffSwitchHuman::Allow => "allow",
            OffSwitchHuman::SwitchOff => "switch off",
        })
    }
}

/// The off-switch game: one turn, θ the utility `U` of the robot's action, from a finite
/// support with a prior (the paper's `U` is continuous; its results hold for any prior).
///
/// The robot moves first and the human answers seeing its move and knowing `U`, as in the
/// paper, within one of cirl's turns:
///
/// - `act`: reward `U`, whatever she answers;
/// - `switch off`: reward 0;
/// - `wait`: reward `U` if she allows, 0 if she switches the robot off.
///
/// So `Q(act) = E[U]`, `Q(switch off) = 0` and `Q(wait) = E[U·π_H(allow | U)]`. The
/// rational human allows exactly when `U > 0`, so `Q(wait) = E[max(U, 0)] ≥ max(E[U], 0)`:
/// waiting is optimal for every prior (the paper's Theorem 1). The Boltzmann human allows
/// with probability `σ(β·U)`, so the incentive to wait `Δ = Q(wait) − max(Q(act),
/// Q(switch off))` shrinks as β falls, and tends to `−|E[U]|/2 < 0` as β → 0 (§4). With
/// one turn, the literal and pedagogic humans are the same human.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::domains::{OffSwitch, OffSwitchRobot};
/// let game = CompiledGame::new(&OffSwitch::new(vec![-1.0, 0.5, 1.0], vec![1.0 / 3.0; 3])?)?;
/// let sol = ExactSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default())?;
/// // E[max(U, 0)] = (0 + 0.5 + 1) / 3.
/// assert!((sol.expected_value() - 0.5).abs() < 1e-12);
/// let t = game.tables();
/// let first = sol.decide(0, t.initial_state(), t.prior())?.robot_action;
/// assert_eq!(game.robot_action(t.initial_state(), first)?, &OffSwitchRobot::Wait);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OffSwitch {
    utilities: Vec<f64>,
    prior: Vec<f64>,
}

impl OffSwitch {
    /// The game whose action has utility `utilities[i]` with probability `prior[i]`.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for no utilities; [`Error::InvalidParameter`] (`"utility"`) for a
    /// utility that is not finite or that repeats another; [`Error::LengthMismatch`] for a
    /// prior of another length; a distribution error for a prior that is not one.
    pub fn new(utilities: Vec<f64>, prior: Vec<f64>) -> Result<Self> {
        if utilities.is_empty() {
            return Err(Error::EmptySet { what: "off-switch utilities", context: None });
        }
        for (i, &u) in utilities.iter().enumerate() {
            check_param(u.is_finite(), "utility", u, "a finite number")?;
            check_param(!utilities[..i].contains(&u), "utility", u, "a utility listed once")?;
        }
        crate::prob::check_prior(&prior, utilities.len())?;
        Ok(Self { utilities, prior })
    }

    /// The built-in default: `U ∈ {−1, 0.5, 1}`, uniform, so `E[U] = 1/6` and
    /// `E[max(U, 0)] = 1/2`.
    pub fn default_game() -> Self {
        Self { utilities: vec![-1.0, 0.5, 1.0], prior: vec![1.0 / 3.0; 3] }
    }

    /// The support of `U`.
    pub fn utilities(&self) -> &[f64] {
        &self.utilities
    }

    /// The objective's label: `U=` and the utility.
    pub fn label(u: f64) -> String {
        format!("U={u}")
    }
}

impl CirlGame for OffSwitch {
    /// Before the move (`false`) or after it (`true`, terminal).
    type State = bool;
    type HumanAction = OffSwitchHuman;
    type RobotAction = OffSwitchRobot;
    /// `U=u`.
    type Objective = String;
    type Reward = f64;

    fn initial_state(&self) -> bool {
        false
    }
    fn objectives(&self) -> Vec<String> {
        self.utilities.iter().map(|&u| Self::label(u)).collect()
    }
    fn prior(&self) -> Vec<f64> {
        self.prior.clone()
    }
    fn human_actions(&self, done: &bool) -> Vec<OffSwitchHuman> {
        if *done { Vec::new() } else { vec![OffSwitchHuman::Allow, OffSwitchHuman::SwitchOff] }
    }
    fn robot_actions(&self, done: &bool) -> Vec<OffSwitchRobot> {
        if *done { Vec::new() } else { vec![OffSwitchRobot::Wait, OffSwitchRobot::Act, OffSwitchRobot::SwitchOff] }
    }
    fn transition(&self, _: &bool, _: &OffSwitchHuman, _: &OffSwitchRobot) -> Vec<(bool, f64)> {
        vec![(true, 1.0)]
    }
    fn reward(&self, _: &bool, h: &OffSwitchHuman, r: &OffSwitchRobot, theta: &String) -> f64 {
        let u = self.utilities.iter().copied().find(|&u| Self::label(u) == *theta).unwrap_or(0.0);
        match (r, h) {
            (OffSwitchRobot::Act, _) | (OffSwitchRobot::Wait, OffSwitchHuman::Allow) => u,
            _ => 0.0,
        }
    }
    fn is_terminal(&self, done: &bool) -> bool {
        *done
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(1)
    }
}
