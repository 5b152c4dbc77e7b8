//! Closed-loop episodes: a robot that acts online (reading a solved policy, or replanning
//! with POMCP) against a simulated human who may follow another model than the one the
//! robot assumes.

use nalgebra::DVector;
use rand::Rng;

use super::{Step, Trajectory};
use crate::error::{Error, Result};
use crate::game::{ActionPair, Tables};
use crate::human::LiteralHuman;
use crate::solver::{GridSolution, PlanSolution, Pomcp, Solution};
use crate::{belief, prob};

/// A robot that acts online: it chooses `a_R` at `(t, s)` from what it has observed, and
/// then observes the human's action and the next state.
///
/// Every robot here keeps its belief with eq. 2, using the human model *it* assumes as the
/// likelihood (off-path actions leave it unchanged).
///
/// # Example
/// A robot of your own: this one always waits and never learns.
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, Robot, SimulatedHuman};
/// use cirl::game::Tables;
/// use rand::{SeedableRng, rngs::StdRng};
///
/// struct Idle(Vec<f64>);
/// impl Robot for Idle {
///     fn act(&mut self, _: &Tables, _: usize, _: usize) -> cirl::Result<usize> {
///         Ok(0) // wait
///     }
///     fn observe(&mut self, _: &Tables, _: usize, _: usize, _: usize, _: usize) -> cirl::Result<()> {
///         Ok(())
///     }
///     fn belief(&self) -> &[f64] {
///         &self.0
///     }
/// }
///
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let t = game.tables();
/// let lit = LiteralHuman::new(t, Rationality::rational())?;
/// let ep = closed_loop(t, &mut Idle(t.prior().to_vec()), &SimulatedHuman::Literal(&lit), 0, None, &mut StdRng::seed_from_u64(0))?;
/// assert!(ep.steps.iter().all(|s| s.robot_action == 0));
/// # Ok::<(), cirl::Error>(())
/// ```
pub trait Robot {
    /// The robot's action at turn `t` in state `s`.
    ///
    /// # Errors
    /// The robot's own errors (for example a state its solution does not cover).
    fn act(&mut self, tables: &Tables, t: usize, s: usize) -> Result<usize>;

    /// The human answered `human_action`, and the game moved to `next_state`.
    ///
    /// # Errors
    /// The robot's own errors.
    fn observe(&mut self, tables: &Tables, t: usize, s: usize, human_action: usize, next_state: usize) -> Result<()>;

    /// The robot's current belief over objectives.
    fn belief(&self) -> &[f64];
}

/// A robot's belief and the likelihood table (laid out `h·|Θ| + θ`) of the human model it
/// assumes at its last action; eq. 2 on each observed human action (off path: unchanged).
#[derive(Debug, Clone)]
struct Tracker {
    belief: Vec<f64>,
    policy: Vec<f64>,
}

impl Tracker {
    fn new(prior: &[f64]) -> Self {
        Self { belief: prior.to_vec(), policy: Vec::new() }
    }

    fn observe(&mut self, h: usize) {
        if self.policy.is_empty() {
            return;
        }
        let nt = self.belief.len();
        let lik = &self.policy[h * nt..(h + 1) * nt];
        let mut post = vec![0.0; nt];
        belief::transition_into(&self.belief, |k| lik[k], &mut post);
        self.belief = post;
    }
}

/// Reads an exact belief-tree [`Solution`]: the node at `(t, s, b)` gives `a_R*` and the
/// equilibrium policy the belief update uses.
///
/// # Example
/// See [`closed_loop`].
#[derive(Debug, Clone)]
pub struct TreeRobot<'a> {
    solution: &'a Solution,
    tracker: Tracker,
}

impl<'a> TreeRobot<'a> {
    /// A robot at the solution's prior.
    ///
    /// # Example
    /// See [`closed_loop`].
    pub fn new(solution: &'a Solution) -> Self {
        Self { solution, tracker: Tracker::new(solution.prior().as_slice()) }
    }
}

impl Robot for TreeRobot<'_> {
    fn act(&mut self, tables: &Tables, t: usize, s: usize) -> Result<usize> {
        let node = super::node_at(tables, self.solution, t, s, &self.tracker.belief)?;
        let nt = tables.num_objectives();
        self.tracker.policy = (0..node.human_policy.ncols())
            .flat_map(|h| (0..nt).map(move |th| (h, th)))
            .map(|(h, th)| node.human_policy[(th, h)])
            .collect();
        Ok(node.robot_action)
    }
    fn observe(&mut self, _: &Tables, _: usize, _: usize, h: usize, _: usize) -> Result<()> {
        self.tracker.observe(h);
        Ok(())
    }
    fn belief(&self) -> &[f64] {
        &self.tracker.belief
    }
}

