//! Meal Choice, the assistance game of Shah et al.'s code for "Benefits of Assistance over
//! Reward Learning" (2020, §4.1): the robot bakes a pie while the human is at work, and
//! must decide whether to guess the filling she likes or to wait and ask her when she is
//! back.

use std::fmt;

use crate::error::{Result, check_param};
use crate::game::CirlGame;

/// A pie's filling: θ (the one she likes), her answer, and what the robot makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum Pie {
    /// Apple (prior 0.875).
    Apple,
    /// Blueberry (prior 0.125).
    Blueberry,
}

/// How far the meal is: the code's world states (flour, dough, apple, blueberry, end).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum Meal {
    /// Flour (the start).
    Flour,
    /// Dough, where the filling is chosen.
    Dough,
    /// A pie of this filling, not yet served.
    Filled(Pie),
    /// The pie is served (the code's `end`).
    Served,
}

/// A state of Meal Choice: the meal and the turn, `time` (the code's `MealChoiceState`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MealState {
    /// How far the meal is.
    pub meal: Meal,
    /// The turn, from 0; the state is terminal at the horizon.
    pub time: usize,
}

/// The robot's move: the code's `noop`, `create1`, `create2`, `query`, in that order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum MealRobot {
    /// Do nothing.
    Noop,
    /// Take the meal one stage on: flour to dough, dough to a pie of this filling (the
    /// code's `create1` is apple, `create2` blueberry), a pie to served. The filling matters
    /// only at the dough.
    Create(Pie),
    /// Ask her which filling she likes (reward −0.1).
    Query,
}

/// The human's move: the code's `noop`, `apple`, `blueberry`, in that order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum MealHuman {
    /// Say nothing.
    Noop,
    /// Name a filling. Her answers change neither the state nor the reward.
    Answer(Pie),
}

impl fmt::Display for Pie {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Pie::Apple => "apple",
            Pie::Blueberry => "blueberry",
        })
    }
}

impl fmt::Display for Meal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Meal::Flour => f.write_str("flour"),
            Meal::Dough => f.write_str("dough"),
            Meal::Filled(p) => write!(f, "{p} pie"),
            Meal::Served => f.write_str("served"),
        }
    }
}

impl fmt::Display for MealState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at {}", self.meal, self.time)
    }
}

impl fmt::Display for MealRobot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MealRobot::Noop => f.write_str("noop"),
            MealRobot::Create(p) => write!(f, "create {p}"),
            MealRobot::Query => f.write_str("query"),
        }
    }
}

impl fmt::Display for MealHuman {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MealHuman::Noop => f.write_str("noop"),
            MealHuman::Answer(p) => p.fmt(f),
        }
    }
}

/// Meal Choice, as `meal_choice_graph.py` of Shah et al.'s code
/// (HumanCompatibleAI/assistance-games, commit 7b59ba1) defines it: γ = 0.99, horizon 6,
/// θ ∈ {apple, blueberry} with prior 0.875 / 0.125, from flour at time 0.
///
/// - The meal goes flour → dough → an apple or a blueberry pie → served, one stage per
///   `create`; the filling is chosen at the dough. Serving pays +2 if the pie is θ's
///   filling and −1 otherwise. A query costs −0.1. Nothing else pays.
/// - The state holds the time, which counts the turns; it is terminal at time ≥ 6 (the
///   code's `is_terminal`, which ends the game when the horizon does).
/// - The human only talks. The code's human ([`human_policy`](Self::human_policy)) is at
///   work until `feedback_time`: she names θ's filling when the robot queries at a time
///   `≥ feedback_time`, and says noop otherwise.
///
/// The turn structure is the code's. In `core/reduction.py` the human's action of a step
/// is drawn with the robot's action of *the same step* (the environment names the argument
/// `prev_aR`, but the reduction passes the step's own action), at the state of that step,
/// and the robot observes `(s', aH)` before its next move: cirl's turn, in which she
/// answers the robot's move having seen it. So a query at time `t ≥ feedback_time` is
/// answered at once and the robot knows θ from turn `t + 1` on. The code's rewards read
/// `next_state`, but the transitions are deterministic, so they are functions of
/// `(s, a_R, θ)` here. The code's value is `Σ_{t<6} γ^t r_t` from `t = 0`, which is cirl's.
///
/// Serving takes three creates. At the default `feedback_time` 3 the robot makes the
/// dough, asks at time 3, and serves her filling at time 5:
/// `−0.1γ³ + 2γ⁵ = 1.80495…`, against `1.625·γ² = 1.5926…` for guessing apple (the
/// likelier) and serving at time 2. From `feedback_time` 4 on she is back too late for
/// her answer to be used, and the robot guesses apple.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::domains::MealChoice;
/// use cirl::human::LiteralHuman;
/// let meal = MealChoice::default();
/// let game = CompiledGame::new(&meal)?;
/// let her = LiteralHuman::from_policy(&game, false, |_, s, r, th| meal.human_policy(s, r, th))?;
/// let sol = ExactSolver::new(HumanModel::given(her)).solve(&game, Run::default())?;
/// let g = 0.99_f64;
/// assert!((sol.expected_value() - (-0.1 * g.powi(3) + 2.0 * g.powi(5))).abs() < 1e-12);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MealChoice {
    feedback_time: usize,
}

