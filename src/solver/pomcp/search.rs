//! One search: the simulations, the simulated human, and the result.

use std::sync::OnceLock;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_pcg::Pcg64;

use super::model::Reader;
use super::rollout::rollout;
use super::tree::{ActionNode, ActionValue, BeliefNode, action_value, best_action, ucb};
use super::{Budget, Pomcp};
use crate::error::{Error, Result, unsupported};
use crate::game::Model;
use crate::game::{HumanActionId, ObjectiveId, RobotActionId, StateId};
use crate::human::literal::LiteralSource;
use crate::human::rules::{self, ChoiceContext};
use crate::human::{HumanKind, table};
use crate::limits::{Limits, Meter};
use crate::prob;
use crate::solver::{Concept, Observer, Status, Termination};

/// The result of a search: the chosen action, the root action values with standard
/// errors, and the tree.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{Budget, Pomcp};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let pomcp = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).with_budget(Budget::Simulations(2000))?;
/// let s = pomcp.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())?;
/// assert_eq!(s.simulations, 2000);
/// assert_eq!(s.actions.iter().map(|a| a.visits).sum::<u64>(), 2000);
/// assert!(s.value <= 1.0 && s.std_error.unwrap() > 0.0 && s.tree_nodes > 1);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Search {
    /// The robot action with the highest mean return (the first on ties).
    pub robot_action: RobotActionId,
    /// Its mean return over the search's own simulations (the window of
    /// [`ActionValue::mean`]): a search statistic, **not** the value of the robot's
    /// policy. It is biased both ways. The literal rollout lets the rollout robot know θ,
    /// which makes it optimistic: on seed ChefWorld at horizon 8 (literal human, β = 5,
    /// 20 000 simulations) it is 0.9565 ± 0.0039 while no robot can earn more than the
    /// exact optimum 0.9272. The UCB exploration below the root makes it pessimistic: at
    /// horizon 5 it is 0.7455 ± 0.0097 while the POMCP policy's exact value is 0.8634. For
    /// the policy's value use [`crate::eval::estimate`] (closed-loop episodes of a
    /// [`PomcpRobot`](super::PomcpRobot), unbiased with an honest standard error) or
    /// [`crate::eval::evaluate_robot`] (exact). `docs/research.md` has the numbers.
    pub value: f64,
    /// The standard error of that mean (`None` below 2 returns): the sampling noise of
    /// the search statistic, not its distance to the policy's value.
    pub std_error: Option<f64>,
    /// Every root robot action's statistics.
    pub actions: Vec<ActionValue>,
    /// Simulations run.
    pub simulations: u64,
    /// Belief and action nodes in the tree.
    pub tree_nodes: usize,
    beliefs: Vec<BeliefNode>,
    action_nodes: Vec<ActionNode>,
    nt: usize,
    termination: Termination,
}

