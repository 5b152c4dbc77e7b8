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
/// let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game)?;
/// let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game)?;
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
        let h = prob::sample(nh, |i| pi[i], rng);
        let (next, p_next) = tables.trans(si, r.index(), h);
        let k = prob::sample(p_next.len(), |i| p_next[i], rng);
        let reward = tables.reward_at(si, r.index(), h, theta.index());
        ret += disc * reward;
        disc *= tables.discount();
        probability *= pi[h] * p_next[k];
        let (ha, sn) = (HumanActionId::new(h), next[k]);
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
