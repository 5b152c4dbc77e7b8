//! Wormy Apples, the assistance game of Shah et al.'s code for "Benefits of Assistance over
//! Reward Learning" (2020, §4.2): the robot fetches apples for a pie, and when they are
//! wormy it must dispose of the worms the way the human likes, which only she knows.

use std::fmt;

use crate::error::{Result, check_param};
use crate::game::CirlGame;

/// Where the pie is: the code's `WormyApplesState`, in its order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum WormyState {
    /// No apples yet (the start).
    Start,
    /// The robot has apples without worms.
    CleanApples,
    /// The robot has apples with worms, which must go before the pie can be made.
    WormyApples,
    /// The worms went into the compost.
    Composted,
    /// The worms went into the trash.
    Trashed,
    /// The pie is made.
    Pie,
}

/// The robot's move: the code's `AR`, in its order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum WormyRobot {
    /// Do nothing.
    Noop,
    /// Fetch apples: at the start, clean with probability 0.8 and wormy with 0.2.
    GetApple,
    /// Throw wormy apples' worms into the compost.
    TossCompost,
    /// Throw wormy apples' worms into the trash.
    TossTrash,
    /// Make the pie, from clean apples or once the worms are gone.
    MakePie,
    /// Ask her where the worms go (reward −0.1).
    Query,
}

/// Where she wants the worms to go: θ, and her answer to a query.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum Bin {
    /// The compost.
    Compost,
    /// The trash.
    Trash,
}

/// The human's move: the code's `AH` (noop, compost, trash), in its order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum WormyHuman {
    /// Say nothing.
    Noop,
    /// Name a bin. Her answers change neither the state nor the reward: they only inform.
    Answer(Bin),
}

impl fmt::Display for WormyState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            WormyState::Start => "start",
            WormyState::CleanApples => "clean apples",
            WormyState::WormyApples => "wormy apples",
            WormyState::Composted => "worms composted",
            WormyState::Trashed => "worms trashed",
            WormyState::Pie => "pie",
        })
    }
}

impl fmt::Display for WormyRobot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            WormyRobot::Noop => "noop",
            WormyRobot::GetApple => "get apple",
            WormyRobot::TossCompost => "toss compost",
            WormyRobot::TossTrash => "toss trash",
            WormyRobot::MakePie => "make pie",
            WormyRobot::Query => "query",
        })
    }
}

impl fmt::Display for Bin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Bin::Compost => "compost",
            Bin::Trash => "trash",
        })
    }
}

impl fmt::Display for WormyHuman {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WormyHuman::Noop => f.write_str("noop"),
            WormyHuman::Answer(bin) => bin.fmt(f),
        }
    }
}

/// Wormy Apples, as `wormy_apples.py` of Shah et al.'s code (HumanCompatibleAI/assistance-games,
/// commit 7b59ba1) defines it: horizon 4, γ = 0.99 by default, θ ∈ {compost, trash}
/// uniform, from the start.
///
/// - The robot fetches apples (at the start: clean with probability 0.8, wormy with 0.2),
///   then makes the pie (+2), from clean apples at once, from wormy ones only once it has
///   tossed the worms into the compost or the trash. Tossing them where she does not want
///   them costs −2. A query costs −0.1. Every other move changes nothing and pays 0.
/// - The human only talks: her answer, noop or a bin, changes neither the state nor the
///   reward. The code's human ([`human_policy`](Self::human_policy)) names θ's bin when the
///   robot queries, and says noop otherwise; with `two_phase` she answers only at the
///   start, so the robot must ask before it fetches (§4.2's "two phase" variant).
/// - The state is observed.
///
/// The turn structure is the code's. In `core/reduction.py` the human's action of a step
/// is drawn from `get_human_action_distribution(s, aR, θ)` with the robot's action `aR` of
/// *the same step* (the environment names that argument `prev_aR`, but
/// `ExtendedTransitionDistribution` and `_create_matrices` pass the step's own action),
/// and the robot observes `(s', aH)` before its next move. That is cirl's turn: the robot
/// acts, she answers having seen its move, and the robot reads her answer before its next
/// one. So a query is answered within its turn and the state needs no memory of the
/// robot's last move. The code's rewards read `next_state`, but every transition that
/// changes what they pay is deterministic given `(s, a_R)` (the one random transition,
/// fetching, pays 0 either way), so they are functions of `(s, a_R, θ)` here. The code's
/// value is `Σ_{t<4} γ^t r_t` from `t = 0` (`run.py`'s discounted return; `exact_vi` backs
/// up `horizon` times), which is cirl's.
///
/// Against the code's human the robot fetches at once, makes the pie from clean apples,
/// and asks only when the apples are wormy: `0.8·2γ + 0.2·(−0.1γ + 2γ³) = 1.9523196` by
/// hand. With `two_phase` it asks first: `−0.1 + 0.8·2γ² + 0.2·2γ³ = 1.8562796`,
/// against `0.8·2γ + 0.2·(−γ + 2γ²) = 1.77804` for fetching at once and guessing the bin.
/// At γ = 0.9 (the README's lower discount) the order flips and the two-phase robot
/// fetches and guesses (1.584 against 1.4876).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::domains::{WormyApples, WormyRobot};
/// use cirl::human::LiteralHuman;
/// let wormy = WormyApples::default();
/// let game = CompiledGame::new(&wormy)?;
/// let her = LiteralHuman::from_policy(&game, false, |_, s, r, th| wormy.human_policy(s, r, th))?;
/// let sol = ExactSolver::new(HumanModel::given(her)).solve(&game, Run::default())?;
/// let g = 0.99_f64;
/// assert!((sol.expected_value() - (0.8 * 2.0 * g + 0.2 * (-0.1 * g + 2.0 * g.powi(3)))).abs() < 1e-12);
/// let t = game.tables();
/// let first = sol.decide(0, t.initial_state(), t.prior())?.robot_action;
/// assert_eq!(game.robot_action(t.initial_state(), first)?, &WormyRobot::GetApple);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WormyApples {
    two_phase: bool,
    discount: f64,
}