impl Search {
    /// The particle belief after the root's chosen action, human action `h` and next
    /// state `s'`: the objectives of the simulations that reached that node, normalised;
    /// `None` if no simulation did (the caller keeps its belief, as off-path).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::game::{ActionPair, HumanActionId};
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&ChefWorld::paper().with_horizon(3)?)?;
    /// let t = game.tables();
    /// let s = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).with_budget(Budget::Simulations(500))?
    ///     .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())?;
    /// let h = HumanActionId::new(0);
    /// let next = t.transition(t.initial_state(), ActionPair::new(s.robot_action, h))?.0[0];
    /// if let Some(b) = s.posterior(h, next) {
    ///     assert!((b.sum() - 1.0).abs() < 1e-12);
    /// }
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn posterior(&self, human_action: HumanActionId, next_state: StateId) -> Option<DVector<f64>> {
        let p = &self.beliefs.get(self.root_child(human_action.index(), next_state.index())?)?.particles;
        let total: u64 = p.iter().sum();
        (total > 0).then(|| DVector::from_iterator(p.len(), p.iter().map(|&c| c as f64 / total as f64)))
    }

    /// The chosen action's mean return per true objective over the window (the second
    /// half of the budget); `None` for an objective no simulation of the window drew.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let s = Pomcp::new(HumanModel::pedagogic(Rational)).with_budget(Budget::Simulations(4000))?
    ///     .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())?;
    /// let v = s.values_by_objective();
    /// assert_eq!(v.len(), 4);
    /// assert!(v.iter().all(|x| x.is_some_and(|x| x <= 1.0)));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn values_by_objective(&self) -> Vec<Option<f64>> {
        let a = self.robot_action.index();
        let late = self.beliefs.first().map_or(&[][..], |root| root.late_theta.as_slice());
        (0..self.nt)
            .map(|th| {
                let (n, sum) = late.get(a * self.nt + th).copied().unwrap_or((0, 0.0));
                (n > 0).then(|| sum / n as f64)
            })
            .collect()
    }

    /// The simulated human's action frequencies at the root's chosen action, as an
    /// `|A_H| × |Θ|` table: column θ is `N_θ(a_H) / N_θ` (zeros for an objective never
    /// sampled there). A replanning robot uses it as its likelihood.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let s = Pomcp::new(HumanModel::pedagogic(Rational)).with_budget(Budget::Simulations(300))?
    ///     .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())?;
    /// let pi = s.human_frequencies();
    /// assert!((pi.column(0).sum() - 1.0).abs() < 1e-12); // θ = 0 sums to 1
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn human_frequencies(&self) -> DMatrix<f64> {
        let nt = self.nt;
        let node = self
            .beliefs
            .first()
            .and_then(|root| root.action.get(self.robot_action.index()).copied().flatten())
            .and_then(|an| self.action_nodes.get(an));
        let Some(node) = node.filter(|n| nt > 0 && n.n_theta.len() == nt && n.n.len() % nt == 0) else {
            return DMatrix::zeros(0, nt);
        };
        let nh = node.n.len() / nt;
        DMatrix::from_fn(nh, nt, |h, th| {
            if node.n_theta[th] > 0 { node.n[th * nh + h] as f64 / node.n_theta[th] as f64 } else { 0.0 }
        })
    }

    /// How the search ended: [`Status::BudgetReached`] with the simulations run.
    pub fn termination(&self) -> &Termination {
        &self.termination
    }

    /// [`Concept::Sampled`].
    pub fn concept(&self) -> Concept {
        Concept::Sampled
    }
}

/// A search tree kept for the next turn ([`Search::subtree`], [`Run::with_tree`]).
#[derive(Debug, Clone)]
pub(crate) struct Tree {
    beliefs: Vec<BeliefNode>,
    actions: Vec<ActionNode>,
}

impl Tree {
    /// The root's `(turn, state)`.
    pub(super) fn root(&self) -> Option<(usize, usize)> {
        self.beliefs.first().map(|r| (r.turn, r.state))
    }
}

impl Search {
    /// The subtree below the root's chosen action, the human's answer `h` and the next
    /// state `s'`, renumbered from its root, for the next turn's search; `None` if no
    /// simulation reached it. The new root's window statistics start empty.
    pub(super) fn subtree(&self, human_action: usize, next_state: usize) -> Option<Tree> {
        let child = self.root_child(human_action, next_state)?;
        // Breadth first: `order[k]` is the old id of new belief node k; a tree, so each
        // node is reached once, from its parent.
        let mut order = vec![child];
        let (mut beliefs, mut actions) = (Vec::new(), Vec::new());
        let mut k = 0;
        while let Some(&old) = order.get(k) {
            let mut node = self.beliefs.get(old)?.clone();
            for slot in node.action.iter_mut() {
                let Some(old_an) = *slot else { continue };
                let mut act = self.action_nodes.get(old_an)?.clone();
                for c in act.children.iter_mut() {
                    let old_child = c.2;
                    c.2 = order.len();
                    order.push(old_child);
                }
                *slot = Some(actions.len());
                actions.push(act);
            }
            beliefs.push(node);
            k += 1;
        }
        let root = &mut beliefs[0];
        root.late.fill((0, 0.0, 0.0));
        root.late_theta.fill((0, 0.0));
        Some(Tree { beliefs, actions })
    }

