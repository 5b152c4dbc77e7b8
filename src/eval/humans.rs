//! Simulated humans for closed-loop episodes: who really acts, whatever the robot assumes.

use nalgebra::DVector;

use crate::error::{Result, unsupported};
use std::sync::Arc;

use crate::game::{CirlGame, HumanActionId, ObjectiveId, RobotActionId, StateId, Tables, TypedModel};
use crate::human::{ChoiceRule, LiteralHuman};
use crate::solver::TreeSolution;

/// The human of a closed-loop episode, who knows the true objective θ. She may follow
/// another model than the robot assumes: that is what a closed loop measures.
///
/// # Example
/// A human who always takes her first action:
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans::SimulatedHuman, seeded};
/// use cirl::game::{CirlGame, ObjectiveId, RobotActionId, StateId, TypedModel};
/// use cirl::nalgebra::DVector;
/// struct Stubborn;
/// impl<G: CirlGame> SimulatedHuman<G> for Stubborn {
///     fn reset(&mut self, _: &dyn TypedModel<G>, _: ObjectiveId) -> cirl::Result<()> {
///         Ok(())
///     }
///     fn policy(&mut self, g: &dyn TypedModel<G>, _: usize, s: StateId, _: RobotActionId) -> cirl::Result<DVector<f64>> {
///         let n = g.human_actions(s)?.len();
///         Ok(DVector::from_fn(n, |h, _| if h == 0 { 1.0 } else { 0.0 }))
///     }
/// }
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// let ep = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut Stubborn, &vec![0, 2, 1], None, &mut seeded(0))?;
/// assert!(ep.steps.iter().all(|s| s.human_action == CountAction::Wait));
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait SimulatedHuman<G: CirlGame> {
    /// Starts an episode on `game`, for the true objective.
    ///
    /// # Errors
    /// [`Error::WrongGame`](crate::Error::WrongGame) if the human was built for another game;
    /// her own errors.
    fn reset(&mut self, game: &dyn TypedModel<G>, objective: ObjectiveId) -> Result<()>;

    /// Her policy over `A_H(s)` at turn `t`, after the robot played `robot`: a
    /// distribution with one entry per human action (`s` is expanded).
    ///
    /// # Errors
    /// Her own errors.
    fn policy(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>>;

    /// [`policy`](Self::policy) written into `out` (replacing what it held), so that a
    /// caller that plays many turns reuses one buffer. The crate's humans write it without
    /// allocating; the default copies `policy`'s vector.
    ///
    /// # Errors
    /// As [`policy`](Self::policy).
    fn policy_into(
        &mut self,
        game: &dyn TypedModel<G>,
        t: usize,
        s: StateId,
        robot: RobotActionId,
        out: &mut Vec<f64>,
    ) -> Result<()> {
        let pi = self.policy(game, t, s, robot)?;
        out.clear();
        out.extend(pi.iter());
        Ok(())
    }

    /// She took `human` and the game moved to `next`. Default: nothing to remember.
    ///
    /// # Errors
    /// Her own errors.
    fn observe(
        &mut self,
        _game: &dyn TypedModel<G>,
        _t: usize,
        _s: StateId,
        _robot: RobotActionId,
        _human: HumanActionId,
        _next: StateId,
    ) -> Result<()> {
        Ok(())
    }
}

/// [`SimulatedHuman::policy`] of a human that writes it with
/// [`policy_into`](SimulatedHuman::policy_into).
fn policy_vector<G: CirlGame>(
    human: &mut impl SimulatedHuman<G>,
    game: &dyn TypedModel<G>,
    t: usize,
    s: StateId,
    robot: RobotActionId,
) -> Result<DVector<f64>> {
    let mut out = Vec::new();
    human.policy_into(game, t, s, robot, &mut out)?;
    Ok(DVector::from_vec(out))
}

/// A boxed human is a human, so that a list of humans of different kinds can be played.
impl<G: CirlGame, H: SimulatedHuman<G> + ?Sized> SimulatedHuman<G> for Box<H> {
    forward! {
        fn reset(&mut self, game: &dyn TypedModel<G>, objective: ObjectiveId) -> Result<()>;
        fn policy(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId)
            -> Result<DVector<f64>>;
        fn policy_into(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId,
            out: &mut Vec<f64>) -> Result<()>;
        fn observe(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId,
            human: HumanActionId, next: StateId) -> Result<()>;
    }
}

/// The compiled tables of `game`, for a human that reads them.
fn tables_of<'a, G: CirlGame>(game: &'a dyn TypedModel<G>, what: &'static str) -> Result<&'a Tables> {
    let reason = "it reads the compiled tables; compile the game, or use humans::Literal::rule or humans::FromFn";
    crate::game::require_tables(game, what, reason)
}

/// The literal human: `π_lit(a_H | t, s, a_R; θ)`, the choice rule applied to the literal
/// `Q_lit` of her table. Built from a table of the game ([`new`](Self::new)), or from the
/// rule alone ([`rule`](Self::rule)): then the table is computed at the first policy of an
/// episode on a compiled game, and on a model that cannot list the whole game (a
/// [`GenerativeGame`](crate::game::GenerativeGame)) from the subgame below each state
/// ([`Model::subgame`](crate::game::Model::subgame)), with the same numbers.
#[derive(Debug, Clone)]
pub struct Literal {
    source: Source,
    objective: ObjectiveId,
}

#[derive(Debug, Clone)]
enum Source {
    /// Shared, so that many copies of her (a vectorised environment's) read one table.
    Table(Arc<LiteralHuman>),
    Rule(Arc<dyn ChoiceRule>, Option<Box<LiteralHuman>>),
}

impl Literal {
    /// The literal human with this table, owned or shared (an `Arc`, so that many copies
    /// of her read one table).
    pub fn new(table: impl Into<Arc<LiteralHuman>>) -> Self {
        Self { source: Source::Table(table.into()), objective: ObjectiveId::new(0) }
    }

    /// The literal human of a choice rule, on any game.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::eval::{closed_loop, humans, seeded};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = ExactSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default())?;
    /// let mut human = humans::Literal::rule(Boltzmann::new(5.0)?);
    /// let ep = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut human, &vec![2, 1, 1], None, &mut seeded(0))?;
    /// assert_eq!(ep.steps.len(), 2);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn rule(rule: impl ChoiceRule + 'static) -> Self {
        Self::shared_rule(Arc::new(rule))
    }

    /// [`rule`](Self::rule) with a shared rule.
    pub fn shared_rule(rule: Arc<dyn ChoiceRule>) -> Self {
        Self { source: Source::Rule(rule, None), objective: ObjectiveId::new(0) }
    }
}

