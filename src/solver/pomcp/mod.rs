//! POMCP (Silver and Veness 2010) adapted to CIRL: simulated humans answer per objective.
//!
//! - [`Pomcp`]: the configured search;
//! - [`Search`] (in `search`): one search's result and tree;
//! - [`Rollout`] (in `rollout`): the playout policy below the tree;
//! - `model`: what a search reads the game from, compiled tables or a
//!   [`GenerativeGame`] read on demand;
//! - [`PomcpRobot`] (in `robot`): an online robot that replans every turn.

mod model;
mod robot;
mod rollout;
mod search;
mod tree;

pub use robot::PomcpRobot;
pub use rollout::{Rollout, RolloutFn};
pub use search::Search;
pub use tree::ActionValue;

use std::sync::Arc;
use std::time::Duration;

use crate::belief::Belief;
use crate::error::{Error, Result, check_param, unsupported};
#[cfg(doc)]
use crate::game::GenerativeGame;
use crate::game::{Model, StateId, Tables};
use crate::human::literal::{LazyLiteral, LiteralSource};
use crate::human::{HumanKind, HumanModel, LiteralHuman, LiteralModel};
use crate::limits::Limits;
use crate::solver::{Observer, Run};

/// How long a search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum Budget {
    /// A number of simulations (reproducible with the seed).
    Simulations(u64),
    /// Wall-clock time (the number of simulations, and so the tree, depends on the machine).
    Time(Duration),
}

/// POMCP for CIRL games too large to solve exactly, with the simulated human answering
/// per objective (the authors' adaptation). Its solution concept is a sampled estimate
/// ([`Concept::Sampled`](crate::solver::Concept::Sampled)).
///
/// The tree alternates robot-action and human-action nodes; the state is observed, so a
/// node is a history `(…, a_R, a_H, s')`. Each simulation draws θ from the root belief
/// and descends:
///
/// - the robot picks by UCB1 over its action statistics: an untried action first (in
///   order), else `argmax Q̂(a_R) + c·√(ln N / N(a_R))`;
/// - the simulated human of the sampled θ answers with her choice rule over her own
///   per-θ action statistics `Q̂_θ(a_H)` at that node: an untried action first, then the
///   rule's policy over `Q̂_θ` (`softmax_β(Q̂_θ)` for a Boltzmann rule), or UCB1 on
///   `Q̂_θ` for the [`Rational`](crate::human::Rational) rule (the argmax in the limit);
///   the literal human samples π_lit (a fixed table);
/// - one node is added per simulation, and the [`Rollout`] plays out the rest, up to the
///   horizon (or, without one, a depth where `γ^d < 10^-3`).
///
/// The answer is the root action with the highest mean return, its mean and standard
/// error.
///
/// The literal table (π_lit and Q_lit, for the literal human, the literal rollout and
/// the literal prior) is computed lazily in a game with a horizon. A search computes the
/// `(t, s)` it reaches, with the later states they depend on, and nothing else. The
/// numbers are those of [`LiteralHuman::new`], bit for bit. A stationary game (no
/// horizon) gets the whole table first.
///
/// The random numbers come from a portable PCG generator (`rand_pcg::Pcg64`)
/// seeded with [`with_seed`](Self::with_seed): the same seed gives the same tree under
/// [`Budget::Simulations`], on every platform.
///
/// # Errors
/// [`Error::InvalidParameter`] from the builders; from a search,
/// [`Error::OutsideStateSpace`] for a terminal or unknown root or a turn at or past the
/// horizon, the belief's length and distribution errors, those of
/// [`LiteralHuman::new`] (for a lazy table, at the states the search reaches), a choice
/// rule whose output is not a distribution, a custom
/// rollout's action out of range ([`Error::IdOutOfRange`]), and
/// [`Error::BudgetExceeded`] for a time budget that allowed no simulation, a simulation
/// count past the game's work budget (checked before the first one), a tree past its
/// memory budget or simulation steps past its work budget ([`crate::limits`]);
/// [`Error::NonFinite`] if a root action's mean return overflows.
#[derive(Debug, Clone)]
pub struct Pomcp {
    human: HumanModel,
    exploration: f64,
    budget: Budget,
    rollout: Rollout,
    seed: u64,
    max_depth: Option<usize>,
    progress_interval: u64,
    prior_visits: f64,
    /// A literal table shared by the searches ([`with_literal_table`](Self::with_literal_table)).
    prepared: Option<Arc<LiteralHuman>>,
}