    /// The belief node below the root's chosen action, human action `h` and next state
    /// `s'`, if a simulation reached it.
    fn root_child(&self, h: usize, s: usize) -> Option<usize> {
        let an = (*self.beliefs.first()?.action.get(self.robot_action.index())?)?;
        self.action_nodes.get(an)?.children.iter().find(|c| (c.0, c.1) == (h, s)).map(|c| c.2)
    }
}

/// One search in progress.
pub(super) struct Run<'a, M: Model> {
    pub(super) cfg: &'a Pomcp,
    pub(super) model: M,
    pub(super) literal: Option<LiteralSource<'a>>,
    pub(super) rng: Pcg64,
    pub(super) beliefs: Vec<BeliefNode>,
    pub(super) actions: Vec<ActionNode>,
    pub(super) depth_limit: usize,
    pub(super) root_belief: &'a [f64],
    /// Whether the search is in the second half of its budget.
    pub(super) late: bool,
    /// Per belief node (parallel to `beliefs`): each robot action's UCB arm, `n + n0` and
    /// `(Σ return + n0·prior)/(n + n0)`, kept up to date by the backup so that a
    /// selection reads it instead of dividing again for every action.
    robot_arms: Vec<Arms>,
    /// Per action node (parallel to `actions`): the simulated human's arms.
    human_arms: Vec<HumanArms>,
    /// The prior's virtual visits n0 as an integer, when they are one: then every UCB total
    /// is an integer and its logarithm comes from [`LN_TABLE`].
    n0_int: Option<u64>,
    /// Scratch for the UCB scores and the literal rollout's action values.
    pub(super) scores: Vec<f64>,
    /// Scratch for the simulated human's policy.
    pi: Vec<f64>,
    /// The search's budgets.
    limits: Limits,
    /// The tree's bytes, against the memory budget.
    memory: Meter,
    /// Simulation steps (in the tree and in rollouts), against the work budget.
    pub(super) work: Meter,
    /// The current simulation's path, root first.
    path: Vec<Step>,
}

/// UCB arms as two parallel columns (visits with virtual ones, mean), so that the scores
/// are computed in one loop the compiler vectorises.
#[derive(Debug, Clone, Default)]
struct Arms {
    visits: Vec<f64>,
    mean: Vec<f64>,
}

/// The simulated human's arms at an action node, `[θ·|A_H| + h]`, with the literal
/// prior's virtual visits: `visits = n + n0`, `mean = (n·q + n0·Q_lit)/(n + n0)` (`n` and
/// `mean = q` without a prior). Empty for the literal human, who does not learn.
#[derive(Debug, Clone, Default)]
struct HumanArms {
    arms: Arms,
    /// `Q_lit(s, h, a_R; θ)`, empty without a prior.
    prior: Vec<f64>,
}

impl HumanArms {
    /// The arm of entry `i` with `n` visits and mean return `q` (the same arithmetic as
    /// the selection used to do at every choice).
    fn set(&mut self, i: usize, n: u64, q: f64, n0: f64) {
        let (visits, mean) = match self.prior.get(i) {
            Some(&p) => {
                let visits = n as f64 + n0;
                (visits, (n as f64 * q + n0 * p) / visits)
            }
            None => (n as f64 + 0.0, q),
        };
        (self.arms.visits[i], self.arms.mean[i]) = (visits, mean);
    }
}

/// The UCB arm of a robot action with `n` visits, return sum `sum` and literal prior mean
/// `prior` (n0 virtual visits).
fn robot_arm(n: u64, sum: f64, prior: f64, n0: f64) -> (f64, f64) {
    let visits = n as f64 + n0;
    (visits, (sum + n0 * prior) / visits)
}

