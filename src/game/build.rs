//! Reading a user's game into dense tables: the readers that check what the game says about
//! one state or one (state, a_H, a_R) pair, shared by the whole compile
//! ([`CompiledGame`](super::CompiledGame): breadth first, every state and pair) and the
//! game read on demand ([`GenerativeGame`](super::GenerativeGame): each state and pair
//! the first time a search needs it); and the compile's [`Builder`].
//!
//! A state is *discovered* when it first appears as a successor (or is the root): it gets
//! the next [`StateId`] and its label. Reading a pair's transition discovers its
//! successors.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::fmt;

use nalgebra::DVector;

use super::{CirlGame, HumanActionId, ObjectiveId, RobotActionId, StateId, Tables};
use crate::error::{Error, Result, check_id, check_len};
use crate::limits::{Limits, Meter, bytes};
use crate::prob;

/// Supports up to this long merge repeated successors by a linear scan; longer ones use a
/// hash map, so that merging is linear in the support.
const LINEAR_MERGE: usize = 32;

/// A byte estimate as a count for a [`Meter`] (saturating).
pub(super) fn to_u64(x: f64) -> u64 {
    if x >= u64::MAX as f64 { u64::MAX } else { x as u64 }
}

/// The bytes counted per state for its label and its entry in the index.
pub(super) fn state_bytes<G: CirlGame>() -> f64 {
    2.0 * bytes::<G::State>(1.0) + 64.0
}

/// The user's labels: what the typed views map ids back to. A state's action lists are
/// empty until they are read (and at terminal states).
#[doc(hidden)]
pub struct Labels<G: CirlGame> {
    pub(super) states: Vec<G::State>,
    pub(super) index: HashMap<G::State, StateId>,
    pub(super) objectives: Vec<G::Objective>,
    pub(super) human_actions: Vec<Vec<G::HumanAction>>,
    pub(super) robot_actions: Vec<Vec<G::RobotAction>>,
}

impl<G: CirlGame> Labels<G> {
    /// Checks γ (the game's, read once by the caller), the horizon and the objectives, and
    /// starts the labels with them, and counts the objectives and the root's label on
    /// `memory`.
    pub(super) fn new(game: &G, discount: f64, horizon: Option<usize>, memory: &mut Meter) -> Result<Self> {
        prob::check_discount_horizon(discount, horizon)?;
        let objectives = game.objectives();
        if objectives.is_empty() {
            return Err(Error::EmptySet { what: "objectives", context: None });
        }
        if !game.labels_known_distinct(super::sealed::Token) {
            check_distinct("objective", &objectives)?;
        }
        memory.add(to_u64(bytes::<G::Objective>(objectives.len() as f64) + state_bytes::<G>()))?;
        let (states, index, human_actions, robot_actions) = (Vec::new(), HashMap::new(), Vec::new(), Vec::new());
        Ok(Self { states, index, objectives, human_actions, robot_actions })
    }

    /// The number of discovered states.
    pub(super) fn len(&self) -> usize {
        self.states.len()
    }

    /// The objective with id `o`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if it is not an objective of this game.
    pub(super) fn objective(&self, o: ObjectiveId) -> Result<&G::Objective> {
        Ok(&self.objectives[check_id("objective", o.index(), self.objectives.len())?])
    }

    /// The id of `objective`, if it is in Θ.
    pub(super) fn objective_id(&self, objective: &G::Objective) -> Option<ObjectiveId> {
        self.objectives.iter().position(|o| o == objective).map(ObjectiveId::new)
    }

    /// The id of `objective`, or [`Error::Unknown`].
    pub(super) fn require_objective(&self, objective: &G::Objective) -> Result<ObjectiveId> {
        self.objective_id(objective)
            .ok_or_else(|| Error::Unknown { what: "objective", label: format!("{objective:?}") })
    }

    /// A belief over Θ as `(objective, probability)` pairs, in objective order.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if `belief` does not have one entry per objective.
    pub(super) fn belief(&self, belief: &crate::belief::Belief) -> Result<Vec<(G::Objective, f64)>> {
        let nt = self.objectives.len();
        check_len("belief", nt, belief.len())?;
        Ok(self.objectives.iter().cloned().zip(belief.iter()).collect())
    }

    /// Human action `h` of the state with valid index `i`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `h` is not one of its actions.
    pub(super) fn human_action(&self, i: usize, h: HumanActionId) -> Result<&G::HumanAction> {
        let all = &self.human_actions[i];
        Ok(&all[check_id("human action", h.index(), all.len())?])
    }

    /// Robot action `r` of the state with valid index `i`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `r` is not one of its actions.
    pub(super) fn robot_action(&self, i: usize, r: RobotActionId) -> Result<&G::RobotAction> {
        let all = &self.robot_actions[i];
        Ok(&all[check_id("robot action", r.index(), all.len())?])
    }