impl<G: CirlGame> SimulatedHuman<G> for Literal {
    fn reset(&mut self, game: &dyn TypedModel<G>, objective: ObjectiveId) -> Result<()> {
        if let Source::Table(table) = &self.source {
            check_table(tables_of(game, "the literal human's table")?, table)?;
        }
        game.objective(objective)?;
        self.objective = objective;
        Ok(())
    }

    fn policy(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>> {
        policy_vector(self, game, t, s, robot)
    }

    fn policy_into(
        &mut self,
        game: &dyn TypedModel<G>,
        t: usize,
        s: StateId,
        robot: RobotActionId,
        out: &mut Vec<f64>,
    ) -> Result<()> {
        let theta = self.objective.index();
        let (table, t, s) = match (&mut self.source, game.tables()) {
            (Source::Table(table), _) => (&**table, t, s),
            // The table of the rule, computed once per game.
            (Source::Rule(rule, kept), Some(tables)) => {
                let table = match kept.take() {
                    Some(k) if k.fingerprint() == tables.fingerprint() => kept.insert(k),
                    _ => kept.insert(Box::new(LiteralHuman::new(tables, rule.as_ref())?)),
                };
                (&**table, t, s)
            }
            // A model without tables: the table of the subgame below `s`, at its turn 0.
            (Source::Rule(rule, kept), None) => {
                let reason = "her policy needs the game below the state, and the model gives no subgame";
                let sub = game.subgame(s, t)?.ok_or_else(|| unsupported("the literal human on this model", reason))?;
                (&**kept.insert(Box::new(LiteralHuman::new(&sub, rule.as_ref())?)), 0, sub.initial_state())
            }
        };
        out.clear();
        out.extend_from_slice(table.policy(t, s, robot)?.column(theta).as_slice());
        Ok(())
    }
}

fn check_table(tables: &Tables, table: &LiteralHuman) -> Result<()> {
    crate::error::check_fingerprint("the literal human's table", tables.fingerprint(), table.fingerprint())
}

/// The human who acts uniformly at random.
#[derive(Debug, Clone, Copy, Default)]
pub struct Uniform;

impl<G: CirlGame> SimulatedHuman<G> for Uniform {
    fn reset(&mut self, game: &dyn TypedModel<G>, objective: ObjectiveId) -> Result<()> {
        game.objective(objective).map(|_| ())
    }

