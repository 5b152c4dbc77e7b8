//! One search: the simulations, the simulated human, and the result.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_pcg::Pcg64;

use super::rollout::rollout;
use super::tree::{ActionNode, ActionValue, BeliefNode, action_value, best_action, ucb};
use super::{Budget, Pomcp};
use crate::error::{Error, Result};
use crate::game::{HumanActionId, ObjectiveId, RobotActionId, StateId, Tables};
use crate::human::literal::LiteralSource;
use crate::human::rules::{self, ChoiceContext};
use crate::human::{HumanKind, table};
use crate::limits::Meter;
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
/// let s = pomcp.search_game(&game)?;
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
    ///     .search_game(&game)?;
    /// let h = HumanActionId::new(0);
    /// let next = t.transition(t.initial_state(), ActionPair::new(s.robot_action, h))?.0[0];
    /// if let Some(b) = s.posterior(h, next) {
    ///     assert!((b.sum() - 1.0).abs() < 1e-12);
    /// }
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn posterior(&self, human_action: HumanActionId, next_state: StateId) -> Option<DVector<f64>> {
        let an = (*self.beliefs.first()?.action.get(self.robot_action.index())?)?;
        let &(_, _, child) = self
            .action_nodes
            .get(an)?
            .children
            .iter()
            .find(|(h, s, _)| *h == human_action.index() && *s == next_state.index())?;
        let p = &self.beliefs.get(child)?.particles;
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
    ///     .search_game(&game)?;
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
    ///     .search_game(&game)?;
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

/// One search in progress.
pub(super) struct Run<'a> {
    pub(super) cfg: &'a Pomcp,
    pub(super) tables: &'a Tables,
    pub(super) literal: Option<LiteralSource<'a>>,
    pub(super) rng: Pcg64,
    pub(super) beliefs: Vec<BeliefNode>,
    pub(super) actions: Vec<ActionNode>,
    pub(super) depth_limit: usize,
    pub(super) root_belief: &'a [f64],
    /// Whether the search is in the second half of its budget.
    pub(super) late: bool,
    /// Scratch for the simulated human's values and policy.
    q: Vec<f64>,
    pi: Vec<f64>,
    /// The tree's bytes, against the memory budget.
    memory: Meter,
    /// Simulation steps (in the tree and in rollouts), against the work budget.
    pub(super) work: Meter,
    /// The current simulation's path, root first.
    path: Vec<Step>,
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
    (std::mem::size_of::<BeliefNode>() + nt * 8 + nr * (16 + 8 + 8 + 8 + 8 + 24) + nr * nt * 16 + 64) as u64
}

/// The estimated bytes of an action node with `nh` human actions.
fn action_node_bytes(nh: usize, nt: usize) -> u64 {
    (std::mem::size_of::<ActionNode>() + nt * nh * 16 + nt * 8 + 4 * 24 + 64) as u64
}

impl<'a> Run<'a> {
    pub(super) fn new(
        cfg: &'a Pomcp,
        tables: &'a Tables,
        literal: Option<LiteralSource<'a>>,
        depth_limit: usize,
        root_belief: &'a [f64],
    ) -> Self {
        Self {
            cfg,
            tables,
            literal,
            rng: Pcg64::seed_from_u64(cfg.seed),
            beliefs: Vec::new(),
            actions: Vec::new(),
            depth_limit,
            root_belief,
            late: false,
            q: Vec::new(),
            pi: Vec::new(),
            memory: tables.limits().memory_meter("bytes of the POMCP search tree"),
            work: tables.limits().work_meter("POMCP simulation steps"),
            path: Vec::new(),
        }
    }

