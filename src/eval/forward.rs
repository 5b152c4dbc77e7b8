//! Exact forward evaluation by branch enumeration: with the human the policy assumes, with
//! another human, and with the human who best-responds to the deployed robot.

use nalgebra::DVector;

use super::humans::SimulatedHuman;
use crate::belief::Belief;
use crate::error::{Error, Result, check_len};
use crate::game::{CirlGame, CompiledGame, HumanActionId, ObjectiveId, RobotActionId, StateId, Tables};
use crate::human::ChoiceRule;
use crate::human::rules::{self, ChoiceContext};
use crate::limits::Limits;
use crate::robot::{Decision, Policy, Robot};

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
/// let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(2.5)?)).solve(&game, Run::default())?;
/// let ev = evaluate(&game, &sol)?;
/// assert!((ev.expected - sol.expected_value()).abs() < 1e-9);
/// // A solution of another game is an error, not a number.
/// let other = CompiledGame::new(&ChefWorld::paper())?;
/// assert!(matches!(evaluate(&other, &sol), Err(Error::WrongGame { .. })));
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn evaluate<G: CirlGame, P: Policy + ?Sized>(game: &CompiledGame<G>, policy: &P) -> Result<Evaluation> {
    let (robot, horizon) = deploy(game, policy)?;
    forward(policy.tables(), game.limits(), horizon, policy.prior(), &robot, &Assumed)
}

/// The exact expected return of a deployed robot policy against a human who really acts
/// otherwise: the misspecification evaluation.
///
/// The robot is the policy as deployed: at each turn it decides at its own belief, and
/// updates that belief with eq. 2 using the human policy *it assumes* (its decision's
/// likelihood, off-path actions leaving it unchanged). The human is `human`, reset to each
/// true objective θ in turn: at each turn her [`SimulatedHuman::policy`] after the robot's
/// action gives the branches, and she observes what happened. Every human action she takes
/// with positive probability and every next state is enumerated, as in [`evaluate`]; a
/// clone of her follows each branch, so a human with memory (such as
/// [`humans::Equilibrium`](super::humans::Equilibrium), who tracks the belief her own
/// solution's robot would hold) is evaluated exactly.
///
/// With the human the policy assumes (for a belief-tree solution,
/// [`humans::Equilibrium`](super::humans::Equilibrium) of that solution, or
/// [`humans::Literal`](super::humans::Literal) of its literal table), this is
/// [`evaluate`].
///
/// # Errors
/// As [`evaluate`]; the human's errors ([`Error::WrongGame`] for a human of another game),
/// and the distribution errors of a human policy with the wrong length or entries.
///
/// # Example
/// The pragmatic robot of Table 1 against the literal human it does not assume, and the
/// literal robot against the pedagogic human:
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{evaluate_against, humans};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let lit_table = LiteralHuman::new(game.tables(), &beta)?;
/// let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
/// let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
/// let literal_human = humans::Literal::new(lit_table.clone());
/// let pedagogic_human = humans::Equilibrium::new(&cirl, lit_table);
/// // The assumed pairings are the solvers' own values.
/// let own = evaluate_against(&game, &cirl, &pedagogic_human)?.expected;
/// assert!((own - cirl.expected_value()).abs() < 1e-12);
/// assert!((evaluate_against(&game, &irl, &literal_human)?.expected - irl.expected_value()).abs() < 1e-12);
/// // Misspecified: the pragmatic robot reads the literal human's actions as signals.
/// let wrong = evaluate_against(&game, &cirl, &literal_human)?.expected;
/// assert!(wrong < own);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn evaluate_against<G, P, H>(game: &CompiledGame<G>, policy: &P, human: &H) -> Result<Evaluation>
where
    G: CirlGame,
    P: Policy + ?Sized,
    H: SimulatedHuman<G> + Clone,
{
    let (robot, horizon) = deploy(game, policy)?;
    forward(policy.tables(), game.limits(), horizon, policy.prior(), &robot, &Actual(human.clone(), game))
}