impl Default for WormyApples {
    /// The code's defaults: not two-phase, γ = 0.99.
    fn default() -> Self {
        Self { two_phase: false, discount: 0.99 }
    }
}

impl WormyApples {
    /// The horizon, the code's: four turns, enough to fetch, dispose, and make the pie
    /// after one query.
    pub const HORIZON: usize = 4;

    /// The game with the human who answers only at the start (`two_phase`) or whenever
    /// she is asked, and discount `discount`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) (`"discount"`) unless
    /// `0 < discount ≤ 1` (γ = 0 would make every move after the first worthless, and the
    /// code's README varies it only between 0.9 and 0.99).
    pub fn new(two_phase: bool, discount: f64) -> Result<Self> {
        check_param(discount > 0.0 && discount <= 1.0, "discount", discount, "a discount γ with 0 < γ ≤ 1")?;
        Ok(Self { two_phase, discount })
    }

    /// Whether she answers only at the start.
    pub fn two_phase(&self) -> bool {
        self.two_phase
    }

    /// The code's human, `get_human_action_distribution` of `wormy_apples.py`: the
    /// distribution over [`human_actions`](CirlGame::human_actions)`(s)` (noop, compost,
    /// trash) of her answer when the robot plays `r` in `s`. She names θ's bin for
    /// certain when `r` is a query (with `two_phase`, only if `s` is the start), and says
    /// noop for certain otherwise.
    pub fn human_policy(&self, s: &WormyState, r: &WormyRobot, theta: &Bin) -> Vec<f64> {
        let answers = *r == WormyRobot::Query && !(self.two_phase && *s != WormyState::Start);
        let said = if answers { WormyHuman::Answer(*theta) } else { WormyHuman::Noop };
        self.human_actions(s).iter().map(|h| f64::from(*h == said)).collect()
    }
}

impl CirlGame for WormyApples {
    type State = WormyState;
    type HumanAction = WormyHuman;
    type RobotAction = WormyRobot;
    /// The bin she wants the worms in.
    type Objective = Bin;
    type Reward = f64;

    fn initial_state(&self) -> WormyState {
        WormyState::Start
    }
    fn objectives(&self) -> Vec<Bin> {
        vec![Bin::Compost, Bin::Trash]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, _: &WormyState) -> Vec<WormyHuman> {
        vec![WormyHuman::Noop, WormyHuman::Answer(Bin::Compost), WormyHuman::Answer(Bin::Trash)]
    }
    fn robot_actions(&self, _: &WormyState) -> Vec<WormyRobot> {
        use WormyRobot::*;
        vec![Noop, GetApple, TossCompost, TossTrash, MakePie, Query]
    }
    fn transition(&self, s: &WormyState, _: &WormyHuman, r: &WormyRobot) -> Vec<(WormyState, f64)> {
        use WormyState::*;
        match (s, r) {
            (Start, WormyRobot::GetApple) => vec![(CleanApples, 0.8), (WormyApples, 0.2)],
            (WormyApples, WormyRobot::TossCompost) => vec![(Composted, 1.0)],
            (WormyApples, WormyRobot::TossTrash) => vec![(Trashed, 1.0)],
            (CleanApples | Composted | Trashed, WormyRobot::MakePie) => vec![(Pie, 1.0)],
            (s, _) => vec![(*s, 1.0)],
        }
    }
    fn reward(&self, s: &WormyState, _: &WormyHuman, r: &WormyRobot, theta: &Bin) -> f64 {
        use WormyState::*;
        let outcome = match (s, r) {
            (WormyApples, WormyRobot::TossCompost) if *theta != Bin::Compost => -2.0,
            (WormyApples, WormyRobot::TossTrash) if *theta != Bin::Trash => -2.0,
            (CleanApples | Composted | Trashed, WormyRobot::MakePie) => 2.0,
            _ => 0.0,
        };
        let query = if *r == WormyRobot::Query { -0.1 } else { 0.0 };
        outcome + query
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        Some(Self::HORIZON)
    }
}