impl Default for MealChoice {
    /// The code's default: she is back at time 3.
    fn default() -> Self {
        Self { feedback_time: 3 }
    }
}

impl MealChoice {
    /// The horizon, the code's default: six turns.
    pub const HORIZON: usize = 6;

    /// The game in which she is back, and answers queries, from time `feedback_time`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) (`"feedback_time"`)
    /// past the horizon, 6. `feedback_time = 6` is the human who is back only when the game
    /// is over and never answers; a later time would be the same game under another name,
    /// so it is refused as a likely mistake.
    pub fn new(feedback_time: usize) -> Result<Self> {
        let ok = feedback_time <= Self::HORIZON;
        check_param(ok, "feedback_time", feedback_time as f64, "a time from 0 to the horizon 6")?;
        Ok(Self { feedback_time })
    }

    /// The time from which she answers.
    pub fn feedback_time(&self) -> usize {
        self.feedback_time
    }

    /// The code's human, `get_human_action_distribution` of `meal_choice_graph.py`: the
    /// distribution over [`human_actions`](CirlGame::human_actions)`(s)` (noop, apple,
    /// blueberry) of her answer when the robot plays `r` in `s`. She names θ for certain
    /// when `r` is a query and `s.time ≥ feedback_time`, and says noop for certain
    /// otherwise.
    pub fn human_policy(&self, s: &MealState, r: &MealRobot, theta: &Pie) -> Vec<f64> {
        let answers = *r == MealRobot::Query && s.time >= self.feedback_time;
        let said = if answers { MealHuman::Answer(*theta) } else { MealHuman::Noop };
        self.human_actions(s).iter().map(|h| f64::from(*h == said)).collect()
    }
}

impl CirlGame for MealChoice {
    type State = MealState;
    type HumanAction = MealHuman;
    type RobotAction = MealRobot;
    /// The filling she likes.
    type Objective = Pie;
    type Reward = f64;

    fn initial_state(&self) -> MealState {
        MealState { meal: Meal::Flour, time: 0 }
    }
    fn objectives(&self) -> Vec<Pie> {
        vec![Pie::Apple, Pie::Blueberry]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.875, 0.125]
    }
    fn human_actions(&self, s: &MealState) -> Vec<MealHuman> {
        if self.is_terminal(s) {
            return Vec::new();
        }
        vec![MealHuman::Noop, MealHuman::Answer(Pie::Apple), MealHuman::Answer(Pie::Blueberry)]
    }
    fn robot_actions(&self, s: &MealState) -> Vec<MealRobot> {
        if self.is_terminal(s) {
            return Vec::new();
        }
        vec![MealRobot::Noop, MealRobot::Create(Pie::Apple), MealRobot::Create(Pie::Blueberry), MealRobot::Query]
    }
    fn transition(&self, s: &MealState, _: &MealHuman, r: &MealRobot) -> Vec<(MealState, f64)> {
        let meal = match (s.meal, r) {
            (meal, MealRobot::Noop | MealRobot::Query) => meal,
            (Meal::Flour, MealRobot::Create(_)) => Meal::Dough,
            (Meal::Dough, MealRobot::Create(p)) => Meal::Filled(*p),
            (Meal::Filled(_) | Meal::Served, MealRobot::Create(_)) => Meal::Served,
        };
        vec![(MealState { meal, time: s.time + 1 }, 1.0)]
    }
    fn reward(&self, s: &MealState, _: &MealHuman, r: &MealRobot, theta: &Pie) -> f64 {
        let query = if *r == MealRobot::Query { -0.1 } else { 0.0 };
        let served = match (s.meal, r) {
            (Meal::Filled(p), MealRobot::Create(_)) if p == *theta => 2.0,
            (Meal::Filled(_), MealRobot::Create(_)) => -1.0,
            _ => 0.0,
        };
        query + served
    }
    fn is_terminal(&self, s: &MealState) -> bool {
        s.time >= Self::HORIZON
    }
    fn discount(&self) -> f64 {
        0.99
    }
    fn horizon(&self) -> Option<usize> {
        Some(Self::HORIZON)
    }
}