/// The exact expected return of an online robot against a human, by forward
/// enumeration: the value of the robot's policy as it is deployed.
///
/// At every history the robot (a clone of `robot`, reset at the start of each θ's
/// enumeration) gives its distribution over its actions with [`Robot::distribution`]
/// (the point mass on [`Robot::act`] unless the robot is stochastic); every robot action
/// it gives positive probability, every human action the human takes with positive
/// probability and every next state is a branch, and a clone of the robot and of the
/// human follows each, after [`Robot::observe`] and [`SimulatedHuman::observe`]. A robot
/// whose actions depend only on what it observed (such as
/// [`PomcpRobot`](crate::solver::PomcpRobot), whose search at turn `t` is seeded with its
/// seed plus `t`, or a stochastic [`TableRobot`](crate::env::TableRobot)) thus gets its
/// exact value; [`estimate`](super::estimate) samples the same quantity.
///
/// The cost is one [`Robot::distribution`] per history: for a replanning robot, one
/// search per history.
///
/// # Errors
/// [`Error::MissingHorizon`] if the game has no horizon; the robot's and the human's
/// errors; a robot's distribution or a human policy that is not a distribution over the
/// state's actions ([`Error::IdOutOfRange`], [`Error::InvalidProbability`],
/// [`Error::NotADistribution`]);
/// [`Error::BudgetExceeded`] past the game's budgets (one step per history);
/// [`Error::NonFinite`] if a value overflows.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{evaluate_against, evaluate_robot, humans};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default())?;
/// let lit = humans::Literal::new(LiteralHuman::new(game.tables(), &Boltzmann::new(5.0)?)?);
/// // A belief robot acting through a solution is that solution, deployed.
/// let online = evaluate_robot(&game, &BeliefRobot::new(&sol), &lit)?;
/// assert!((online.expected - evaluate_against(&game, &sol, &lit)?.expected).abs() < 1e-12);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn evaluate_robot<G, R, H>(game: &CompiledGame<G>, robot: &R, human: &H) -> Result<Evaluation>
where
    G: CirlGame,
    R: Robot + Clone,
    H: SimulatedHuman<G> + Clone,
{
    let tables = game.tables();
    let horizon = tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })?;
    let mut online = Online(robot.clone());
    online.0.reset(&&**tables)?;
    forward(tables, game.limits(), horizon, tables.prior(), &online, &Actual(human.clone(), game))
}

/// A robot's actions at a history with their probabilities, and the decision behind them
/// when it has one (a policy's).
type Acts = (Vec<(usize, f64)>, Option<Decision>);

/// The robot of a forward enumeration: its actions at a history, and its state along a
/// branch.
trait Deployed: Clone {
    /// The robot's actions at this history ([`Acts`]).
    fn act(&mut self, tables: &Tables, t: usize, s: StateId) -> Result<Acts>;
    /// The robot after the human's action `h` and the next state, given its decision `d`
    /// at this history.
    fn child(
        &self,
        tables: &Tables,
        t: usize,
        s: StateId,
        d: Option<&Decision>,
        h: usize,
        next: StateId,
    ) -> Result<Self>;
}

/// A policy deployed: it decides at its own belief and updates it with its decision's
/// likelihood.
struct Deploy<'p, P: ?Sized> {
    policy: &'p P,
    belief: Belief,
}

impl<P: ?Sized> Clone for Deploy<'_, P> {
    fn clone(&self) -> Self {
        Self { policy: self.policy, belief: self.belief.clone() }
    }
}

impl<P: Policy + ?Sized> Deployed for Deploy<'_, P> {
    fn act(&mut self, tables: &Tables, t: usize, s: StateId) -> Result<Acts> {
        let d = self.policy.decide(t, s, &self.belief)?;
        crate::robot::check_decision(tables, s, &d)?;
        Ok((vec![(d.robot_action.index(), 1.0)], Some(d)))
    }
    fn child(&self, _: &Tables, _: usize, _: StateId, d: Option<&Decision>, h: usize, _: StateId) -> Result<Self> {
        let d = d.ok_or_else(crate::pedagogic::stalled)?;
        let belief = crate::robot::online::observe(&d.belief, &d.human_policy, HumanActionId::new(h))?;
        Ok(Self { policy: self.policy, belief })
    }
}

/// An online robot.
#[derive(Clone)]
struct Online<R>(R);