    /// `1 / |A_H(s)|` for each human action.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`](crate::Error::IdOutOfRange) for a state or robot action out of
    /// range, or a turn at or past the horizon.
    fn policy(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>> {
        policy_vector(self, game, t, s, robot)
    }

    fn policy_into(
        &mut self,
        game: &dyn TypedModel<G>,
        t: usize,
        s: StateId,
        robot: RobotActionId,
        out: &mut Vec<f64>,
    ) -> Result<()> {
        if let Some(h) = game.horizon() {
            crate::error::check_id("turn", t, h)?;
        }
        game.robot_action(s, robot)?;
        let n = game.human_actions(s)?.len();
        out.clear();
        out.resize(n, 1.0 / n as f64);
        Ok(())
    }
}

/// The pedagogic human of an exact equilibrium ([`TreeSolution`]): she tracks the belief
/// that solution's robot would hold and plays her equilibrium policy at that node, as
/// long as the robot takes the node's action. Once the robot leaves the equilibrium path
/// she can no longer tell what it believes, and acts literally from then on.
#[derive(Debug, Clone)]
pub struct Equilibrium<'a> {
    solution: Solution<'a>,
    fallback: Literal,
    objective: ObjectiveId,
    /// The belief she ascribes to the robot, unless she has `lost` track.
    belief: crate::belief::Belief,
    lost: bool,
    /// Her node at the current turn, while she can follow the robot.
    node: Option<crate::game::NodeId>,
    /// Buffers reused from turn to turn: the memo key of a lookup, and the next belief.
    key: Vec<i64>,
    next: DVector<f64>,
}

/// The solution an [`Equilibrium`] human plays: borrowed, or shared by what holds her.
#[derive(Debug, Clone)]
enum Solution<'a> {
    Borrowed(&'a TreeSolution),
    Shared(Arc<TreeSolution>),
}

impl std::ops::Deref for Solution<'_> {
    type Target = TreeSolution;
    fn deref(&self) -> &TreeSolution {
        match self {
            Solution::Borrowed(s) => s,
            Solution::Shared(s) => s,
        }
    }
}

impl<'a> Equilibrium<'a> {
    /// The human of `solution`'s equilibrium, with the literal table as her fallback.
    /// The table is owned or shared, as in [`Literal::new`].
    pub fn new(solution: &'a TreeSolution, fallback: impl Into<Arc<LiteralHuman>>) -> Self {
        Self::of(Solution::Borrowed(solution), fallback.into())
    }

    fn of(solution: Solution<'a>, fallback: Arc<LiteralHuman>) -> Self {
        use crate::robot::Policy;
        let (belief, key, next) = (solution.tables().prior().clone(), Vec::new(), DVector::zeros(0));
        let fallback = Literal::new(fallback);
        Self { solution, fallback, objective: ObjectiveId::new(0), belief, lost: true, node: None, key, next }
    }
}

impl Equilibrium<'static> {
    /// [`new`](Self::new) with the solution shared, for a human that must own what she
    /// plays (an environment's, or one sent to another thread).
    pub fn shared(solution: Arc<TreeSolution>, fallback: impl Into<Arc<LiteralHuman>>) -> Self {
        Self::of(Solution::Shared(solution), fallback.into())
    }
}

