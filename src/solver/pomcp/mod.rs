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

use model::Model;
pub use robot::PomcpRobot;
pub use rollout::{Rollout, RolloutFn};
pub use search::Search;
pub use tree::ActionValue;

use std::time::Duration;

use crate::belief::Belief;
use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, GenerativeGame, StateId, Tables};
use crate::human::literal::{LazyLiteral, LiteralSource};
use crate::human::{HumanKind, HumanModel, LiteralHuman, LiteralModel};
use crate::solver::Observer;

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
}

impl Pomcp {
    /// POMCP with this simulated human: exploration constant 1, 10 000 simulations, the
    /// literal rollout, seed 0, the literal prior with 1 virtual visit.
    pub fn new(human: HumanModel) -> Self {
        Self {
            human,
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
    pub fn with_rollout(mut self, rollout: Rollout) -> Self {
        self.rollout = rollout;
        self
    }

    /// The seed of the search's random number generator.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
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
    pub fn with_max_depth(mut self, depth: usize) -> Result<Self> {
        if depth == 0 {
            return Err(Error::InvalidParameter { name: "max_depth", value: 0.0, expected: "a depth of at least 1" });
        }
        self.max_depth = Some(depth);
        Ok(self)
    }

    /// How often (in simulations) the observer is told the progress; it is also told at
    /// the end.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0.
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

    /// The simulated human.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }

    /// Searches from a compiled game's root `(0, s0, b0)`. See [`Pomcp`] for the errors.
    pub fn search_game<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<Search> {
        let t = game.tables();
        self.search(t, 0, t.initial_state(), t.prior())
    }

    /// Searches from turn `t`, state `s` and belief `b`. See [`Pomcp`] for the errors.
    pub fn search(&self, tables: &Tables, t: usize, s: StateId, b: &Belief) -> Result<Search> {
        self.search_observed(tables, t, s, b, &mut ())
    }

    /// [`Pomcp::search`], reporting progress every `progress_interval` simulations and at
    /// the end.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp, Progress};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let p = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
    ///     .with_budget(Budget::Simulations(3000))?
    ///     .with_progress_interval(1000)?
    ///     .with_seed(7);
    /// let mut seen = Vec::new();
    /// let a = p.search_observed(t, 0, t.initial_state(), t.prior(), &mut |pr: &Progress| seen.push(pr.done))?;
    /// assert_eq!(seen, vec![1000, 2000, 3000, 3000]);
    /// assert_eq!(a, p.search(t, 0, t.initial_state(), t.prior())?); // the same seed, the same tree
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn search_observed(
        &self,
        tables: &Tables,
        t: usize,
        s: StateId,
        b: &Belief,
        observer: &mut dyn Observer,
    ) -> Result<Search> {
        tables.check_point("search root", t, s, b.as_slice(), tables.horizon())?;
        self.check_literal_model()?;
        if self.needs_literal() && tables.horizon().is_some() {
            // The literal table computed lazily: only the (t, s) the search touches, with
            // the same numbers as the eager table.
            let lazy = LazyLiteral::new(tables, self.human.rule().clone())?;
            return self.run(tables, Some(LiteralSource::Lazy(&lazy, tables)), (t, s), b, None, observer);
        }
        let literal = self.prepare(tables)?;
        self.search_prepared(tables, literal.as_ref(), t, s, b, observer)
    }

    /// Whether this planner's searches use the literal human's table: the literal model,
    /// a literal rollout, or the literal prior.
    pub fn needs_literal(&self) -> bool {
        self.human.kind() == HumanKind::Literal || matches!(self.rollout, Rollout::Literal) || self.prior_visits > 0.0
    }

    /// The whole literal human's table ([`LiteralHuman::new`] with the simulated human's
    /// rule) if the planner [needs it](Self::needs_literal), else `None`. Pass it to
    /// [`search_prepared`](Self::search_prepared) to share one table across searches.
    /// [`search`](Self::search) itself computes only the part it reaches, lazily, in a game
    /// with a horizon. The numbers are the same, and the searches are identical.
    ///
    /// # Errors
    /// Those of [`LiteralHuman::new`]; [`Error::Unsupported`] for a human with the
    /// team-optimal literal model ([`LiteralModel::TeamOptimal`]), which POMCP does not
    /// simulate: its literal rollout and prior read the table's Q as the game's own value.
    pub fn prepare(&self, tables: &Tables) -> Result<Option<LiteralHuman>> {
        self.check_literal_model()?;
        if !self.needs_literal() {
            return Ok(None);
        }
        Ok(Some(LiteralHuman::new(tables, self.human.rule().as_ref())?.keeping(self.human.rule())))
    }

    /// [`Error::Unsupported`] unless the human's literal table is the time-indexed one.
    fn check_literal_model(&self) -> Result<()> {
        match self.human.literal_model() {
            LiteralModel::TimeIndexed => Ok(()),
            other => Err(Error::Unsupported {
                what: "POMCP with the team-optimal literal model",
                reason: format!(
                    "{other:?}: the literal rollout and prior read the literal table's Q as the game's value; use an exact solver"
                ),
            }),
        }
    }

    /// [`search_observed`](Self::search_observed) with the literal table computed
    /// beforehand by [`prepare`](Self::prepare): the same search, bit for bit.
    ///
    /// # Errors
    /// As [`search_observed`](Self::search_observed); [`Error::WrongGame`] if `literal`
    /// was computed for other tables; [`Error::Unsupported`] if it was computed with another choice rule;
    /// [`Error::EmptySet`] if the planner needs a table and `literal` is `None`.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::{Budget, Pomcp};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let p = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).with_budget(Budget::Simulations(2000))?;
    /// let literal = p.prepare(t)?; // once
    /// let a = p.search_prepared(t, literal.as_ref(), 0, t.initial_state(), t.prior(), &mut ())?;
    /// assert_eq!(a, p.search(t, 0, t.initial_state(), t.prior())?);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn search_prepared(
        &self,
        tables: &Tables,
        literal: Option<&LiteralHuman>,
        t: usize,
        s: StateId,
        b: &Belief,
        observer: &mut dyn Observer,
    ) -> Result<Search> {
        tables.check_point("search root", t, s, b.as_slice(), tables.horizon())?;
        self.check_literal_model()?;
        let literal = if self.needs_literal() {
            let lit = literal.ok_or(Error::EmptySet { what: "literal human table", context: None })?;
            if lit.fingerprint() != tables.fingerprint() {
                return Err(Error::WrongGame {
                    what: "the literal human's table",
                    expected: tables.fingerprint(),
                    found: lit.fingerprint(),
                });
            }
            let rule = crate::human::RuleId::of(self.human.rule().as_ref());
            if lit.rule() != rule {
                return Err(Error::Unsupported {
                    what: "a literal table of another choice rule",
                    reason: format!("the table was computed with {}, the planner's human uses {rule}", lit.rule()),
                });
            }
            if lit.model() != LiteralModel::TimeIndexed {
                return Err(Error::Unsupported {
                    what: "a team-optimal literal table in POMCP",
                    reason: "POMCP's rollout and prior need the time-indexed table (LiteralHuman::new)".to_string(),
                });
            }
            Some(LiteralSource::Table(lit))
        } else {
            None
        };
        self.run(tables, literal, (t, s), b, None, observer)
    }

    /// Searches from `state` at turn `t` with belief `b` on a game discovered as the search
    /// reaches it ([`GenerativeGame`]): the actions of each state a simulation stands on,
    /// and the rewards and transition of each (state, a_R, a_H) pair it plays, are read
    /// from the user's game, checked and cached the first time, and nothing else is. The
    /// search is the one [`search`](Self::search) runs on the compiled game from the same
    /// point, simulation for simulation, up to the renaming of the states
    /// (`tests/generative.rs`); its [`StateId`]s and action ids are the generative game's,
    /// which maps them back to the user's types.
    ///
    /// The planner must not need the literal human's table
    /// ([`needs_literal`](Self::needs_literal)): its `Q_lit(t, s)` depends on every state
    /// play from `(t, s)` can reach before the horizon, which is what a generative search
    /// avoids reading. So the simulated human is Boltzmann or rational, the rollout is
    /// [`Rollout::None`] or [`Rollout::Uniform`] (a custom rollout reads compiled tables),
    /// and the literal prior is off (`with_literal_prior(0.0)`). For a search with the literal table on a game too
    /// large to compile, compile the part below the root with
    /// [`CompiledGame::local`](crate::game::CompiledGame::local).
    ///
    /// A game without a horizon is searched to [`with_max_depth`](Self::with_max_depth),
    /// or to the depth where `γ^d < 10^-3`, however many states that reaches.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for a planner that needs the literal table; the errors of
    /// [`search`](Self::search) for the root and the belief, and of its budgets; the errors
    /// of reading [`GenerativeGame`] for any state or pair the search reaches (invalid
    /// actions, transition or reward, [`Error::TooManyStates`], the cache's memory
    /// budget), which end the search. [`Error::Unsupported`] also for a custom rollout,
    /// which reads compiled tables.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::game::GenerativeGame;
    /// use cirl::solver::{Budget, Pomcp, Rollout};
    /// // 8 ingredients, up to 20 of each: about 3.8·10^10 states.
    /// let big = CountChefWorld::new(8, 20, vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]], 2)?;
    /// let mut game = GenerativeGame::new(&big)?;
    /// let pomcp = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
    ///     .with_rollout(Rollout::Uniform)
    ///     .with_literal_prior(0.0)?
    ///     .with_budget(Budget::Simulations(2000))?;
    /// let (s0, b0) = (big.initial_state(), game.prior().clone());
    /// let search = pomcp.search_generative(&mut game, 0, &s0, &b0)?;
    /// let root = game.state_id(&s0).unwrap();
    /// println!("{:?}", game.robot_action(root, search.robot_action)?); // the user's action type
    /// assert_eq!(search.simulations, 2000);
    /// println!("{} states read, {} expanded", game.num_states(), game.num_expanded());
    /// assert!(game.num_expanded() <= 46); // the root and the 45 states of turn 1 at most
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn search_generative<G: CirlGame>(
        &self,
        game: &mut GenerativeGame<G>,
        t: usize,
        state: &G::State,
        b: &Belief,
    ) -> Result<Search> {
        self.search_generative_observed(game, t, state, b, &mut ())
    }

    /// [`search_generative`](Self::search_generative), reporting progress every
    /// `progress_interval` simulations and at the end.
    ///
    /// # Errors
    /// As [`search_generative`](Self::search_generative).
    pub fn search_generative_observed<G: CirlGame>(
        &self,
        game: &mut GenerativeGame<G>,
        t: usize,
        state: &G::State,
        b: &Belief,
        observer: &mut dyn Observer,
    ) -> Result<Search> {
        self.check_literal_model()?;
        if self.needs_literal() {
            return Err(Error::Unsupported {
                what: "a generative POMCP search that needs the literal human's table",
                reason: format!(
                    "the literal human, rollout or prior reads Q_lit, which depends on every state below the root; \
                     use a Boltzmann or rational human, Rollout::Uniform or None, and with_literal_prior(0.0), \
                     or CompiledGame::local (this planner: {:?} human, {:?} rollout, literal prior {})",
                    self.human.kind(),
                    self.rollout,
                    self.prior_visits
                ),
            });
        }
        if matches!(self.rollout, Rollout::Custom(_)) {
            return Err(Error::Unsupported {
                what: "a custom rollout in a generative POMCP search",
                reason: "a custom rollout reads the compiled tables, which a generative game does not have; \
                         use Rollout::Uniform or None, or CompiledGame::local"
                    .to_string(),
            });
        }
        let s = game.discover(state)?;
        // The root's turn, state and belief (its terminal flag is known on discovery), before
        // the search reads its actions.
        game.check_point(t, s, b.as_slice())?;
        self.run(game, None, (t, s), b, None, observer)
    }

    /// The search itself from the root `(t, s)` with belief `b`, with the literal table (if
    /// the planner needs one) checked, from a kept tree rooted there if there is one.
    pub(crate) fn run<M: Model>(
        &self,
        model: M,
        literal: Option<LiteralSource<'_>>,
        (t, s): (usize, StateId),
        b: &Belief,
        tree: Option<search::Tree>,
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
        let run = search::Run::new(self, model, literal, depth_limit, b.as_slice());
        match tree {
            Some(tree) => run.with_tree(tree)?.run(t, s.index(), observer),
            None => run.run(t, s.index(), observer),
        }
    }
}