/// `n0` as an integer when it is one (at most `u32::MAX`), else `None`.
#[allow(clippy::float_cmp)] // exactly an integer, or not
fn integer_visits(n0: f64) -> Option<u64> {
    let k = n0 as u64;
    (k as f64 == n0 && k <= u64::from(u32::MAX)).then_some(k)
}

/// Entries of [`LN_TABLE`] at most (8 MiB); larger totals are computed each time.
const LN_TABLE_MAX: usize = 1 << 20;

/// Entries per chunk of [`LN_TABLE`] (32 KiB).
const LN_CHUNK: usize = 1 << 12;

/// `ln max(k, 1)` for `k < LN_TABLE_MAX`, UCB1's `ln N` for integer totals, shared by every
/// search of the process. A chunk of [`LN_CHUNK`] entries is computed when a search
/// first needs one of them, so a search of `n` simulations fills at most the chunks below
/// its largest total (about `n + n0·|A|`), and later searches read them. It is not
/// counted on a search's memory budget: it is at most 8 MiB for the whole process.
static LN_TABLE: [OnceLock<Box<[f64]>>; LN_TABLE_MAX / LN_CHUNK] = [const { OnceLock::new() }; LN_TABLE_MAX / LN_CHUNK];

/// [`LN_TABLE`]'s entry `k < LN_TABLE_MAX`: the bits of `ln max(k, 1)`.
#[inline]
fn ln_table(k: usize) -> f64 {
    if let Some(chunk) = LN_TABLE[k / LN_CHUNK].get() { chunk[k % LN_CHUNK] } else { ln_chunk(k)[k % LN_CHUNK] }
}

/// Computes the chunk of [`LN_TABLE`] that holds entry `k`, once per process.
#[cold]
fn ln_chunk(k: usize) -> &'static [f64] {
    LN_TABLE[k / LN_CHUNK].get_or_init(|| {
        let first = k / LN_CHUNK * LN_CHUNK;
        (first..first + LN_CHUNK).map(|j| (j as f64).max(1.0).ln()).collect()
    })
}

/// One step of a simulation's path: the belief node, the robot action, its action node,
/// the human's answer and the reward.
#[derive(Debug, Clone, Copy)]
struct Step {
    id: usize,
    a: usize,
    an: usize,
    h: usize,
    nh: usize,
    reward: f64,
}

/// The estimated bytes of a belief node with `nr` robot actions.
fn belief_node_bytes(nr: usize, nt: usize) -> u64 {
    (std::mem::size_of::<BeliefNode>() + nt * 8 + nr * (16 + 8 + 8 + 8 + 8 + 24 + 16) + nr * nt * 16 + 88) as u64
}

/// The estimated bytes of an action node with `nh` human actions.
fn action_node_bytes(nh: usize, nt: usize) -> u64 {
    (std::mem::size_of::<ActionNode>() + nt * nh * (16 + 24) + nt * 8 + 7 * 24 + 64) as u64
}

impl<'a, M: Model> Run<'a, M> {
    pub(super) fn new(
        cfg: &'a Pomcp,
        model: M,
        literal: Option<LiteralSource<'a>>,
        depth_limit: usize,
        root_belief: &'a [f64],
        limits: Limits,
    ) -> Self {
        let (memory, work) =
            (limits.memory_meter("bytes of the POMCP search tree"), limits.work_meter("POMCP simulation steps"));
        Self {
            cfg,
            model,
            literal,
            rng: Pcg64::seed_from_u64(cfg.seed),
            beliefs: Vec::new(),
            actions: Vec::new(),
            depth_limit,
            root_belief,
            late: false,
            robot_arms: Vec::new(),
            human_arms: Vec::new(),
            n0_int: integer_visits(cfg.prior_visits),
            scores: Vec::new(),
            pi: Vec::new(),
            memory,
            work,
            path: Vec::new(),
            limits,
        }
    }