/// POMCP as a [`Planner`](crate::robot::Planner): [`search`](Pomcp::search) seeded `seed`,
/// whose human policy is the search's simulated-human frequencies
/// ([`Search::human_frequencies`]).
impl crate::robot::Planner for Pomcp {
    fn plan(
        &self,
        game: &mut dyn Model,
        turn: usize,
        state: StateId,
        belief: &Belief,
        seed: u64,
        run: Run<'_>,
    ) -> Result<crate::robot::Planned> {
        let search = self.clone().with_seed(seed).search(game, turn, state, belief, run)?;
        Ok(crate::robot::Planned::new(search.robot_action, search.human_frequencies(), search.value))
    }
}

impl Pomcp {
    /// POMCP with this simulated human: exploration constant 1, 10 000 simulations, the
    /// literal rollout, seed 0, the literal prior with 1 virtual visit.
    pub fn new(human: HumanModel) -> Self {
        let (budget, rollout, max_depth, prepared) = (Budget::Simulations(10_000), Rollout::default(), None, None);
        let (exploration, seed, progress_interval, prior_visits) = (1.0, 0, 1000, 1.0);
        Self { human, exploration, budget, rollout, seed, max_depth, progress_interval, prior_visits, prepared }
    }

    /// The UCB1 exploration constant `c ≥ 0` (for the robot and the rational human).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite `c`.
    pub fn with_exploration(self, c: f64) -> Result<Self> {
        check_param(c.is_finite() && c >= 0.0, "exploration", c, "a finite UCB constant ≥ 0")?;
        Ok(Self { exploration: c, ..self })
    }

    /// The budget.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for zero simulations or zero time.
    pub fn with_budget(self, budget: Budget) -> Result<Self> {
        let zero = match budget {
            Budget::Simulations(n) => n == 0,
            Budget::Time(d) => d.is_zero(),
        };
        check_param(!zero, "budget", 0.0, "at least one simulation")?;
        Ok(Self { budget, ..self })
    }

    /// The rollout policy.
    pub fn with_rollout(self, rollout: Rollout) -> Self {
        Self { rollout, ..self }
    }

    /// The seed of the search's random number generator.
    pub fn with_seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The depth limit for games without a horizon (default: the smallest `d` with
    /// `γ^d < 10^-3`, at most 10 000).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    pub fn with_max_depth(self, depth: usize) -> Result<Self> {
        check_param(depth != 0, "max_depth", 0.0, "a depth of at least 1")?;
        Ok(Self { max_depth: Some(depth), ..self })
    }

