//! Closed-loop episodes: online robots against simulated humans.

mod common;

use cirl::Error;
use cirl::belief::Belief;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::eval::humans::{Equilibrium, Literal, SimulatedHuman, Uniform};
use cirl::eval::{SimRng, closed_loop, seeded};
use cirl::game::{CirlGame, CompiledGame, GenerativeGame, HumanActionId, Model, RobotActionId, StateId, Tables, Views};
use cirl::human::LiteralHuman;
use cirl::prelude::{Solution, Solver};
use cirl::rand::RngExt;
use cirl::robot::{BeliefRobot, Robot};
use cirl::solver::Run;
use cirl::solver::{Budget, ExactSolver, GridSolver, PlanSolver, Pomcp, PomcpRobot};
use common::{pedagogic, rule};

/// Mean return and its standard error over `n` episodes, θ drawn from the prior.
fn average<G: CirlGame>(
    game: &CompiledGame<G>,
    mut robot: impl FnMut() -> Box<dyn Robot>,
    human: &mut dyn SimulatedHuman<G>,
    n: usize,
    seed: u64,
) -> (f64, f64) {
    let mut rng: SimRng = seeded(seed);
    let prior = game.tables().prior().clone();
    let returns: Vec<f64> = (0..n)
        .map(|_| {
            let u: f64 = rng.random();
            let mut acc = 0.0;
            let theta = prior.iter().position(|p| {
                acc += p;
                u < acc
            });
            let theta = &game.objectives()[theta.unwrap_or(prior.len() - 1)];
            closed_loop(game, robot().as_mut(), human, theta, None, &mut rng).unwrap().discounted_return
        })
        .collect();
    let mean = returns.iter().sum::<f64>() / n as f64;
    let var = returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, (var / n as f64).sqrt())
}

fn table1() -> CompiledGame<CountChefWorld> {
    CompiledGame::new(&CountChefWorld::table1()).unwrap()
}

fn literal_table(t: &Tables, beta: f64) -> LiteralHuman {
    LiteralHuman::new(t, rule(beta).as_ref()).unwrap()
}

#[test]
fn a_robot_reading_its_solution_against_the_human_it_assumes_earns_the_solved_value() {
    let game = table1();
    let lit = literal_table(game.tables(), 5.0);
    let cirl = ExactSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    let mut human = Equilibrium::new(&cirl, lit.clone());
    let v = cirl.expected_value();
    let (m, se) = average(&game, || Box::new(BeliefRobot::new(cirl.clone())), &mut human, 4000, 1);
    assert!((m - v).abs() < 4.0 * se, "tree robot: {m} ± {se} vs {v}");
    // The best plan is the equilibrium here, so the plan robot earns the same.
    let plans = PlanSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    let (m, se) = average(&game, || Box::new(BeliefRobot::new(plans.clone())), &mut human, 4000, 2);
    assert!((m - v).abs() < 4.0 * se, "plan robot: {m} ± {se} vs {v}");
    // The literal robot with the literal human earns the literal value.
    let irl = ExactSolver::new(common::literal(5.0)).solve(&game, Run::default()).unwrap();
    let (m, se) = average(&game, || Box::new(BeliefRobot::new(irl.clone())), &mut Literal::new(lit), 4000, 3);
    assert!((m - irl.expected_value()).abs() < 4.0 * se, "literal: {m} ± {se} vs {}", irl.expected_value());
}

#[test]
fn a_grid_robot_on_seed_chefworld_earns_the_exact_value() {
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let lit = literal_table(game.tables(), 5.0);
    let exact = ExactSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    let grid = GridSolver::new(pedagogic(5.0)).with_resolution(16).unwrap().solve(&game, Run::default()).unwrap();
    let mut human = Equilibrium::new(&exact, lit);
    let (m, se) = average(&game, || Box::new(BeliefRobot::new(grid.clone())), &mut human, 3000, 4);
    assert!((m - exact.expected_value()).abs() < 4.0 * se, "{m} ± {se} vs {}", exact.expected_value());
}