    /// The id of `state`, and whether it is new (then it has the next id).
    ///
    /// # Errors
    /// [`Error::TooManyStates`] for a new state past `max_states`.
    pub(super) fn discover(&mut self, state: G::State, max_states: usize) -> Result<(StateId, bool)> {
        let n = self.states.len();
        match self.index.entry(state) {
            Entry::Occupied(e) => Ok((*e.get(), false)),
            Entry::Vacant(e) => {
                if n >= max_states {
                    return Err(Error::TooManyStates { limit: max_states });
                }
                let id = StateId::new(n);
                self.states.push(e.key().clone());
                e.insert(id);
                self.human_actions.push(Vec::new());
                self.robot_actions.push(Vec::new());
                Ok((id, true))
            }
        }
    }
}

/// A state's action lists, `(A_H(s), A_R(s))`.
pub(super) type Actions<G> = (Vec<<G as CirlGame>::HumanAction>, Vec<<G as CirlGame>::RobotAction>);

/// `A_H(s)` and `A_R(s)` of a non-terminal state, checked: neither empty, no action twice.
pub(super) fn read_actions<G: CirlGame>(game: &G, s: &G::State) -> Result<Actions<G>> {
    let hs = game.human_actions(s);
    let rs = game.robot_actions(s);
    for (what, empty) in [("human actions", hs.is_empty()), ("robot actions", rs.is_empty())] {
        if empty {
            return Err(Error::EmptySet { what, context: Some(format!("state {s:?}")) });
        }
    }
    if !game.labels_known_distinct(super::sealed::Token) {
        check_distinct("human action", &hs)?;
        check_distinct("robot action", &rs)?;
    }
    Ok((hs, rs))
}

/// `r(s, a_H, a_R; θ)`, converted to `f64` and checked finite.
pub(super) fn read_reward<G: CirlGame>(
    game: &G,
    s: &G::State,
    ah: &G::HumanAction,
    ar: &G::RobotAction,
    theta: &G::Objective,
) -> Result<f64> {
    let raw = game.reward(s, ah, ar, theta);
    // The point the reward is for, in the error's words, built only on the error path.
    let at = || (format!("{s:?}"), format!("{ah:?}"), format!("{ar:?}"), format!("{theta:?}"));
    let Some(value) = num_traits::ToPrimitive::to_f64(&raw) else {
        let (state, human_action, robot_action, objective) = at();
        let value = format!("{raw:?}");
        return Err(Error::RewardNotConvertible { state, human_action, robot_action, objective, value });
    };
    if !value.is_finite() {
        let (state, human_action, robot_action, objective) = at();
        return Err(Error::NonFiniteReward { state, human_action, robot_action, objective, value });
    }
    Ok(value)
}

/// Reads `T(· | s, a_H, a_R)`, checks that it is a distribution, and appends its support to
/// `next` and `prob`: zero entries dropped, repeated successors summed in the order of
/// first appearance, each successor's id from `discover` (which may count a new state on
/// the meter it is given), each stored entry counted on `memory`. `seen` is scratch.
#[allow(clippy::too_many_arguments)] // one pair's reading, with its outputs and scratch
pub(super) fn read_transition<G: CirlGame>(
    game: &G,
    s: &G::State,
    ah: &G::HumanAction,
    ar: &G::RobotAction,
    discover: &mut dyn FnMut(G::State, &mut Meter) -> Result<StateId>,
    next: &mut Vec<StateId>,
    prob: &mut Vec<f64>,
    seen: &mut HashMap<StateId, usize>,
    memory: &mut Meter,
    sampled: bool,
) -> Result<()> {
    let support = game.transition(s, ah, ar);
    if sampled && support.is_empty() {
        // A game that only samples this transition (`CirlGame::sample_transition`).
        return Ok(());
    }
    let tctx = || format!("state {s:?}, human {ah:?}, robot {ar:?}");
    let probs: Vec<f64> = support.iter().map(|(_, p)| *p).collect();
    prob::check_distribution("transition", Some(&tctx), &probs)?;
    let start = next.len();
    let long = support.len() > LINEAR_MERGE;
    seen.clear();
    for (state, p) in support {
        if p == 0.0 {
            continue;
        }
        let j = discover(state, memory)?;
        let found =
            if long { seen.get(&j).copied() } else { next[start..].iter().position(|&k| k == j).map(|k| start + k) };
        match found {
            Some(k) => prob[k] += p,
            None => {
                memory.add(to_u64(bytes::<(StateId, f64)>(1.0)))?;
                if long {
                    seen.insert(j, next.len());
                }
                next.push(j);
                prob.push(p);
            }
        }
    }
    Ok(())
}

/// The compile's tables and labels under construction: states expanded in id order, each
/// with all of its pairs.
pub(super) struct Builder<G: CirlGame> {
    pub(super) tables: Tables,
    pub(super) labels: Labels<G>,
    /// Each state's depth below the root at its discovery (its shallowest: breadth first).
    pub(super) depth: Vec<usize>,
    /// Bytes of the tables and labels, counted before each block is stored.
    memory: Meter,
    max_states: usize,
    seen: HashMap<StateId, usize>,
}

