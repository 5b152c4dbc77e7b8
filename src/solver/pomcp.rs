//! POMCP (Silver and Veness 2010) adapted to CIRL: simulated humans answer per objective.

use std::fmt;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, RngCore, SeedableRng};

use crate::error::{Error, Result};
use crate::game::{ActionPair, CirlGame, CompiledGame, Tables};
use crate::human::{LiteralHuman, Rationality};
use crate::solver::HumanModel;
use crate::{prob, robot};

/// How long a search runs.
///
/// # Example
/// ```
/// use cirl::solver::Budget;
/// let _ = Budget::Simulations(10_000);
/// let _ = Budget::Time(std::time::Duration::from_millis(50)); // not reproducible
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// A number of simulations (reproducible with the seed).
    Simulations(u64),
    /// Wall-clock time (the number of simulations, and so the tree, depends on the machine).
    Time(Duration),
}

/// A user rollout policy: `(tables, turn, state, sampled θ, rng) → (a_R, a_H)`. An index
/// past a state's action set acts as its last action.
///
/// # Example
/// See [`Rollout::custom`], which wraps a closure of this type.
pub type RolloutFn = dyn Fn(&Tables, usize, usize, usize, &mut dyn RngCore) -> ActionPair + Send + Sync;

/// The policy that plays out a simulation below the tree's leaves.
///
/// # Example
/// ```
/// use cirl::game::ActionPair;
/// use cirl::solver::Rollout;
/// let _ = Rollout::Literal;
/// let wait = Rollout::custom(|_tables, _t, _s, _theta, _rng| ActionPair { robot: 0, human: 0 });
/// assert!(format!("{wait:?}").contains("Custom"));
/// ```
#[derive(Clone, Default)]
pub enum Rollout {
    /// No rollout: value 0 below the leaves.
    None,
    /// Both agents uniformly at random.
    Uniform,
    /// The full-information team game of the sampled θ: the robot takes
    /// `argmax_aR Σ_aH π_lit·Q_lit` and the human samples π_lit (a heuristic; the robot
    /// in the tree never sees θ).
    #[default]
    Literal,
    /// A user policy.
    Custom(Arc<RolloutFn>),
}

impl Rollout {
    /// Wraps a closure as [`Rollout::Custom`].
    ///
    /// # Example
    /// See [`Rollout`].
    pub fn custom(
        f: impl Fn(&Tables, usize, usize, usize, &mut dyn RngCore) -> ActionPair + Send + Sync + 'static,
    ) -> Self {
        Self::Custom(Arc::new(f))
    }
}

impl fmt::Debug for Rollout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::None => write!(f, "None"),
            Self::Uniform => write!(f, "Uniform"),
            Self::Literal => write!(f, "Literal"),
            Self::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

/// What the progress callback sees.
///
/// # Example
/// See [`Pomcp::search_with_progress`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Progress {
    /// Simulations run so far.
    pub simulations: u64,
    /// Wall-clock time so far.
    pub elapsed: Duration,
    /// The current best robot action's mean return.
    pub value: f64,
    /// Belief and action nodes in the tree.
    pub tree_nodes: usize,
}

/// A root robot action's statistics.
///
/// # Example
/// See [`Search`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct ActionValue {
    /// Simulations that started with this action.
    pub visits: u64,
    /// Those of them in the second half of the budget, which the mean is taken over.
    pub window: u64,
    /// The mean discounted return over the window (over all visits if the window has
    /// fewer than 2): the first half is the search's warm-up, whose returns are lower
    /// while the tree grows, and would bias the mean down.
    pub mean: f64,
    /// The standard error of that mean, `sd / √n` (∞ below 2 returns).
    pub std_error: f64,
}

#[derive(Debug, Clone, PartialEq)]
struct BeliefNode {
    turn: usize,
    state: usize,
    /// Simulations per objective that passed through (the particle belief).
    particles: Vec<u64>,
    visits: u64,
    /// Per robot action: the action node, visits, Σ return, Σ return².
    action: Vec<Option<usize>>,
    n: Vec<u64>,
    sum: Vec<f64>,
    sumsq: Vec<f64>,
    /// Per robot action: the literal prior mean (see [`Pomcp::with_literal_prior`]).
    prior: Vec<f64>,
    /// The root's returns in the second half of the budget: count, Σ, Σ².
    late: Vec<(u64, f64, f64)>,
    /// The same per (robot action, objective), `a·|Θ| + θ`: count, Σ.
    late_theta: Vec<(u64, f64)>,
}

