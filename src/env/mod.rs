//! Environments for learners: a game played turn by turn against a simulated human, with
//! the robot's actions given by the caller, in the form reinforcement-learning libraries
//! step (reset, step, observation, action mask).
//!
//! - [`Env`]: one episode at a time. At [`reset`](Env::reset) the true objective θ is drawn
//!   from the prior `P0` and the human ([`SimulatedHuman`]) is told it; each
//!   [`step`](Env::step) takes the robot's action `a_R`, draws her answer
//!   `a_H ~ π_H(· | t, s, a_R; θ)` and nature's next state `s' ~ T(· | s, a_H, a_R)`, and
//!   returns the reward `r(s, a_H, a_R; θ)`.
//! - [`Actions`]: a side's actions as one fixed list (the union over the states, in the
//!   game's order), with each state's mask, for learners whose action space is one
//!   `Discrete(n)`.
//! - [`BeliefView`]: the robot's exact Bayesian belief (eq. 2) under a chosen model of the
//!   human, as part of the observation, for learners that should not have to learn Bayes.
//! - [`VecEnv`]: N copies stepped in one call into caller-owned buffers, resetting each
//!   copy on the step after its episode ends.
//! - [`TableRobot`]: a robot that plays a table of the observation (turn, state, the
//!   human's last action), what a tabular learner ends with;
//!   [`evaluate_robot`](crate::eval::evaluate_robot) gives its exact value.
//!
//! An environment's episodes are those of [`closed_loop`](crate::eval::closed_loop) with
//! the same robot and human: both play a turn with [`play_turn`], which draws the human's
//! answer and then nature's next state from the environment's generator. With
//! [`Env::reset_to`] (no draw of θ) and the same seed they are the same episodes, bit for
//! bit.

mod table;
mod vector;

pub use table::TableRobot;
pub use vector::{Batch, VecEnv, copy_seed};

use rand::SeedableRng;

use crate::error::{Error, Result};
use crate::eval::SimRng;
use crate::eval::humans::SimulatedHuman;
use crate::game::{ActionPair, CirlGame, HumanActionId, ObjectiveId, RobotActionId, StateId, TypedModel};
use crate::prob;

/// The seed of an environment's generator of objectives is its seed with these bits
/// flipped (its turns' generator has the seed itself).
const OBJECTIVE_STREAM: u64 = 0x9e37_79b9_7f4a_7c15;

/// An environment's generator of turns for `seed`: [`seeded`](crate::eval::seeded)`(seed)`.
fn turns_rng(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}

/// An environment's generator of objectives for `seed`.
fn objectives_rng(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed ^ OBJECTIVE_STREAM)
}

/// [`Error::LengthMismatch`] unless the unions list every state's actions of the game.
fn check_unions<R: Clone + Eq, H: Clone + Eq>(
    t: &crate::game::Tables,
    robot: &Actions<R>,
    human: &Actions<H>,
) -> Result<()> {
    for s in t.states() {
        crate::error::check_len(
            "robot actions of a state in the union",
            t.num_robot_actions(s)?,
            robot.of_state(s)?.len(),
        )?;
        crate::error::check_len(
            "human actions of a state in the union",
            t.num_human_actions(s)?,
            human.of_state(s)?.len(),
        )?;
    }
    Ok(())
}

/// What one turn of play drew, after the robot chose its action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// The human's answer `a_H`.
    pub human_action: HumanActionId,
    /// Nature's next state `s'`.
    pub next_state: StateId,
    /// `r(s, a_H, a_R; θ)`.
    pub reward: f64,
    /// `π_H(a_H | t, s, a_R; θ)`.
    pub human_probability: f64,
    /// `T(s' | s, a_H, a_R)`, or `None` if nature's move was only sampled
    /// ([`Model::sample_next`](crate::game::Model::sample_next)).
    pub next_probability: Option<f64>,
}