    /// Runs the budget from the root `(t, s)` and returns the result.
    pub(super) fn run(mut self, t: usize, s: usize, observer: &mut dyn Observer) -> Result<Search> {
        if let Budget::Simulations(n) = self.cfg.budget {
            // Every simulation takes at least one step.
            self.limits.check_work("POMCP simulations (at least one step each)", n as f64)?;
        }
        match self.beliefs.first() {
            // A kept tree ([`Run::with_tree`]) must be rooted here.
            Some(root) if (root.turn, root.state) != (t, s) => {
                let reason = format!("the tree is rooted at turn {}, state {}", root.turn, root.state);
                return Err(unsupported("a kept POMCP tree for another root", reason));
            }
            Some(_) => {}
            None => _ = self.add_belief_node(t, s)?,
        }
        let start = Instant::now();
        let b = self.root_belief;
        let (total, interval) = match self.cfg.budget {
            Budget::Simulations(n) => (Some(n), self.cfg.progress_interval),
            Budget::Time(_) => (None, self.cfg.progress_interval),
        };
        let mut sims = 0u64;
        loop {
            let done = match self.cfg.budget {
                Budget::Simulations(n) => sims >= n,
                Budget::Time(d) => start.elapsed() >= d,
            };
            if done {
                break;
            }
            self.late = match self.cfg.budget {
                Budget::Simulations(n) => 2 * sims >= n,
                Budget::Time(d) => 2 * start.elapsed().as_nanos() >= d.as_nanos(),
            };
            let theta = prob::sample_slice(b, &mut self.rng);
            self.simulate(theta)?;
            sims += 1;
            if sims.is_multiple_of(interval) {
                crate::solver::report(observer, &self.progress(sims, total, start))?;
            }
        }
        crate::solver::report(observer, &self.progress(sims, total, start))?;
        let root = &self.beliefs[0];
        let actions: Vec<ActionValue> = (0..root.n.len()).map(|a| action_value(root, a)).collect();
        crate::error::check_finite(
            "a POMCP mean return (the sum of the returns overflows)",
            actions.iter().filter_map(|a| a.mean),
            || "the root".to_string(),
        )?;
        let best = best_action(root);
        let (what, setting) = ("simulations the budget allowed (the search needs at least one)", "Pomcp::with_budget");
        let value = actions[best].mean.ok_or(Error::BudgetExceeded { what, needed: 1.0, limit: 0, setting })?;
        let tree_nodes = self.beliefs.len() + self.actions.len();
        Ok(Search {
            robot_action: RobotActionId::new(best),
            value,
            std_error: actions[best].std_error,
            actions,
            simulations: sims,
            tree_nodes,
            nt: self.model.num_objectives(),
            beliefs: self.beliefs,
            action_nodes: self.actions,
            termination: Termination {
                status: Status::BudgetReached,
                fixed_point_runs: 0,
                nonconverged_runs: 0,
                iterations: sims,
                residual: None,
            },
        })
    }

    /// Adds an empty belief node for `(t, s)` (reading `s` first) and returns its id.
    fn add_belief_node(&mut self, t: usize, s: usize) -> Result<usize> {
        let ((nr, _), nt) = (self.model.expand_at(s)?, self.model.num_objectives());
        self.memory.add(belief_node_bytes(nr, nt))?;
        let node = self.new_belief_node(t, s)?;
        self.push_belief(node);
        Ok(self.beliefs.len() - 1)
    }

    fn new_belief_node(&self, t: usize, s: usize) -> Result<BeliefNode> {
        let model = &self.model;
        let (nr, nt) = (model.nr(s)?, model.num_objectives());
        let prior = self.literal_prior(t, s)?;
        Ok(BeliefNode {
            turn: t,
            state: s,
            particles: vec![0; nt],
            visits: 0,
            action: vec![None; nr],
            n: vec![0; nr],
            sum: vec![0.0; nr],
            sumsq: vec![0.0; nr],
            prior,
            late: vec![(0, 0.0, 0.0); nr],
            late_theta: vec![(0, 0.0); nr * nt],
        })
    }

