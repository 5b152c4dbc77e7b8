//! Closed-loop episodes: an online robot against a simulated human.

use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, Episode, HumanActionId, Step, Trajectory};
use crate::prob;
use crate::robot::Robot;

use super::humans::SimulatedHuman;

/// One episode of `robot` against `human` for the true objective `objective`, for the
/// game's horizon (or `max_turns` if it has none), with nature and the human sampled from
/// `rng`. The episode records the robot's belief before each turn; its probability is the
/// product of the human's and nature's probabilities of the sampled choices.
///
/// # Errors
/// [`Error::Unknown`] for an objective not in the game; [`Error::MissingHorizon`] if the
/// game has no horizon and `max_turns` is `None`; [`Error::IdOutOfRange`] for a robot
/// action the state does not have; the errors of a human policy that is not a
/// distribution over the state's actions; the robot's and the human's own errors
/// (a robot or human of another game is [`Error::WrongGame`]); [`Error::BudgetExceeded`]
/// past the game's work budget (one step per turn: an endless game stops here) or memory
/// budget (the episode's steps), see [`crate::limits`]; [`Error::NonFinite`] if the return
/// overflows.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans, seeded};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let lit = LiteralHuman::new(game.tables(), &beta)?;
/// let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
/// let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
/// let mut rng = seeded(1);
/// // The pragmatic robot with the pedagogic human it assumes …
/// let mut human = humans::Equilibrium::new(&cirl, lit);
/// let recipe = vec![2, 1, 1];
/// let ep = closed_loop(&game, &mut BeliefRobot::new(&cirl), &mut human, &recipe, None, &mut rng)?;
/// assert_eq!(ep.steps.len(), 2);
/// // … and the literal robot with a pedagogic human it does not assume.
/// let ep = closed_loop(&game, &mut BeliefRobot::new(&irl), &mut human, &recipe, None, &mut rng)?;
/// assert!(ep.probability > 0.0);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn closed_loop<G, R>(
    game: &CompiledGame<G>,
    robot: &mut dyn Robot,
    human: &mut dyn SimulatedHuman,
    objective: &G::Objective,
    max_turns: Option<usize>,
    rng: &mut R,
) -> Result<Episode<G>>
where
    G: CirlGame,
    R: rand::Rng + ?Sized,
{
    let theta = game.require_objective(objective)?;
    let tables = &**game.tables();
    let turns = tables.horizon().or(max_turns).ok_or(Error::MissingHorizon { discount: tables.discount() })?;
    robot.reset(tables)?;
    human.reset(tables, theta)?;
    let mut s = tables.initial_state();
    let (mut steps, mut ret, mut disc, mut probability) = (Vec::new(), 0.0, 1.0, 1.0);
    let mut meter = super::EpisodeMeter::new(tables);
    for t in 0..turns {
        if tables.terminal_at(s.index()) {
            break;
        }
        meter.turn()?;
        let belief = robot.belief().clone();
        let r = robot.act(tables, t, s)?;
        let (si, nr, nh) = (s.index(), tables.nr(s.index()), tables.nh(s.index()));
        if r.index() >= nr {
            return Err(Error::IdOutOfRange { what: "robot action", index: r.index(), len: nr });
        }
        let pi = human.policy(tables, t, s, r)?;
        if pi.len() != nh {
            return Err(Error::LengthMismatch { what: "simulated human's policy", expected: nh, found: pi.len() });
        }
        prob::check_distribution("simulated human's policy", None, pi.as_slice())?;
        let (ha, sn, reward, p) = draw_turn(tables, si, r.index(), pi.as_slice(), theta.index(), rng);
        ret += disc * reward;
        disc *= tables.discount();
        probability *= p;
        robot.observe(tables, t, s, ha, sn)?;
        human.observe(tables, t, s, r, ha, sn)?;
        steps.push(Step { turn: t, state: s, belief, robot_action: r, human_action: ha, reward, next_state: sn });
        s = sn;
    }
    let traj = Trajectory {
        objective: theta,
        steps,
        final_state: s,
        final_belief: robot.belief().clone(),
        discounted_return: super::check_return("an episode's discounted return", ret)?,
        probability,
        fingerprint: tables.fingerprint(),
    };
    game.episode(&traj)
}