    /// How often (in simulations) the observer is told the progress; it is also told at
    /// the end.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
    pub fn with_progress_interval(self, every: u64) -> Result<Self> {
        check_param(every != 0, "progress_interval", 0.0, "at least 1")?;
        Ok(Self { progress_interval: every, ..self })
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
    pub fn with_literal_prior(self, visits: f64) -> Result<Self> {
        let expected = "a finite number of virtual visits ≥ 0";
        check_param(visits.is_finite() && visits >= 0.0, "prior_visits", visits, expected)?;
        Ok(Self { prior_visits: visits, ..self })
    }

    /// The simulated human.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }

    /// Searches from turn `turn`, state `state` and belief `belief` of any [`Model`]:
    /// compiled tables (`&Tables` or `&CompiledGame`), or a [`GenerativeGame`] read as the
    /// search reaches it (`&mut game`; [`GenerativeGame::discover`] gives a user state's
    /// id). The search keeps to `run`'s limits (by default the model's) and reports to its
    /// observer every `progress_interval` simulations and at the end. See [`Pomcp`] for
    /// the errors.
    ///
    /// On compiled tables the literal table is the one set with
    /// [`with_literal_table`](Self::with_literal_table), or else the part the search
    /// reaches, computed lazily, with the same numbers.
    ///
    /// On a model without tables, the search reads only what it reaches: the actions of
    /// each state a simulation stands on and the reward and next state of each pair it
    /// plays, sampled where the model only samples ([`Model::sample_next`]). With a listed
    /// transition it is the search on the compiled game from the same point, simulation
    /// for simulation, up to the renaming of the states (`tests/generative.rs`). A planner
    /// that needs the literal human's table ([`needs_literal`](Self::needs_literal)) or a
    /// custom rollout searches the model's [`subgame`](Model::subgame) below the root
    /// instead, compiled: the literal `Q_lit(t, s)` depends on every state play from
    /// `(t, s)` can reach before the horizon. A game without a horizon is searched to
    /// [`with_max_depth`](Self::with_max_depth), or to the depth where `γ^d < 10^-3`.
    ///
    /// # Errors
    /// Those of [`Pomcp`]; with a table set by
    /// [`with_literal_table`](Self::with_literal_table), [`Error::WrongGame`] if it was
    /// computed for other tables and [`Error::Unsupported`] if with another choice rule or
    /// on a model without tables; the model's errors for any state or pair the search
    /// reaches (for a [`GenerativeGame`]: invalid actions, transition or reward,
    /// [`Error::TooManyStates`], the cache's memory budget) and those of its subgame;
    /// [`Error::Cancelled`] when the run's observer stops it.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::game::GenerativeGame;
    /// use cirl::solver::{Budget, Pomcp, Progress, Rollout};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let p = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
    ///     .with_budget(Budget::Simulations(3000))?
    ///     .with_progress_interval(1000)?
    ///     .with_seed(7);
    /// let mut seen = Vec::new();
    /// let mut watch = |pr: &Progress| seen.push(pr.done);
    /// let a = p.search(&game, 0, t.initial_state(), t.prior(), Run::default().with_observer(&mut watch))?;
    /// assert_eq!(seen, vec![1000, 2000, 3000, 3000]);
    /// assert_eq!(a, p.search(&**t, 0, t.initial_state(), t.prior(), Run::default())?); // same seed, same tree
    /// // 8 ingredients, up to 20 of each: about 3.8·10^10 states, read on demand.
    /// let big = CountChefWorld::new(8, 20, vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]], 2)?;
    /// let mut lazy = GenerativeGame::new(&big)?;
    /// let generative = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
    ///     .with_rollout(Rollout::Uniform)
    ///     .with_literal_prior(0.0)?
    ///     .with_budget(Budget::Simulations(2000))?;
    /// let (s0, b0) = (lazy.initial_state(), lazy.prior().clone());
    /// let search = generative.search(&mut lazy, 0, s0, &b0, Run::default())?;
    /// assert_eq!(search.simulations, 2000);
    /// assert!(lazy.num_expanded() <= 46); // the root and the 45 states of turn 1 at most
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn search<M: Model>(
        &self,
        mut game: M,
        turn: usize,
        state: StateId,
        belief: &Belief,
        mut run: Run<'_>,
    ) -> Result<Search> {
        let limits = run.limits().copied().unwrap_or_else(|| game.limits());
        if let Some(tables) = game.tables() {
            return self.search_tables(tables, turn, state, belief, limits, run.observer());
        }
        self.check_literal_model()?;
        if self.prepared.is_some() {
            let reason = "the table belongs to compiled tables; search those";
            return Err(unsupported("a prepared literal table on a model without tables", reason));
        }
        if self.needs_literal() || matches!(self.rollout, Rollout::Custom(_)) {
            let sub = game.subgame(state, turn)?.ok_or_else(|| Error::Unsupported {
                what: "a POMCP search that needs compiled tables on this model",
                reason: format!(
                    "the literal human, rollout or prior, or a custom rollout, reads the game below the root, \
                     and the model gives no subgame; use a Boltzmann or rational human, Rollout::Uniform or None, \
                     and with_literal_prior(0.0) (this planner: {} human, {} rollout, literal prior {})",
                    match self.human.kind() {
                        HumanKind::Pedagogic => "pedagogic",
                        HumanKind::Literal => "literal",
                    },
                    match self.rollout {
                        Rollout::None => "no",
                        Rollout::Uniform => "uniform",
                        Rollout::Literal => "literal",
                        Rollout::Custom(_) => "a custom",
                    },
                    self.prior_visits
                ),
            })?;
            return self.search_tables(&sub, 0, sub.initial_state(), belief, limits, run.observer());
        }
        let nt = game.num_objectives();
        crate::game::check_point("search root", (turn, state, belief.as_slice()), nt, game.horizon(), |s| {
            game.is_terminal(s)
        })?;
        self.run(&mut game, None, (turn, state), belief, None, limits, run.observer())
    }

    /// The same planner searching with `table`, computed once by [`prepare`](Self::prepare)
    /// and shared by every search (cheap to clone); each search checks that it fits its
    /// game and the planner's rule. The searches are those with a table computed afresh,
    /// bit for bit.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t: &cirl::game::Tables = game.tables();
    /// let p = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).with_budget(Budget::Simulations(2000))?;
    /// let shared = p.clone().with_literal_table(p.prepare(t)?.expect("a pedagogic planner reads it"));
    /// let (s0, b0) = (t.initial_state(), t.prior());
    /// assert_eq!(shared.search(t, 0, s0, b0, Run::default())?, p.search(t, 0, s0, b0, Run::default())?);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_literal_table(self, table: LiteralHuman) -> Self {
        Self { prepared: Some(Arc::new(table)), ..self }
    }

