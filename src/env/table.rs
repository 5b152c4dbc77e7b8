//! A robot whose action is a table of the environment's observation: what a tabular
//! learner ends with, and what any policy of (turn, state, last human action) is.

use std::sync::Arc;

use super::Actions;
use crate::belief::Belief;
use crate::error::{Error, Result};
use crate::eval::SimRng;
use crate::game::{CirlGame, CompiledGame, HumanActionId, Model, RobotActionId, StateId};
use crate::robot::Robot;

/// `local` at a terminal state (never played).
const TERMINAL: u32 = u32::MAX;
/// `local` of an entry that is not an action of its state.
const NOT_AN_ACTION: u32 = u32::MAX - 1;
/// The bytes counted for one entry that is not an action (its place in a `BTreeMap`).
const BAD_ENTRY_BYTES: u64 = 64;

/// A robot that plays `table[t][s][h]` at turn `t` in state `s`, where `h` is 0 at the
/// first turn and else 1 + the union index of the human's last action
/// ([`Actions::human`]); each entry is a union index of a robot action
/// ([`Actions::robot`]), the indices of [`VecEnv`](super::VecEnv)'s observations and
/// actions. Its belief is the prior: it does not keep one. [`evaluate_robot`](crate::eval::evaluate_robot)
/// gives its exact value against any simulated human.
///
/// # Example
/// The robot that always plays the union's first action its state allows, against the
/// pragmatic robot's value (Table 1, the pedagogic human at β = 5):
/// ```
/// use cirl::prelude::*;
/// use cirl::env::{Actions, TableRobot};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let (robot, human) = (Actions::robot(&game)?, Actions::human(&game)?);
/// let t = game.tables();
/// let (turns, ns, nh) = (t.horizon().unwrap(), t.num_states(), human.len() + 1);
/// let mut table = vec![0; turns * ns * nh];
/// for s in t.states() {
///     let first = robot.of_state(s)?.iter().copied().min().unwrap_or(0);
///     for k in 0..turns {
///         for h in 0..nh {
///             table[(k * ns + s.index()) * nh + h] = first as i64;
///         }
///     }
/// }
/// let table = TableRobot::new(&game, &table)?;
/// let beta = Boltzmann::new(5.0)?;
/// let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
/// let her = humans::Equilibrium::new(&cirl, LiteralHuman::new(t, &beta)?);
/// let mine = evaluate_robot(&game, &table, &her)?.expected;
/// assert!(mine < cirl.expected_value());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct TableRobot {
    /// The table, shared by the clones an exact evaluation makes at every history.
    table: Arc<Table>,
    /// The observation's last human action, `h` above.
    last: usize,
    /// The generator a stochastic table's [`Robot::act`] draws with.
    rng: SimRng,
}

/// A [`TableRobot`]'s entries and the game they belong to.
#[derive(Debug)]
struct Table {
    /// `local[(t·S + s)·H + h]`: the state's own id of the entry's action (`u32::MAX` at a
    /// terminal state, [`NOT_AN_ACTION`] for an entry that is not an action; 0 in a
    /// stochastic table).
    local: Vec<u32>,
    /// A stochastic table's distributions: `probs[k·A..(k + 1)·A]` for entry `k`, over the
    /// `A` robot actions of the union.
    probs: Option<Vec<f64>>,
    states: usize,
    human_width: usize,
    /// Each state's robot actions' union indices: `robot[robot_offsets[s]..robot_offsets[s + 1]]`.
    robot: Vec<usize>,
    robot_offsets: Vec<usize>,
    robot_width: usize,
    /// Each state's human actions' union indices, as `robot`.
    human: Vec<usize>,
    human_offsets: Vec<usize>,
    /// The entries that are not actions of their state, by cell (for the error if played).
    bad: std::collections::BTreeMap<usize, i64>,
    prior: Belief,
    fingerprint: u64,
}

/// The union indices of each state's actions, flattened, and each state's offsets.
fn unions<A: Clone + Eq>(t: &crate::game::Tables, actions: &Actions<A>) -> Result<(Vec<usize>, Vec<usize>)> {
    let mut offsets = vec![0];
    let mut globals = Vec::new();
    for s in t.states() {
        globals.extend_from_slice(actions.of_state(s)?);
        offsets.push(globals.len());
    }
    Ok((globals, offsets))
}