/// One turn's draws once the robot has chosen `r` in state `s`: the human's answer from her
/// policy `pi`, then nature's next state, from `rng` in that order. Returns them with the
/// reward for objective `theta` and the probability of the two draws, `π(a_H)·T(s')`.
fn draw_turn<R: rand::Rng + ?Sized>(
    tables: &crate::game::Tables,
    s: usize,
    r: usize,
    pi: &[f64],
    theta: usize,
    rng: &mut R,
) -> (HumanActionId, crate::game::StateId, f64, f64) {
    let h = prob::sample(pi.len(), |i| pi[i], rng);
    let (next, p_next) = tables.trans(s, r, h);
    let k = prob::sample(p_next.len(), |i| p_next[i], rng);
    (HumanActionId::new(h), next[k], tables.reward_at(s, r, h, theta), pi[h] * p_next[k])
}

/// [`closed_loop`] of a replanning [`PomcpRobot`](crate::solver::PomcpRobot) against the
/// literal human, on a game that is never compiled as a whole. Each turn compiles the
/// local game from the current state and turn ([`CompiledGame::local`]), searches it from
/// its root, computes the literal human's table on it and samples her answer and nature's
/// from `rng`. The searches and the human's policies are those of the whole game, and the
/// draws come in the same order. So the episode is the one of
/// `closed_loop(&CompiledGame::new(game)?, &mut PomcpRobot::new(planner.clone(), seed),
/// &mut humans::Literal::new(LiteralHuman::new(tables, rule)?), objective, None, rng)`,
/// bit for bit (`tests/closed_loop.rs`). This is POMCP in closed loop on a game too large
/// to compile. Each turn costs a local compile and a literal table, which a robot on the
/// whole compiled game does not pay.
///
/// # Errors
/// [`Error::MissingHorizon`] for a game without a horizon; [`Error::Unknown`] for an
/// objective not in the game; the errors of [`CompiledGame::local`], of the searches and
/// of [`LiteralHuman::new`](crate::human::LiteralHuman::new); [`Error::BudgetExceeded`] past the game's budgets, as
/// [`closed_loop`].
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{local_closed_loop, seeded};
/// use cirl::solver::{Budget, Pomcp};
/// // 21^8 ≈ 3.8·10^10 states: CompiledGame::new would give up.
/// let recipes = vec![vec![1, 0, 1, 0, 0, 0, 0, 1], vec![0, 1, 0, 0, 1, 0, 1, 0]];
/// let big = CountChefWorld::new(8, 20, recipes, 3)?;
/// let planner = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).with_budget(Budget::Simulations(2000))?;
/// let recipe = vec![1, 0, 1, 0, 0, 0, 0, 1];
/// let ep = local_closed_loop(&big, &planner, 0, &Boltzmann::new(5.0)?, &recipe, &mut seeded(2))?;
/// assert_eq!(ep.steps.len(), 3);
/// assert!(ep.probability > 0.0);
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn local_closed_loop<G, R>(
    game: &G,
    planner: &crate::solver::Pomcp,
    seed: u64,
    rule: &dyn crate::human::ChoiceRule,
    objective: &G::Objective,
    rng: &mut R,
) -> Result<Episode<G>>
where
    G: CirlGame,
    R: rand::Rng + ?Sized,
{
    use crate::game::EpisodeStep;
    let turns = game.horizon().ok_or(Error::MissingHorizon { discount: game.discount() })?;
    // Turn 0's local game validates the game; every local game lists the game's
    // objectives in its order, so θ's id is the same in all of them.
    let mut local = CompiledGame::local(game, game.initial_state(), 0)?;
    let theta = local.require_objective(objective)?;
    let mut robot = crate::solver::PomcpRobot::new(planner.clone(), seed);
    robot.reset(local.tables())?;
    let mut meter = super::EpisodeMeter::new(local.tables());
    let mut state = game.initial_state();
    let (mut steps, mut ret, mut disc, mut probability) = (Vec::new(), 0.0, 1.0, 1.0);
    for t in 0..turns {
        if t > 0 {
            local = CompiledGame::local(game, state.clone(), t)?;
        }
        let tables = &**local.tables();
        let root = tables.initial_state();
        if tables.terminal_at(root.index()) {
            break;
        }
        meter.turn()?;
        let belief = robot.belief().clone();
        // The robot's turn-t search, seeded as on the whole game, from the local root.
        robot = robot.with_seed(seed.wrapping_add(t as u64));
        let r = robot.act(tables, 0, root)?;
        let mut human = super::humans::Literal::new(crate::human::LiteralHuman::new(tables, rule)?);
        human.reset(tables, theta)?;
        let pi = human.policy(tables, 0, root, r)?;
        prob::check_distribution("simulated human's policy", None, pi.as_slice())?;
        let (ha, sn, reward, p) = draw_turn(tables, root.index(), r.index(), pi.as_slice(), theta.index(), rng);
        ret += disc * reward;
        disc *= tables.discount();
        probability *= p;
        robot.observe(tables, 0, root, ha, sn)?;
        let next_state = local.state(sn)?.clone();
        steps.push(EpisodeStep {
            turn: t,
            state: std::mem::replace(&mut state, next_state.clone()),
            belief: local.belief(&belief)?,
            robot_action: local.robot_action(root, r)?.clone(),
            human_action: local.human_action(root, ha)?.clone(),
            reward,
            next_state,
        });
    }
    Ok(Episode {
        objective: objective.clone(),
        steps,
        final_state: state,
        final_belief: local.belief(robot.belief())?,
        discounted_return: super::check_return("an episode's discounted return", ret)?,
        probability,
    })
}