#[derive(Debug, Clone, PartialEq)]
struct ActionNode {
    /// `[θ·|A_H| + h]`: visits and mean return of the human of θ taking h.
    n: Vec<u64>,
    q: Vec<f64>,
    /// Per θ: visits.
    n_theta: Vec<u64>,
    /// `(h, s', belief node)`.
    children: Vec<(usize, usize, usize)>,
}

/// The result of a search: the chosen action, the root action values with standard
/// errors, and the tree.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::{Budget, Pomcp};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let t = game.tables();
/// let pomcp = Pomcp::pedagogic(Rationality::boltzmann(5.0)?).with_budget(Budget::Simulations(2000))?;
/// let s = pomcp.search(t, 0, t.initial_state(), t.prior())?;
/// assert_eq!(s.simulations, 2000);
/// assert_eq!(s.actions.iter().map(|a| a.visits).sum::<u64>(), 2000);
/// assert!(s.value <= 1.0 && s.std_error > 0.0 && s.tree_nodes > 1);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Search {
    /// The robot action with the highest mean return (the first on ties).
    pub robot_action: usize,
    /// Its mean return: the value estimate.
    pub value: f64,
    /// Its standard error.
    pub std_error: f64,
    /// Every root robot action's statistics.
    pub actions: Vec<ActionValue>,
    /// Simulations run.
    pub simulations: u64,
    /// Belief and action nodes in the tree.
    pub tree_nodes: usize,
    beliefs: Vec<BeliefNode>,
    actions_nodes: Vec<ActionNode>,
    nt: usize,
}

impl Search {
    /// The particle belief after the root's chosen action, human action `h` and next
    /// state `s'`: the objectives of the simulations that reached that node, normalised;
    /// `None` if no simulation did (the caller keeps its belief, as off-path).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&ChefWorld::paper().with_horizon(3)?)?;
    /// let t = game.tables();
    /// let s = Pomcp::pedagogic(Rationality::boltzmann(5.0)?).with_budget(Budget::Simulations(500))?
    ///     .search(t, 0, t.initial_state(), t.prior())?;
    /// let a = cirl::game::ActionPair { robot: s.robot_action, human: 0 };
    /// let next = t.transition(t.initial_state(), a).0[0];
    /// if let Some(b) = s.posterior(0, next) {
    ///     assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    /// }
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn posterior(&self, human_action: usize, next_state: usize) -> Option<Vec<f64>> {
        let root = &self.beliefs[0];
        let an = root.action[self.robot_action]?;
        let &(_, _, child) =
            self.actions_nodes[an].children.iter().find(|(h, s, _)| *h == human_action && *s == next_state)?;
        let p = &self.beliefs[child].particles;
        let total: u64 = p.iter().sum();
        (total > 0).then(|| p.iter().map(|&c| c as f64 / total as f64).collect())
    }

