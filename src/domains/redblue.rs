//! RedBlue, the assistance game of Shah et al.'s code for "Benefits of Assistance over
//! Reward Learning" (2020): the human walks to a fork and picks the colour she likes, the
//! robot can fetch an object of a colour, and only she knows which colour is right.

use std::fmt;

use super::Colour;
use crate::game::CirlGame;

/// Where the human is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum Walk {
    /// At the start (turn 0).
    Start,
    /// At the fork, about to pick a colour.
    Fork,
    /// Past the fork, at the colour she picked.
    Took(Colour),
}

/// A state of RedBlue: where she is, and the colour of the object the robot fetched (`None`
/// while it has fetched none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RedBlueState {
    /// Where the human is.
    pub human: Walk,
    /// What the robot fetched.
    pub robot: Option<Colour>,
}

/// The robot's move in RedBlue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum RedBlueRobot {
    /// Fetch the object of this colour (once: later moves change nothing).
    Fetch(Colour),
    /// Wait.
    Wait,
}

impl fmt::Display for RedBlueState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let human = match self.human {
            Walk::Start => "start".to_string(),
            Walk::Fork => "fork".to_string(),
            Walk::Took(c) => format!("took {c:?}").to_lowercase(),
        };
        match self.robot {
            None => write!(f, "human {human}, robot waiting"),
            Some(c) => write!(f, "human {human}, robot fetched {}", format!("{c:?}").to_lowercase()),
        }
    }
}

impl fmt::Display for RedBlueRobot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RedBlueRobot::Fetch(c) => write!(f, "fetch {}", format!("{c:?}").to_lowercase()),
            RedBlueRobot::Wait => f.write_str("wait"),
        }
    }
}

/// RedBlue, as `redblue.py` of Shah et al.'s code (HumanCompatibleAI/assistance-games)
/// defines it: γ = 0.9, horizon 4, θ ∈ {red, blue} uniform, from (start, waiting).
///
/// - Her walk: start → fork → the colour of her answer at the fork, where she stays. Her
///   answer pays 1 at the fork if it is the colour she likes (θ), and is ignored elsewhere.
/// - The robot, while it has fetched nothing, may fetch an object of either colour (1 if
///   it is θ's) or wait; once it has fetched one, its moves change nothing.
/// - The state is observed, so once she has taken a colour the robot sees which.
///
/// The turn is the code's: in its reduction to a POMDP (`core/reduction.py`) the human's
/// action of a step reads the robot's action of the same step (the argument the
/// environment calls `prev_aR`), as in cirl's turn, where the robot moves and she answers
/// having seen it. Her answer at the fork ignores the robot's move anyway. The robot that
/// waits twice and then fetches her colour earns `γ·1 + γ²·1 = 1.71` against the code's
/// human ([`human_policy`](Self::human_policy), who answers θ at the fork); fetching at
/// once earns `0.5 + 0.9 = 1.4`.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::domains::{RedBlue, RedBlueRobot};
/// let game = CompiledGame::new(&RedBlue)?;
/// let sol = ExactSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default())?;
/// assert!((sol.expected_value() - 1.71).abs() < 1e-12);
/// let t = game.tables();
/// let first = sol.decide(0, t.initial_state(), t.prior())?.robot_action;
/// assert_eq!(game.robot_action(t.initial_state(), first)?, &RedBlueRobot::Wait);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RedBlue;

impl RedBlue {
    /// The code's hand-written human, `π_H(a_H | s, a_R; θ)` over [`Colour::Red`, `Colour::Blue`]:
    /// at the fork she answers θ; elsewhere, where her answer changes nothing, red (the
    /// code's action 0). It does not read the robot's move. It is the built-in `redblue`'s
    /// own human ([`LiteralHuman::from_policy`](crate::human::LiteralHuman::from_policy)
    /// makes it a human of the solvers).
    ///
    /// ```
    /// use cirl::domains::{Colour, RedBlue, RedBlueRobot, RedBlueState, Walk};
    /// let fork = RedBlueState { human: Walk::Fork, robot: None };
    /// assert_eq!(RedBlue.human_policy(&fork, &RedBlueRobot::Wait, &Colour::Blue), [0.0, 1.0]);
    /// ```
    pub fn human_policy(&self, s: &RedBlueState, _: &RedBlueRobot, theta: &Colour) -> Vec<f64> {
        match (s.human, theta) {
            (Walk::Fork, Colour::Blue) => vec![0.0, 1.0],
            _ => vec![1.0, 0.0],
        }
    }
}

impl CirlGame for RedBlue {
    type State = RedBlueState;
    /// Her answer: the colour she walks to at the fork.
    type HumanAction = Colour;
    type RobotAction = RedBlueRobot;
    /// The colour she likes.
    type Objective = Colour;
    type Reward = f64;

    fn initial_state(&self) -> RedBlueState {
        RedBlueState { human: Walk::Start, robot: None }
    }
    fn objectives(&self) -> Vec<Colour> {
        vec![Colour::Red, Colour::Blue]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, _: &RedBlueState) -> Vec<Colour> {
        vec![Colour::Red, Colour::Blue]
    }
    fn robot_actions(&self, _: &RedBlueState) -> Vec<RedBlueRobot> {
        vec![RedBlueRobot::Fetch(Colour::Red), RedBlueRobot::Fetch(Colour::Blue), RedBlueRobot::Wait]
    }
    fn transition(&self, s: &RedBlueState, h: &Colour, r: &RedBlueRobot) -> Vec<(RedBlueState, f64)> {
        let human = match s.human {
            Walk::Start => Walk::Fork,
            Walk::Fork => Walk::Took(*h),
            took => took,
        };
        let robot = match (s.robot, r) {
            (None, RedBlueRobot::Fetch(c)) => Some(*c),
            (kept, _) => kept,
        };
        vec![(RedBlueState { human, robot }, 1.0)]
    }
    fn reward(&self, s: &RedBlueState, h: &Colour, r: &RedBlueRobot, theta: &Colour) -> f64 {
        let answer = f64::from(s.human == Walk::Fork && h == theta);
        let fetch = f64::from(s.robot.is_none() && *r == RedBlueRobot::Fetch(*theta));
        answer + fetch
    }
    fn is_terminal(&self, _: &RedBlueState) -> bool {
        false
    }
    fn discount(&self) -> f64 {
        0.9
    }
    fn horizon(&self) -> Option<usize> {
        Some(4)
    }
}