impl<R: Robot + Clone> Deployed for Online<R> {
    fn act(&mut self, tables: &Tables, t: usize, s: StateId) -> Result<Acts> {
        let acts = self.0.distribution(&mut { tables }, t, s)?;
        let nr = tables.nr(s.index());
        let raw: Vec<f64> = acts.iter().map(|&(_, q)| q).collect();
        crate::prob::check_probabilities("robot's distribution over its actions", None, &raw)?;
        let mut p = vec![0.0; nr];
        for &(r, q) in &acts {
            p[crate::error::check_id("robot action", r.index(), nr)?] += q;
        }
        crate::prob::check_distribution("robot's distribution over its actions", None, &p)?;
        Ok((acts.into_iter().filter(|&(_, q)| q > 0.0).map(|(r, q)| (r.index(), q)).collect(), None))
    }
    fn child(
        &self,
        tables: &Tables,
        t: usize,
        s: StateId,
        _: Option<&Decision>,
        h: usize,
        next: StateId,
    ) -> Result<Self> {
        let mut child = self.clone();
        child.0.observe(&tables, t, s, HumanActionId::new(h), next)?;
        Ok(child)
    }
}

/// Who acts in a forward enumeration: her policy at a decision, and her state along a
/// branch.
trait Actor: Clone {
    fn reset(&mut self, tables: &Tables, theta: ObjectiveId) -> Result<()>;
    fn policy(
        &mut self,
        tables: &Tables,
        t: usize,
        s: StateId,
        r: usize,
        d: Option<&Decision>,
        theta: usize,
    ) -> Result<DVector<f64>>;
    fn observe(&mut self, tables: &Tables, t: usize, s: StateId, r: usize, h: usize, next: StateId) -> Result<()>;
}

/// The human the decision assumes (stateless).
#[derive(Clone, Copy)]
struct Assumed;

impl Actor for Assumed {
    fn reset(&mut self, _: &Tables, _: ObjectiveId) -> Result<()> {
        Ok(())
    }
    fn policy(
        &mut self,
        _: &Tables,
        _: usize,
        _: StateId,
        _: usize,
        d: Option<&Decision>,
        theta: usize,
    ) -> Result<DVector<f64>> {
        Ok(d.ok_or_else(crate::pedagogic::stalled)?.human_policy.column(theta).into_owned())
    }
    fn observe(&mut self, _: &Tables, _: usize, _: StateId, _: usize, _: usize, _: StateId) -> Result<()> {
        Ok(())
    }
}

/// A simulated human of the game, checked at every turn.
struct Actual<'g, G: CirlGame, H>(H, &'g CompiledGame<G>);

impl<G: CirlGame, H: Clone> Clone for Actual<'_, G, H> {
    fn clone(&self) -> Self {
        Self(self.0.clone(), self.1)
    }
}

impl<G: CirlGame, H: SimulatedHuman<G> + Clone> Actor for Actual<'_, G, H> {
    fn reset(&mut self, _: &Tables, theta: ObjectiveId) -> Result<()> {
        self.0.reset(&self.1, theta)
    }
    fn policy(
        &mut self,
        tables: &Tables,
        t: usize,
        s: StateId,
        r: usize,
        _: Option<&Decision>,
        _: usize,
    ) -> Result<DVector<f64>> {
        let pi = self.0.policy(&self.1, t, s, RobotActionId::new(r))?;
        let nh = tables.nh(s.index());
        check_len("simulated human's policy", nh, pi.len())?;
        crate::prob::check_distribution("simulated human's policy", None, pi.as_slice())?;
        Ok(pi)
    }
    fn observe(&mut self, _: &Tables, t: usize, s: StateId, r: usize, h: usize, next: StateId) -> Result<()> {
        self.0.observe(&self.1, t, s, RobotActionId::new(r), HumanActionId::new(h), next)
    }
}

/// The horizon of a forward enumeration: the policy's, else the game's.
fn horizon_of<G: CirlGame, P: Policy + ?Sized>(game: &CompiledGame<G>, policy: &P) -> Result<usize> {
    game.check("policy", policy.tables())?;
    let tables = policy.tables();
    policy.horizon().or(game.tables().horizon()).ok_or(Error::MissingHorizon { discount: tables.discount() })
}

/// A policy deployed with its prior, and its horizon.
fn deploy<'p, G: CirlGame, P: Policy + ?Sized>(
    game: &CompiledGame<G>,
    policy: &'p P,
) -> Result<(Deploy<'p, P>, usize)> {
    let horizon = horizon_of(game, policy)?;
    Ok((Deploy { policy, belief: policy.prior().clone() }, horizon))
}