    /// The chosen action's mean return per true objective over the window (the second
    /// half of the budget); `None` for an objective no simulation of the window drew.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let s = Pomcp::pedagogic(Rationality::rational()).with_budget(Budget::Simulations(4000))?
    ///     .search(t, 0, t.initial_state(), t.prior())?;
    /// let v = s.values_by_objective();
    /// assert_eq!(v.len(), 4);
    /// assert!(v.iter().all(|x| x.is_some_and(|x| x <= 1.0)));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn values_by_objective(&self) -> Vec<Option<f64>> {
        let root = &self.beliefs[0];
        (0..self.nt)
            .map(|th| {
                let (n, sum) = root.late_theta[self.robot_action * self.nt + th];
                (n > 0).then(|| sum / n as f64)
            })
            .collect()
    }

    /// The simulated human's action frequencies at the root's chosen action: for each
    /// objective θ, `N_θ(a_H) / N_θ`, laid out `h·|Θ| + θ` (zeros for an objective never
    /// sampled).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let s = Pomcp::pedagogic(Rationality::rational()).with_budget(Budget::Simulations(300))?
    ///     .search(t, 0, t.initial_state(), t.prior())?;
    /// let pi = s.human_frequencies();
    /// assert!((pi.iter().step_by(4).sum::<f64>() - 1.0).abs() < 1e-12); // θ = 0 sums to 1
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn human_frequencies(&self) -> Vec<f64> {
        let nt = self.nt;
        let Some(an) = self.beliefs[0].action[self.robot_action] else { return Vec::new() };
        let node = &self.actions_nodes[an];
        let nh = node.n.len() / nt;
        let mut out = vec![0.0; nh * nt];
        for th in 0..nt {
            if node.n_theta[th] > 0 {
                for h in 0..nh {
                    out[h * nt + th] = node.n[th * nh + h] as f64 / node.n_theta[th] as f64;
                }
            }
        }
        out
    }
}

/// POMCP for CIRL games too large to solve exactly, with the simulated human answering
/// per objective (the authors' adaptation).
///
/// The tree alternates robot-action and human-action nodes; the state is observed, so a
/// node is a history `(…, a_R, a_H, s')`. Each simulation draws θ from the root belief
/// and descends:
///
/// - the robot picks by UCB1 over its action statistics: an untried action first (in
///   order), else `argmax Q̂(a_R) + c·√(ln N / N(a_R))`;
/// - the simulated human of the sampled θ answers with her model over her own per-θ
///   action statistics `Q̂_θ(a_H)` at that node: an untried action first, then
///   `softmax_β(Q̂_θ)` (Boltzmann), UCB1 on `Q̂_θ` (rational: the argmax in the limit), or
///   π_lit (literal, a fixed table);
/// - one node is added per simulation, and the [`Rollout`] plays out the rest, up to the
///   horizon (or, without one, a depth where `γ^d < 10^-3`).
///
/// The answer is the root action with the highest mean return, its mean and standard
/// error. The same seed gives the same tree under [`Budget::Simulations`].
///
/// # Errors
/// [`Error::InvalidParameter`] from the builders; from a search,
/// [`Error::OutsideStateSpace`] for a terminal or unknown root or a turn at or past the
/// horizon, the belief's length and distribution errors, and those of
/// [`LiteralHuman::new`].
///
/// # Example
/// See [`Search`].
#[derive(Debug, Clone)]
pub struct Pomcp {
    model: HumanModel,
    rationality: Rationality,
    exploration: f64,
    budget: Budget,
    rollout: Rollout,
    seed: u64,
    max_depth: Option<usize>,
    progress_interval: u64,
    prior_visits: f64,
}

impl Pomcp {
    /// POMCP with a pedagogic simulated human: exploration constant 1, 10 000
    /// simulations, the literal rollout, seed 0.
    ///
    /// # Example
    /// See [`Search`].
    pub fn pedagogic(rationality: Rationality) -> Self {
        Self::new(HumanModel::Pedagogic, rationality)
    }

