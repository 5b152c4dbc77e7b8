//! Every function that takes a solution (or a policy, robot, human table or trajectory)
//! and a game checks that they belong together: a wrong-game call is a typed error, never
//! a panic and never a silent value.

mod common;

use cirl::Error;
use cirl::domains::{ChefWorld, Recipe};
use cirl::eval::humans::{Equilibrium, Literal};
use cirl::eval::{closed_loop, evaluate, most_likely_episode, rollout, seeded};
use cirl::game::CompiledGame;
use cirl::human::LiteralHuman;
use cirl::prelude::{Policy, Solver};
use cirl::robot::{BeliefRobot, Robot};
use cirl::solver::Run;
use cirl::solver::{ExactSolver, GridSolver, PlanSolver, PomcpRobot};
use common::{pedagogic, rule};

/// Two kitchens of the same shape (18 states, the same actions, two recipes): only the
/// recipes, and so the rewards, differ.
fn kitchens() -> (CompiledGame<ChefWorld>, CompiledGame<ChefWorld>) {
    let paper = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let toast = Recipe::parse("toast:absent/absent/toasted").unwrap();
    let other = CompiledGame::new(&ChefWorld::new(vec![Recipe::salad(), toast]).unwrap()).unwrap();
    assert_eq!(paper.tables().num_states(), other.tables().num_states());
    assert_ne!(paper.tables().fingerprint(), other.tables().fingerprint());
    (paper, other)
}

fn wrong<T: std::fmt::Debug>(r: cirl::Result<T>) -> bool {
    matches!(r, Err(Error::WrongGame { .. }))
}

#[test]
fn evaluation_and_simulation_check_the_game() {
    let (paper, other) = kitchens();
    let tree = ExactSolver::new(pedagogic(5.0)).solve(&paper, Run::default()).unwrap();
    let grid = GridSolver::new(pedagogic(5.0)).with_resolution(4).unwrap().solve(&paper, Run::default()).unwrap();
    let plans = PlanSolver::new(pedagogic(5.0)).solve(&paper, Run::default()).unwrap();
    let salad = Recipe::salad();
    for policy in [&tree as &dyn Policy, &grid, &plans] {
        assert!(evaluate(&paper, policy).is_ok());
        assert!(wrong(evaluate(&other, policy)));
        assert!(wrong(rollout(&other, policy, &salad, &mut seeded(0))));
        assert!(wrong(most_likely_episode(&other, policy, &salad)));
    }
}

#[test]
fn closed_loop_checks_the_robot_and_the_human() {
    let (paper, other) = kitchens();
    let tree = ExactSolver::new(pedagogic(5.0)).solve(&paper, Run::default()).unwrap();
    let grid = GridSolver::new(pedagogic(5.0)).with_resolution(4).unwrap().solve(&paper, Run::default()).unwrap();
    let plans = PlanSolver::new(pedagogic(5.0)).solve(&paper, Run::default()).unwrap();
    let lit_paper = LiteralHuman::new(paper.tables(), rule(5.0).as_ref()).unwrap();
    let lit_other = LiteralHuman::new(other.tables(), rule(5.0).as_ref()).unwrap();
    let salad = Recipe::salad();
    // Robots of one game, in the other (the 0.1 plan robot panicked here, and the grid
    // robot answered a value neither game can produce).
    let robots: Vec<Box<dyn Robot>> =
        vec![Box::new(BeliefRobot::new(&tree)), Box::new(BeliefRobot::new(&grid)), Box::new(BeliefRobot::new(&plans))];
    for mut robot in robots {
        let mut human = Literal::new(lit_other.clone());
        assert!(wrong(closed_loop(&other, robot.as_mut(), &mut human, &salad, None, &mut seeded(0))));
    }
    // A literal human, or an equilibrium human, of the other game.
    let mut robot = BeliefRobot::new(&tree);
    assert!(wrong(closed_loop(&paper, &mut robot, &mut Literal::new(lit_other), &salad, None, &mut seeded(0))));
    let other_tree = ExactSolver::new(pedagogic(5.0)).solve(&other, Run::default()).unwrap();
    let mut eq = Equilibrium::new(&other_tree, lit_paper.clone());
    assert!(wrong(closed_loop(&paper, &mut robot, &mut eq, &salad, None, &mut seeded(0))));
    // The matched pair runs.
    let mut eq = Equilibrium::new(&tree, lit_paper);
    assert!(closed_loop(&paper, &mut robot, &mut eq, &salad, None, &mut seeded(0)).is_ok());
    // A replanning robot plans on the game it is given, so it has no game of its own.
    let planner = cirl::solver::Pomcp::new(pedagogic(5.0)).with_budget(cirl::solver::Budget::Simulations(500)).unwrap();
    let mut pomcp = PomcpRobot::new(planner, 0);
    let mut human = Literal::new(LiteralHuman::new(other.tables(), rule(5.0).as_ref()).unwrap());
    assert!(closed_loop(&other, &mut pomcp, &mut human, &salad, None, &mut seeded(0)).is_ok());
    // The robot keeps the literal table it prepared for one game, and prepares a new one
    // for another: both games' episodes run.
    let mut human = Literal::new(lit_paper_again(&paper));
    assert!(closed_loop(&paper, &mut pomcp, &mut human, &salad, None, &mut seeded(0)).is_ok());
}

