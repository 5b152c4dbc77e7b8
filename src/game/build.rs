//! The state-by-state construction of [`Tables`], shared by the whole compile
//! ([`CompiledGame`](super::CompiledGame), breadth first) and the game discovered on demand
//! ([`GenerativeGame`](super::GenerativeGame), in the order a search reaches its states).
//!
//! A state is *discovered* when it first appears as a successor (or is the root): it gets
//! the next [`StateId`], its label and its terminal flag. It is *expanded* when its
//! actions, rewards and transitions are read from the user's game and validated: its
//! pairs are appended to the tables, so `pair_offset[s]` is the first pair of `s` in the
//! order of expansion. The whole compile expands in id order, which makes the offsets
//! cumulative, as [`Tables`] requires.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::fmt;

use nalgebra::DVector;

use super::{CirlGame, StateId, Tables};
use crate::error::{Error, Result};
use crate::limits::{Limits, Meter, bytes};
use crate::prob;

/// Supports up to this long merge repeated successors by a linear scan; longer ones use a
/// hash map, so that merging is linear in the support.
const LINEAR_MERGE: usize = 32;

/// A byte estimate as a count for a [`Meter`] (saturating).
fn to_u64(x: f64) -> u64 {
    if x >= u64::MAX as f64 { u64::MAX } else { x as u64 }
}

/// The user's labels: what the typed views map ids back to. The action lists of a state
/// that is not expanded are empty.
pub(super) struct Labels<G: CirlGame> {
    pub(super) states: Vec<G::State>,
    pub(super) index: HashMap<G::State, StateId>,
    pub(super) objectives: Vec<G::Objective>,
    pub(super) human_actions: Vec<Vec<G::HumanAction>>,
    pub(super) robot_actions: Vec<Vec<G::RobotAction>>,
}

/// Tables and labels under construction.
pub(super) struct Builder<G: CirlGame> {
    /// The tables so far: per-state entries for every discovered state (zero actions
    /// until it is expanded), pairs for every expanded one.
    pub(super) tables: Tables,
    pub(super) labels: Labels<G>,
    /// Each state's depth below the root at its discovery (its shallowest: breadth first).
    pub(super) depth: Vec<usize>,
    /// Whether each discovered state is expanded.
    pub(super) expanded: Vec<bool>,
    /// Bytes of the tables and labels, counted before each block is stored.
    memory: Meter,
    max_states: usize,
    state_bytes: f64,
    /// Positions of the successors of one (s, a_H, a_R) seen so far, for supports too
    /// long for a linear scan.
    seen: HashMap<StateId, usize>,
}

impl<G: CirlGame> Builder<G> {
    /// Checks γ, the horizon and the objectives, and discovers `root` (id 0). The prior is
    /// set by [`finish_prior`](Self::finish_prior).
    pub(super) fn new(
        game: &G,
        root: G::State,
        horizon: Option<usize>,
        max_states: usize,
        limits: Limits,
    ) -> Result<Self> {
        let discount = game.discount();
        prob::check_discount_horizon(discount, horizon)?;
        let objectives = game.objectives();
        if objectives.is_empty() {
            return Err(Error::EmptySet { what: "objectives", context: None });
        }
        check_distinct("objective", &objectives)?;
        let nt = objectives.len();
        let mut memory = limits.memory_meter("bytes of the compiled tables");
        let state_bytes = 2.0 * bytes::<G::State>(1.0) + 64.0;
        memory.add(to_u64(bytes::<G::Objective>(nt as f64) + state_bytes))?;
        let tables = Tables {
            num_objectives: nt,
            terminal: Vec::new(),
            n_human: Vec::new(),
            n_robot: Vec::new(),
            pair_offset: Vec::new(),
            rewards: Vec::new(),
            trans_offset: vec![0],
            trans_next: Vec::new(),
            trans_prob: Vec::new(),
            initial: StateId::new(0),
            prior: DVector::zeros(0),
            discount,
            horizon,
            fingerprint: 0,
            limits,
        };
        let labels = Labels {
            states: Vec::new(),
            index: HashMap::new(),
            objectives,
            human_actions: Vec::new(),
            robot_actions: Vec::new(),
        };
        let mut b = Self {
            tables,
            labels,
            depth: Vec::new(),
            expanded: Vec::new(),
            memory,
            max_states,
            state_bytes,
            seen: HashMap::new(),
        };
        b.discover(game, root, 0)?;
        Ok(b)
    }

    /// Sets the game's prior ([`Error`]s as [`prob::check_prior`]).
    pub(super) fn finish_prior(&mut self, game: &G) -> Result<()> {
        self.tables.set_prior(game.prior())
    }

    /// The number of discovered states.
    pub(super) fn len(&self) -> usize {
        self.labels.states.len()
    }

    /// The id of `state`, discovering it at `depth` if it is new.
    ///
    /// # Errors
    /// [`Error::TooManyStates`] past the state limit.
    pub(super) fn discover(&mut self, game: &G, state: G::State, depth: usize) -> Result<StateId> {
        let n = self.labels.states.len();
        match self.labels.index.entry(state) {
            Entry::Occupied(e) => Ok(*e.get()),
            Entry::Vacant(e) => {
                if n >= self.max_states {
                    return Err(Error::TooManyStates { limit: self.max_states });
                }
                let id = StateId::new(n);
                self.tables.terminal.push(game.is_terminal(e.key()));
                self.labels.states.push(e.key().clone());
                e.insert(id);
                self.tables.n_human.push(0);
                self.tables.n_robot.push(0);
                self.tables.pair_offset.push(0);
                self.labels.human_actions.push(Vec::new());
                self.labels.robot_actions.push(Vec::new());
                self.depth.push(depth);
                self.expanded.push(false);
                Ok(id)
            }
        }
    }