/// Reads a [`GridSolution`]: at each `(t, s, b)` the lookahead backup
/// ([`GridSolution::decide`]) gives `a_R*` and the human's fixed point.
///
/// # Example
/// See [`closed_loop`].
#[derive(Debug, Clone)]
pub struct GridRobot<'a> {
    solution: &'a GridSolution,
    tracker: Tracker,
}

impl<'a> GridRobot<'a> {
    /// A robot at the prior `b0`.
    ///
    /// # Example
    /// See [`closed_loop`].
    pub fn new(solution: &'a GridSolution, prior: &[f64]) -> Self {
        Self { solution, tracker: Tracker::new(prior) }
    }
}

impl Robot for GridRobot<'_> {
    fn act(&mut self, tables: &Tables, t: usize, s: usize) -> Result<usize> {
        let d = self.solution.decide(tables, t, s, &self.tracker.belief)?;
        self.tracker.policy = d.policy;
        Ok(d.robot_action)
    }
    fn observe(&mut self, _: &Tables, _: usize, _: usize, h: usize, _: usize) -> Result<()> {
        self.tracker.observe(h);
        Ok(())
    }
    fn belief(&self) -> &[f64] {
        &self.tracker.belief
    }
}

/// Reads a [`PlanSolution`]: the best plan at `(t, s, b)` gives `a_R` and the human's
/// answer to it.
///
/// # Example
/// See [`closed_loop`].
#[derive(Debug, Clone)]
pub struct PlanRobot<'a> {
    solution: &'a PlanSolution,
    tracker: Tracker,
}

impl<'a> PlanRobot<'a> {
    /// A robot at the solution's prior.
    ///
    /// # Example
    /// See [`closed_loop`].
    pub fn new(solution: &'a PlanSolution) -> Self {
        Self { solution, tracker: Tracker::new(solution.prior().as_slice()) }
    }
}

impl Robot for PlanRobot<'_> {
    fn act(&mut self, _: &Tables, t: usize, s: usize) -> Result<usize> {
        let i = self.solution.best(t, s, &self.tracker.belief).ok_or_else(|| Error::OutsideStateSpace {
            what: "plan lookup",
            label: format!("turn {t}, state {s}"),
            detail: "the solution has no plan there".to_string(),
        })?;
        let plan = &self.solution.plans(t, s)[i];
        self.tracker.policy = plan.policy.clone();
        Ok(plan.robot_action)
    }
    fn observe(&mut self, _: &Tables, _: usize, _: usize, h: usize, _: usize) -> Result<()> {
        self.tracker.observe(h);
        Ok(())
    }
    fn belief(&self) -> &[f64] {
        &self.tracker.belief
    }
}

/// Replans online with [`Pomcp`]: a fresh search from `(t, s, b)` every turn (seeded
/// with the planner's seed plus the turn), and the belief update with the simulated
/// human's action frequencies at the chosen action ([`crate::solver::Search::human_frequencies`]).
///
/// # Example
/// See [`closed_loop`].
#[derive(Debug, Clone)]
pub struct PomcpRobot {
    planner: Pomcp,
    seed: u64,
    tracker: Tracker,
    /// The last search's value estimate and standard error.
    pub last_value: Option<(f64, f64)>,
}

impl PomcpRobot {
    /// A robot at the prior `b0` with the planner's settings; `seed` seeds turn 0's search.
    ///
    /// # Example
    /// See [`closed_loop`].
    pub fn new(planner: Pomcp, seed: u64, prior: &[f64]) -> Self {
        Self { planner, seed, tracker: Tracker::new(prior), last_value: None }
    }
}

impl Robot for PomcpRobot {
    fn act(&mut self, tables: &Tables, t: usize, s: usize) -> Result<usize> {
        let search = self.planner.clone().with_seed(self.seed.wrapping_add(t as u64)).search(
            tables,
            t,
            s,
            &self.tracker.belief,
        )?;
        self.tracker.policy = search.human_frequencies();
        self.last_value = Some((search.value, search.std_error));
        Ok(search.robot_action)
    }
    fn observe(&mut self, _: &Tables, _: usize, _: usize, h: usize, _: usize) -> Result<()> {
        self.tracker.observe(h);
        Ok(())
    }
    fn belief(&self) -> &[f64] {
        &self.tracker.belief
    }
}

/// The human of a closed-loop episode, who knows the true θ.
///
/// # Example
/// See [`closed_loop`].
#[derive(Debug, Clone)]
pub enum SimulatedHuman<'a> {
    /// The literal human: π_lit(a_H | t, s, a_R; θ).
    Literal(&'a LiteralHuman),
    /// The pedagogic equilibrium of an exact solution: she tracks the belief that
    /// solution's robot would hold and plays her equilibrium policy at that node, as long
    /// as the robot takes the node's action. Once the robot leaves the equilibrium path
    /// she can no longer tell what it believes, and acts literally from then on.
    Equilibrium {
        /// The solution whose equilibrium she plays.
        solution: &'a Solution,
        /// Her fallback for robot actions off the equilibrium.
        literal: &'a LiteralHuman,
    },
    /// Uniformly at random.
    Uniform,
}