    /// The literal prior mean of each robot action at `(t, s)` under the root belief,
    /// `Σ_θ b(θ)·Σ_aH π_lit·Q_lit` (zeros without the prior).
    fn literal_prior(&self, t: usize, s: usize) -> Result<Vec<f64>> {
        let model = &self.model;
        let ((nr, nh), nt) = (model.num_actions(StateId::new(s))?, model.num_objectives());
        match self.literal.filter(|_| self.cfg.prior_visits > 0.0) {
            Some(lit) => (0..nr)
                .map(|r| {
                    let (pi, q) = (table(lit.policy_block(t, s, r)?, nh), table(lit.q_block(t, s, r)?, nh));
                    Ok((0..nt).map(|th| self.root_belief[th] * pi.column(th).dot(&q.column(th))).sum())
                })
                .collect(),
            None => Ok(vec![0.0; nr]),
        }
    }

    /// Starts from a tree kept from the last turn ([`Search::subtree`]) instead of an
    /// empty one: its statistics stay, the literal priors are those of this search's root
    /// belief, and the arms are rebuilt from the statistics (the same arithmetic as the
    /// backup). The root's window statistics start empty.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] if the tree passes the memory budget; the literal
    /// table's errors.
    pub(super) fn with_tree(mut self, tree: Tree) -> Result<Self> {
        let nt = self.model.num_objectives();
        let Tree { mut beliefs, actions } = tree;
        for node in &mut beliefs {
            self.memory.add(belief_node_bytes(self.model.nr(node.state)?, nt))?;
            node.prior = self.literal_prior(node.turn, node.state)?;
        }
        self.human_arms = vec![HumanArms::default(); actions.len()];
        for node in &beliefs {
            for (a, an) in node.action.iter().enumerate() {
                let Some(an) = *an else { continue };
                self.memory.add(action_node_bytes(self.model.nh(node.state)?, nt))?;
                self.human_arms[an] = self.human_arms_at(node.turn, node.state, a, &actions[an])?;
            }
        }
        for node in beliefs {
            self.push_belief(node);
        }
        self.actions = actions;
        Ok(self)
    }

    /// Adds a belief node with its robot arms, from its statistics.
    fn push_belief(&mut self, node: BeliefNode) {
        let n0 = self.cfg.prior_visits;
        let (visits, mean) =
            node.n.iter().zip(&node.sum).zip(&node.prior).map(|((&n, &sum), &p)| robot_arm(n, sum, p, n0)).unzip();
        self.robot_arms.push(Arms { visits, mean });
        self.beliefs.push(node);
    }

    /// The human's arms at action node `act` of `(t, s, a_R)`, from its statistics, with
    /// the literal prior's column if the search has one (none for the literal human).
    fn human_arms_at(&self, t: usize, s: usize, a: usize, act: &ActionNode) -> Result<HumanArms> {
        if self.cfg.human.kind() == HumanKind::Literal {
            return Ok(HumanArms::default());
        }
        let n0 = self.cfg.prior_visits;
        let prior = match self.literal.filter(|_| n0 > 0.0) {
            Some(l) => l.q_block(t, s, a)?.to_vec(),
            None => Vec::new(),
        };
        let len = act.n.len();
        let mut arms = HumanArms { arms: Arms { visits: vec![0.0; len], mean: vec![0.0; len] }, prior };
        for (i, (&n, &q)) in act.n.iter().zip(&act.q).enumerate() {
            arms.set(i, n, q, n0);
        }
        Ok(arms)
    }

    /// UCB1's `ln max(N, 1)` for `N = count + n0·arms` (the visits of a node, or of one
    /// objective's human, with the prior's virtual visits on `arms` arms): from the
    /// process's [`LN_TABLE`] when `N` is an integer below [`LN_TABLE_MAX`], which holds
    /// the same bits.
    #[inline]
    fn ln(&self, count: u64, arms: usize) -> f64 {
        let k = self.n0_int.and_then(|n0| n0.checked_mul(arms as u64)?.checked_add(count));
        match k.and_then(|k| usize::try_from(k).ok()).filter(|&k| k < LN_TABLE_MAX) {
            Some(k) => ln_table(k),
            None => self.ln_computed(count, arms),
        }
    }