/// One turn at `(t, s)` after the robot chose `robot`: the human's policy
/// `π_H(· | t, s, a_R; θ)` (written into `policy`, a buffer reused between turns), her
/// answer drawn from `rng` (one uniform draw), the reward, and
/// nature's next state drawn from `rng` (one uniform draw from the listed
/// `T(· | s, a_H, a_R)`, or the model's sampler where it lists none). The human observes
/// the turn. [`closed_loop`](crate::eval::closed_loop) and [`Env`] both play their turns
/// with it.
///
/// # Errors
/// [`Error::IdOutOfRange`] for a robot action the state does not have;
/// [`Error::LengthMismatch`], [`Error::InvalidProbability`] or [`Error::NotADistribution`]
/// for a human policy that is not a distribution over the state's actions; the human's
/// and the model's own errors.
#[allow(clippy::too_many_arguments)] // one turn: who plays, where, the draws and a buffer
pub fn play_turn<G, M, R>(
    game: &mut M,
    human: &mut (impl SimulatedHuman<G> + ?Sized),
    t: usize,
    s: StateId,
    robot: RobotActionId,
    theta: ObjectiveId,
    rng: &mut R,
    policy: &mut Vec<f64>,
) -> Result<Turn>
where
    G: CirlGame,
    M: TypedModel<G>,
    R: rand::Rng + ?Sized,
{
    let (nr, nh) = game.expand(s)?;
    crate::error::check_id("robot action", robot.index(), nr)?;
    human.policy_into(game, t, s, robot, policy)?;
    let pi = &*policy;
    crate::error::check_len("simulated human's policy", nh, pi.len())?;
    prob::check_distribution("simulated human's policy", None, pi)?;
    // Her answer, then nature's next state, from `rng` in that order.
    let h = HumanActionId::new(prob::sample(nh, |i| pi[i], rng));
    let pair = ActionPair::new(robot, h);
    game.read(s, pair)?;
    let reward = game.reward(s, pair, theta)?;
    let (next_state, next_probability) = match game.transition(s, pair)? {
        Some((next, p)) => {
            let k = crate::game::draw_next(next, p, rng)?;
            (next[k], Some(p[k]))
        }
        None => (game.sample_next(s, pair, &mut &mut *rng)?, None),
    };
    human.observe(game, t, s, robot, h, next_state)?;
    Ok(Turn { human_action: h, next_state, reward, human_probability: pi[h.index()], next_probability })
}

/// The robot's exact Bayesian belief over Θ under a model of the human (eq. 2): for every
/// θ, a simulated human who knows θ gives the likelihood `π(a_H | t, s, a_R; θ)` of each
/// answer, and after each turn `b'(θ) ∝ b(θ)·π(a_H | t, s, a_R; θ)`. An answer that the
/// model gives probability 0 under every θ the belief allows leaves the belief unchanged,
/// as in the solvers' belief transition (`docs/semantics.md`), and is counted in
/// [`off_model`](Self::off_model).
///
/// The model need not be the human the environment plays: a literal model
/// ([`humans::Literal`](crate::eval::humans::Literal)) gives the belief of the IRL robot
/// whoever the human is.
pub struct BeliefView<'h, G: CirlGame> {
    humans: Vec<Box<dyn SimulatedHuman<G> + Send + 'h>>,
    belief: Vec<f64>,
    /// The likelihoods of the last answer under each θ.
    likelihood: Vec<f64>,
    /// The posterior, before it is swapped in as the belief.
    next: Vec<f64>,
    /// A model human's policy, reused.
    policy: Vec<f64>,
    off_model: usize,
}

