//! N copies of an environment stepped in one call, into caller-owned buffers.

use super::{Actions, BeliefView, Env};
use crate::error::{Error, Result};
use crate::eval::humans::SimulatedHuman;
use crate::game::{CirlGame, CompiledGame, RobotActionId, Views};

/// The caller's buffers of one call to [`VecEnv::reset`] or [`VecEnv::step`]: row `i` is
/// copy `i`. Every slice has one entry per copy (`masks`, `beliefs` and `features` one row
/// per copy), and the optional ones are written when given.
#[derive(Debug)]
pub struct Batch<'a> {
    /// Each copy's state id.
    pub states: &'a mut [i64],
    /// Each copy's turn, from 0.
    pub turns: &'a mut [i64],
    /// Each copy's last human action, as an index into the union of human actions
    /// ([`VecEnv::human_actions`]), or -1 at the first turn.
    pub last_human: &'a mut [i64],
    /// The reward of the step (0 on a reset).
    pub rewards: &'a mut [f64],
    /// Whether the step ended the copy's episode in a terminal state or at the horizon.
    pub terminated: &'a mut [bool],
    /// Whether the step cut the episode at the cap on its turns.
    pub truncated: &'a mut [bool],
    /// `N × |union of robot actions|`: each copy's action mask, row by row (all true for a
    /// copy whose episode just ended, whose next action is ignored).
    pub masks: Option<&'a mut [bool]>,
    /// `N × |Θ|`: each copy's belief view, row by row (an environment with views).
    pub beliefs: Option<&'a mut [f64]>,
    /// `N × dim`: each copy's features of its state ([`VecEnv::with_features`]).
    pub features: Option<&'a mut [f32]>,
}

/// The user's features of a state, written into a row of `dim` numbers.
type Features<G> = Box<dyn Fn(&<G as CirlGame>::State, &mut [f32]) + Send + Sync>;

/// N copies of an [`Env`] of one compiled game, each with its own human, belief view and
/// generators (copy `i` seeded with [`copy_seed`]`(seed, i)`), stepped in one call into a [`Batch`]
/// without allocating per step (the crate's humans allocate nothing either; a user's may). Actions are indices into
/// the union of the game's robot actions ([`Actions::robot`]).
///
/// A copy whose episode ended at a step is reset at its next step, whose action is then
/// ignored: that step writes the new episode's first observation with reward 0 and
/// neither flag set (Gymnasium 1.x's default, next-step autoreset).
///
/// Give the copies one literal table behind an `Arc`, as below:
/// [`humans::Literal::new`](crate::eval::humans::Literal::new) and
/// [`humans::Equilibrium::shared`](crate::eval::humans::Equilibrium::shared) take one. A
/// table each is built or copied N times and, for large N, no longer fits in the cache.
///
/// # Example
/// ```
/// use std::sync::Arc;
/// use cirl::prelude::*;
/// use cirl::env::{Batch, VecEnv};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let table = Arc::new(LiteralHuman::new(game.tables(), &Boltzmann::new(5.0)?)?);
/// let mut env = VecEnv::new(&game, 4, |_| humans::Literal::new(Arc::clone(&table)), 1)?;
/// let n = env.len();
/// let (mut s, mut t, mut h, mut r) = (vec![0; n], vec![0; n], vec![0; n], vec![0.0; n]);
/// let (mut term, mut trunc) = (vec![false; n], vec![false; n]);
/// let mut masks = vec![false; n * env.robot_actions().len()];
/// let mut batch = Batch {
///     states: &mut s, turns: &mut t, last_human: &mut h, rewards: &mut r,
///     terminated: &mut term, truncated: &mut trunc, masks: Some(&mut masks), beliefs: None, features: None,
/// };
/// env.reset(&mut batch)?;
/// // The first action each copy may take, from its mask.
/// let width = env.robot_actions().len();
/// let actions: Vec<i64> =
///     (0..n).map(|i| batch.masks.as_ref().unwrap()[i * width..].iter().position(|&m| m).unwrap() as i64).collect();
/// env.step(&actions, &mut batch)?;
/// assert!(batch.turns.iter().all(|&t| t == 1));
/// # Ok::<(), cirl::Error>(())
/// ```
pub struct VecEnv<'h, G: CirlGame, H: SimulatedHuman<G>> {
    envs: Vec<Env<'h, G, CompiledGame<G>, H>>,
    robot: Actions<G::RobotAction>,
    human: Actions<G::HumanAction>,
    features: Option<(usize, Features<G>)>,
    /// Copies whose episode ended at their last step (reset at their next).
    ended: Vec<bool>,
    /// A step failed part way: some copies moved and some did not, so the next step is
    /// refused until a reset.
    broken: bool,
    /// Each copy's own action of the step in progress (reused).
    locals: Vec<RobotActionId>,
}

