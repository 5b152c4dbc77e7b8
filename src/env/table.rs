//! A robot whose action is a table of the environment's observation: what a tabular
//! learner ends with, and what any policy of (turn, state, last human action) is.

use super::Actions;
use crate::belief::Belief;
use crate::error::{Error, Result};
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
    /// `local[(t·S + s)·H + h]`: the state's own id of the entry's action (`u32::MAX` at a
    /// terminal state, [`NOT_AN_ACTION`] for an entry that is not an action).
    local: Vec<u32>,
    states: usize,
    human_width: usize,
    /// Each state's human actions' union indices: `human[offsets[s]..offsets[s + 1]]`.
    human: Vec<usize>,
    human_offsets: Vec<usize>,
    /// The observation's last human action, `h` above.
    last: usize,
    /// The entries that are not actions of their state, by cell (for the error if played).
    bad: std::collections::BTreeMap<usize, i64>,
    prior: Belief,
    fingerprint: u64,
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
        let t = game.tables();
        let turns = t.horizon().ok_or(Error::MissingHorizon { discount: t.discount() })?;
        super::check_unions(t, robot, human)?;
        let (ns, nh) = (t.num_states(), human.len() + 1);
        let expected = turns.checked_mul(ns).and_then(|x| x.checked_mul(nh)).ok_or(Error::InvalidParameter {
            name: "policy table size",
            value: f64::INFINITY,
            expected: "horizon × states × (human actions + 1) that fits in memory",
        })?;
        if table.len() != expected {
            return Err(Error::LengthMismatch { what: "policy table", expected, found: table.len() });
        }
        // The table's own ids, then each entry that is not an action (kept, with its value,
        // for the error if it is played: a map entry each), counted before they are stored.
        let mut memory = game.limits().memory_meter("bytes of the policy table");
        memory.add((expected as u64).saturating_mul(4))?;
        let mut local = vec![TERMINAL; expected];
        let mut bad = std::collections::BTreeMap::new();
        for (k, (&a, out)) in table.iter().zip(&mut local).enumerate() {
            let s = StateId::new((k / nh) % ns);
            if t.is_terminal(s)? {
                continue;
            }
            // An entry that is not an action of its state is an error only if it is played:
            // a learner's table may hold anything at cells no episode reaches.
            let index = usize::try_from(a).unwrap_or(usize::MAX);
            *out = match robot.local(s, index) {
                Ok(r) => r as u32,
                Err(_) => {
                    memory.add(BAD_ENTRY_BYTES)?;
                    bad.insert(k, a);
                    NOT_AN_ACTION
                }
            };
        }
        let mut human_offsets = vec![0];
        let mut globals = Vec::new();
        for s in t.states() {
            globals.extend_from_slice(human.of_state(s)?);
            human_offsets.push(globals.len());
        }
        Ok(Self {
            local,
            states: ns,
            human_width: nh,
            human: globals,
            human_offsets,
            last: 0,
            bad,
            prior: t.prior().clone(),
            fingerprint: t.fingerprint(),
        })
    }
}

impl Robot for TableRobot {
    fn reset(&mut self, game: &dyn Model) -> Result<()> {
        let t = crate::game::require_tables(game, "a table robot", "it plays a compiled game")?;
        if t.fingerprint() != self.fingerprint || t.num_states() != self.states {
            return Err(Error::WrongGame { what: "table robot", expected: self.fingerprint, found: t.fingerprint() });
        }
        self.last = 0;
        Ok(())
    }

    fn act(&mut self, _: &mut dyn Model, t: usize, s: StateId) -> Result<RobotActionId> {
        let k = t
            .checked_mul(self.states)
            .and_then(|x| x.checked_add(s.index()))
            .and_then(|x| x.checked_mul(self.human_width))
            .and_then(|x| x.checked_add(self.last))
            .filter(|&k| k < self.local.len() && s.index() < self.states)
            .ok_or(Error::IdOutOfRange {
                what: "turn and state of the policy table",
                index: t,
                len: self.local.len(),
            })?;
        match self.local[k] {
            TERMINAL => {
                Err(Error::IdOutOfRange { what: "state with actions (terminal)", index: s.index(), len: self.states })
            }
            NOT_AN_ACTION => Err(Error::Unknown {
                what: "robot action of the policy table",
                label: format!(
                    "{} at turn {t}, state {}, last human action {} (not an action of that state)",
                    self.bad.get(&k).copied().unwrap_or(-1),
                    s.index(),
                    self.last
                ),
            }),
            r => Ok(RobotActionId::new(r as usize)),
        }
    }

    fn observe(&mut self, _: &dyn Model, _: usize, s: StateId, h: HumanActionId, _: StateId) -> Result<()> {
        let i = s.index();
        let own = self.human_offsets.get(i..i + 2).map(|w| &self.human[w[0]..w[1]]).ok_or(Error::IdOutOfRange {
            what: "state",
            index: i,
            len: self.states,
        })?;
        let g =
            own.get(h.index()).ok_or(Error::IdOutOfRange { what: "human action", index: h.index(), len: own.len() })?;
        self.last = g + 1;
        Ok(())
    }

    fn belief(&self) -> &Belief {
        &self.prior
    }
}