impl<'h, G: CirlGame> BeliefView<'h, G> {
    /// The view whose model of the human for objective θ is `human(θ)`, for every θ of a
    /// game of `num_objectives` objectives.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for no objectives.
    pub fn new<H>(num_objectives: usize, mut human: impl FnMut(ObjectiveId) -> H) -> Result<Self>
    where
        H: SimulatedHuman<G> + Send + 'h,
    {
        if num_objectives == 0 {
            return Err(Error::EmptySet { what: "objectives", context: Some("a belief view".into()) });
        }
        let humans = (0..num_objectives)
            .map(|k| Box::new(human(ObjectiveId::new(k))) as Box<dyn SimulatedHuman<G> + Send + 'h>)
            .collect();
        let zeros = vec![0.0; num_objectives];
        Ok(Self {
            humans,
            belief: zeros.clone(),
            likelihood: zeros.clone(),
            next: zeros,
            policy: Vec::new(),
            off_model: 0,
        })
    }

    /// The belief, one entry per objective.
    pub fn belief(&self) -> &[f64] {
        &self.belief
    }

    /// The answers so far in this episode that the model gave probability 0 (the belief
    /// stayed as it was).
    pub fn off_model(&self) -> usize {
        self.off_model
    }

    fn reset(&mut self, game: &dyn TypedModel<G>) -> Result<()> {
        if self.humans.len() != game.num_objectives() {
            return Err(Error::LengthMismatch {
                what: "belief view's humans (one per objective)",
                expected: game.num_objectives(),
                found: self.humans.len(),
            });
        }
        self.belief.copy_from_slice(game.prior().as_slice());
        self.off_model = 0;
        for (k, h) in self.humans.iter_mut().enumerate() {
            h.reset(game, ObjectiveId::new(k))?;
        }
        Ok(())
    }

    /// Eq. 2 for the turn `(t, s, a_R, a_H) → s'`, then every model human observes it.
    fn update(
        &mut self,
        game: &dyn TypedModel<G>,
        (t, s, r): (usize, StateId, RobotActionId),
        h: HumanActionId,
        next: StateId,
    ) -> Result<()> {
        for (k, human) in self.humans.iter_mut().enumerate() {
            // Only θ the belief allows need a likelihood (a human model of a θ with
            // belief 0 may not even be defined there).
            self.likelihood[k] = if self.belief[k] > 0.0 {
                human.policy_into(game, t, s, r, &mut self.policy)?;
                let p = self.policy.get(h.index()).copied().ok_or(Error::LengthMismatch {
                    what: "belief view's human policy",
                    expected: h.index() + 1,
                    found: self.policy.len(),
                })?;
                if !(0.0..=1.0).contains(&p) {
                    return Err(Error::InvalidProbability {
                        what: "belief view's human policy",
                        context: None,
                        index: h.index(),
                        value: p,
                    });
                }
                p
            } else {
                0.0
            };
        }
        let likelihood = &self.likelihood;
        if !crate::belief::transition_into(&self.belief, |k| likelihood[k], &mut self.next) {
            self.off_model += 1;
        }
        std::mem::swap(&mut self.belief, &mut self.next);
        for human in &mut self.humans {
            human.observe(game, t, s, r, h, next)?;
        }
        Ok(())
    }
}

/// The result of one [`Env::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The turn that was played and what it drew.
    pub turn: Turn,
    /// The episode ended in a terminal state, or at the game's horizon (the horizon is
    /// part of the game, and the turn is part of the observation).
    pub terminated: bool,
    /// The episode was cut at the cap of [`Env::with_max_turns`] (for a game without a
    /// horizon, or one longer than the cap).
    pub truncated: bool,
}

/// What a learner observes before choosing the robot's action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation<'a> {
    /// The turn `t`, from 0.
    pub turn: usize,
    /// The state `s`.
    pub state: StateId,
    /// The state of the turn before and the human's action there (`None` at the first
    /// turn).
    pub last_human_action: Option<(StateId, HumanActionId)>,
    /// The belief of the [`BeliefView`], if the environment has one.
    pub belief: Option<&'a [f64]>,
}

/// One episode at a time of a game against a simulated human, stepped by the caller's
/// robot actions, with its own seeded generators ([`SimRng`]): one for the objectives
/// drawn at each reset, one for the turns, which is [`seeded`](crate::eval::seeded)`(seed)`
/// so that the turns draw what [`closed_loop`](crate::eval::closed_loop) with that
/// generator draws.
///
/// # Example
/// The literal human of Table 1, with the belief of a robot who assumes her: the learner
/// here adds the first ingredient it may, twice.
/// ```
/// use cirl::prelude::*;
/// use cirl::env::{BeliefView, Env};
/// use cirl::game::RobotActionId;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let view = BeliefView::new(game.tables().num_objectives(), |_| humans::Literal::rule(beta))?;
/// let mut env = Env::new(&game, humans::Literal::rule(beta), 7)?.with_belief(view)?;
/// let mut total = 0.0;
/// loop {
///     let step = env.step(RobotActionId::new(0))?;
///     total += step.turn.reward;
///     if step.terminated || step.truncated {
///         break;
///     }
/// }
/// let b = env.observation().belief.unwrap();
/// assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-12);
/// assert_eq!(env.observation().turn, 2);
/// assert!(env.step(RobotActionId::new(0)).is_err()); // the episode is over: reset first
/// env.reset()?;
/// # Ok::<(), cirl::Error>(())
/// ```
pub struct Env<'h, G: CirlGame, M: TypedModel<G>, H: SimulatedHuman<G>> {
    game: M,
    human: H,
    /// The turns' draws: the human's answers and nature's moves.
    rng: SimRng,
    /// The objectives' draws at each reset, apart from the turns' so that an episode of
    /// [`reset_to`](Self::reset_to) draws what [`closed_loop`](crate::eval::closed_loop) draws.
    objectives: SimRng,
    turns: usize,
    truncates: bool,
    belief: Option<BeliefView<'h, G>>,
    objective: ObjectiveId,
    state: StateId,
    turn: usize,
    last_human: Option<(StateId, HumanActionId)>,
    done: bool,
    /// The human's policy of the turn, reused.
    policy: Vec<f64>,
}