/// Copy `i`'s seed in a [`VecEnv`] seeded with `seed`: SplitMix64 of `seed` and `i`, so that
/// the copies of one environment, and those of environments seeded `seed` and `seed + 1`,
/// have unrelated streams (`seed + i` would give seed `s + 1`'s copies `0..N − 1` to seed
/// `s`'s copies `1..N`).
pub fn copy_seed(seed: u64, i: usize) -> u64 {
    fn splitmix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    splitmix(seed ^ splitmix(i as u64))
}

impl<'h, G: CirlGame, H: SimulatedHuman<G>> VecEnv<'h, G, H> {
    /// `n` copies of the environment of `game`, copy `i` against `human(i)` with its
    /// generators seeded with [`copy_seed`]`(seed, i)`. Episodes end at the horizon.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for `n = 0`; [`Error::BudgetExceeded`] if `n` copies would pass
    /// the game's memory budget (checked before any is made); the errors of [`Env::new`]
    /// and [`Actions::robot`].
    pub fn new(game: &CompiledGame<G>, n: usize, human: impl FnMut(usize) -> H, seed: u64) -> Result<Self> {
        Self::build(game, n, human, seed, None)
    }

    /// [`new`](Self::new) with episodes cut (truncated) after `max_turns` turns, for a game
    /// with or without a horizon ([`Env::with_max_turns`]).
    ///
    /// # Errors
    /// As [`new`](Self::new), and [`Error::InvalidParameter`] for `max_turns = 0`.
    pub fn with_max_turns(
        game: &CompiledGame<G>,
        n: usize,
        human: impl FnMut(usize) -> H,
        seed: u64,
        max_turns: usize,
    ) -> Result<Self> {
        Self::build(game, n, human, seed, Some(max_turns))
    }

    fn build(
        game: &CompiledGame<G>,
        n: usize,
        mut human: impl FnMut(usize) -> H,
        seed: u64,
        max_turns: Option<usize>,
    ) -> Result<Self> {
        if n == 0 {
            return Err(Error::EmptySet { what: "environment copies", context: None });
        }
        let nt = game.tables().num_objectives() as f64;
        let per_copy = std::mem::size_of::<Env<'h, G, CompiledGame<G>, H>>() as f64 + 8.0 * (3.0 * nt + 8.0);
        game.limits().check_memory("bytes of the environment copies", n as f64 * per_copy)?;
        let robot = Actions::robot(game)?;
        let human_actions = Actions::human(game)?;
        let mut envs = Vec::with_capacity(n);
        for i in 0..n {
            let (h, seed) = (human(i), copy_seed(seed, i));
            envs.push(match max_turns {
                Some(m) => Env::with_max_turns(game.clone(), h, seed, m)?,
                None => Env::new(game.clone(), h, seed)?,
            });
        }
        Ok(Self {
            envs,
            robot,
            human: human_actions,
            features: None,
            ended: vec![false; n],
            broken: false,
            locals: Vec::with_capacity(n),
        })
    }

    /// The copies with belief views, copy `i`'s made by `view(i)` (its episode restarted
    /// with the same objective).
    ///
    /// # Errors
    /// The errors of [`Env::with_belief`].
    pub fn with_beliefs(mut self, mut view: impl FnMut(usize) -> Result<BeliefView<'h, G>>) -> Result<Self> {
        let envs = std::mem::take(&mut self.envs);
        self.envs = envs.into_iter().enumerate().map(|(i, e)| e.with_belief(view(i)?)).collect::<Result<_>>()?;
        Ok(self)
    }

    /// The copies with these unions of robot and human actions in place of the game's
    /// ([`Actions::from_indices`]), for labels the game's own do not tell apart.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] unless each union lists every state's actions.
    pub fn with_actions(mut self, robot: Actions<G::RobotAction>, human: Actions<G::HumanAction>) -> Result<Self> {
        super::check_unions(self.envs[0].game().tables(), &robot, &human)?;
        self.robot = robot;
        self.human = human;
        Ok(self)
    }