    /// The search on compiled tables ([`search`](Self::search)).
    fn search_tables(
        &self,
        tables: &Tables,
        t: usize,
        s: StateId,
        b: &Belief,
        limits: Limits,
        observer: &mut dyn Observer,
    ) -> Result<Search> {
        if let Some(table) = &self.prepared {
            return self.search_prepared(tables, Some(table), t, s, b, limits, observer);
        }
        tables.check_point("search root", t, s, b.as_slice(), tables.horizon())?;
        self.check_literal_model()?;
        if self.needs_literal() && tables.horizon().is_some() && !self.human.is_given() {
            // The literal table computed lazily: only the (t, s) the search touches, with
            // the same numbers as the eager table.
            let lazy = LazyLiteral::new(tables, self.human.rule().clone(), &limits)?;
            return self.run(tables, Some(LiteralSource::Lazy(&lazy, tables)), (t, s), b, None, limits, observer);
        }
        let literal = self.prepare_in(tables, &limits)?;
        self.search_prepared(tables, literal.as_ref(), t, s, b, limits, observer)
    }

    /// Whether this planner's searches use the literal human's table: the literal model,
    /// a literal rollout, or the literal prior.
    pub fn needs_literal(&self) -> bool {
        self.human.kind() == HumanKind::Literal || matches!(self.rollout, Rollout::Literal) || self.prior_visits > 0.0
    }

    /// The whole literal human's table ([`LiteralHuman::new`] with the simulated human's
    /// rule) if the planner [needs it](Self::needs_literal), else `None`. Pass it to
    /// [`with_literal_table`](Self::with_literal_table) to share one table across searches.
    /// [`search`](Self::search) itself computes only the part it reaches, lazily, in a game
    /// with a horizon. The numbers are the same, and the searches are identical.
    ///
    /// # Errors
    /// Those of [`LiteralHuman::new`]; [`Error::Unsupported`] for a human with the
    /// team-optimal literal model ([`LiteralModel::TeamOptimal`]), which POMCP does not
    /// simulate: its literal rollout and prior read the table's Q as the game's own value.
    pub fn prepare(&self, tables: &Tables) -> Result<Option<LiteralHuman>> {
        self.prepare_in(tables, &Limits::default())
    }