    /// Reads state `i`'s actions, rewards and transitions from `game`, validates them and
    /// appends them, discovering its successors; with `cut`, `i` is made terminal instead
    /// (the local game's horizon). A no-op for an expanded state.
    ///
    /// # Errors
    /// The compile's ([`CompiledGame::new`](super::CompiledGame::new)): empty action sets or
    /// supports, a transition that is not a distribution, a non-finite reward, duplicate
    /// actions, [`Error::TooManyStates`], and the memory budget.
    pub(super) fn expand(&mut self, game: &G, i: usize, cut: bool) -> Result<()> {
        if self.expanded[i] {
            return Ok(());
        }
        let s = self.labels.states[i].clone();
        let ctx = || format!("state {s:?}");
        let is_terminal = cut || self.tables.terminal[i];
        let (hs, rs) = if is_terminal {
            (Vec::new(), Vec::new())
        } else {
            let hs = game.human_actions(&s);
            let rs = game.robot_actions(&s);
            if hs.is_empty() {
                return Err(Error::EmptySet { what: "human actions", context: Some(ctx()) });
            }
            if rs.is_empty() {
                return Err(Error::EmptySet { what: "robot actions", context: Some(ctx()) });
            }
            check_distinct("human action", &hs)?;
            check_distinct("robot action", &rs)?;
            (hs, rs)
        };
        // This state's rewards (|A_R|·|A_H|·|Θ| entries), offsets and labels, before any
        // of them is computed.
        let nt = self.tables.num_objectives;
        let (nh_f, nr_f) = (hs.len() as f64, rs.len() as f64);
        self.memory.add(to_u64(
            bytes::<f64>(nr_f * nh_f * nt as f64)
                + bytes::<usize>(nr_f * nh_f)
                + bytes::<G::HumanAction>(nh_f)
                + bytes::<G::RobotAction>(nr_f)
                + self.state_bytes,
        ))?;
        let first_pair = self.tables.trans_offset.len() - 1;
        for ar in &rs {
            // The reward block of (s, a_R): |A_H| × |Θ|, column-major (θ·|A_H| + h).
            let rewards = &mut self.tables.rewards;
            let base = rewards.len();
            rewards.resize(base + hs.len() * nt, 0.0);
            for (h, ah) in hs.iter().enumerate() {
                for (th, theta) in self.labels.objectives.iter().enumerate() {
                    let value = game.reward(&s, ah, ar, theta);
                    if !value.is_finite() {
                        return Err(Error::NonFiniteReward {
                            state: format!("{s:?}"),
                            human_action: format!("{ah:?}"),
                            robot_action: format!("{ar:?}"),
                            objective: format!("{theta:?}"),
                            value,
                        });
                    }
                    rewards[base + th * hs.len() + h] = value;
                }
            }
            for ah in &hs {
                let support = game.transition(&s, ah, ar);
                let tctx = || format!("state {s:?}, human {ah:?}, robot {ar:?}");
                let probs: Vec<f64> = support.iter().map(|(_, p)| *p).collect();
                prob::check_distribution("transition", Some(&tctx), &probs)?;
                let start = self.tables.trans_next.len();
                let long = support.len() > LINEAR_MERGE;
                self.seen.clear();
                for (next, p) in support {
                    if p == 0.0 {
                        continue;
                    }
                    let j = self.discover(game, next, self.depth[i] + 1)?;
                    // Repeated successors are summed, in the order of first appearance.
                    let t = &mut self.tables;
                    let found = if long {
                        self.seen.get(&j).copied()
                    } else {
                        t.trans_next[start..].iter().position(|&k| k == j).map(|k| start + k)
                    };
                    match found {
                        Some(k) => t.trans_prob[k] += p,
                        None => {
                            self.memory.add(to_u64(bytes::<(StateId, f64)>(1.0)))?;
                            if long {
                                self.seen.insert(j, t.trans_next.len());
                            }
                            t.trans_next.push(j);
                            t.trans_prob.push(p);
                        }
                    }
                }
                self.tables.trans_offset.push(self.tables.trans_next.len());
            }
        }
        self.tables.terminal[i] = is_terminal;
        self.tables.n_human[i] = hs.len();
        self.tables.n_robot[i] = rs.len();
        self.tables.pair_offset[i] = first_pair;
        self.labels.human_actions[i] = hs;
        self.labels.robot_actions[i] = rs;
        self.expanded[i] = true;
        Ok(())
    }

    /// The finished tables of a compile that expanded every state in id order: the
    /// offsets' final entry, the prior and the fingerprint.
    pub(super) fn finish(mut self, game: &G) -> Result<(Tables, Labels<G>)> {
        debug_assert!(self.expanded.iter().all(|&e| e));
        self.tables.pair_offset.push(self.tables.trans_offset.len() - 1);
        self.finish_prior(game)?;
        self.tables.fingerprint = self.tables.compute_fingerprint();
        Ok((self.tables, self.labels))
    }
}

fn check_distinct<T: PartialEq + fmt::Debug>(what: &'static str, items: &[T]) -> Result<()> {
    for (i, a) in items.iter().enumerate() {
        if items[..i].contains(a) {
            return Err(Error::DuplicateLabel { what, label: format!("{a:?}") });
        }
    }
    Ok(())
}