impl<G: CirlGame> SimulatedHuman<G> for Equilibrium<'_> {
    fn reset(&mut self, game: &dyn TypedModel<G>, objective: ObjectiveId) -> Result<()> {
        use crate::robot::Policy;
        let tables = tables_of(game, "the pedagogic human of an equilibrium")?;
        tables.check_same_game("the human's equilibrium", self.solution.tables())?;
        self.fallback.reset(game, objective)?;
        self.objective = objective;
        // In place: a reset in an environment's step allocates nothing.
        self.belief.assign(self.solution.tables().prior());
        self.lost = false;
        self.node = None;
        Ok(())
    }

    fn policy(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>> {
        policy_vector(self, game, t, s, robot)
    }

    fn policy_into(
        &mut self,
        game: &dyn TypedModel<G>,
        t: usize,
        s: StateId,
        robot: RobotActionId,
        out: &mut Vec<f64>,
    ) -> Result<()> {
        // A point the solution does not cover (past its horizon, say) is the fallback's,
        // which checks the ids.
        let solution = &*self.solution;
        let key = &mut self.key;
        let node = (!self.lost)
            .then_some(&self.belief)
            .and_then(|b| solution.lookup_with(t, s, b, key))
            .and_then(|id| Some((id, solution.node(id).ok()?)))
            .filter(|(_, n)| n.robot_action == robot && n.state == s);
        self.node = node.map(|(id, _)| id);
        match node {
            Some((_, node)) => {
                out.clear();
                out.extend_from_slice(node.human_policy.column(self.objective.index()).as_slice());
                Ok(())
            }
            None => self.fallback.policy_into(game, t, s, robot, out),
        }
    }

    fn observe(
        &mut self,
        game: &dyn TypedModel<G>,
        _: usize,
        s: StateId,
        _: RobotActionId,
        human: HumanActionId,
        next: StateId,
    ) -> Result<()> {
        game.human_action(s, human)?;
        game.state(next)?;
        // She follows the belief the solution's robot would have, or loses track for good.
        // The node of this turn's policy; a turn she was not asked for (a belief view skips
        // an objective it rules out) loses track, as leaving the path does.
        let node = self.node.take().and_then(|id| self.solution.node(id).ok());
        match node {
            Some(node) if !self.lost => {
                crate::robot::online::observe_into(&self.belief, &node.human_policy, human, &mut self.next)?;
                self.belief.swap_trusted(&mut self.next);
            }
            _ => self.lost = true,
        }
        Ok(())
    }
}

/// A simulated human given as a closure of the user's types:
/// `(turn, state, robot action, true objective, A_H(state))` → her distribution over
/// `A_H(state)`, in that order. It runs on any model with typed views, compiled or not.
///
/// # Example
/// A human who adds an ingredient of her recipe that is still missing, else waits, on a
/// game of 21^8 ≈ 3.8·10^10 states read only as far as the episode and the searches go:
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans, seeded};
/// use cirl::game::GenerativeGame;
/// use cirl::solver::{Budget, Pomcp, PomcpRobot, Rollout};
/// let recipes = vec![vec![1, 0, 1, 0, 0, 0, 0, 1], vec![0, 1, 0, 0, 1, 0, 1, 0]];
/// let big = CountChefWorld::new(8, 20, recipes, 3)?;
/// let mut game = GenerativeGame::new(&big)?;
/// let planner = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
///     .with_rollout(Rollout::Uniform)
///     .with_literal_prior(0.0)?
///     .with_budget(Budget::Simulations(2000))?;
/// let mut human = humans::FromFn::new(|_t: usize, s: &CountState, _r: &CountAction, theta: &Vec<u8>, actions: &[CountAction]| {
///     let CountState::Counts(n) = s else { return vec![1.0 / actions.len() as f64; actions.len()] };
///     let wanted = (0..n.len()).find(|&i| n[i] < theta[i]);
///     let pick = actions.iter().position(|a| match (a, wanted) {
///         (CountAction::Add(i), Some(w)) => *i == w,
///         (CountAction::Wait, None) => true,
///         _ => false,
///     });
///     let mut p = vec![0.0; actions.len()];
///     p[pick.unwrap_or(0)] = 1.0;
///     p
/// });
/// let recipe = vec![1, 0, 1, 0, 0, 0, 0, 1];
/// let ep = closed_loop(&mut game, &mut PomcpRobot::new(planner, 0), &mut human, &recipe, None, &mut seeded(2))?;
/// assert_eq!(ep.steps.len(), 3);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct FromFn<F> {
    f: F,
    objective: ObjectiveId,
}

impl<F> FromFn<F> {
    /// The human whose policy is `f`.
    pub fn new(f: F) -> Self {
        Self { f, objective: ObjectiveId::new(0) }
    }
}

impl<G, F> SimulatedHuman<G> for FromFn<F>
where
    G: CirlGame,
    F: FnMut(usize, &G::State, &G::RobotAction, &G::Objective, &[G::HumanAction]) -> Vec<f64>,
{
    fn reset(&mut self, game: &dyn TypedModel<G>, objective: ObjectiveId) -> Result<()> {
        game.objective(objective)?;
        self.objective = objective;
        Ok(())
    }

    fn policy(&mut self, game: &dyn TypedModel<G>, t: usize, s: StateId, robot: RobotActionId) -> Result<DVector<f64>> {
        let (state, theta) = (game.state(s)?, game.objective(self.objective)?);
        Ok(DVector::from_vec((self.f)(t, state, game.robot_action(s, robot)?, theta, game.human_actions(s)?)))
    }
}