impl TableRobot {
    /// The robot of `table`, of `horizon × |S| × (|union of human actions| + 1)` entries,
    /// turn-major then state then `h`.
    ///
    /// # Errors
    /// [`Error::MissingHorizon`] for a game without a horizon; [`Error::LengthMismatch`]
    /// for a table of another size; [`Error::BudgetExceeded`] if the robot's table (4 bytes
    /// an entry, and 64 more for each entry that is not an action) would pass the game's
    /// memory budget. An entry that is not one of its state's robot actions
    /// is [`Error::Unknown`] when it is played ([`Robot::act`]), not here: a learner's
    /// table may hold anything at cells no episode reaches.
    pub fn new<G: CirlGame>(game: &CompiledGame<G>, table: &[i64]) -> Result<Self> {
        Self::with_actions(game, table, &Actions::robot(game)?, &Actions::human(game)?)
    }

    /// [`new`](Self::new) with these unions of robot and human actions in place of the
    /// game's ([`VecEnv::with_actions`](super::VecEnv::with_actions)).
    ///
    /// # Errors
    /// As [`new`](Self::new), and [`Error::LengthMismatch`] unless the unions list every
    /// state's actions.
    pub fn with_actions<G: CirlGame>(
        game: &CompiledGame<G>,
        table: &[i64],
        robot: &Actions<G::RobotAction>,
        human: &Actions<G::HumanAction>,
    ) -> Result<Self> {
        let (mut out, mut memory) = Self::empty(game, table.len(), 4, robot, human)?;
        let t = game.tables();
        let (ns, nh) = (out.states, out.human_width);
        // The table's own ids, then each entry that is not an action (kept, with its value,
        // for the error if it is played: a map entry each), counted before they are stored.
        for (k, (&a, entry)) in table.iter().zip(&mut out.local).enumerate() {
            let s = StateId::new((k / nh) % ns);
            if t.is_terminal(s)? {
                continue;
            }
            // An entry that is not an action of its state is an error only if it is played:
            // a learner's table may hold anything at cells no episode reaches.
            let index = usize::try_from(a).unwrap_or(usize::MAX);
            *entry = match robot.local(s, index) {
                Ok(r) => r as u32,
                Err(_) => {
                    memory.add(BAD_ENTRY_BYTES)?;
                    out.bad.insert(k, a);
                    NOT_AN_ACTION
                }
            };
        }
        Ok(Self::from_table(out))
    }

