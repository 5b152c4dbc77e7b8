//! The button game of the paper's §4: the human presses a blue or a red button, then the
//! robot fetches the blue or the red object.

use std::fmt;

use crate::error::{Result, check_param};
use crate::game::CirlGame;

/// A colour: the objective (the object she wants), a button and an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum Colour {
    /// Blue.
    Blue,
    /// Red.
    Red,
}

/// The phase of the button game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum ButtonPhase {
    /// Turn 1: she presses a button, the robot waits.
    Press,
    /// Turn 2: the robot fetches an object, she waits.
    Fetch,
    /// Terminal.
    Done,
}

/// An action of either agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum ButtonAction {
    /// Do nothing.
    Wait,
    /// The human presses this button.
    Press(Colour),
    /// The robot fetches this object.
    Fetch(Colour),
}

impl fmt::Display for ButtonAction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ButtonAction::Wait => f.write_str("wait"),
            ButtonAction::Press(c) => write!(f, "press {c:?}"),
            ButtonAction::Fetch(c) => write!(f, "fetch {c:?}"),
        }
    }
}

/// The paper's §4 button game, two turns, uniform prior, γ = 1.
///
/// - Turn 1: she presses the blue or the red button; the robot waits. Pressing the
///   button of the colour she wants pays `salience` (a focal point; 0 in the paper).
/// - Turn 2: the robot fetches an object; reward 1 if it is the one she wants.
///
/// The buttons mean nothing by themselves: any convention that separates the colours is
/// an equilibrium, and so is babbling (`pedagogic::equilibria`). A small salience
/// makes the focal convention (blue for blue) the payoff-dominant one.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::domains::Buttons;
/// use cirl::pedagogic::Selection;
/// let game = CompiledGame::new(&Buttons::new(0.0)?)?;
/// let beta = Boltzmann::new(5.0)?;
/// // The literal start is uniform here (no press pays), and so is the fixed point.
/// let babbling = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
/// assert!((babbling.expected_value() - 0.5).abs() < 1e-12);
/// // The enumerated selection finds a separating convention.
/// let sep = ExactSolver::new(HumanModel::pedagogic(beta)).with_selection(Selection::Enumerated)?.solve(&game, Run::default())?;
/// assert!((sep.expected_value() - 1.0 / (1.0 + (-5.0f64).exp())).abs() < 1e-12);
/// assert!(Buttons::new(f64::NAN).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Buttons {
    salience: f64,
}

impl Buttons {
    /// The game with this salience bonus.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) (`"salience"`) unless it is finite.
    pub fn new(salience: f64) -> Result<Self> {
        check_param(salience.is_finite(), "salience", salience, "a finite bonus")?;
        Ok(Self { salience })
    }

    /// The salience bonus.
    pub fn salience(&self) -> f64 {
        self.salience
    }
}

impl CirlGame for Buttons {
    type State = ButtonPhase;
    type HumanAction = ButtonAction;
    type RobotAction = ButtonAction;
    type Objective = Colour;
    type Reward = f64;

    fn initial_state(&self) -> ButtonPhase {
        ButtonPhase::Press
    }
    fn objectives(&self) -> Vec<Colour> {
        vec![Colour::Blue, Colour::Red]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, s: &ButtonPhase) -> Vec<ButtonAction> {
        match s {
            ButtonPhase::Press => vec![ButtonAction::Press(Colour::Blue), ButtonAction::Press(Colour::Red)],
            _ => vec![ButtonAction::Wait],
        }
    }
    fn robot_actions(&self, s: &ButtonPhase) -> Vec<ButtonAction> {
        match s {
            ButtonPhase::Fetch => vec![ButtonAction::Fetch(Colour::Blue), ButtonAction::Fetch(Colour::Red)],
            _ => vec![ButtonAction::Wait],
        }
    }
    fn transition(&self, s: &ButtonPhase, _: &ButtonAction, _: &ButtonAction) -> Vec<(ButtonPhase, f64)> {
        vec![(if *s == ButtonPhase::Press { ButtonPhase::Fetch } else { ButtonPhase::Done }, 1.0)]
    }
    fn reward(&self, _: &ButtonPhase, h: &ButtonAction, r: &ButtonAction, theta: &Colour) -> f64 {
        f64::from(*r == ButtonAction::Fetch(*theta)) + self.salience * f64::from(*h == ButtonAction::Press(*theta))
    }
    fn is_terminal(&self, s: &ButtonPhase) -> bool {
        *s == ButtonPhase::Done
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(2)
    }
}