impl<'h, G: CirlGame, M: TypedModel<G>, H: SimulatedHuman<G>> Env<'h, G, M, H> {
    /// An environment of `game` against `human`, its generator seeded with `seed`, with a
    /// first episode started ([`reset`](Self::reset)).
    ///
    /// # Errors
    /// [`Error::MissingHorizon`] for a game without a horizon (cap its episodes with
    /// [`with_max_turns`](Self::with_max_turns)); the errors of [`reset`](Self::reset).
    pub fn new(game: M, human: H, seed: u64) -> Result<Self> {
        let turns = game.horizon().ok_or(Error::MissingHorizon { discount: game.discount() })?;
        Self::build(game, human, seed, turns, false)
    }

    /// An environment whose episodes stop after `max_turns` turns (truncated), for a game
    /// with or without a horizon (the horizon still ends an episode first).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `max_turns = 0`; the errors of
    /// [`reset`](Self::reset).
    pub fn with_max_turns(game: M, human: H, seed: u64, max_turns: usize) -> Result<Self> {
        if max_turns == 0 {
            return Err(Error::InvalidParameter { name: "max_turns", value: 0.0, expected: "at least 1" });
        }
        match game.horizon() {
            Some(h) if h <= max_turns => Self::build(game, human, seed, h, false),
            _ => Self::build(game, human, seed, max_turns, true),
        }
    }

    fn build(game: M, human: H, seed: u64, turns: usize, truncates: bool) -> Result<Self> {
        let s0 = game.initial_state();
        let mut env = Self {
            game,
            human,
            rng: turns_rng(seed),
            objectives: objectives_rng(seed),
            turns,
            truncates,
            belief: None,
            objective: ObjectiveId::new(0),
            state: s0,
            turn: 0,
            last_human: None,
            done: false,
            policy: Vec::new(),
        };
        env.reset()?;
        Ok(env)
    }

    /// The environment with the belief view `view` in its observation, and its episode
    /// restarted with the same objective.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if the view does not have one human per objective; the
    /// view's humans' errors.
    pub fn with_belief(mut self, view: BeliefView<'h, G>) -> Result<Self> {
        self.belief = Some(view);
        self.reset_to(self.objective)?;
        Ok(self)
    }

    /// Seeds the generators again with `seed`, as [`new`](Self::new) did, and starts a new
    /// episode ([`reset`](Self::reset)).
    ///
    /// # Errors
    /// The errors of [`reset`](Self::reset).
    pub fn reseed(&mut self, seed: u64) -> Result<ObjectiveId> {
        (self.rng, self.objectives) = (turns_rng(seed), objectives_rng(seed));
        self.reset()
    }

    /// Starts a new episode: θ drawn from the prior with one uniform draw of the
    /// environment's generator of objectives, the start state `s0`, turn 0.
    ///
    /// # Errors
    /// The human's and the belief view's errors.
    pub fn reset(&mut self) -> Result<ObjectiveId> {
        let prior = self.game.prior();
        let k = prob::sample(prior.len(), |i| prior[i], &mut self.objectives);
        let theta = ObjectiveId::new(k);
        self.reset_to(theta)?;
        Ok(theta)
    }