    /// The stochastic robot of `probs`: `probs[k·A..(k + 1)·A]` is entry `k`'s distribution
    /// over the `A` robot actions of the union ([`Actions::robot`]), entries in
    /// [`new`](Self::new)'s order (`horizon × |S| × (|union of human actions| + 1)` of
    /// them). [`Robot::distribution`] returns the entry's distribution, which
    /// [`evaluate_robot`](crate::eval::evaluate_robot) enumerates exactly, and
    /// [`Robot::act`] draws from it with the robot's own generator
    /// ([`with_seed`](Self::with_seed); seed 0 by default), one uniform draw a turn.
    ///
    /// # Errors
    /// As [`new`](Self::new), counting 8 bytes an entry and action. An entry that is not
    /// a distribution over its state's actions is [`Error::InvalidProbability`] or
    /// [`Error::NotADistribution`] when it is played, not here.
    ///
    /// # Example
    /// The uniform robot on Table 1: its exact value is a certified number, not an
    /// estimate.
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::env::{Actions, TableRobot};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let (robot, human) = (Actions::robot(&game)?, Actions::human(&game)?);
    /// let t = game.tables();
    /// let (turns, ns, nh, na) = (t.horizon().unwrap(), t.num_states(), human.len() + 1, robot.len());
    /// let mut probs = vec![0.0; turns * ns * nh * na];
    /// for (k, row) in probs.chunks_mut(na).enumerate() {
    ///     let own = robot.of_state(StateId::new((k / nh) % ns))?;
    ///     for &a in own {
    ///         row[a] = 1.0 / own.len() as f64;
    ///     }
    /// }
    /// let uniform = TableRobot::stochastic(&game, &probs)?;
    /// let beta = Boltzmann::new(5.0)?;
    /// let her = humans::Literal::new(LiteralHuman::new(t, &beta)?);
    /// let value = evaluate_robot(&game, &uniform, &her)?.expected;
    /// // The literal robot is the best response to the literal human; chance ruins dishes.
    /// let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
    /// assert!(value < 0.0 && irl.expected_value() > 0.0);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn stochastic<G: CirlGame>(game: &CompiledGame<G>, probs: &[f64]) -> Result<Self> {
        Self::stochastic_with_actions(game, probs, &Actions::robot(game)?, &Actions::human(game)?)
    }

    /// [`stochastic`](Self::stochastic) with these unions of robot and human actions in
    /// place of the game's.
    ///
    /// # Errors
    /// As [`stochastic`](Self::stochastic), and [`Error::LengthMismatch`] unless the unions
    /// list every state's actions.
    pub fn stochastic_with_actions<G: CirlGame>(
        game: &CompiledGame<G>,
        probs: &[f64],
        robot: &Actions<G::RobotAction>,
        human: &Actions<G::HumanAction>,
    ) -> Result<Self> {
        let width = robot.len().max(1);
        if !probs.len().is_multiple_of(width) {
            return Err(Error::LengthMismatch {
                what: "stochastic policy table (entries × robot actions)",
                expected: probs.len().div_ceil(width) * width,
                found: probs.len(),
            });
        }
        let (mut out, mut memory) = Self::empty(game, probs.len() / width, 4, robot, human)?;
        memory.add((probs.len() as u64).saturating_mul(8))?;
        let t = game.tables();
        for (k, entry) in out.local.iter_mut().enumerate() {
            if !t.is_terminal(StateId::new((k / out.human_width) % out.states))? {
                *entry = 0;
            }
        }
        out.probs = Some(probs.to_vec());
        Ok(Self::from_table(out))
    }

    /// The robot with its generator seeded `seed` ([`crate::eval::seeded`]): what a
    /// stochastic table's [`Robot::act`] draws with. It is not reset with the episode.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.rng = crate::eval::seeded(seed);
        self
    }

    fn from_table(table: Table) -> Self {
        Self { table: Arc::new(table), last: 0, rng: crate::eval::seeded(0) }
    }

    /// A table of `cells` entries with every entry terminal, checked against the game's
    /// horizon, the unions and the memory budget (`bytes` an entry), and its meter.
    fn empty<G: CirlGame>(
        game: &CompiledGame<G>,
        cells: usize,
        bytes: u64,
        robot: &Actions<G::RobotAction>,
        human: &Actions<G::HumanAction>,
    ) -> Result<(Table, crate::limits::Meter)> {
        let t = game.tables();
        let turns = t.horizon().ok_or(Error::MissingHorizon { discount: t.discount() })?;
        super::check_unions(t, robot, human)?;
        let (ns, nh) = (t.num_states(), human.len() + 1);
        let expected = turns.checked_mul(ns).and_then(|x| x.checked_mul(nh)).ok_or(Error::InvalidParameter {
            name: "policy table size",
            value: f64::INFINITY,
            expected: "horizon × states × (human actions + 1) that fits in memory",
        })?;
        if cells != expected {
            return Err(Error::LengthMismatch { what: "policy table", expected, found: cells });
        }
        let mut memory = game.limits().memory_meter("bytes of the policy table");
        memory.add((expected as u64).saturating_mul(bytes))?;
        let (robot_union, robot_offsets) = unions(t, robot)?;
        let (human_union, human_offsets) = unions(t, human)?;
        let table = Table {
            local: vec![TERMINAL; expected],
            probs: None,
            states: ns,
            human_width: nh,
            robot: robot_union,
            robot_offsets,
            robot_width: robot.len().max(1),
            human: human_union,
            human_offsets,
            bad: std::collections::BTreeMap::new(),
            prior: t.prior().clone(),
            fingerprint: t.fingerprint(),
        };
        Ok((table, memory))
    }

    /// The entry of turn `t`, state `s` and the last human action, and its `local`.
    fn entry(&self, t: usize, s: StateId) -> Result<(usize, u32)> {
        let table = &self.table;
        let k = t
            .checked_mul(table.states)
            .and_then(|x| x.checked_add(s.index()))
            .and_then(|x| x.checked_mul(table.human_width))
            .and_then(|x| x.checked_add(self.last))
            .filter(|&k| k < table.local.len() && s.index() < table.states)
            .ok_or(Error::IdOutOfRange {
                what: "turn and state of the policy table",
                index: t,
                len: table.local.len(),
            })?;
        match table.local[k] {
            TERMINAL => {
                Err(Error::IdOutOfRange { what: "state with actions (terminal)", index: s.index(), len: table.states })
            }
            NOT_AN_ACTION => Err(Error::Unknown {
                what: "robot action of the policy table",
                label: format!(
                    "{} at turn {t}, state {}, last human action {} (not an action of that state)",
                    table.bad.get(&k).copied().unwrap_or(-1),
                    s.index(),
                    self.last
                ),
            }),
            r => Ok((k, r)),
        }
    }
}

