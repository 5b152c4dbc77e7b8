//! A robot that replans with POMCP every turn.

use std::sync::Arc;

use nalgebra::DVector;

use super::search::Tree;
use super::{Pomcp, Search};
use crate::belief::Belief;
use crate::error::{Error, Result};
use crate::game::{HumanActionId, Model, RobotActionId, StateId, Tables};
use crate::human::LiteralHuman;
use crate::human::literal::{LazyLiteral, LiteralSource};
use crate::robot::Robot;

/// Replans online with [`Pomcp`]: a fresh search from `(t, s, b)` every turn (seeded
/// with the robot's seed plus the turn; [`with_tree_reuse`](Self::with_tree_reuse) starts
/// it from the last turn's subtree instead), and the belief update (eq. 2, off-path rule) with
/// the simulated human's action frequencies at the chosen action
/// ([`super::Search::human_frequencies`]) as the likelihood. Its literal table is kept
/// across turns and episodes of a game. In a game with a horizon the table is lazy: the
/// robot computes a state's part the first time one of its searches reaches it.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans, seeded};
/// use cirl::solver::{Budget, Pomcp, PomcpRobot};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let human = HumanModel::pedagogic(Rational);
/// let planner = Pomcp::new(human).with_budget(Budget::Simulations(2000))?;
/// let mut robot = PomcpRobot::new(planner, 1);
/// let mut lit = humans::Literal::rule(Rational);
/// let ep = closed_loop(&game, &mut robot, &mut lit, &vec![2, 0, 2], None, &mut seeded(0))?;
/// assert_eq!(ep.steps.len(), 2);
/// assert!(robot.last_value().is_some());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct PomcpRobot {
    planner: Pomcp,
    seed: u64,
    belief: Belief,
    /// The literal table of the game last played, kept across turns and episodes.
    literal: Option<Prepared>,
    /// Whether the next turn's search starts from this turn's subtree.
    reuse: bool,
    /// The last search: its action, value and the likelihood `observe` reads. Shared, so
    /// that the clones of the robot that `eval::evaluate_robot` makes at every branch do
    /// not copy the tree.
    search: Option<Arc<Search>>,
    /// The subtree kept for the next turn's search (with `reuse`), after `observe`, with
    /// the fingerprint of the game it was searched in.
    kept: Option<(u64, Tree)>,
}

/// A [`PomcpRobot`]'s literal table: lazy for a game with a horizon (only the states its
/// searches touch are computed, once), eager for a stationary one.
#[derive(Debug, Clone)]
enum Prepared {
    Table(Arc<LiteralHuman>),
    Lazy(Arc<LazyLiteral>),
}

impl Prepared {
    fn fingerprint(&self) -> u64 {
        match self {
            Prepared::Table(l) => l.fingerprint(),
            Prepared::Lazy(l) => l.fingerprint(),
        }
    }

    fn source<'a>(&'a self, tables: &'a Tables) -> LiteralSource<'a> {
        match self {
            Prepared::Table(l) => LiteralSource::Table(l),
            Prepared::Lazy(l) => LiteralSource::Lazy(l, tables),
        }
    }
}

impl PomcpRobot {
    /// A robot with the planner's settings; `seed` seeds turn 0's search. Its belief is
    /// the game's prior once [`reset`](Robot::reset).
    pub fn new(planner: Pomcp, seed: u64) -> Self {
        let belief = Belief::trusted(DVector::zeros(0));
        Self { planner, seed, belief, literal: None, reuse: false, search: None, kept: None }
    }