    /// POMCP with the literal simulated human (π_lit).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let s = Pomcp::literal(Rationality::rational()).with_budget(Budget::Simulations(500))?
    ///     .search(t, 0, t.initial_state(), t.prior())?;
    /// assert_eq!(s.simulations, 500);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn literal(rationality: Rationality) -> Self {
        Self::new(HumanModel::Literal, rationality)
    }

    /// POMCP with a human model and the defaults of [`Pomcp::pedagogic`].
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{HumanModel, Pomcp}};
    /// let _ = Pomcp::new(HumanModel::Pedagogic, Rationality::rational());
    /// ```
    pub fn new(model: HumanModel, rationality: Rationality) -> Self {
        Self {
            model,
            rationality,
            exploration: 1.0,
            budget: Budget::Simulations(10_000),
            rollout: Rollout::default(),
            seed: 0,
            max_depth: None,
            progress_interval: 1000,
            prior_visits: 1.0,
        }
    }

    /// The UCB1 exploration constant `c ≥ 0` (for the robot and the rational human).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite `c`.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::Pomcp};
    /// assert!(Pomcp::pedagogic(Rationality::rational()).with_exploration(-1.0).is_err());
    /// ```
    pub fn with_exploration(mut self, c: f64) -> Result<Self> {
        if !(c.is_finite() && c >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "exploration",
                value: c,
                expected: "a finite UCB constant ≥ 0",
            });
        }
        self.exploration = c;
        Ok(self)
    }

    /// The budget.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for zero simulations or zero time.
    ///
    /// # Example
    /// See [`Search`].
    pub fn with_budget(mut self, budget: Budget) -> Result<Self> {
        let zero = match budget {
            Budget::Simulations(n) => n == 0,
            Budget::Time(d) => d.is_zero(),
        };
        if zero {
            return Err(Error::InvalidParameter { name: "budget", value: 0.0, expected: "at least one simulation" });
        }
        self.budget = budget;
        Ok(self)
    }

    /// The rollout policy.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{Pomcp, Rollout}};
    /// let _ = Pomcp::pedagogic(Rationality::rational()).with_rollout(Rollout::Uniform);
    /// ```
    pub fn with_rollout(mut self, rollout: Rollout) -> Self {
        self.rollout = rollout;
        self
    }

    /// The seed of the search's random number generator (`rand::rngs::StdRng`).
    ///
    /// # Example
    /// See [`Pomcp::search_with_progress`].
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The depth limit for games without a horizon (default: the smallest `d` with
    /// `γ^d < 10^-3`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::Pomcp};
    /// assert!(Pomcp::pedagogic(Rationality::rational()).with_max_depth(0).is_err());
    /// ```
    pub fn with_max_depth(mut self, depth: usize) -> Result<Self> {
        if depth == 0 {
            return Err(Error::InvalidParameter { name: "max_depth", value: 0.0, expected: "a depth of at least 1" });
        }
        self.max_depth = Some(depth);
        Ok(self)
    }

    /// How often (in simulations) the progress callback is called; it is also called at
    /// the end.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::Pomcp};
    /// assert!(Pomcp::pedagogic(Rationality::rational()).with_progress_interval(0).is_err());
    /// ```
    pub fn with_progress_interval(mut self, every: u64) -> Result<Self> {
        if every == 0 {
            return Err(Error::InvalidParameter { name: "progress_interval", value: 0.0, expected: "at least 1" });
        }
        self.progress_interval = every;
        Ok(self)
    }

    /// The weight, in virtual visits, of the literal prior (default 1; 0 turns it off).
    ///
    /// With a weight `n0 > 0` a new robot action starts from `n0` virtual visits at the
    /// full-information value `Σ_θ b0(θ) Σ_aH π_lit·Q_lit` (the team that knows θ, an
    /// optimistic guess), and the simulated human of θ starts each action from `n0`
    /// virtual visits at `Q_lit(a_H; θ)`: she knows θ, so she does not have to try a
    /// ruinous action to learn that it is one. Only real returns enter the reported means
    /// and standard errors. With 0, untried actions go first.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite weight.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::Pomcp};
    /// assert!(Pomcp::pedagogic(Rationality::rational()).with_literal_prior(0.0).is_ok());
    /// assert!(Pomcp::pedagogic(Rationality::rational()).with_literal_prior(f64::NAN).is_err());
    /// ```
    pub fn with_literal_prior(mut self, visits: f64) -> Result<Self> {
        if !(visits.is_finite() && visits >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "prior_visits",
                value: visits,
                expected: "a finite number of virtual visits ≥ 0",
            });
        }
        self.prior_visits = visits;
        Ok(self)
    }

    /// The human model the simulated human follows.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{HumanModel, Pomcp}};
    /// assert_eq!(Pomcp::literal(Rationality::rational()).model(), HumanModel::Literal);
    /// ```
    pub fn model(&self) -> HumanModel {
        self.model
    }

    /// Searches from a compiled game's root `(0, s0, b0)`. See [`Pomcp`] for the errors.
    ///
    /// # Example
    /// See [`Search`].
    pub fn search_game<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<Search> {
        let t = game.tables();
        self.search(t, 0, t.initial_state(), t.prior())
    }

    /// Searches from turn `t`, state `s` and belief `b`. See [`Pomcp`] for the errors.
    ///
    /// # Example
    /// See [`Search`].
    pub fn search(&self, tables: &Tables, t: usize, s: usize, b: &[f64]) -> Result<Search> {
        self.search_with_progress(tables, t, s, b, &mut |_| {})
    }

    /// [`Pomcp::search`], calling `progress` every `progress_interval` simulations and at
    /// the end (for a progress bar).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let p = Pomcp::pedagogic(Rationality::boltzmann(5.0)?)
    ///     .with_budget(Budget::Simulations(3000))?
    ///     .with_progress_interval(1000)?
    ///     .with_seed(7);
    /// let mut seen = Vec::new();
    /// let a = p.search_with_progress(t, 0, t.initial_state(), t.prior(), &mut |pr| seen.push(pr.simulations))?;
    /// assert_eq!(seen, vec![1000, 2000, 3000, 3000]);
    /// assert_eq!(a, p.search(t, 0, t.initial_state(), t.prior())?); // the same seed, the same tree
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn search_with_progress(
        &self,
        tables: &Tables,
        t: usize,
        s: usize,
        b: &[f64],
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<Search> {
        let nt = tables.num_objectives();
        tables.check_point("search root", t, s, b, tables.horizon())?;
        let needs_literal =
            self.model == HumanModel::Literal || matches!(self.rollout, Rollout::Literal) || self.prior_visits > 0.0;
        let literal = if needs_literal { Some(LiteralHuman::new(tables, self.rationality)?) } else { None };
        let depth_limit = match (tables.horizon(), self.max_depth) {
            (Some(h), _) => h - t,
            (None, Some(d)) => d,
            (None, None) => {
                let g = tables.discount();
                if g <= 0.0 { 1 } else { ((1e-3f64).ln() / g.ln()).ceil().clamp(1.0, 10_000.0) as usize }
            }
        };
        let mut run = Run {
            cfg: self,
            tables,
            literal: literal.as_ref(),
            rng: StdRng::seed_from_u64(self.seed),
            beliefs: Vec::new(),
            actions: Vec::new(),
            depth_limit,
            root_belief: b,
            late: false,
        };
        let root = run.new_belief_node(t, s);
        run.beliefs.push(root);
        let start = Instant::now();
        let mut sims = 0u64;
        loop {
            let done = match self.budget {
                Budget::Simulations(n) => sims >= n,
                Budget::Time(d) => start.elapsed() >= d,
            };
            if done {
                break;
            }
            run.late = match self.budget {
                Budget::Simulations(n) => 2 * sims >= n,
                Budget::Time(d) => 2 * start.elapsed().as_nanos() >= d.as_nanos(),
            };
            let theta = prob::sample(b.len(), |i| b[i], &mut run.rng);
            run.simulate(0, theta, 0);
            sims += 1;
            if sims.is_multiple_of(self.progress_interval) {
                progress(&run.progress(sims, start));
            }
        }
        progress(&run.progress(sims, start));
        let root = &run.beliefs[0];
        let actions: Vec<ActionValue> = (0..root.n.len()).map(|a| action_value(root, a)).collect();
        let best = best_action(root);
        let tree_nodes = run.beliefs.len() + run.actions.len();
        Ok(Search {
            robot_action: best,
            value: actions[best].mean,
            std_error: actions[best].std_error,
            actions,
            simulations: sims,
            tree_nodes,
            beliefs: run.beliefs,
            actions_nodes: run.actions,
            nt,
        })
    }
}