#[test]
fn a_model_mismatch_costs_the_literal_robot() {
    // The pedagogic human teaches; the literal robot reads her actions as if she did not.
    let game = table1();
    let lit = literal_table(game.tables(), 5.0);
    let cirl = ExactSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    let irl = ExactSolver::new(common::literal(5.0)).solve(&game, Run::default()).unwrap();
    let mut human = Equilibrium::new(&cirl, lit);
    let (pragmatic, se1) = average(&game, || Box::new(BeliefRobot::new(cirl.clone())), &mut human, 3000, 5);
    let (literal, se2) = average(&game, || Box::new(BeliefRobot::new(irl.clone())), &mut human, 3000, 5);
    assert!(pragmatic - literal > 5.0 * (se1 * se1 + se2 * se2).sqrt(), "{pragmatic} vs {literal}");
    // A uniformly random human defeats both.
    let (random, _) = average(&game, || Box::new(BeliefRobot::new(cirl.clone())), &mut Uniform, 2000, 6);
    assert!(random < literal);
}

#[test]
fn a_pomcp_robot_reused_across_episodes_plays_as_a_fresh_one() {
    // The robot keeps its literal table across episodes (Pomcp::prepare once per game);
    // a reused, reseeded robot plays exactly the episodes of fresh robots.
    let game = table1();
    let lit = literal_table(game.tables(), 5.0);
    let planner = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(2000)).unwrap();
    let objectives = game.objectives().to_vec();
    let mut reused = PomcpRobot::new(planner.clone(), 0);
    for k in 0..6u64 {
        let theta = &objectives[k as usize % objectives.len()];
        reused = reused.with_seed(k);
        let a = closed_loop(&game, &mut reused, &mut Literal::new(lit.clone()), theta, None, &mut seeded(k)).unwrap();
        let mut fresh = PomcpRobot::new(planner.clone(), k);
        let b = closed_loop(&game, &mut fresh, &mut Literal::new(lit.clone()), theta, None, &mut seeded(k)).unwrap();
        assert_eq!(a, b);
    }
}

#[test]
fn a_replanning_pomcp_robot_earns_close_to_the_exact_value_but_can_learn_another_convention() {
    let game = table1();
    let lit = literal_table(game.tables(), 5.0);
    let cirl = ExactSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    let mut human = Equilibrium::new(&cirl, lit);
    let planner =
        Pomcp::new(pedagogic(5.0)).with_exploration(0.5).unwrap().with_budget(Budget::Simulations(20_000)).unwrap();
    let mut k = 0;
    let (m, se) = average(
        &game,
        || {
            k += 1;
            Box::new(PomcpRobot::new(planner.clone(), k))
        },
        &mut human,
        300,
        7,
    );
    // From the method (docs/theory.md): the replanning robot earns a little less than the
    // exact 0.9727, because its first search sometimes learns another convention.
    let v = cirl.expected_value();
    assert!(m > v - 0.06 && m < v + 4.0 * se, "{m} ± {se} vs {v}");
    // The shortfall: the simulated humans' learning dynamics sometimes settle on another
    // signalling convention than the payoff-dominant equilibrium's (paper §4: the fixed
    // point is not unique). Seed CONVENTION_SEED is one; a human who uses the exact
    // convention is then misread.
    let root = cirl.node(cirl.root().unwrap()).unwrap();
    let code = |pi: &cirl::nalgebra::DMatrix<f64>| -> Vec<usize> {
        (0..4).map(|th| (0..4).max_by(|&a, &b| pi[(a, th)].total_cmp(&pi[(b, th)])).unwrap()).collect()
    };
    let exact_code = code(&root.human_policy);
    let s = planner
        .clone()
        .with_seed(CONVENTION_SEED)
        .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())
        .unwrap();
    let learned = code(&s.human_frequencies());
    assert_eq!(s.robot_action, root.robot_action);
    // The exact convention has θ = 0 signal "add ingredient 2"; this search's humans learn
    // to signal it with "wait" (action 0).
    assert_eq!((exact_code[0], learned[0]), (2, 0), "{learned:?} vs {exact_code:?}");
}

/// A seed whose first search learns another signalling convention than the exact one:
/// from the method, 12 of seeds 0..200 give θ = 0 another signal, 29 is the first whose
/// robot action is the exact one (docs/theory.md).
const CONVENTION_SEED: u64 = 29;