    /// [`Run::ln`] past the table, or for a non-integer `n0`: computed each time.
    #[cold]
    fn ln_computed(&self, count: u64, arms: usize) -> f64 {
        (count as f64 + self.cfg.prior_visits * arms as f64).max(1.0).ln()
    }

    fn progress(&self, sims: u64, total: Option<u64>, start: Instant) -> crate::solver::Progress {
        let root = &self.beliefs[0];
        let mut p = crate::solver::progress("pomcp", "simulations", sims, total, start);
        p.value = action_value(root, best_action(root)).mean;
        p
    }

    /// One simulation from the root for objective `theta`: down the tree by UCB1 and
    /// the simulated human, a new leaf and its rollout, then the discounted returns
    /// backed up along the path. A loop over the path, not a recursion: any depth fits.
    fn simulate(&mut self, theta: usize) -> Result<()> {
        let nt = self.model.num_objectives();
        let (c, n0) = (self.cfg.exploration, self.cfg.prior_visits);
        self.path.clear();
        let (mut id, mut depth) = (0, 0);
        let leaf = loop {
            let (t, s) = (self.beliefs[id].turn, self.beliefs[id].state);
            self.beliefs[id].particles[theta] += 1;
            if self.model.terminal_at(s)? || depth >= self.depth_limit {
                break 0.0;
            }
            self.work.add(1)?;
            let (nr, nh) = self.model.num_actions(StateId::new(s))?;
            let ln = self.ln(self.beliefs[id].visits, nr);
            let arms = &self.robot_arms[id];
            let a = ucb(&arms.visits, &arms.mean, ln, c, n0 > 0.0, &mut self.scores);
            let an = match self.beliefs[id].action[a] {
                Some(an) => an,
                None => {
                    self.memory.add(action_node_bytes(nh, nt))?;
                    let act = ActionNode::new(nh, nt);
                    let arms = self.human_arms_at(t, s, a, &act)?;
                    self.actions.push(act);
                    self.human_arms.push(arms);
                    let an = self.actions.len() - 1;
                    self.beliefs[id].action[a] = Some(an);
                    an
                }
            };
            let h = self.human_choice(an, theta, t, s, a, nh)?;
            let (reward, sn) = self.model.step(s, a, h, theta, &mut self.rng)?;
            self.path.push(Step { id, a, an, h, nh, reward });
            if self.model.terminal_at(sn)? || depth + 1 >= self.depth_limit {
                break 0.0;
            }
            let child = self.actions[an].children.iter().find(|(hh, ss, _)| *hh == h && *ss == sn).map(|c| c.2);
            let Some(cid) = child else {
                let cid = self.add_belief_node(t + 1, sn)?;
                self.actions[an].children.push((h, sn, cid));
                self.beliefs[cid].particles[theta] += 1;
                break rollout(self, t + 1, sn, theta, depth + 1)?;
            };
            id = cid;
            depth += 1;
        };
        // ret = r + γ·(the return below), from the leaf up.
        let mut future = leaf;
        let gamma = self.model.discount();
        for &Step { id, a, an, h, nh, reward } in self.path.iter().rev() {
            let ret = reward + gamma * future;
            let node = &mut self.beliefs[id];
            node.visits += 1;
            node.n[a] += 1;
            node.sum[a] += ret;
            node.sumsq[a] += ret * ret;
            let arms = &mut self.robot_arms[id];
            (arms.visits[a], arms.mean[a]) = robot_arm(node.n[a], node.sum[a], node.prior[a], n0);
            if id == 0 && self.late {
                let l = &mut node.late[a];
                *l = (l.0 + 1, l.1 + ret, l.2 + ret * ret);
                let l = &mut node.late_theta[a * nt + theta];
                *l = (l.0 + 1, l.1 + ret);
            }
            let act = &mut self.actions[an];
            let i = theta * nh + h;
            act.n[i] += 1;
            act.q[i] += (ret - act.q[i]) / act.n[i] as f64;
            act.n_theta[theta] += 1;
            if let Some(arms) = self.human_arms.get_mut(an).filter(|h| !h.arms.visits.is_empty()) {
                arms.set(i, act.n[i], act.q[i], n0);
            }
            future = ret;
        }
        crate::error::check_finite("a POMCP simulation's return", [future], || format!("objective {theta}"))
    }