fn action_value(node: &BeliefNode, a: usize) -> ActionValue {
    let (window, late_sum, late_sumsq) = node.late[a];
    let (n, sum, sumsq) =
        if window >= 2 { (window, late_sum, late_sumsq) } else { (node.n[a], node.sum[a], node.sumsq[a]) };
    if n == 0 {
        return ActionValue { visits: 0, window, mean: f64::NEG_INFINITY, std_error: f64::INFINITY };
    }
    let mean = sum / n as f64;
    let std_error = if n < 2 {
        f64::INFINITY
    } else {
        let var = ((sumsq - n as f64 * mean * mean) / (n - 1) as f64).max(0.0);
        (var / n as f64).sqrt()
    };
    ActionValue { visits: node.n[a], window, mean, std_error }
}

/// The visited robot action with the highest mean, the first on ties.
fn best_action(node: &BeliefNode) -> usize {
    let means: Vec<f64> = (0..node.n.len()).map(|a| action_value(node, a).mean).collect();
    robot::argmax_first(&means)
}

/// UCB1 over `(visits, mean)` pairs (visits may include virtual ones): an untried index
/// first, else the largest `mean + c·√(ln N / n)`, the first on ties.
fn ucb(n: impl Fn(usize) -> f64, mean: impl Fn(usize) -> f64, k: usize, total: f64, c: f64) -> usize {
    if let Some(i) = (0..k).find(|&i| n(i) <= 0.0) {
        return i;
    }
    let ln = total.max(1.0).ln();
    let scores: Vec<f64> = (0..k).map(|i| mean(i) + c * (ln / n(i)).sqrt()).collect();
    robot::argmax_first(&scores)
}