fn lit_paper_again(paper: &CompiledGame<ChefWorld>) -> LiteralHuman {
    LiteralHuman::new(paper.tables(), rule(5.0).as_ref()).unwrap()
}

#[test]
fn a_prepared_literal_table_belongs_to_its_game_and_its_rule() {
    let (paper, other) = kitchens();
    let planner = cirl::solver::Pomcp::new(pedagogic(5.0)).with_budget(cirl::solver::Budget::Simulations(200)).unwrap();
    let t = paper.tables();
    let (s0, b0) = (t.initial_state(), t.prior());
    // A table of the other game.
    let foreign = planner.prepare(other.tables()).unwrap();
    let with =
        |p: &cirl::solver::Pomcp, table: &Option<LiteralHuman>| p.clone().with_literal_table(table.clone().unwrap());
    assert!(wrong(with(&planner, &foreign).search(&**t, 0, s0, b0, Run::default())));
    // A table of another rule.
    let other_rule = cirl::solver::Pomcp::new(pedagogic(2.0)).prepare(t).unwrap();
    let e = with(&planner, &other_rule).search(&**t, 0, s0, b0, Run::default()).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    // A user's rule is one rule per instance: a table of one instance is refused for a
    // planner with another (even of the same type and parameters), and accepted for its own.
    #[derive(Debug)]
    struct Soft;
    impl cirl::human::ChoiceRule for Soft {
        fn policy(&self, _: &cirl::human::ChoiceContext, q: &[f64], out: &mut [f64]) {
            cirl::human::softmax(5.0, q, out);
        }
    }
    let (mine, theirs): (std::sync::Arc<dyn cirl::human::ChoiceRule>, std::sync::Arc<dyn cirl::human::ChoiceRule>) =
        (std::sync::Arc::new(Soft), std::sync::Arc::new(Soft));
    let pedagogic_with = |r: &std::sync::Arc<dyn cirl::human::ChoiceRule>| {
        cirl::solver::Pomcp::new(cirl::human::HumanModel::new(cirl::human::HumanKind::Pedagogic, r.clone()))
            .with_budget(cirl::solver::Budget::Simulations(200))
            .unwrap()
    };
    let own_table = pedagogic_with(&mine).prepare(t).unwrap();
    let e = with(&pedagogic_with(&theirs), &own_table).search(&**t, 0, s0, b0, Run::default()).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    assert!(e.to_string().contains("a user's rule"), "{e}");
    assert!(with(&pedagogic_with(&mine), &own_table).search(&**t, 0, s0, b0, Run::default()).is_ok());
    // The table keeps its planner's rule alive: once that planner and rule are gone, a new
    // rule cannot take its address and pass for it.
    let orphan =
        pedagogic_with(&(std::sync::Arc::new(Soft) as std::sync::Arc<dyn cirl::human::ChoiceRule>)).prepare(t).unwrap();
    for _ in 0..8 {
        let fresh: std::sync::Arc<dyn cirl::human::ChoiceRule> = std::sync::Arc::new(Soft);
        assert!(with(&pedagogic_with(&fresh), &orphan).search(&**t, 0, s0, b0, Run::default()).is_err());
    }
    // The right table: the search with a table computed afresh, bit for bit.
    assert!(planner.needs_literal());
    let own = planner.prepare(t).unwrap();
    assert_eq!(
        with(&planner, &own).search(&**t, 0, s0, b0, Run::default()).unwrap(),
        planner.search(&**t, 0, s0, b0, Run::default()).unwrap()
    );
}

#[test]
fn typed_episodes_check_the_game_of_their_trajectory() {
    let (paper, other) = kitchens();
    let tree = ExactSolver::new(pedagogic(5.0)).solve(&paper, Run::default()).unwrap();
    // A trajectory's typed view is built by the game it was played on…
    let ep = most_likely_episode(&paper, &tree, &Recipe::soup()).unwrap();
    assert_eq!(ep.objective, Recipe::soup());
    // … and an objective the game does not have is an error.
    let pizza = Recipe::parse("pizza:chopped/pureed/sliced").unwrap();
    assert!(matches!(most_likely_episode(&paper, &tree, &pizza), Err(Error::Unknown { .. })));
    // The check every typed function uses.
    assert!(paper.check("solution", tree.tables()).is_ok());
    assert!(wrong(other.check("solution", tree.tables())));
    // Re-targeting keeps the dynamics, and so the fingerprint.
    let retargeted = paper.with_prior(vec![0.2, 0.8]).unwrap();
    assert!(evaluate(&retargeted, &tree).is_ok());
}