/// The forward enumeration: for every θ, every episode of `robot` against `actor`,
/// weighted by its probability, from the initial state; the values are averaged over
/// `prior`.
fn forward<R: Deployed, A: Actor>(
    tables: &Tables,
    limits: &Limits,
    horizon: usize,
    prior: &Belief,
    robot: &R,
    actor: &A,
) -> Result<Evaluation> {
    let nt = tables.num_objectives();
    let mut values = DVector::zeros(nt);
    let mut episodes = 0;
    let mut work = limits.work_meter("decisions of the forward evaluation");
    // The stack holds (turn, state, robot, human, probability, discount) entries.
    let entry_bytes = (std::mem::size_of::<(usize, StateId, R, A, f64, f64)>() + nt * 8 + 16) as f64;
    for theta in 0..nt {
        let mut first = actor.clone();
        first.reset(tables, ObjectiveId::new(theta))?;
        // (turn, state, the robot's state, her state, P(prefix), γ^t)
        let mut stack: Vec<(usize, StateId, R, A, f64, f64)> =
            vec![(0, tables.initial_state(), robot.clone(), first, 1.0, 1.0)];
        let mut total = 0.0;
        while let Some((t, s, mut robot, mut her, p_prefix, disc)) = stack.pop() {
            if t >= horizon || tables.terminal_at(s.index()) {
                episodes += 1;
                continue;
            }
            work.add(1)?;
            let (acts, d) = robot.act(tables, t, s)?;
            for (r, p_r) in acts {
                let pi = her.policy(tables, t, s, r, d.as_ref(), theta)?;
                for h in 0..tables.nh(s.index()) {
                    let p_h = pi[h];
                    if p_h <= 0.0 {
                        continue;
                    }
                    let reward = tables.reward_at(s.index(), r, h, theta);
                    let (next, prob) = tables.trans(s.index(), r, h);
                    for (&sn, &p_s) in next.iter().zip(prob) {
                        let p = p_prefix * p_r * p_h * p_s;
                        total += p * disc * reward;
                        let mut child = her.clone();
                        child.observe(tables, t, s, r, h, sn)?;
                        let next_robot = robot.child(tables, t, s, d.as_ref(), h, sn)?;
                        stack.push((t + 1, sn, next_robot, child, p, disc * tables.discount()));
                    }
                }
            }
            limits.check_memory("bytes of the forward evaluation's stack", stack.len() as f64 * entry_bytes)?;
        }
        values[theta] = super::check_return("an objective's expected return (forward evaluation)", total)?;
    }
    let expected = prior.as_vector().dot(&values);
    Ok(Evaluation { values, expected, episodes })
}

