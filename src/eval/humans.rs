//! Simulated humans for closed-loop episodes: who really acts, whatever the robot assumes.

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::game::{HumanActionId, ObjectiveId, RobotActionId, StateId, Tables};
use crate::human::LiteralHuman;
use crate::solver::TreeSolution;

/// The human of a closed-loop episode, who knows the true objective θ. She may follow
/// another model than the robot assumes: that is what a closed loop measures.
///
/// # Example
/// A human who always takes her first action:
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans::SimulatedHuman, seeded};
/// use cirl::game::{ObjectiveId, RobotActionId, StateId, Tables};
/// use cirl::nalgebra::DVector;
///
/// struct Stubborn;
/// impl SimulatedHuman for Stubborn {
///     fn reset(&mut self, _: &Tables, _: ObjectiveId) -> cirl::Result<()> {
///         Ok(())
///     }
///     fn policy(&mut self, t: &Tables, _: usize, s: StateId, _: RobotActionId) -> cirl::Result<DVector<f64>> {
///         let n = t.num_human_actions(s)?;
///         Ok(DVector::from_fn(n, |h, _| if h == 0 { 1.0 } else { 0.0 }))
///     }
/// }
///
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// let ep = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut Stubborn, &vec![0, 2, 1], None, &mut seeded(0))?;
/// assert!(ep.steps.iter().all(|s| s.human_action == CountAction::Wait));
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait SimulatedHuman {
    /// Starts an episode of the game with these tables, for the true objective.
    ///
    /// # Errors
    /// [`Error::WrongGame`] if the human was built for another game; her own errors.
    fn reset(&mut self, tables: &Tables, objective: ObjectiveId) -> Result<()>;

    /// Her policy over `A_H(s)` at turn `t`, after the robot played `robot`: a
    /// distribution with one entry per human action.
    ///
    /// # Errors
    /// Her own errors.
    fn policy(&mut self, tables: &Tables, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>>;

    /// She took `human` and the game moved to `next`. Default: nothing to remember.
    ///
    /// # Errors
    /// Her own errors.
    fn observe(
        &mut self,
        _tables: &Tables,
        _t: usize,
        _s: StateId,
        _robot: RobotActionId,
        _human: HumanActionId,
        _next: StateId,
    ) -> Result<()> {
        Ok(())
    }
}

/// The literal human: `π_lit(a_H | t, s, a_R; θ)` from her table (which must belong to the
/// game).
#[derive(Debug, Clone)]
pub struct Literal {
    table: LiteralHuman,
    objective: ObjectiveId,
}

impl Literal {
    /// The literal human with this table.
    pub fn new(table: LiteralHuman) -> Self {
        Self { table, objective: ObjectiveId::new(0) }
    }
}

impl SimulatedHuman for Literal {
    fn reset(&mut self, tables: &Tables, objective: ObjectiveId) -> Result<()> {
        check_table(tables, &self.table)?;
        tables.check_objective(objective)?;
        self.objective = objective;
        Ok(())
    }

    fn policy(&mut self, _: &Tables, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>> {
        Ok(self.table.policy(t, s, robot)?.column(self.objective.index()).into_owned())
    }
}

fn check_table(tables: &Tables, table: &LiteralHuman) -> Result<()> {
    if table.fingerprint() != tables.fingerprint() {
        return Err(Error::WrongGame {
            what: "the literal human's table",
            expected: tables.fingerprint(),
            found: table.fingerprint(),
        });
    }
    Ok(())
}

/// The human who acts uniformly at random.
#[derive(Debug, Clone, Copy, Default)]
pub struct Uniform;

impl SimulatedHuman for Uniform {
    fn reset(&mut self, tables: &Tables, objective: ObjectiveId) -> Result<()> {
        tables.check_objective(objective).map(|_| ())
    }

    fn policy(&mut self, tables: &Tables, _: usize, s: StateId, _: RobotActionId) -> Result<DVector<f64>> {
        let n = tables.num_human_actions(s)?;
        Ok(DVector::from_element(n, 1.0 / n as f64))
    }
}

/// The pedagogic human of an exact equilibrium ([`TreeSolution`]): she tracks the belief
/// that solution's robot would hold and plays her equilibrium policy at that node, as
/// long as the robot takes the node's action. Once the robot leaves the equilibrium path
/// she can no longer tell what it believes, and acts literally from then on.
#[derive(Debug, Clone)]
pub struct Equilibrium<'a> {
    solution: &'a TreeSolution,
    fallback: Literal,
    objective: ObjectiveId,
    /// The belief she ascribes to the robot (`None`: lost track).
    belief: Option<crate::belief::Belief>,
    /// Her node at the current turn, while she can follow the robot.
    node: Option<&'a crate::solver::Node>,
}

impl<'a> Equilibrium<'a> {
    /// The human of `solution`'s equilibrium, with the literal table as her fallback.
    pub fn new(solution: &'a TreeSolution, fallback: LiteralHuman) -> Self {
        Self { solution, fallback: Literal::new(fallback), objective: ObjectiveId::new(0), belief: None, node: None }
    }
}

impl SimulatedHuman for Equilibrium<'_> {
    fn reset(&mut self, tables: &Tables, objective: ObjectiveId) -> Result<()> {
        use crate::robot::Policy;
        tables.check_same_game("the human's equilibrium", self.solution.tables())?;
        self.fallback.reset(tables, objective)?;
        self.objective = objective;
        self.belief = Some(self.solution.tables().prior().clone());
        self.node = None;
        Ok(())
    }

    fn policy(&mut self, tables: &Tables, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>> {
        self.node = self
            .belief
            .as_ref()
            .and_then(|b| self.solution.lookup(t, s, b))
            .and_then(|id| self.solution.node(id).ok())
            .filter(|n| n.robot_action == robot && n.state == s);
        match self.node {
            Some(node) => Ok(node.human_policy.column(self.objective.index()).into_owned()),
            None => self.fallback.policy(tables, t, s, robot),
        }
    }

    fn observe(
        &mut self,
        _: &Tables,
        _: usize,
        _: StateId,
        _: RobotActionId,
        human: HumanActionId,
        _: StateId,
    ) -> Result<()> {
        // She follows the belief the solution's robot would have, or loses track for good.
        self.belief = match (self.node, self.belief.as_ref()) {
            (Some(node), Some(b)) => Some(crate::robot::online::observe(b, &node.human_policy, human)?),
            _ => None,
        };
        Ok(())
    }
}