    /// The copies with the user's features: `features(state, row)` writes `dim` numbers
    /// about a state into `row`.
    pub fn with_features(
        mut self,
        dim: usize,
        features: impl Fn(&G::State, &mut [f32]) + Send + Sync + 'static,
    ) -> Self {
        self.features = Some((dim, Box::new(features)));
        self
    }

    /// The number of copies.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether there are no copies (never: [`new`](Self::new) refuses 0).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The union of the game's robot actions: the action space.
    pub fn robot_actions(&self) -> &Actions<G::RobotAction> {
        &self.robot
    }

    /// The union of the game's human actions, which `Batch::last_human` indexes.
    pub fn human_actions(&self) -> &Actions<G::HumanAction> {
        &self.human
    }

    /// The width of a feature row (0 without features).
    pub fn feature_dim(&self) -> usize {
        self.features.as_ref().map_or(0, |f| f.0)
    }

    /// Copy `i`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for `i ≥ len()`.
    pub fn get(&self, i: usize) -> Result<&Env<'h, G, CompiledGame<G>, H>> {
        self.envs.get(i).ok_or(Error::IdOutOfRange { what: "environment copy", index: i, len: self.envs.len() })
    }

    /// Starts a new episode in every copy ([`Env::reset`]) and writes the first
    /// observations, rewards 0 and no flags.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a buffer of the wrong length; the copies' errors.
    pub fn reset(&mut self, out: &mut Batch<'_>) -> Result<()> {
        self.restart(out, |env, _| env.reset().map(|_| ()))
    }

    /// Seeds every copy again (copy `i` with [`copy_seed`]`(seed, i)`, as
    /// [`new`](Self::new)), starts new episodes and writes the first observations.
    ///
    /// # Errors
    /// As [`reset`](Self::reset).
    pub fn reseed(&mut self, seed: u64, out: &mut Batch<'_>) -> Result<()> {
        self.restart(out, |env, i| env.reseed(copy_seed(seed, i)).map(|_| ()))
    }

    /// Seeds copy `i` as a one-copy environment reseeded with `seeds[i]` is
    /// ([`copy_seed`]`(seeds[i], 0)`), starts new episodes and writes the first
    /// observations.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] unless there is one seed per copy; as
    /// [`reset`](Self::reset).
    pub fn reseed_each(&mut self, seeds: &[u64], out: &mut Batch<'_>) -> Result<()> {
        crate::error::check_len("seeds (one per copy)", self.envs.len(), seeds.len())?;
        self.restart(out, |env, i| env.reseed(copy_seed(seeds[i], 0)).map(|_| ()))
    }

    /// Restarts every copy with `start` and writes the first observations.
    fn restart(
        &mut self,
        out: &mut Batch<'_>,
        mut start: impl FnMut(&mut Env<'h, G, CompiledGame<G>, H>, usize) -> Result<()>,
    ) -> Result<()> {
        self.check(out)?;
        self.broken = true;
        for (i, env) in self.envs.iter_mut().enumerate() {
            start(env, i)?;
        }
        self.ended.fill(false);
        self.broken = false;
        for i in 0..self.envs.len() {
            self.write(i, out, 0.0, false, false)?;
        }
        Ok(())
    }

    /// Steps every copy with its action `actions[i]` (an index into the union of robot
    /// actions), or resets a copy whose episode ended at its last step (its action is then
    /// ignored), and writes the observations, rewards and flags.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for `actions` or a buffer of the wrong length;
    /// [`Error::InvalidParameter`] for a negative action and [`Error::IdOutOfRange`] for an
    /// action outside its copy's mask, checked for every copy before any is stepped; the
    /// copies' errors, after which some copies have moved and others not, so that the
    /// next step is [`Error::Unsupported`] until a reset.
    pub fn step(&mut self, actions: &[i64], out: &mut Batch<'_>) -> Result<()> {
        self.check(out)?;
        if self.broken {
            return Err(Error::Unsupported {
                what: "a step after a step that failed part way",
                reason: "some copies moved and others did not: reset the environment first".into(),
            });
        }
        let n = self.envs.len();
        crate::error::check_len("actions (one per copy)", n, actions.len())?;
        // Every copy's own action, found once, before any copy moves.
        let mut locals = std::mem::take(&mut self.locals);
        locals.clear();
        for (i, &a) in actions.iter().enumerate() {
            locals.push(if self.ended[i] { RobotActionId::new(0) } else { self.local(i, a)? });
        }
        self.broken = true;
        let stepped = self.step_all(&locals, out);
        self.locals = locals;
        stepped?;
        self.broken = false;
        Ok(())
    }

    fn step_all(&mut self, locals: &[RobotActionId], out: &mut Batch<'_>) -> Result<()> {
        for (i, &r) in locals.iter().enumerate() {
            if self.ended[i] {
                self.envs[i].reset()?;
                self.ended[i] = false;
                self.write(i, out, 0.0, false, false)?;
                continue;
            }
            let step = self.envs[i].step(r)?;
            self.ended[i] = step.terminated || step.truncated;
            self.write(i, out, step.turn.reward, step.terminated, step.truncated)?;
        }
        Ok(())
    }

    /// Copy `i`'s own id of union action `a`.
    fn local(&self, i: usize, a: i64) -> Result<RobotActionId> {
        let len = self.robot.len();
        let a = usize::try_from(a).map_err(|_| Error::InvalidParameter {
            name: "robot action",
            value: a as f64,
            expected: "an index into the union of robot actions, from 0",
        })?;
        crate::error::check_id("robot action", a, len)?;
        Ok(RobotActionId::new(self.robot.local(self.envs[i].observation().state, a)?))
    }

    /// [`Error::LengthMismatch`] for a buffer that does not have one entry (or row) per copy.
    fn check(&self, out: &Batch<'_>) -> Result<()> {
        let n = self.envs.len();
        let nt = self.envs[0].game().tables().num_objectives();
        let len = |b: Option<usize>, row: usize| (b.unwrap_or(0), b.map_or(0, |_| n * row));
        let rows = [
            ("batch buffer states", (out.states.len(), n)),
            ("batch buffer turns", (out.turns.len(), n)),
            ("batch buffer last_human", (out.last_human.len(), n)),
            ("batch buffer rewards", (out.rewards.len(), n)),
            ("batch buffer terminated", (out.terminated.len(), n)),
            ("batch buffer truncated", (out.truncated.len(), n)),
            ("batch buffer masks (copies × robot actions)", len(out.masks.as_ref().map(|m| m.len()), self.robot.len())),
            ("batch buffer beliefs (copies × objectives)", len(out.beliefs.as_ref().map(|b| b.len()), nt)),
            (
                "batch buffer features (copies × feature width)",
                len(out.features.as_ref().map(|f| f.len()), self.feature_dim()),
            ),
        ];
        for (what, (found, expected)) in rows {
            if found != expected {
                return Err(Error::LengthMismatch { what, expected, found });
            }
        }
        if out.beliefs.is_some() && self.envs[0].belief_view().is_none() {
            return Err(Error::Unsupported {
                what: "a beliefs buffer",
                reason: "the copies have no belief views: build them with VecEnv::with_beliefs".into(),
            });
        }
        if out.features.is_some() && self.features.is_none() {
            return Err(Error::Unsupported {
                what: "a features buffer",
                reason: "the copies have no features: build them with VecEnv::with_features".into(),
            });
        }
        Ok(())
    }

    /// Writes copy `i`'s observation, reward and flags into row `i`.
    fn write(&self, i: usize, out: &mut Batch<'_>, reward: f64, terminated: bool, truncated: bool) -> Result<()> {
        let env = &self.envs[i];
        let obs = env.observation();
        out.states[i] = obs.state.index() as i64;
        out.turns[i] = obs.turn as i64;
        out.last_human[i] = match obs.last_human_action {
            Some((prev, h)) => self.human.global(prev, h.index())? as i64,
            None => -1,
        };
        out.rewards[i] = reward;
        out.terminated[i] = terminated;
        out.truncated[i] = truncated;
        if let Some(masks) = out.masks.as_deref_mut() {
            let w = self.robot.len();
            if env.is_done() {
                // Its next action is ignored (the copy resets): any is allowed, so that a
                // masked learner always has one to sample.
                masks[i * w..(i + 1) * w].fill(true);
            } else {
                self.robot.mask(obs.state, &mut masks[i * w..(i + 1) * w])?;
            }
        }
        if let (Some(beliefs), Some(b)) = (out.beliefs.as_deref_mut(), obs.belief) {
            beliefs[i * b.len()..(i + 1) * b.len()].copy_from_slice(b);
        }
        if let (Some(rows), Some((dim, f))) = (out.features.as_deref_mut(), self.features.as_ref()) {
            f(env.game().state(obs.state)?, &mut rows[i * dim..(i + 1) * dim]);
        }
        Ok(())
    }
}