/// The exact expected return of a deployed robot policy against the human who
/// best-responds to it: Boltzmann (or any choice rule) in the Q of that robot's fixed
/// strategy.
///
/// The robot acts as in [`evaluate_against`]: it decides at its own belief and updates
/// it with the likelihood it assumes. The human knows θ and the robot's whole strategy,
/// so she knows its belief at every history; her action values are computed by backward
/// induction over the robot's history tree (every human action, every next state):
///
/// - `Q_BR(n, a_H; θ) = r(s, a_H, a_R(n); θ) + γ·Σ_s' T(s' | s, a_H, a_R(n))·V_BR(n', θ)`,
///   where `n'` is the history after `a_H` and `s'` (the robot's belief moved by eq. 2
///   with its own likelihood), and `V_BR = 0` at the horizon and at terminal states;
/// - `π_BR(· | n; θ) = rule(Q_BR(n, ·; θ))`, and `V_BR(n; θ) = Σ_aH π_BR·Q_BR`.
///
/// With the rational rule she is the robot's best teammate given its strategy (uniform
/// over ties): her value is at least that of any other human against the same robot.
/// [`Evaluation::episodes`] counts the histories' leaves.
///
/// # Errors
/// As [`evaluate`]; the rule's errors; [`Error::BudgetExceeded`] past the game's memory
/// budget (the history tree) or work budget (one step per decision).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{evaluate_against, evaluate_best_response, humans};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
/// // A rational best response to the literal robot does at least as well as the literal
/// // human the robot assumes.
/// let br = evaluate_best_response(&game, &irl, &Rational)?.expected;
/// let lit = evaluate_against(&game, &irl, &humans::Literal::new(LiteralHuman::new(game.tables(), &beta)?))?;
/// assert!(br >= lit.expected - 1e-12);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn evaluate_best_response<G, P>(game: &CompiledGame<G>, policy: &P, rule: &dyn ChoiceRule) -> Result<Evaluation>
where
    G: CirlGame,
    P: Policy + ?Sized,
{
    let horizon = horizon_of(game, policy)?;
    let tables = policy.tables();
    let nt = tables.num_objectives();
    let tree = HistoryTree::build(tables, game.limits(), policy, horizon)?;
    let mut values = DVector::zeros(nt);
    let mut v = vec![0.0; tree.nodes.len()];
    let (mut q, mut pi) = (Vec::new(), Vec::new());
    for theta in 0..nt {
        // Children come after their parent: one backward sweep.
        for (i, node) in tree.nodes.iter().enumerate().rev() {
            let (s, r) = (node.state.index(), node.robot_action);
            let nh = tables.nh(s);
            q.clear();
            q.resize(nh, 0.0);
            pi.resize(nh, 0.0);
            for &(h, p_s, child) in &node.children {
                q[h] += p_s * child.map_or(0.0, |c| v[c]);
            }
            for (h, qh) in q.iter_mut().enumerate() {
                *qh = tables.reward_at(s, r, h, theta) + tables.discount() * *qh;
            }
            rules::apply(rule, &ChoiceContext::new(ObjectiveId::new(theta), node.state), &q, &mut pi[..nh])?;
            v[i] = pi[..nh].iter().zip(&q).map(|(p, q)| p * q).sum();
        }
        values[theta] = match tree.nodes.first() {
            Some(_) => super::check_return("an objective's expected return (best response)", v[0])?,
            None => 0.0,
        };
    }
    let expected = policy.prior().as_vector().dot(&values);
    Ok(Evaluation { values, expected, episodes: tree.leaves })
}

/// The deployed robot's histories: one node per (turn, state, robot belief) reached
/// through any human action and next state, children after their parent.
struct HistoryTree {
    nodes: Vec<HistoryNode>,
    leaves: usize,
}

struct HistoryNode {
    state: StateId,
    robot_action: usize,
    /// `(human action, T(s' | …), child node)`: `None` at the horizon or a terminal state.
    children: Vec<(usize, f64, Option<usize>)>,
}

impl HistoryTree {
    fn build<P: Policy + ?Sized>(tables: &Tables, limits: &Limits, policy: &P, horizon: usize) -> Result<Self> {
        let mut work = limits.work_meter("decisions of the best-response evaluation");
        let mut memory = limits.memory_meter("bytes of the best-response evaluation's history tree");
        let mut tree = Self { nodes: Vec::new(), leaves: 0 };
        let s0 = tables.initial_state();
        if horizon == 0 || tables.terminal_at(s0.index()) {
            return Ok(tree);
        }
        // (node index, turn, belief): nodes whose decision is not made yet.
        let mut pending = vec![(0usize, 0usize, policy.prior().clone())];
        tree.nodes.push(HistoryNode { state: s0, robot_action: 0, children: Vec::new() });
        while let Some((i, t, b)) = pending.pop() {
            work.add(1)?;
            let s = tree.nodes[i].state;
            let d = policy.decide(t, s, &b)?;
            crate::robot::check_decision(tables, s, &d)?;
            let r = d.robot_action.index();
            let mut children = Vec::new();
            for h in 0..tables.nh(s.index()) {
                let post = crate::robot::online::observe(&d.belief, &d.human_policy, HumanActionId::new(h))?;
                let (next, prob) = tables.trans(s.index(), r, h);
                for (&sn, &p_s) in next.iter().zip(prob) {
                    let child = if t + 1 < horizon && !tables.terminal_at(sn.index()) {
                        let c = tree.nodes.len();
                        memory.add((std::mem::size_of::<HistoryNode>() + 64) as u64)?;
                        tree.nodes.push(HistoryNode { state: sn, robot_action: 0, children: Vec::new() });
                        pending.push((c, t + 1, post.clone()));
                        Some(c)
                    } else {
                        tree.leaves += 1;
                        None
                    };
                    memory.add(std::mem::size_of::<(usize, f64, Option<usize>)>() as u64)?;
                    children.push((h, p_s, child));
                }
            }
            tree.nodes[i].robot_action = r;
            tree.nodes[i].children = children;
        }
        Ok(tree)
    }
}