/// One episode of `robot` against `human` for the true objective `objective`, for the
/// game's horizon (or `max_turns` if it has none), with nature and the human sampled from
/// `rng`. The trajectory records the robot's belief before each turn; its probability is
/// the product of the human's and nature's probabilities of the sampled choices.
///
/// # Errors
/// [`Error::Unknown`] for an objective out of range; [`Error::MissingHorizon`] if the game
/// has no horizon and `max_turns` is `None`; the robot's errors.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, SimulatedHuman, TreeRobot};
/// use rand::{SeedableRng, rngs::StdRng};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let t = game.tables();
/// let beta = Rationality::boltzmann(5.0)?;
/// let lit = LiteralHuman::new(t, beta)?;
/// let cirl = ExactSolver::pedagogic(beta).solve(&game)?;
/// let irl = ExactSolver::literal(beta).solve(&game)?;
/// let mut rng = StdRng::seed_from_u64(1);
/// // The pragmatic robot with the pedagogic human it assumes …
/// let human = SimulatedHuman::Equilibrium { solution: &cirl, literal: &lit };
/// let ep = closed_loop(t, &mut TreeRobot::new(&cirl), &human, 2, None, &mut rng)?;
/// assert_eq!(ep.steps.len(), 2);
/// // … and the literal robot with a pedagogic human it does not assume.
/// let ep = closed_loop(t, &mut TreeRobot::new(&irl), &human, 2, None, &mut rng)?;
/// assert!(ep.probability > 0.0);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn closed_loop<R: Rng + ?Sized>(
    tables: &Tables,
    robot: &mut dyn Robot,
    human: &SimulatedHuman<'_>,
    objective: usize,
    max_turns: Option<usize>,
    rng: &mut R,
) -> Result<Trajectory> {
    let nt = tables.num_objectives();
    if objective >= nt {
        return Err(Error::Unknown { what: "objective index", label: objective.to_string() });
    }
    let turns = tables.horizon().or(max_turns).ok_or(Error::MissingHorizon { discount: tables.discount() })?;
    // The belief the equilibrium human ascribes to the robot (None: lost track).
    let mut human_belief: Option<Vec<f64>> = match human {
        SimulatedHuman::Equilibrium { solution, .. } => Some(solution.prior().iter().copied().collect()),
        _ => None,
    };
    let mut s = tables.initial_state();
    let (mut steps, mut ret, mut disc, mut probability) = (Vec::new(), 0.0, 1.0, 1.0);
    for t in 0..turns {
        if tables.is_terminal(s) {
            break;
        }
        let belief = DVector::from_column_slice(robot.belief());
        let r = robot.act(tables, t, s)?;
        let nh = tables.num_human_actions(s);
        // The equilibrium human's node, while she can still follow the robot.
        let mut eq_node = None;
        let pi: Vec<f64> = match human {
            SimulatedHuman::Literal(lit) => (0..nh).map(|h| lit.policy(t, s, r)[h * nt + objective]).collect(),
            SimulatedHuman::Uniform => vec![1.0 / nh as f64; nh],
            SimulatedHuman::Equilibrium { solution, literal } => {
                let node = human_belief.as_ref().and_then(|b| super::node_at(tables, solution, t, s, b).ok());
                eq_node = node.filter(|n| n.robot_action == r);
                match eq_node {
                    Some(node) => node.human_policy.row(objective).iter().copied().collect(),
                    None => (0..nh).map(|h| literal.policy(t, s, r)[h * nt + objective]).collect(),
                }
            }
        };
        let h = prob::sample(nh, |i| pi[i], rng);
        let a = ActionPair { robot: r, human: h };
        let (next, prob) = tables.transition(s, a);
        let k = prob::sample(prob.len(), |i| prob[i], rng);
        let reward = tables.reward(s, a)[objective];
        ret += disc * reward;
        disc *= tables.discount();
        probability *= pi[h] * prob[k];
        // She follows the belief the solution's robot would have, or loses track for good.
        human_belief = match (eq_node, human_belief.as_ref()) {
            (Some(node), Some(b)) => {
                let lik = node.human_policy.column(h);
                let mut post = vec![0.0; nt];
                belief::transition_into(b, |j| lik[j], &mut post);
                Some(post)
            }
            _ => None,
        };
        robot.observe(tables, t, s, h, next[k])?;
        steps.push(Step { turn: t, state: s, belief, robot_action: r, human_action: h, reward, next_state: next[k] });
        s = next[k];
    }
    Ok(Trajectory {
        objective,
        steps,
        final_state: s,
        final_belief: DVector::from_column_slice(robot.belief()),
        discounted_return: ret,
        probability,
    })
}