    /// Starts a new episode for the true objective `objective`, without drawing it.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an objective not in the game; the human's and the
    /// belief view's errors.
    pub fn reset_to(&mut self, objective: ObjectiveId) -> Result<()> {
        crate::error::check_id("objective", objective.index(), self.game.num_objectives())?;
        self.objective = objective;
        self.state = self.game.initial_state();
        self.turn = 0;
        self.last_human = None;
        self.human.reset(&self.game, objective)?;
        if let Some(view) = self.belief.as_mut() {
            view.reset(&self.game)?;
        }
        self.done = self.game.is_terminal(self.state)?;
        Ok(())
    }

    /// Plays one turn with the robot's action `robot` ([`play_turn`]), then updates the
    /// belief view.
    ///
    /// # Errors
    /// [`Error::EpisodeOver`] after the episode ended (call [`reset`](Self::reset));
    /// [`Error::IdOutOfRange`] for a robot action the state does not have (nothing is
    /// played); the errors of [`play_turn`] and of the belief view's humans, after which
    /// the episode is over (the turn was half played).
    pub fn step(&mut self, robot: RobotActionId) -> Result<Step> {
        if self.done {
            return Err(Error::EpisodeOver { turns: self.turn });
        }
        let (t, s) = (self.turn, self.state);
        // An action out of range changes nothing; any later error leaves the turn half
        // played (the human has seen it, the generator has moved), so the episode ends.
        let (nr, _) = self.game.expand(s)?;
        crate::error::check_id("robot action", robot.index(), nr)?;
        let played =
            play_turn(&mut self.game, &mut self.human, t, s, robot, self.objective, &mut self.rng, &mut self.policy)
                .and_then(|turn| {
                    if let Some(view) = self.belief.as_mut() {
                        view.update(&self.game, (t, s, robot), turn.human_action, turn.next_state)?;
                    }
                    Ok(turn)
                });
        let turn = played.inspect_err(|_| self.done = true)?;
        self.turn += 1;
        self.state = turn.next_state;
        self.last_human = Some((s, turn.human_action));
        let end = self.turn >= self.turns;
        let terminated = self.game.is_terminal(self.state)? || (end && !self.truncates);
        let truncated = end && !terminated;
        self.done = terminated || truncated;
        Ok(Step { turn, terminated, truncated })
    }

    /// What the learner observes now.
    pub fn observation(&self) -> Observation<'_> {
        Observation {
            turn: self.turn,
            state: self.state,
            last_human_action: self.last_human,
            belief: self.belief.as_ref().map(BeliefView::belief),
        }
    }

    /// The episode's true objective.
    pub fn objective(&self) -> ObjectiveId {
        self.objective
    }

    /// Whether the episode has ended (the next step is an error until a reset).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The belief view, if the environment has one.
    pub fn belief_view(&self) -> Option<&BeliefView<'h, G>> {
        self.belief.as_ref()
    }

    /// The game.
    pub fn game(&self) -> &M {
        &self.game
    }

    /// The number of turns an episode lasts at most (the horizon, or the cap of
    /// [`with_max_turns`](Self::with_max_turns)).
    pub fn max_turns(&self) -> usize {
        self.turns
    }
}

/// One side's actions of a compiled game as one fixed list: the union of every state's
/// `A_R(s)` (or `A_H(s)`), in the game's order (states by id, each state's actions in
/// order, each action at its first appearance), so that a learner's `Discrete(n)` action
/// `i` is the same action in every state; and each state's actions as indices into it.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::env::Actions;
/// use cirl::game::RobotActionId;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let actions = Actions::robot(&game)?;
/// let s0 = game.tables().initial_state();
/// let mut mask = vec![false; actions.len()];
/// actions.mask(s0, &mut mask)?;
/// let i = mask.iter().position(|&m| m).unwrap();
/// let local = RobotActionId::new(actions.local(s0, i)?);
/// assert_eq!(game.robot_action(s0, local)?, &actions.labels()[i]);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Actions<A> {
    labels: Vec<A>,
    /// `offsets[s]..offsets[s + 1]` indexes `global`: state `s`'s actions in the union.
    offsets: Vec<usize>,
    global: Vec<usize>,
}

impl<A: Clone + Eq> Actions<A> {
    /// The union of the robot actions of `game`. The labels are only comparable (no hash),
    /// so each state's actions are looked up in the union by a scan: the work is
    /// `Σ_s |A_R(s)| × (size of the union)`, counted on the game's work budget.
    ///
    /// # Errors
    /// [`Error::BudgetExceeded`] past the game's work budget.
    pub fn robot<G: CirlGame<RobotAction = A>>(game: &crate::game::CompiledGame<G>) -> Result<Self> {
        use crate::game::Views;
        Self::union(game, |s| game.robot_actions(s))
    }