impl<G: CirlGame> Builder<G> {
    /// Checks γ, the horizon and the objectives, and discovers `root` (id 0).
    pub(super) fn new(
        game: &G,
        root: G::State,
        horizon: Option<usize>,
        max_states: usize,
        limits: Limits,
    ) -> Result<Self> {
        let mut memory = limits.memory_meter("bytes of the compiled tables");
        let discount = game.discount();
        let mut labels = Labels::new(game, discount, horizon, &mut memory)?;
        labels.discover(root, max_states)?;
        let tables = Tables {
            num_objectives: labels.objectives.len(),
            terminal: Vec::new(),
            n_human: Vec::new(),
            n_robot: Vec::new(),
            pair_offset: vec![0],
            rewards: Vec::new(),
            trans_offset: vec![0],
            trans_next: Vec::new(),
            trans_prob: Vec::new(),
            initial: StateId::new(0),
            prior: crate::belief::Belief::trusted(DVector::zeros(0)),
            discount,
            horizon,
            fingerprint: 0,
            derived: Default::default(),
        };
        Ok(Self { tables, labels, depth: vec![0], memory, max_states, seen: HashMap::new() })
    }

    /// The number of discovered states.
    pub(super) fn len(&self) -> usize {
        self.labels.len()
    }

    /// Reads state `i` (the next one in id order) with all its pairs; with `cut`, `i` is
    /// stored without actions and terminal instead (the local game's horizon).
    ///
    /// # Errors
    /// Those of [`CompiledGame::new`](super::CompiledGame::new) for this state.
    pub(super) fn expand(&mut self, game: &G, i: usize, cut: bool) -> Result<()> {
        debug_assert_eq!(i, self.tables.terminal.len());
        let s = self.labels.states[i].clone();
        let is_terminal = cut || game.is_terminal(&s);
        let (hs, rs) = if is_terminal { (Vec::new(), Vec::new()) } else { read_actions(game, &s)? };
        // This state's rewards (|A_R|·|A_H|·|Θ| entries), offsets and labels, before any
        // of them is computed.
        let nt = self.labels.objectives.len();
        let (nh_f, nr_f) = (hs.len() as f64, rs.len() as f64);
        self.memory.add(to_u64(
            bytes::<f64>(nr_f * nh_f * nt as f64)
                + bytes::<usize>(nr_f * nh_f)
                + bytes::<G::HumanAction>(nh_f)
                + bytes::<G::RobotAction>(nr_f)
                + bytes::<u32>(nr_f + nr_f * nh_f)
                + bytes::<u64>(nr_f)
                + bytes::<usize>(1.0)
                + state_bytes::<G>(),
        ))?;
        // The objectives are moved out while the labels discover successors (and put back
        // below; on an error the compile drops the builder).
        let objectives = std::mem::take(&mut self.labels.objectives);
        let (labels, depth, max_states) = (&mut self.labels, &mut self.depth, self.max_states);
        let child_depth = depth[i] + 1;
        let mut discover = |state: G::State, _: &mut Meter| {
            let (id, new) = labels.discover(state, max_states)?;
            if new {
                depth.push(child_depth);
            }
            Ok(id)
        };
        let t = &mut self.tables;
        for ar in &rs {
            // The reward block of (s, a_R): |A_H| × |Θ|, column-major (θ·|A_H| + h).
            let base = t.rewards.len();
            t.rewards.resize(base + hs.len() * nt, 0.0);
            for (h, ah) in hs.iter().enumerate() {
                for (th, theta) in objectives.iter().enumerate() {
                    t.rewards[base + th * hs.len() + h] = read_reward(game, &s, ah, ar, theta)?;
                }
            }
            for ah in &hs {
                read_transition(
                    game,
                    &s,
                    ah,
                    ar,
                    &mut discover,
                    &mut t.trans_next,
                    &mut t.trans_prob,
                    &mut self.seen,
                    &mut self.memory,
                    false,
                )?;
                t.trans_offset.push(t.trans_next.len());
            }
        }
        t.terminal.push(is_terminal);
        t.n_human.push(hs.len());
        t.n_robot.push(rs.len());
        t.pair_offset.push(t.pair_offset[i] + hs.len() * rs.len());
        self.labels.objectives = objectives;
        self.labels.human_actions[i] = hs;
        self.labels.robot_actions[i] = rs;
        Ok(())
    }

    /// The finished tables (every state expanded): the prior and the fingerprint.
    pub(super) fn finish(mut self, game: &G) -> Result<(Tables, Labels<G>)> {
        self.tables.set_prior(game.prior())?;
        self.tables.fingerprint = self.tables.compute_fingerprint();
        self.tables.derive();
        Ok((self.tables, self.labels))
    }
}

/// [`Error::DuplicateLabel`] for the first item that repeats one before it. The labels
/// are only `Eq` (no `Hash` or `Ord` bound on a game's actions and objectives), so this
/// compares every pair: quadratic in the list's length. Games whose lists are already
/// known to be distinct skip it ([`CirlGame::labels_known_distinct`]).
fn check_distinct<T: PartialEq + fmt::Debug>(what: &'static str, items: &[T]) -> Result<()> {
    for (i, a) in items.iter().enumerate() {
        if items[..i].contains(a) {
            return Err(Error::DuplicateLabel { what, label: format!("{a:?}") });
        }
    }
    Ok(())
}