/// A simulated human given as a function of the user's types, for
/// [`generative_closed_loop`]: `(turn, state, robot action, true objective, A_H(state))` →
/// her distribution over `A_H(state)`, in that order.
pub type HumanPolicy<'a, G> = dyn FnMut(
        usize,
        &<G as CirlGame>::State,
        &<G as CirlGame>::RobotAction,
        &<G as CirlGame>::Objective,
        &[<G as CirlGame>::HumanAction],
    ) -> Vec<f64>
    + 'a;

/// [`closed_loop`] of a replanning POMCP robot on a [`GenerativeGame`](crate::game::GenerativeGame),
/// against a simulated human given as a function of the user's types. Each turn `t` the
/// robot searches from `(t, s, b)` with [`Pomcp::search`](crate::solver::Pomcp::search),
/// seeded `seed + t`, and takes the search's action. The human answers from
/// `human(t, s, a_R, θ, A_H(s))`, then nature draws the next state, both from `rng` in
/// that order. The robot updates its belief by eq. 2 on the search's simulated-human
/// frequencies, as [`PomcpRobot`](crate::solver::PomcpRobot) does. So the episode is
/// `closed_loop(&CompiledGame::new(game)?, &mut PomcpRobot::new(planner.clone(), seed),
/// human, objective, max_turns, rng)` on the compiled game, bit for bit, for a simulated
/// human with the same policies (`tests/generative.rs`). The game is read only as far as
/// the searches and the episode reach, and the cache keeps it for the next episode.
///
/// The episode lasts until a terminal state or the horizon, or for `max_turns` turns in a
/// game without a horizon, as in [`closed_loop`].
///
/// # Errors
/// [`Error::MissingHorizon`] for a game without a horizon and no `max_turns`;
/// [`Error::Unknown`] for an objective not in the game; the errors of
/// [`Pomcp::search`](crate::solver::Pomcp::search) and of reading
/// the game; [`Error::LengthMismatch`], [`Error::InvalidProbability`] or
/// [`Error::NotADistribution`] for a human policy that is not a distribution over
/// `A_H(s)`; [`Error::ZeroEvidence`](crate::Error) from the belief update;
/// [`Error::BudgetExceeded`] past the game's budgets.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{generative_closed_loop, seeded};
/// use cirl::game::GenerativeGame;
/// use cirl::solver::{Budget, Pomcp, Rollout};
/// // 21^8 ≈ 3.8·10^10 states, and three turns.
/// let recipes = vec![vec![1, 0, 1, 0, 0, 0, 0, 1], vec![0, 1, 0, 0, 1, 0, 1, 0]];
/// let big = CountChefWorld::new(8, 20, recipes, 3)?;
/// let mut game = GenerativeGame::new(&big)?;
/// let planner = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
///     .with_rollout(Rollout::Uniform)
///     .with_literal_prior(0.0)?
///     .with_budget(Budget::Simulations(2000))?;
/// // A human who adds an ingredient of her recipe that is still missing, else waits.
/// let mut human = |_t: usize, s: &CountState, _r: &CountAction, theta: &Vec<u8>, actions: &[CountAction]| {
///     let CountState::Counts(n) = s else { return vec![1.0 / actions.len() as f64; actions.len()] };
///     let wanted = (0..n.len()).find(|&i| n[i] < theta[i]);
///     let pick = actions.iter().position(|a| match (a, wanted) {
///         (CountAction::Add(i), Some(w)) => *i == w,
///         (CountAction::Wait, None) => true,
///         _ => false,
///     });
///     let mut p = vec![0.0; actions.len()];
///     p[pick.unwrap_or(0)] = 1.0;
///     p
/// };
/// let recipe = vec![1, 0, 1, 0, 0, 0, 0, 1];
/// let ep = generative_closed_loop(&mut game, &planner, 0, &mut human, &recipe, None, &mut seeded(2))?;
/// assert_eq!(ep.steps.len(), 3);
/// println!("return {}, {} states read", ep.discounted_return, game.num_states());
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn generative_closed_loop<G, R>(
    game: &mut crate::game::GenerativeGame<G>,
    planner: &crate::solver::Pomcp,
    seed: u64,
    human: &mut HumanPolicy<'_, G>,
    objective: &G::Objective,
    max_turns: Option<usize>,
    rng: &mut R,
) -> Result<Episode<G>>
where
    G: CirlGame,
    R: rand::Rng + ?Sized,
{
    use crate::game::{ActionPair, EpisodeStep, HumanActionId};
    // As `closed_loop`: the horizon, or `max_turns` for a game without one.
    let turns = game.horizon().or(max_turns).ok_or(Error::MissingHorizon { discount: game.discount() })?;
    let theta = game.require_objective(objective)?;
    let mut meter = super::EpisodeMeter::with_limits(game.limits(), game.objectives().len());
    let mut belief = game.prior().clone();
    let mut state = game.game().initial_state();
    let (mut steps, mut ret, mut disc, mut probability) = (Vec::new(), 0.0, 1.0, 1.0);
    for t in 0..turns {
        let s = game.discover(&state)?;
        if game.is_terminal(s)? {
            break;
        }
        meter.turn()?;
        let planner = planner.clone().with_seed(seed.wrapping_add(t as u64));
        let search = planner.search(&mut *game, t, state.clone(), &belief, crate::solver::Run::default())?;
        let r = search.robot_action;
        let robot_action = game.robot_action(s, r)?.clone();
        let actions = game.human_actions(s)?;
        let pi = human(t, &state, &robot_action, objective, actions);
        if pi.len() != actions.len() {
            return Err(Error::LengthMismatch {
                what: "simulated human's policy",
                expected: actions.len(),
                found: pi.len(),
            });
        }
        prob::check_distribution("simulated human's policy", None, &pi)?;
        // The draws of `draw_turn`, in its order: her answer, then nature's next state.
        let h = HumanActionId::new(prob::sample(pi.len(), |i| pi[i], rng));
        let pair = ActionPair::new(r, h);
        let reward = game.reward(s, pair, theta)?;
        let (next, p_next) = game.transition(s, pair)?;
        let k = prob::sample(p_next.len(), |i| p_next[i], rng);
        let (sn, p) = (next[k], pi[h.index()] * p_next[k]);
        ret += disc * reward;
        disc *= game.discount();
        probability *= p;
        let after = crate::robot::online::observe(&belief, &search.human_frequencies(), h)?;
        let before = std::mem::replace(&mut belief, after);
        let next_state = game.state(sn)?.clone();
        steps.push(EpisodeStep {
            turn: t,
            state: std::mem::replace(&mut state, next_state.clone()),
            belief: game.belief(&before)?,
            robot_action,
            human_action: game.human_action(s, h)?.clone(),
            reward,
            next_state,
        });
    }
    Ok(Episode {
        objective: objective.clone(),
        steps,
        final_state: state,
        final_belief: game.belief(&belief)?,
        discounted_return: super::check_return("an episode's discounted return", ret)?,
        probability,
    })
}