    /// [`prepare`](Self::prepare) within `limits`.
    pub(crate) fn prepare_in(&self, tables: &Tables, limits: &Limits) -> Result<Option<LiteralHuman>> {
        self.check_literal_model()?;
        if !self.needs_literal() {
            return Ok(None);
        }
        if self.human.is_given() {
            // A given human's own table (the numbers are the user's; nothing to compute).
            return Ok(Some(self.human.literal_table(tables, limits)?));
        }
        Ok(Some(LiteralHuman::new_in(tables, self.human.rule().as_ref(), limits)?.keeping(self.human.rule())))
    }

    /// [`Error::Unsupported`] unless the human's literal table is the time-indexed one.
    pub(crate) fn check_literal_model(&self) -> Result<()> {
        match self.human.literal_model() {
            LiteralModel::TimeIndexed => Ok(()),
            LiteralModel::TeamOptimal { discount } => Err(Error::Unsupported {
                what: "POMCP with the team-optimal literal model",
                reason: format!(
                    "the team-optimal literal model (γ_H = {discount}): the literal rollout and prior read the literal \
                     table's Q as the game's value; use an exact solver"
                ),
            }),
        }
    }

    /// The search on compiled tables with a literal table computed beforehand
    /// ([`prepare`](Self::prepare), [`with_literal_table`](Self::with_literal_table)), checked
    /// to fit the tables and the planner's rule.
    #[allow(clippy::too_many_arguments)] // one search's inputs: its game, table, root and run
    fn search_prepared(
        &self,
        tables: &Tables,
        literal: Option<&LiteralHuman>,
        t: usize,
        s: StateId,
        b: &Belief,
        limits: Limits,
        observer: &mut dyn Observer,
    ) -> Result<Search> {
        tables.check_point("search root", t, s, b.as_slice(), tables.horizon())?;
        self.check_literal_model()?;
        let literal = if self.needs_literal() {
            let lit = literal.ok_or(Error::EmptySet { what: "literal human table", context: None })?;
            crate::error::check_fingerprint("the literal human's table", tables.fingerprint(), lit.fingerprint())?;
            let rule = self.human.rule_id();
            if lit.rule() != rule {
                let reason = format!("the table was computed with {}, the planner's human uses {rule}", lit.rule());
                return Err(unsupported("a literal table of another choice rule", reason));
            }
            if lit.model() != LiteralModel::TimeIndexed {
                let reason = "POMCP's rollout and prior need the time-indexed table (LiteralHuman::new)";
                return Err(unsupported("a team-optimal literal table in POMCP", reason));
            }
            Some(LiteralSource::Table(lit))
        } else {
            None
        };
        self.run(tables, literal, (t, s), b, None, limits, observer)
    }

    /// The search on a game read on demand ([`search`](Self::search)).
    #[allow(clippy::too_many_arguments)] // one search's inputs: its game, root, tree and run
    pub(crate) fn run<M: Model>(
        &self,
        model: M,
        literal: Option<LiteralSource<'_>>,
        (t, s): (usize, StateId),
        b: &Belief,
        tree: Option<search::Tree>,
        limits: Limits,
        observer: &mut dyn Observer,
    ) -> Result<Search> {
        let depth_limit = match (model.horizon(), self.max_depth) {
            (Some(h), _) => h - t,
            (None, Some(d)) => d,
            (None, None) => {
                let g = model.discount();
                if g <= 0.0 { 1 } else { ((1e-3f64).ln() / g.ln()).ceil().clamp(1.0, 10_000.0) as usize }
            }
        };
        let run = search::Run::new(self, model, literal, depth_limit, b.as_slice(), limits);
        match tree {
            Some(tree) => run.with_tree(tree)?.run(t, s.index(), observer),
            None => run.run(t, s.index(), observer),
        }
    }
}
