//! Online robots: agents that choose `a_R` turn by turn from what they have observed.

use nalgebra::{DMatrix, DVector};

use super::{Decision, Policy};
use crate::belief::{self, Belief};
use crate::error::{Error, Result, check_len};
use crate::game::{HumanActionId, Model, RobotActionId, StateId};

/// A robot that acts online: at `(t, s)` it chooses `a_R` from what it has observed, and
/// then observes the human's action and the next state. [`crate::eval::closed_loop`] plays
/// an episode with one.
///
/// # Example
/// A robot of your own: this one always waits and never learns.
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans};
/// use cirl::game::{HumanActionId, Model, RobotActionId, StateId};
/// use cirl::robot::Robot;
///
/// struct Idle(Belief);
/// impl Robot for Idle {
///     fn reset(&mut self, game: &dyn Model) -> cirl::Result<()> {
///         self.0 = game.prior().clone();
///         Ok(())
///     }
///     fn act(&mut self, _: &mut dyn Model, _: usize, _: StateId) -> cirl::Result<RobotActionId> {
///         Ok(RobotActionId::new(0)) // wait
///     }
///     fn observe(&mut self, _: &dyn Model, _: usize, _: StateId, _: HumanActionId, _: StateId) -> cirl::Result<()> {
///         Ok(())
///     }
///     fn belief(&self) -> &Belief {
///         &self.0
///     }
/// }
///
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let mut human = humans::Literal::rule(Rational);
/// let mut rng = cirl::eval::seeded(0);
/// let ep = closed_loop(&game, &mut Idle(Belief::uniform(4)?), &mut human, &vec![0, 2, 1], None, &mut rng)?;
/// assert!(ep.steps.iter().all(|s| s.robot_action == CountAction::Wait));
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Robot {
    /// Starts an episode on `game` (the robot's belief becomes its prior).
    ///
    /// # Errors
    /// [`Error::WrongGame`] if the robot belongs to another game; the robot's own errors.
    fn reset(&mut self, game: &dyn Model) -> Result<()>;

    /// The robot's action at turn `t` in state `s` of `game`, which it may read further
    /// (a search expands the states it reaches).
    ///
    /// # Errors
    /// The robot's own errors (for example a state its solution does not cover).
    fn act(&mut self, game: &mut dyn Model, t: usize, s: StateId) -> Result<RobotActionId>;

    /// The human answered `human_action`, and the game moved to `next_state`.
    ///
    /// # Errors
    /// The robot's own errors. The crate's robots return [`Error::IdOutOfRange`] for a
    /// human action or a next state out of range.
    fn observe(
        &mut self,
        game: &dyn Model,
        t: usize,
        s: StateId,
        human_action: HumanActionId,
        next_state: StateId,
    ) -> Result<()>;

    /// The robot's current belief over objectives.
    fn belief(&self) -> &Belief;
}

/// The robot that acts through any [`Policy`] and keeps its belief with eq. 2: at each
/// turn it asks the policy for the decision at its belief, plays `a_R*`, and updates its
/// belief with the human policy the decision assumes as the likelihood (off-path actions
/// leave it unchanged).
///
/// It reads a belief-tree, grid or plan solution alike; a reference to a solution is a
/// policy too, so `BeliefRobot::new(&solution)` borrows it.
#[derive(Debug, Clone)]
pub struct BeliefRobot<P: Policy> {
    policy: P,
    belief: Belief,
    last: Option<Decision>,
}

impl<P: Policy> BeliefRobot<P> {
    /// A robot at the policy's prior.
    pub fn new(policy: P) -> Self {
        let belief = policy.prior().clone();
        Self { policy, belief, last: None }
    }

    /// The policy it acts through.
    pub fn policy(&self) -> &P {
        &self.policy
    }

    /// The decision of its last action, if it has acted in this episode.
    pub fn last_decision(&self) -> Option<&Decision> {
        self.last.as_ref()
    }
}

impl<P: Policy> Robot for BeliefRobot<P> {
    fn reset(&mut self, game: &dyn Model) -> Result<()> {
        compiled(game, "a robot acting through a policy")?
            .check_same_game("the robot's policy", self.policy.tables())?;
        self.belief = self.policy.prior().clone();
        self.last = None;
        Ok(())
    }

    fn act(&mut self, game: &mut dyn Model, t: usize, s: StateId) -> Result<RobotActionId> {
        compiled(game, "a robot acting through a policy")?
            .check_same_game("the robot's policy", self.policy.tables())?;
        let d = self.policy.decide(t, s, &self.belief)?;
        self.belief = d.belief.clone();
        let a = d.robot_action;
        self.last = Some(d);
        Ok(a)
    }

    fn observe(&mut self, game: &dyn Model, _: usize, _: StateId, h: HumanActionId, next: StateId) -> Result<()> {
        self.belief = observe_answer(game, &self.belief, self.last.as_ref().map(|d| &d.human_policy), h, next)?;
        Ok(())
    }

    fn belief(&self) -> &Belief {
        &self.belief
    }
}

