//! Closed-loop episodes: an online robot against a simulated human, on any [`Model`].

use crate::error::{Error, Result};
use crate::game::{CirlGame, Episode, EpisodeStep, TypedModel};
use crate::robot::Robot;

use super::humans::SimulatedHuman;

/// One episode of `robot` against `human` for the true objective `objective`, on any
/// model with typed views: a compiled game (`&game`) or a [`GenerativeGame`](crate::game::GenerativeGame)
/// read as far as the episode and the robot's searches reach (`&mut game`).
///
/// Each turn `t` in state `s` (the turn is [`env::play_turn`](crate::env::play_turn), which
/// an [`Env`](crate::env::Env) plays too): the robot acts ([`Robot::act`]), the human's policy
/// ([`SimulatedHuman::policy`]) gives `a_H`, drawn from `rng`, and then nature's next state
/// is drawn from `rng`: from the listed `T(· | s, a_H, a_R)` with one uniform draw, or by
/// the model's sampler ([`Model::sample_next`](crate::game::Model::sample_next)) where it lists none. Both observe the
/// turn. The episode lasts until a terminal state or the horizon, or `max_turns` turns in
/// a game without one. It records the robot's belief before each turn; its probability is
/// the product of the human's and nature's probabilities of the drawn choices, or `None`
/// if a transition was only sampled.
///
/// # Errors
/// [`Error::Unknown`] for an objective not in the game; [`Error::MissingHorizon`] if the
/// game has no horizon and `max_turns` is `None`; [`Error::IdOutOfRange`] for a robot
/// action the state does not have; [`Error::LengthMismatch`], [`Error::InvalidProbability`]
/// or [`Error::NotADistribution`] for a human policy that is not a distribution over the
/// state's actions; the robot's, the human's and the model's own errors (a robot or human
/// of another game is [`Error::WrongGame`]); [`Error::BudgetExceeded`] past the model's
/// work budget (one step per turn: an endless game stops here) or memory budget (the
/// episode's steps, `|Θ|·(size of (G::Objective, f64)) + 32` bytes each plus their list,
/// counted before the list grows to twice its capacity), see [`crate::limits`];
/// [`Error::NonFinite`] if the return overflows.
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
/// assert!(ep.probability.is_some_and(|p| p > 0.0));
/// # Ok::<(), cirl::Error>(())
/// ```
///
/// A replanning POMCP robot on a game too large to compile, against the literal human,
/// whose policy at each turn comes from the subgame below the state
/// ([`Model::subgame`](crate::game::Model::subgame)):
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans, seeded};
/// use cirl::game::GenerativeGame;
/// use cirl::solver::{Budget, Pomcp, PomcpRobot};
/// // 21^8 ≈ 3.8·10^10 states: CompiledGame::new would give up.
/// let recipes = vec![vec![1, 0, 1, 0, 0, 0, 0, 1], vec![0, 1, 0, 0, 1, 0, 1, 0]];
/// let big = CountChefWorld::new(8, 20, recipes, 3)?;
/// let mut game = GenerativeGame::new(&big)?;
/// let beta = Boltzmann::new(5.0)?;
/// let planner = Pomcp::new(HumanModel::pedagogic(beta)).with_budget(Budget::Simulations(2000))?;
/// let mut human = humans::Literal::rule(beta);
/// let recipe = vec![1, 0, 1, 0, 0, 0, 0, 1];
/// let ep = closed_loop(&mut game, &mut PomcpRobot::new(planner, 0), &mut human, &recipe, None, &mut seeded(2))?;
/// assert_eq!(ep.steps.len(), 3);
/// println!("return {}, {} states read", ep.discounted_return, game.num_states());
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn closed_loop<G, M, R>(
    mut game: M,
    robot: &mut dyn Robot,
    human: &mut dyn SimulatedHuman<G>,
    objective: &G::Objective,
    max_turns: Option<usize>,
    rng: &mut R,
) -> Result<Episode<G>>
where
    G: CirlGame,
    M: TypedModel<G>,
    R: rand::Rng + ?Sized,
{
    let theta = crate::game::require_objective(&game, objective)?;
    let turns = game.horizon().or(max_turns).ok_or(Error::MissingHorizon { discount: game.discount() })?;
    robot.reset(&game)?;
    human.reset(&game, theta)?;
    let belief_bytes = game.num_objectives() * std::mem::size_of::<(G::Objective, f64)>();
    let mut meter = super::EpisodeMeter::with_limits(&game.limits(), belief_bytes);
    let mut s = game.initial_state();
    let (mut steps, mut ret, mut disc, mut probability) = (Vec::new(), 0.0, 1.0, Some(1.0));
    let mut policy = Vec::new();
    for t in 0..turns {
        if game.is_terminal(s)? {
            break;
        }
        meter.turn(&mut steps)?;
        let belief = game.belief(robot.belief())?;
        let r = robot.act(&mut game, t, s)?;
        // Her answer, then nature's next state, from `rng` in that order.
        let turn = crate::env::play_turn(&mut game, &mut *human, t, s, r, theta, rng, &mut policy)?;
        let (h, sn, reward) = (turn.human_action, turn.next_state, turn.reward);
        ret += disc * reward;
        disc *= game.discount();
        probability = probability.zip(turn.next_probability).map(|(q, p)| q * turn.human_probability * p);
        robot.observe(&game, t, s, h, sn)?;
        steps.push(EpisodeStep {
            turn: t,
            state: game.state(s)?.clone(),
            belief,
            robot_action: game.robot_action(s, r)?.clone(),
            human_action: game.human_action(s, h)?.clone(),
            reward,
            next_state: game.state(sn)?.clone(),
        });
        s = sn;
    }
    Ok(Episode {
        objective: objective.clone(),
        steps,
        final_state: game.state(s)?.clone(),
        final_belief: game.belief(robot.belief())?,
        discounted_return: super::check_return("an episode's discounted return", ret)?,
        probability,
    })
}