#[test]
fn episodes_are_deterministic_and_bad_input_is_an_error() {
    let game = table1();
    let lit = literal_table(game.tables(), 2.0);
    let sol = ExactSolver::new(pedagogic(2.0)).solve(&game, Run::default()).unwrap();
    let recipe = vec![1, 0, 2];
    let run = |seed| {
        closed_loop(
            &game,
            &mut BeliefRobot::new(&sol),
            &mut Literal::new(lit.clone()),
            &recipe,
            None,
            &mut seeded(seed),
        )
        .unwrap()
    };
    assert_eq!(run(9), run(9));
    let e = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut Uniform, &vec![9, 9, 9], None, &mut seeded(0));
    assert!(matches!(e, Err(Error::Unknown { .. })));
    let w = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let g = CompiledGame::new(&w).unwrap();
    let grid = GridSolver::new(pedagogic(f64::INFINITY)).with_resolution(4).unwrap().solve(&g, Run::default()).unwrap();
    let mut robot = BeliefRobot::new(&grid);
    let e = closed_loop(&g, &mut robot, &mut Uniform, &recipe, None, &mut seeded(0));
    assert!(matches!(e, Err(Error::MissingHorizon { .. })));
    let ep = closed_loop(&g, &mut robot, &mut Uniform, &recipe, Some(5), &mut seeded(0)).unwrap();
    assert!(ep.steps.len() <= 5);
}

/// A robot that answers an action its state does not have.
struct Rogue(Belief);
impl Robot for Rogue {
    fn reset(&mut self, g: &dyn Model) -> cirl::Result<()> {
        self.0 = g.prior().clone();
        Ok(())
    }
    fn act(&mut self, _: &mut dyn Model, _: usize, _: StateId) -> cirl::Result<RobotActionId> {
        Ok(RobotActionId::new(999))
    }
    fn observe(&mut self, _: &dyn Model, _: usize, _: StateId, _: HumanActionId, _: StateId) -> cirl::Result<()> {
        Ok(())
    }
    fn belief(&self) -> &Belief {
        &self.0
    }
}

#[test]
fn wrong_games_and_rogue_robots_are_typed_errors() {
    let game = table1();
    let chef = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let sol = ExactSolver::new(pedagogic(2.0)).solve(&game, Run::default()).unwrap();
    let chef_sol = ExactSolver::new(pedagogic(2.0)).solve(&chef, Run::default()).unwrap();
    let recipe = vec![0, 2, 1];
    // A robot reading another game's solution.
    let e = closed_loop(&game, &mut BeliefRobot::new(&chef_sol), &mut Uniform, &recipe, None, &mut seeded(0));
    assert!(matches!(e, Err(Error::WrongGame { .. })), "{e:?}");
    // A literal human of another game.
    let mut foreign = Literal::new(literal_table(chef.tables(), 2.0));
    let e = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut foreign, &recipe, None, &mut seeded(0));
    assert!(matches!(e, Err(Error::WrongGame { .. })), "{e:?}");
    // The equilibrium of another game.
    let mut other = Equilibrium::new(&chef_sol, literal_table(chef.tables(), 2.0));
    let e = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut other, &recipe, None, &mut seeded(0));
    assert!(matches!(e, Err(Error::WrongGame { .. })), "{e:?}");
    // A robot that answers an action the state does not have.
    let e = closed_loop(&game, &mut Rogue(Belief::uniform(4).unwrap()), &mut Uniform, &recipe, None, &mut seeded(0));
    assert!(matches!(e, Err(Error::IdOutOfRange { what: "robot action", index: 999, .. })), "{e:?}");
}

/// Drives a robot by hand for one episode: the human answers each search with the action
/// its simulated human of θ = 0 took most often. Returns, per turn, the robot's action,
/// the bits of the search's value and the root's visits.
fn drive(robot: &mut PomcpRobot, t: &Tables, turns: usize) -> Vec<(RobotActionId, u64, u64)> {
    robot.reset(&t).unwrap();
    let mut s = t.initial_state();
    let mut out = Vec::new();
    for turn in 0..turns {
        if t.is_terminal(s).unwrap() {
            break;
        }
        let a = robot.act(&mut { t }, turn, s).unwrap();
        let search = robot.last_search().unwrap();
        let visits = search.actions.iter().map(|v| v.visits).sum::<u64>();
        out.push((a, search.value.to_bits(), visits));
        let freq = search.human_frequencies();
        let h = (0..freq.nrows()).max_by(|&x, &y| freq[(x, 0)].total_cmp(&freq[(y, 0)]).then(y.cmp(&x))).unwrap();
        let h = HumanActionId::new(h);
        let next = t.transition(s, cirl::game::ActionPair::new(a, h)).unwrap().0[0];
        robot.observe(&t, turn, s, h, next).unwrap();
        s = next;
    }
    out
}