/// Eq. 2 with the off-path rule on row `h` of a policy table.
///
/// # Errors
/// [`Error::LengthMismatch`] and [`Error::IdOutOfRange`] for a table of another shape;
/// [`Error::InvalidProbability`] for a negative or non-finite likelihood;
/// [`Error::NonFiniteValue`] if the posterior overflows.
/// An online planner: from one `(turn, state, belief)` of a model, the robot's action and
/// the human's policy the planner predicts under it, the likelihood of eq. 2.
/// [`Pomcp`](crate::solver::Pomcp) is one; [`PlanningRobot`] acts through any.
///
/// # Example
/// A planner of your own, on any model: always the first action, and a uniform human.
/// ```
/// use cirl::prelude::*;
/// use cirl::belief::Belief;
/// use cirl::eval::{closed_loop, humans, seeded};
/// use cirl::game::{Model, RobotActionId, StateId};
/// use cirl::nalgebra::DMatrix;
/// use cirl::robot::{Planned, Planner, PlanningRobot};
/// struct First;
/// impl Planner for First {
///     fn plan(&self, game: &mut dyn Model, _: usize, s: StateId, _: &Belief, _: u64, _: Run<'_>) -> cirl::Result<Planned> {
///         let (_, nh) = game.expand(s)?;
///         let uniform = DMatrix::from_element(nh, game.num_objectives(), 1.0 / nh as f64);
///         Ok(Planned::new(RobotActionId::new(0), uniform, 0.0))
///     }
/// }
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let ep = closed_loop(&game, &mut PlanningRobot::new(First, 0), &mut humans::Uniform, &vec![2, 1, 1], None, &mut seeded(1))?;
/// assert_eq!(ep.steps.len(), 2);
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Planner {
    /// The plan at turn `turn`, state `state` and belief `belief` of `game`, within `run`.
    /// A planner that draws at random takes its draws from `seed`.
    ///
    /// # Errors
    /// The planner's own errors, and the model's.
    fn plan(
        &self,
        game: &mut dyn Model,
        turn: usize,
        state: StateId,
        belief: &Belief,
        seed: u64,
        run: crate::solver::Run<'_>,
    ) -> Result<Planned>;
}

/// What a [`Planner`] answers at one point.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Planned {
    /// `a_R`.
    pub robot_action: RobotActionId,
    /// The human's policy the planner predicts under `a_R`, an `|A_H| × |Θ|` table: row
    /// `a_H` is the likelihood of the robot's belief update.
    pub human_policy: DMatrix<f64>,
    /// The planner's estimate of the expected return from the point.
    pub value: f64,
}

impl Planned {
    /// A plan.
    pub fn new(robot_action: RobotActionId, human_policy: DMatrix<f64>, value: f64) -> Self {
        Self { robot_action, human_policy, value }
    }
}

/// A robot that replans with a [`Planner`] every turn: at turn `t` it plans from its
/// belief with seed `seed + t`, takes the plan's action, and updates its belief by eq. 2 on
/// the plan's human policy. On POMCP it is [`PomcpRobot`](crate::solver::PomcpRobot)
/// without tree reuse, bit for bit.
#[derive(Debug, Clone)]
pub struct PlanningRobot<P> {
    planner: P,
    seed: u64,
    belief: Belief,
    last: Option<Planned>,
}

impl<P: Planner> PlanningRobot<P> {
    /// The robot of `planner`, seeded `seed`.
    pub fn new(planner: P, seed: u64) -> Self {
        Self { planner, seed, belief: Belief::trusted(DVector::zeros(0)), last: None }
    }

    /// The last plan, if the robot has acted.
    pub fn last_plan(&self) -> Option<&Planned> {
        self.last.as_ref()
    }
}

impl<P: Planner> Robot for PlanningRobot<P> {
    fn reset(&mut self, game: &dyn Model) -> Result<()> {
        self.belief = game.prior().clone();
        self.last = None;
        Ok(())
    }

    fn act(&mut self, game: &mut dyn Model, t: usize, s: StateId) -> Result<RobotActionId> {
        let seed = self.seed.wrapping_add(t as u64);
        let plan = self.planner.plan(game, t, s, &self.belief, seed, crate::solver::Run::default())?;
        let action = plan.robot_action;
        self.last = Some(plan);
        Ok(action)
    }

    fn observe(&mut self, game: &dyn Model, _: usize, _: StateId, h: HumanActionId, next: StateId) -> Result<()> {
        self.belief = observe_answer(game, &self.belief, self.last.as_ref().map(|p| &p.human_policy), h, next)?;
        Ok(())
    }

    fn belief(&self) -> &Belief {
        &self.belief
    }
}

/// The compiled tables of `game`, for a robot whose policy was computed on them.
fn compiled<'a>(game: &'a dyn Model, what: &'static str) -> Result<&'a crate::game::Tables> {
    crate::game::require_tables(game, what, "its policy was computed on compiled tables; play it on the CompiledGame")
}

/// The belief after the human's answer `h` to the robot's last action, whose assumed
/// human policy is `last` (`None` before the robot has acted), in `next` of `game`.
pub(crate) fn observe_answer(
    game: &dyn Model,
    b: &Belief,
    last: Option<&DMatrix<f64>>,
    h: HumanActionId,
    next: StateId,
) -> Result<Belief> {
    game.is_terminal(next)?; // a state of the game
    let reason = "the robot observes the human's answer to its own action".to_string();
    let Some(policy) = last else { return Err(Error::Unsupported { what: "observing before acting", reason }) };
    observe(b, policy, h)
}

pub(crate) fn observe(b: &Belief, policy: &DMatrix<f64>, h: HumanActionId) -> Result<Belief> {
    check_len("human policy columns", b.len(), policy.ncols())?;
    crate::error::check_id("human action", h.index(), policy.nrows())?;
    // The likelihoods of `h`, each a probability: then the posterior is a distribution
    // (or the belief is kept, off path). A policy from a deserialized solution or a
    // user's robot may break that, and a `Belief` must not.
    let row: Vec<f64> = policy.row(h.index()).iter().copied().collect();
    crate::prob::check_probabilities("likelihood of the human's action", None, &row)?;
    let mut post = DVector::zeros(b.len());
    belief::transition_into(b.as_slice(), |k| row[k], post.as_mut_slice());
    crate::prob::check_finite("posterior belief", post.as_slice())?;
    Ok(Belief::trusted(post))
}