    /// Runs the budget from the root `(t, s)` and returns the result.
    pub(super) fn run(mut self, t: usize, s: usize, observer: &mut dyn Observer) -> Result<Search> {
        if let Budget::Simulations(n) = self.cfg.budget {
            // Every simulation takes at least one step.
            self.tables.limits().check_work("POMCP simulations (at least one step each)", n as f64)?;
        }
        self.memory.add(belief_node_bytes(self.tables.nr(s), self.tables.num_objectives()))?;
        let root = self.new_belief_node(t, s)?;
        self.beliefs.push(root);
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
            let theta = prob::sample(b.len(), |i| b[i], &mut self.rng);
            self.simulate(theta)?;
            sims += 1;
            if sims.is_multiple_of(interval) {
                observer.progress(&self.progress(sims, total, start));
            }
        }
        observer.progress(&self.progress(sims, total, start));
        let root = &self.beliefs[0];
        let actions: Vec<ActionValue> = (0..root.n.len()).map(|a| action_value(root, a)).collect();
        crate::error::check_finite(
            "a POMCP mean return (the sum of the returns overflows)",
            actions.iter().filter_map(|a| a.mean),
            || "the root".to_string(),
        )?;
        let best = best_action(root);
        let value = actions[best].mean.ok_or(Error::BudgetExceeded {
            what: "simulations the budget allowed (the search needs at least one)",
            needed: 1.0,
            limit: 0,
            setting: "Pomcp::with_budget",
        })?;
        let tree_nodes = self.beliefs.len() + self.actions.len();
        Ok(Search {
            robot_action: RobotActionId::new(best),
            value,
            std_error: actions[best].std_error,
            actions,
            simulations: sims,
            tree_nodes,
            nt: self.tables.num_objectives(),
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

    fn new_belief_node(&self, t: usize, s: usize) -> Result<BeliefNode> {
        let tables = self.tables;
        let (nr, nh, nt) = (tables.nr(s), tables.nh(s), tables.num_objectives());
        let prior = match self.literal.filter(|_| self.cfg.prior_visits > 0.0) {
            Some(lit) => (0..nr)
                .map(|r| {
                    let (pi, q) = (table(lit.policy_block(t, s, r)?, nh), table(lit.q_block(t, s, r)?, nh));
                    Ok((0..nt).map(|th| self.root_belief[th] * pi.column(th).dot(&q.column(th))).sum())
                })
                .collect::<Result<_>>()?,
            None => vec![0.0; nr],
        };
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
        let tables = self.tables;
        let nt = tables.num_objectives();
        let (c, n0) = (self.cfg.exploration, self.cfg.prior_visits);
        self.path.clear();
        let (mut id, mut depth) = (0, 0);
        let leaf = loop {
            let (t, s) = (self.beliefs[id].turn, self.beliefs[id].state);
            self.beliefs[id].particles[theta] += 1;
            if tables.terminal_at(s) || depth >= self.depth_limit {
                break 0.0;
            }
            self.work.add(1)?;
            let (nr, nh) = (tables.nr(s), tables.nh(s));
            let node = &self.beliefs[id];
            let a = ucb(
                |i| node.n[i] as f64 + n0,
                |i| (node.sum[i] + n0 * node.prior[i]) / (node.n[i] as f64 + n0),
                nr,
                node.visits as f64 + n0 * nr as f64,
                c,
            );
            let an = match self.beliefs[id].action[a] {
                Some(an) => an,
                None => {
                    self.memory.add(action_node_bytes(nh, nt))?;
                    self.actions.push(ActionNode::new(nh, nt));
                    let an = self.actions.len() - 1;
                    self.beliefs[id].action[a] = Some(an);
                    an
                }
            };
            let h = self.human_choice(an, theta, t, s, a, nh)?;
            let (next, probs) = tables.trans(s, a, h);
            let k = prob::sample(probs.len(), |i| probs[i], &mut self.rng);
            let sn = next[k].index();
            self.path.push(Step { id, a, an, h, nh, reward: tables.reward_at(s, a, h, theta) });
            if tables.terminal_at(sn) || depth + 1 >= self.depth_limit {
                break 0.0;
            }
            let child = self.actions[an].children.iter().find(|(hh, ss, _)| *hh == h && *ss == sn).map(|c| c.2);
            match child {
                Some(cid) => {
                    id = cid;
                    depth += 1;
                }
                None => {
                    self.memory.add(belief_node_bytes(tables.nr(sn), nt))?;
                    let child = self.new_belief_node(t + 1, sn)?;
                    self.beliefs.push(child);
                    let cid = self.beliefs.len() - 1;
                    self.actions[an].children.push((h, sn, cid));
                    self.beliefs[cid].particles[theta] += 1;
                    break rollout(self, t + 1, sn, theta, depth + 1)?;
                }
            }
        };
        // ret = r + γ·(the return below), from the leaf up.
        let mut future = leaf;
        let gamma = tables.discount();
        for &Step { id, a, an, h, nh, reward } in self.path.iter().rev() {
            let ret = reward + gamma * future;
            let node = &mut self.beliefs[id];
            node.visits += 1;
            node.n[a] += 1;
            node.sum[a] += ret;
            node.sumsq[a] += ret * ret;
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
            future = ret;
        }
        if !future.is_finite() {
            return Err(Error::NonFinite {
                what: "a POMCP simulation's return",
                context: Some(format!("objective {theta}")),
                value: future,
            });
        }
        Ok(())
    }

    /// The simulated human of θ at action node `an` (see [`Pomcp`]).
    fn human_choice(&mut self, an: usize, theta: usize, t: usize, s: usize, a: usize, nh: usize) -> Result<usize> {
        if self.cfg.human.kind() == HumanKind::Literal {
            let pi = table(self.literal_table()?.policy_block(t, s, a)?, nh);
            return Ok(prob::sample(nh, |h| pi[(h, theta)], &mut self.rng));
        }
        let node = &self.actions[an];
        let base = theta * nh;
        let n0 = self.cfg.prior_visits;
        let prior = self.literal.filter(|_| n0 > 0.0).map(|l| l.q_block(t, s, a).map(|b| table(b, nh))).transpose()?;
        // Her statistics with the literal prior's virtual visits: Q̂ = (n·q + n0·Q_lit)/(n + n0).
        let visits = |h: usize| node.n[base + h] as f64 + prior.map_or(0.0, |_| n0);
        let q = |h: usize| match &prior {
            Some(p) => (node.n[base + h] as f64 * node.q[base + h] + n0 * p[(h, theta)]) / visits(h),
            None => node.q[base + h],
        };
        let rule = self.cfg.human.rule();
        if rule.is_rational() {
            let total = node.n_theta[theta] as f64 + prior.map_or(0.0, |_| n0 * nh as f64);
            return Ok(ucb(visits, q, nh, total, self.cfg.exploration));
        }
        if let Some(h) = (0..nh).find(|&h| visits(h) <= 0.0) {
            return Ok(h);
        }
        self.q.clear();
        self.q.extend((0..nh).map(q));
        self.pi.resize(nh, 0.0);
        let ctx = ChoiceContext::new(ObjectiveId::new(theta), StateId::new(s));
        rules::apply(rule.as_ref(), &ctx, &self.q, &mut self.pi)?;
        let pi = &self.pi;
        Ok(prob::sample(nh, |h| pi[h], &mut self.rng))
    }

    /// The literal table, which the configuration guarantees for the models that use it.
    pub(super) fn literal_table(&self) -> Result<LiteralSource<'a>> {
        self.literal.ok_or(Error::EmptySet { what: "literal human table", context: None })
    }
}