    /// The same robot, reusing the search tree between turns (off by default): after it
    /// acts and observes the human's answer `a_H` and the next state `s'`, its next search
    /// starts from the subtree below (chosen `a_R`, `a_H`, `s'`) of its last one and adds
    /// the budget's simulations to those already there (Silver and Veness's POMCP). The
    /// subtree's statistics were gathered with θ drawn from the last turn's belief, of
    /// which the simulations through that node are a sample of the posterior; the new
    /// ones draw θ from the robot's updated belief, and the literal priors are
    /// recomputed with it. An episode's first search, and a turn whose answer no
    /// simulation reached, start from an empty tree, and so does a search in another game
    /// or from another `(t, s)` than the kept subtree's. Turn it on for better decisions at
    /// the same budget per turn; it does not make a turn faster, and it changes the
    /// searches (not the crate's defaults).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::eval::{closed_loop, humans, seeded};
    /// use cirl::solver::{Budget, Pomcp, PomcpRobot};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let planner = Pomcp::new(HumanModel::pedagogic(Rational)).with_budget(Budget::Simulations(2000))?;
    /// let mut robot = PomcpRobot::new(planner, 1).with_tree_reuse(true);
    /// let mut lit = humans::Literal::rule(Rational);
    /// closed_loop(&game, &mut robot, &mut lit, &vec![2, 0, 2], None, &mut seeded(0))?;
    /// // The last turn's search added 2000 simulations to a kept subtree.
    /// let last = robot.last_search().unwrap();
    /// assert_eq!(last.simulations, 2000);
    /// assert!(last.actions.iter().map(|a| a.visits).sum::<u64>() > 2000);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_tree_reuse(mut self, reuse: bool) -> Self {
        self.reuse = reuse;
        self.kept = None;
        self
    }

    /// The last turn's search (its root statistics and tree), `None` before the first. The
    /// robot holds it until its next search or [`reset`](Robot::reset).
    pub fn last_search(&self) -> Option<&Search> {
        self.search.as_deref()
    }

    /// The same robot with another seed for its searches. It keeps its literal table, so
    /// that a robot reseeded for every episode of a game computes each part of the table
    /// once. For a game with a horizon the table is lazy: only the states its searches
    /// reach are computed.
    pub fn with_seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }

    /// The last search's value estimate and standard error.
    pub fn last_value(&self) -> Option<(f64, Option<f64>)> {
        self.search.as_ref().map(|s| (s.value, s.std_error))
    }
}

impl Robot for PomcpRobot {
    fn reset(&mut self, game: &dyn Model) -> Result<()> {
        self.belief = game.prior().clone();
        self.search = None;
        self.kept = None;
        Ok(())
    }

    /// Searches from `(t, s)` with the robot's belief, seeded `seed + t`. On compiled
    /// tables the literal table is computed once per game (lazily, for a game with a
    /// horizon); on a model without tables the search is [`Pomcp::search`]'s, on the
    /// subgame below `s` when the planner needs the literal table.
    fn act(&mut self, game: &mut dyn Model, t: usize, s: StateId) -> Result<RobotActionId> {
        let planner = self.planner.clone().with_seed(self.seed.wrapping_add(t as u64));
        let limits = game.limits();
        let Some(tables) = game.tables() else {
            self.kept = None;
            let search = planner.search(game, t, s, &self.belief, crate::solver::Run::default())?;
            let action = search.robot_action;
            self.search = Some(Arc::new(search));
            return Ok(action);
        };
        tables.check_point("search root", t, s, self.belief.as_slice(), tables.horizon())?;
        self.planner.check_literal_model()?;
        if self.planner.needs_literal() && self.literal.as_ref().is_none_or(|l| l.fingerprint() != tables.fingerprint())
        {
            self.literal = Some(match tables.horizon() {
                Some(_) if !self.planner.human.is_given() => {
                    Prepared::Lazy(Arc::new(LazyLiteral::new(tables, self.planner.human.rule().clone(), &limits)?))
                }
                _ => match self.planner.prepare_in(tables, &limits)? {
                    Some(table) => Prepared::Table(Arc::new(table)),
                    None => return Err(Error::EmptySet { what: "literal human table", context: None }),
                },
            });
        }
        let literal = self.literal.as_ref().filter(|_| planner.needs_literal()).map(|l| l.source(tables));
        // A kept subtree of another game or for another root (a robot driven by hand) is
        // dropped.
        let kept = self.kept.take().and_then(|(fingerprint, tree)| {
            (fingerprint == tables.fingerprint() && tree.root() == Some((t, s.index()))).then_some(tree)
        });
        let search = planner.run(tables, literal, (t, s), &self.belief, kept, limits, &mut ())?;
        let action = search.robot_action;
        self.search = Some(Arc::new(search));
        Ok(action)
    }

    fn observe(&mut self, game: &dyn Model, _: usize, _: StateId, h: HumanActionId, next: StateId) -> Result<()> {
        let frequencies = self.search.as_ref().map(|search| search.human_frequencies());
        self.belief = crate::robot::online::observe_answer(game, &self.belief, frequencies.as_ref(), h, next)?;
        // A tree is kept on compiled tables only: a search of a subgame names its states
        // otherwise.
        if let (true, Some(tables), Some(search)) = (self.reuse, game.tables(), &self.search) {
            self.kept = search.subtree(h.index(), next.index()).map(|tree| (tables.fingerprint(), tree));
        }
        Ok(())
    }

    fn belief(&self) -> &Belief {
        &self.belief
    }
}