impl Robot for TableRobot {
    fn reset(&mut self, game: &dyn Model) -> Result<()> {
        let t = crate::game::require_tables(game, "a table robot", "it plays a compiled game")?;
        if t.fingerprint() != self.table.fingerprint || t.num_states() != self.table.states {
            return Err(Error::WrongGame {
                what: "table robot",
                expected: self.table.fingerprint,
                found: t.fingerprint(),
            });
        }
        self.last = 0;
        Ok(())
    }

    fn act(&mut self, game: &mut dyn Model, t: usize, s: StateId) -> Result<RobotActionId> {
        if self.table.probs.is_none() {
            return Ok(RobotActionId::new(self.entry(t, s)?.1 as usize));
        }
        let d = self.distribution(game, t, s)?;
        let i = crate::prob::sample(d.len(), |i| d[i].1, &mut self.rng);
        Ok(d[i].0)
    }

    fn distribution(&mut self, _: &mut dyn Model, t: usize, s: StateId) -> Result<Vec<(RobotActionId, f64)>> {
        let (k, r) = self.entry(t, s)?;
        let table = &self.table;
        let Some(probs) = &table.probs else {
            return Ok(vec![(RobotActionId::new(r as usize), 1.0)]);
        };
        let row = &probs[k * table.robot_width..(k + 1) * table.robot_width];
        let context = || format!("the policy table at turn {t}, state {}, last human action {}", s.index(), self.last);
        crate::prob::check_distribution("stochastic policy table's entry", Some(&context), row)?;
        let own = &table.robot[table.robot_offsets[s.index()]..table.robot_offsets[s.index() + 1]];
        let out: Vec<_> = own.iter().enumerate().map(|(j, &u)| (RobotActionId::new(j), row[u])).collect();
        let sum: f64 = out.iter().map(|&(_, p)| p).sum();
        if (sum - 1.0).abs() > crate::tol::DISTRIBUTION_SUM {
            return Err(Error::NotADistribution {
                what: "stochastic policy table's entry over its state's actions",
                context: Some(context()),
                sum,
                tolerance: crate::tol::DISTRIBUTION_SUM,
            });
        }
        Ok(out)
    }

    fn observe(&mut self, _: &dyn Model, _: usize, s: StateId, h: HumanActionId, _: StateId) -> Result<()> {
        let (i, table) = (s.index(), &self.table);
        let own = table.human_offsets.get(i..i + 2).map(|w| &table.human[w[0]..w[1]]).ok_or(Error::IdOutOfRange {
            what: "state",
            index: i,
            len: table.states,
        })?;
        let g =
            own.get(h.index()).ok_or(Error::IdOutOfRange { what: "human action", index: h.index(), len: own.len() })?;
        self.last = g + 1;
        Ok(())
    }

    fn belief(&self) -> &Belief {
        &self.table.prior
    }
}