#[test]
fn a_pomcp_robot_that_reuses_its_tree_adds_the_budget_to_the_kept_subtree() {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(4).unwrap()).unwrap();
    let t = game.tables();
    let planner = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(3000)).unwrap();
    // Without reuse every search starts empty: its root has exactly the budget's visits.
    let mut fresh = PomcpRobot::new(planner.clone(), 3);
    let plain = drive(&mut fresh, t, 4);
    assert!(plain.len() >= 2 && plain.iter().all(|&(_, _, v)| v == 3000), "{plain:?}");
    let mut robot = PomcpRobot::new(planner.clone(), 3).with_tree_reuse(true);
    for episode in 0..2 {
        let turns = drive(&mut robot, t, 4);
        // The first search is the same as without reuse (an episode starts empty, the
        // same seed); a later one adds the budget to the simulations kept below the
        // answer that was observed, which the most frequent answer always has.
        assert_eq!(turns[0], plain[0], "episode {episode}");
        assert!(turns[1..].iter().all(|&(_, _, v)| v > 3000), "episode {episode}: {turns:?}");
        // Deterministic: another robot with the same seed plays the same searches.
        let mut twin = PomcpRobot::new(planner.clone(), 3).with_tree_reuse(true);
        assert_eq!(drive(&mut twin, t, 4), turns);
    }
    // A stationary game (eager literal table, depth-limited searches) reuses its tree too.
    let stationary = CompiledGame::new(&CountChefWorld::table1().with_discount(0.9, None).unwrap()).unwrap();
    let planner = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(1000)).unwrap().with_max_depth(3).unwrap();
    let mut robot = PomcpRobot::new(planner, 5).with_tree_reuse(true);
    let turns = drive(&mut robot, stationary.tables(), 3);
    assert_eq!(turns.len(), 3);
    assert_eq!(turns[0].2, 1000);
    assert!(turns[1..].iter().all(|&(_, _, v)| v > 1000), "{turns:?}");
}

#[test]
fn a_closed_loop_on_a_generative_game_is_the_closed_loop_on_the_whole_game() {
    use cirl::human::Boltzmann;
    // The planner needs the literal table (its prior): on the generative game each search
    // runs on the subgame below its state, and so does the literal human's policy.
    let planner = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(2000)).unwrap();
    let rule = Boltzmann::new(3.0).unwrap();
    let games = [
        // Three turns on a small count game, two on the authors' recipes with up to 6 of
        // each ingredient (16,808 states in all).
        CountChefWorld::new(4, 3, vec![vec![2, 0, 1, 1], vec![0, 2, 1, 0]], 3).unwrap(),
        CountChefWorld::new(5, 6, vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]], 2)
            .unwrap()
            .with_discount(0.95, Some(2))
            .unwrap(),
    ];
    for game in &games {
        let whole = CompiledGame::new(game).unwrap();
        let lit = LiteralHuman::new(whole.tables(), &rule).unwrap();
        let mut lazy = GenerativeGame::new(game).unwrap();
        for (k, objective) in whole.objectives().iter().enumerate() {
            for seed in 0..3u64 {
                let mut robot = PomcpRobot::new(planner.clone(), seed);
                let mut human = Literal::new(lit.clone());
                let mut rng = seeded(10 + seed + k as u64);
                let a = closed_loop(&whole, &mut robot, &mut human, objective, None, &mut rng).unwrap();
                let mut rng = seeded(10 + seed + k as u64);
                let mut robot = PomcpRobot::new(planner.clone(), seed);
                let b =
                    closed_loop(&mut lazy, &mut robot, &mut Literal::rule(rule), objective, None, &mut rng).unwrap();
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "objective {objective:?}, seed {seed}");
            }
        }
    }
    // A game without a horizon has no subgame, and an objective that is not in the game is
    // an error.
    let stationary = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let mut lazy = GenerativeGame::new(&stationary).unwrap();
    let mut robot = PomcpRobot::new(planner.clone(), 0);
    let e = closed_loop(&mut lazy, &mut robot, &mut Literal::rule(rule), &vec![2, 0, 2], Some(3), &mut seeded(0))
        .unwrap_err();
    assert!(matches!(e, Error::MissingHorizon { .. }), "{e}");
    let mut lazy = GenerativeGame::new(CountChefWorld::table1()).unwrap();
    let e =
        closed_loop(&mut lazy, &mut robot, &mut Literal::rule(rule), &vec![9, 9, 9], None, &mut seeded(0)).unwrap_err();
    assert!(matches!(e, Error::Unknown { what: "objective", .. }), "{e}");
}