    /// The simulated human of θ at action node `an` (see [`Pomcp`]).
    fn human_choice(&mut self, an: usize, theta: usize, t: usize, s: usize, a: usize, nh: usize) -> Result<usize> {
        if self.cfg.human.kind() == HumanKind::Literal {
            let pi = table(self.literal_table()?.policy_block(t, s, a)?, nh);
            return Ok(prob::sample(nh, |h| pi[(h, theta)], &mut self.rng));
        }
        let base = theta * nh;
        let rule = self.cfg.human.rule();
        if rule.is_rational() {
            let with_prior = !self.human_arms[an].prior.is_empty();
            let ln = self.ln(self.actions[an].n_theta[theta], if with_prior { nh } else { 0 });
            let arms = &self.human_arms[an].arms;
            let (visits, mean) = (&arms.visits[base..base + nh], &arms.mean[base..base + nh]);
            // With the prior every arm has n0 > 0 virtual visits.
            let tried = with_prior && self.cfg.prior_visits > 0.0;
            return Ok(ucb(visits, mean, ln, self.cfg.exploration, tried, &mut self.scores));
        }
        let arms = &self.human_arms[an].arms;
        if let Some(h) = arms.visits[base..base + nh].iter().position(|&v| v <= 0.0) {
            return Ok(h);
        }
        self.pi.resize(nh, 0.0);
        let ctx = ChoiceContext::new(ObjectiveId::new(theta), StateId::new(s));
        rules::apply(rule.as_ref(), &ctx, &arms.mean[base..base + nh], &mut self.pi)?;
        Ok(prob::sample_slice(&self.pi, &mut self.rng))
    }

    /// The literal table, which the configuration guarantees for the models that use it.
    pub(super) fn literal_table(&self) -> Result<LiteralSource<'a>> {
        self.literal.ok_or(Error::EmptySet { what: "literal human table", context: None })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;

    /// UCB1's `ln N` holds the bits of `ln max(N, 1)` for integer and non-integer virtual
    /// visits n0, inside the table (across a chunk's edge) and past its end.
    #[test]
    fn the_ucb_logarithm_is_the_logarithm_bit_for_bit() {
        let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
        let tables = game.tables();
        let b = tables.prior().as_slice().to_vec();
        let edge = (LN_CHUNK as u64, LN_TABLE_MAX as u64);
        for n0 in [0.0, 1.0, 3.0, 0.5, 2.25] {
            let cfg = Pomcp::new(HumanModel::pedagogic(Rational)).with_literal_prior(n0).unwrap();
            let run = super::Run::new(&cfg, &**tables, None, 4, &b, crate::limits::Limits::default());
            for (count, arms) in [
                (0u64, 0usize),
                (0, 4),
                (1, 0),
                (7, 3),
                (1000, 6),
                (3, 3),
                (123_456, 5),
                (edge.0 - 1, 0),
                (edge.0, 0),
                (edge.1 - 1, 0),
                (edge.1, 0),
                (1 << 40, 2),
            ] {
                let want = (count as f64 + n0 * arms as f64).max(1.0).ln();
                assert_eq!(run.ln(count, arms).to_bits(), want.to_bits(), "n0 = {n0}, N = {count} + n0·{arms}");
            }
        }
        assert_eq!(integer_visits(2.0), Some(2));
        assert_eq!(integer_visits(f64::NAN), None);
        assert_eq!(integer_visits(1e12), None);
    }
}