struct Run<'a> {
    cfg: &'a Pomcp,
    tables: &'a Tables,
    literal: Option<&'a LiteralHuman>,
    rng: StdRng,
    beliefs: Vec<BeliefNode>,
    actions: Vec<ActionNode>,
    depth_limit: usize,
    root_belief: &'a [f64],
    /// Whether the search is in the second half of its budget.
    late: bool,
}

impl Run<'_> {
    fn new_belief_node(&self, t: usize, s: usize) -> BeliefNode {
        let tables = self.tables;
        let (nr, nh, nt) = (tables.num_robot_actions(s), tables.num_human_actions(s), tables.num_objectives());
        let prior = match self.literal.filter(|_| self.cfg.prior_visits > 0.0) {
            Some(lit) => (0..nr)
                .map(|r| {
                    let (pi, q) = (lit.policy(t, s, r), lit.q(t, s, r));
                    (0..nt)
                        .map(|th| self.root_belief[th] * (0..nh).map(|h| pi[h * nt + th] * q[h * nt + th]).sum::<f64>())
                        .sum()
                })
                .collect(),
            None => vec![0.0; nr],
        };
        BeliefNode {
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
        }
    }

    fn progress(&self, sims: u64, start: Instant) -> Progress {
        let root = &self.beliefs[0];
        Progress {
            simulations: sims,
            elapsed: start.elapsed(),
            value: action_value(root, best_action(root)).mean,
            tree_nodes: self.beliefs.len() + self.actions.len(),
        }
    }

    /// One simulation from belief node `id` for objective `theta` at depth `depth`;
    /// returns the discounted return.
    fn simulate(&mut self, id: usize, theta: usize, depth: usize) -> f64 {
        let tables = self.tables;
        let (t, s) = (self.beliefs[id].turn, self.beliefs[id].state);
        self.beliefs[id].particles[theta] += 1;
        if tables.is_terminal(s) || depth >= self.depth_limit {
            return 0.0;
        }
        let nt = tables.num_objectives();
        let (nr, nh) = (tables.num_robot_actions(s), tables.num_human_actions(s));
        let (c, n0) = (self.cfg.exploration, self.cfg.prior_visits);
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
                self.actions.push(ActionNode {
                    n: vec![0; nt * nh],
                    q: vec![0.0; nt * nh],
                    n_theta: vec![0; nt],
                    children: Vec::new(),
                });
                let an = self.actions.len() - 1;
                self.beliefs[id].action[a] = Some(an);
                an
            }
        };
        let h = self.human_choice(an, theta, t, s, a, nh);
        let pair = ActionPair { robot: a, human: h };
        let (next, probs) = tables.transition(s, pair);
        let k = prob::sample(probs.len(), |i| probs[i], &mut self.rng);
        let sn = next[k];
        let r = tables.reward(s, pair)[theta];
        let ends = tables.is_terminal(sn) || depth + 1 >= self.depth_limit;
        let future = if ends {
            0.0
        } else {
            let child = self.actions[an].children.iter().find(|(hh, ss, _)| *hh == h && *ss == sn).map(|c| c.2);
            match child {
                Some(cid) => self.simulate(cid, theta, depth + 1),
                None => {
                    let child = self.new_belief_node(t + 1, sn);
                    self.beliefs.push(child);
                    let cid = self.beliefs.len() - 1;
                    self.actions[an].children.push((h, sn, cid));
                    self.beliefs[cid].particles[theta] += 1;
                    self.rollout(t + 1, sn, theta, depth + 1)
                }
            }
        };
        let ret = r + tables.discount() * future;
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
        ret
    }

    /// The simulated human of θ at action node `an` (see [`Pomcp`]).
    fn human_choice(&mut self, an: usize, theta: usize, t: usize, s: usize, a: usize, nh: usize) -> usize {
        let nt = self.tables.num_objectives();
        if self.cfg.model == HumanModel::Literal {
            let pi = self.literal.expect("the literal model has its table").policy(t, s, a);
            return prob::sample(nh, |h| pi[h * nt + theta], &mut self.rng);
        }
        let node = &self.actions[an];
        let base = theta * nh;
        let n0 = self.cfg.prior_visits;
        let prior = self.literal.filter(|_| n0 > 0.0).map(|l| l.q(t, s, a));
        // Her statistics with the literal prior's virtual visits: Q̂ = (n·q + n0·Q_lit)/(n + n0).
        let visits = |h: usize| node.n[base + h] as f64 + prior.map_or(0.0, |_| n0);
        let q = |h: usize| match prior {
            Some(p) => (node.n[base + h] as f64 * node.q[base + h] + n0 * p[h * nt + theta]) / visits(h),
            None => node.q[base + h],
        };
        if self.cfg.rationality.is_rational() {
            let total = node.n_theta[theta] as f64 + prior.map_or(0.0, |_| n0 * nh as f64);
            return ucb(visits, q, nh, total, self.cfg.exploration);
        }
        if let Some(h) = (0..nh).find(|&h| visits(h) <= 0.0) {
            return h;
        }
        let mut pi = vec![0.0; nh];
        self.cfg.rationality.policy_strided(nh, q, |h, p| pi[h] = p);
        prob::sample(nh, |h| pi[h], &mut self.rng)
    }

    /// The rollout from `(t, s)` at depth `depth` for objective θ.
    fn rollout(&mut self, mut t: usize, mut s: usize, theta: usize, mut depth: usize) -> f64 {
        let tables = self.tables;
        let nt = tables.num_objectives();
        let (mut total, mut discount) = (0.0, 1.0);
        while depth < self.depth_limit && !tables.is_terminal(s) {
            let (nr, nh) = (tables.num_robot_actions(s), tables.num_human_actions(s));
            let pair = match &self.cfg.rollout {
                Rollout::None => return 0.0,
                Rollout::Uniform => {
                    ActionPair { robot: self.rng.random_range(0..nr), human: self.rng.random_range(0..nh) }
                }
                Rollout::Literal => {
                    let lit = self.literal.expect("the literal rollout has its table");
                    let values: Vec<f64> = (0..nr)
                        .map(|r| {
                            let (pi, q) = (lit.policy(t, s, r), lit.q(t, s, r));
                            (0..nh).map(|h| pi[h * nt + theta] * q[h * nt + theta]).sum()
                        })
                        .collect();
                    let r = robot::argmax_first(&values);
                    let pi = lit.policy(t, s, r);
                    ActionPair { robot: r, human: prob::sample(nh, |h| pi[h * nt + theta], &mut self.rng) }
                }
                Rollout::Custom(f) => {
                    let p = f(tables, t, s, theta, &mut self.rng);
                    ActionPair { robot: p.robot.min(nr - 1), human: p.human.min(nh - 1) }
                }
            };
            let (next, probs) = tables.transition(s, pair);
            let k = prob::sample(probs.len(), |i| probs[i], &mut self.rng);
            total += discount * tables.reward(s, pair)[theta];
            discount *= tables.discount();
            s = next[k];
            t += 1;
            depth += 1;
        }
        total
    }
}