#[test]
fn a_kept_tree_is_not_used_in_another_game() {
    // A robot driven by hand keeps a subtree of game A, then is asked to act in game B
    // (the same objectives' count, far fewer states) at the kept root's (turn, state id).
    // The tree's states are A's: B's search must start empty instead of reading them.
    let recipes = vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]];
    let a = CompiledGame::new(&CountChefWorld::new(5, 6, recipes, 2).unwrap()).unwrap();
    let b = CompiledGame::new(&CountChefWorld::new(3, 2, vec![vec![2, 0, 1], vec![0, 2, 1]], 2).unwrap()).unwrap();
    let (ta, tb) = (&**a.tables(), &**b.tables());
    let planner = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(3000)).unwrap();
    let mut robot = PomcpRobot::new(planner, 1).with_tree_reuse(true);
    robot.reset(&ta).unwrap();
    let s0 = ta.initial_state();
    let r = robot.act(&mut { ta }, 0, s0).unwrap();
    let h = HumanActionId::new(0);
    let next = ta.transition(s0, cirl::game::ActionPair::new(r, h)).unwrap().0[0];
    assert!(robot.last_search().unwrap().posterior(h, next).is_some(), "the search reached the answer");
    robot.observe(&ta, 0, s0, h, next).unwrap();
    assert!(next.index() < tb.num_states(), "{next:?}");
    robot.act(&mut { tb }, 1, next).unwrap();
    let visits: u64 = robot.last_search().unwrap().actions.iter().map(|v| v.visits).sum();
    assert_eq!(visits, 3000, "an empty tree, not game A's");
}

#[test]
fn a_planning_robot_on_pomcp_is_the_pomcp_robot_without_tree_reuse() {
    use cirl::robot::PlanningRobot;
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(4).unwrap()).unwrap();
    let stationary = CompiledGame::new(&CountChefWorld::table1().with_discount(0.9, None).unwrap()).unwrap();
    let planner = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(1000)).unwrap();
    let lit = LiteralHuman::new(game.tables(), &cirl::human::Boltzmann::new(5.0).unwrap()).unwrap();
    for seed in 0..3u64 {
        for theta in game.objectives() {
            let mut human = Literal::new(lit.clone());
            let a = closed_loop(
                &game,
                &mut PomcpRobot::new(planner.clone(), seed),
                &mut human,
                theta,
                None,
                &mut seeded(seed),
            )
            .unwrap();
            let b = closed_loop(
                &game,
                &mut PlanningRobot::new(planner.clone(), seed),
                &mut human,
                theta,
                None,
                &mut seeded(seed),
            )
            .unwrap();
            assert_eq!(a, b, "seed {seed}");
        }
        // Without a horizon (the eager literal table), for a few turns.
        let p = planner.clone().with_max_depth(3).unwrap();
        let theta = &stationary.objectives()[1];
        let a = closed_loop(
            &stationary,
            &mut PomcpRobot::new(p.clone(), seed),
            &mut Uniform,
            theta,
            Some(3),
            &mut seeded(seed),
        );
        let b =
            closed_loop(&stationary, &mut PlanningRobot::new(p, seed), &mut Uniform, theta, Some(3), &mut seeded(seed));
        assert_eq!(a.unwrap(), b.unwrap());
    }
    // Observing before acting is an error.
    let mut robot = PlanningRobot::new(planner, 0);
    let t: &Tables = game.tables();
    robot.reset(&t).unwrap();
    let (s0, h) = (t.initial_state(), HumanActionId::new(0));
    assert!(matches!(robot.observe(&t, 0, s0, h, s0), Err(Error::Unsupported { .. })));
}