    /// The union of the human actions of `game`, as [`robot`](Self::robot).
    ///
    /// # Errors
    /// As [`robot`](Self::robot).
    pub fn human<G: CirlGame<HumanAction = A>>(game: &crate::game::CompiledGame<G>) -> Result<Self> {
        use crate::game::Views;
        Self::union(game, |s| game.human_actions(s))
    }

    fn union<'g, G: CirlGame>(
        game: &'g crate::game::CompiledGame<G>,
        of: impl Fn(StateId) -> Result<&'g [A]>,
    ) -> Result<Self>
    where
        A: 'g,
    {
        let mut work = game.limits().work_meter("actions compared (the union of a side's actions)");
        let (mut labels, mut offsets, mut global) = (Vec::<A>::new(), vec![0], Vec::new());
        for s in game.tables().states() {
            for a in of(s)? {
                work.add(labels.len() as u64 + 1)?;
                let i = match labels.iter().position(|l| l == a) {
                    Some(i) => i,
                    None => {
                        labels.push(a.clone());
                        labels.len() - 1
                    }
                };
                global.push(i);
            }
            offsets.push(global.len());
        }
        Ok(Self { labels, offsets, global })
    }

    /// A union given as its labels and each state's actions as indices into them, for
    /// labels the game's own do not tell apart (a game whose labels are positions, such as
    /// one from Python functions).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for an index past the labels; [`Error::DuplicateLabel`] for a
    /// state with one index twice.
    pub fn from_indices(labels: Vec<A>, per_state: &[Vec<usize>]) -> Result<Self>
    where
        A: std::fmt::Debug,
    {
        let (mut offsets, mut global) = (vec![0], Vec::new());
        for own in per_state {
            for (k, &i) in own.iter().enumerate() {
                crate::error::check_id("action (into the union's labels)", i, labels.len())?;
                if own[..k].contains(&i) {
                    return Err(Error::DuplicateLabel { what: "action of a state", label: format!("{:?}", labels[i]) });
                }
                global.push(i);
            }
            offsets.push(global.len());
        }
        Ok(Self { labels, offsets, global })
    }

    /// The number of actions in the union.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether the union is empty (every state is terminal).
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// The union's actions, in order.
    pub fn labels(&self) -> &[A] {
        &self.labels
    }

    /// State `s`'s actions, as indices into the union, in the state's order.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state not in the game.
    pub fn of_state(&self, s: StateId) -> Result<&[usize]> {
        let n = self.offsets.len() - 1;
        if s.index() >= n {
            return Err(Error::IdOutOfRange { what: "state", index: s.index(), len: n });
        }
        Ok(&self.global[self.offsets[s.index()]..self.offsets[s.index() + 1]])
    }

    /// Writes state `s`'s mask: `out[i]` is whether union action `i` is one of the state's.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if `out` is not as long as the union;
    /// [`Error::IdOutOfRange`] for a state not in the game.
    pub fn mask(&self, s: StateId, out: &mut [bool]) -> Result<()> {
        if out.len() != self.len() {
            return Err(Error::LengthMismatch { what: "action mask", expected: self.len(), found: out.len() });
        }
        out.fill(false);
        for &i in self.of_state(s)? {
            out[i] = true;
        }
        Ok(())
    }

    /// State `s`'s own index of union action `i`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `i` is not in the union or not an action of `s` (the
    /// mask is false there).
    pub fn local(&self, s: StateId, i: usize) -> Result<usize> {
        let own = self.of_state(s)?;
        own.iter().position(|&g| g == i).ok_or(Error::IdOutOfRange {
            what: "action (not in this state's action mask)",
            index: i,
            len: self.len(),
        })
    }

    /// Union index of state `s`'s own action `local`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state not in the game or an action it does not have.
    pub fn global(&self, s: StateId, local: usize) -> Result<usize> {
        let own = self.of_state(s)?;
        own.get(local).copied().ok_or(Error::IdOutOfRange { what: "action", index: local, len: own.len() })
    }
}

#[cfg(test)]
mod tests;
