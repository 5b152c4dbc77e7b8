//! Unit tests of the parent module.

#![allow(clippy::float_cmp)] // exact 0/1 values and point masses
use super::*;
use crate::game::{CirlGame, CompiledGame};
use crate::human::{Boltzmann, Rational};
use crate::pedagogic::{Selection, Start};
use crate::robot::Policy;
use crate::solver::Solution;

/// Turn 1: the human signals 0 or 1 (free); turn 2: the robot guesses θ ∈ {0, 1}
/// and is paid 1 if right.
struct Signal {
    prior: Vec<f64>,
}
impl CirlGame for Signal {
    type State = u8;
    type HumanAction = u8;
    type RobotAction = u8;
    type Objective = u8;
    type Reward = f64;
    fn initial_state(&self) -> u8 {
        0
    }
    fn objectives(&self) -> Vec<u8> {
        vec![0, 1]
    }
    fn prior(&self) -> Vec<f64> {
        self.prior.clone()
    }
    fn human_actions(&self, s: &u8) -> Vec<u8> {
        if *s == 0 { vec![0, 1] } else { vec![0] }
    }
    fn robot_actions(&self, s: &u8) -> Vec<u8> {
        if *s == 0 { vec![0] } else { vec![0, 1] }
    }
    fn transition(&self, s: &u8, _: &u8, _: &u8) -> Vec<(u8, f64)> {
        vec![(s + 1, 1.0)]
    }
    fn reward(&self, s: &u8, _: &u8, r: &u8, th: &u8) -> f64 {
        f64::from(u8::from(*s == 1 && r == th))
    }
    fn is_terminal(&self, s: &u8) -> bool {
        *s == 2
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(2)
    }
}

fn solve(prior: Vec<f64>, human: HumanModel) -> TreeSolution {
    ExactSolver::new(human).solve(&CompiledGame::new(&Signal { prior }).unwrap(), Run::default()).unwrap()
}

#[test]
fn the_robot_guesses_the_more_likely_objective_and_ties_go_first() {
    // The literal human knows the robot would know θ: signals are uninformative, so
    // the robot guesses by the prior.
    let lit = HumanModel::literal(Rational);
    let sol = solve(vec![0.3, 0.7], lit.clone());
    assert_eq!(sol.values().as_slice(), &[0.0, 1.0]);
    assert!((sol.expected_value() - 0.7).abs() < 1e-15);
    let sol = solve(vec![0.5, 0.5], lit);
    assert_eq!(sol.values().as_slice(), &[1.0, 0.0], "a tie goes to the first guess");
    let root = sol.node(sol.root().unwrap()).unwrap();
    assert_eq!(root.children.len(), 2);
    assert!(root.children.iter().all(|c| c.on_path && c.node.is_some()));
    assert_eq!(sol.stats().fixed_point_iterations, 0);
    assert!(sol.termination().is_converged());
}

#[test]
fn babbling_is_a_fixed_point_and_counted() {
    // Both starts are uniform here, so the default selection runs one start per node.
    let sol = solve(vec![0.5, 0.5], HumanModel::pedagogic(Boltzmann::new(2.0).unwrap()));
    assert!((sol.expected_value() - 0.5).abs() < 1e-15);
    let root = sol.node(sol.root().unwrap()).unwrap();
    assert_eq!(root.start, Some(Start::Literal));
    assert_eq!(root.human_policy.as_slice(), &[0.5; 4]);
    let s = sol.stats();
    assert_eq!((s.nonconverged_runs, s.nonconverged_nodes), (0, 0));
    // One run per (node, robot action): one robot action at s0, two guesses at the leaf.
    assert_eq!((s.nodes, s.fixed_point_runs), (2, 3));
    assert!(s.fixed_point_iterations >= s.fixed_point_runs);
    assert_eq!(sol.termination().fixed_point_runs, 3);
}

/// Every robot action of the game twice, `(a, 0)` and its copy `(a, 1)`, whose stages
/// are the same; and with `.1`, every human action twice too, whose rows are the same.
struct Twice<G>(G, bool);
impl<G: CirlGame> CirlGame for Twice<G> {
    type State = G::State;
    type HumanAction = (G::HumanAction, u8);
    type RobotAction = (G::RobotAction, u8);
    type Objective = G::Objective;
    type Reward = G::Reward;
    fn initial_state(&self) -> G::State {
        self.0.initial_state()
    }
    fn objectives(&self) -> Vec<G::Objective> {
        self.0.objectives()
    }
    fn prior(&self) -> Vec<f64> {
        self.0.prior()
    }
    fn human_actions(&self, s: &G::State) -> Vec<(G::HumanAction, u8)> {
        let copies: &[u8] = if self.1 { &[0, 1] } else { &[0] };
        self.0.human_actions(s).into_iter().flat_map(|a| copies.iter().map(move |&c| (a.clone(), c))).collect()
    }
    fn robot_actions(&self, s: &G::State) -> Vec<(G::RobotAction, u8)> {
        self.0.robot_actions(s).into_iter().flat_map(|a| [(a.clone(), 0), (a, 1)]).collect()
    }
    fn transition(&self, s: &G::State, h: &(G::HumanAction, u8), r: &(G::RobotAction, u8)) -> Vec<(G::State, f64)> {
        self.0.transition(s, &h.0, &r.0)
    }
    fn reward(&self, s: &G::State, h: &(G::HumanAction, u8), r: &(G::RobotAction, u8), th: &G::Objective) -> G::Reward {
        self.0.reward(s, &h.0, &r.0, th)
    }
    fn is_terminal(&self, s: &G::State) -> bool {
        self.0.is_terminal(s)
    }
    fn discount(&self) -> f64 {
        self.0.discount()
    }
    fn horizon(&self) -> Option<usize> {
        self.0.horizon()
    }
}

/// The bits of a solution: its values, statistics and every node.
fn bits(sol: &TreeSolution) -> Vec<u64> {
    let st = sol.stats();
    let mut out: Vec<u64> = sol.values().iter().map(|v| v.to_bits()).collect();
    out.extend([st.fixed_point_runs, st.fixed_point_iterations, st.nonconverged_runs, st.nodes].map(|n| n as u64));
    out.push(st.closed_form_evaluations);
    out.extend(st.memo_nodes_by_turn.iter().map(|&n| n as u64));
    for node in sol.nodes() {
        out.extend([node.turn as u64, node.state.index() as u64, node.robot_action.index() as u64]);
        let numbers = node.belief.as_slice().iter().chain(&node.robot_values).chain(&node.human_policy);
        out.extend(numbers.chain(&node.q).chain(&node.value).map(|x| x.to_bits()));
        out.extend(node.children.iter().map(|c| c.node.map_or(u64::MAX, |n| n.index() as u64)));
    }
    out
}

/// Solves `game` as compiled, and with every robot action's stage and every human
/// action's row its own (no sharing, [`Tables::same_stage`], [`Tables::same_human`]),
/// and checks that the two agree bit for bit; returns how many robot actions and how
/// many human actions (over every robot action) repeat an earlier one.
fn shares_nothing_but_work<G: CirlGame>(game: &CompiledGame<G>, solver: &ExactSolver) -> (usize, usize) {
    let tables = game.tables();
    let rows = || (0..tables.num_states()).flat_map(|s| (0..tables.nr(s)).map(move |r| (s, r)));
    let shared = rows().filter(|&(s, r)| tables.same_stage(s, r) != r).count();
    let repeated =
        rows().map(|(s, r)| tables.same_human(s, r).iter().enumerate().filter(|&(h, &f)| f as usize != h).count());
    let repeated = repeated.sum();
    // Every robot action's stage and every human action's row its own (both tables
    // are laid out state by state, robot action by robot action).
    let mut alone = Tables::clone(tables);
    let d = &mut alone.derived;
    for (i, (_, r)) in rows().enumerate() {
        d.same_stage[i] = r as u32;
    }
    for (i, h) in rows().flat_map(|(s, _)| 0..tables.nh(s)).enumerate() {
        d.same_human[i] = h as u32;
    }
    let alone = Arc::new(alone);
    for storage in [NodeStorage::Reachable, NodeStorage::All] {
        let solver = solver.clone().with_storage(storage);
        let with = solver.solve(tables, Run::default()).unwrap();
        let keep = storage == NodeStorage::All;
        let (without, reads) = solver
            .with_ctx(&alone, &crate::limits::Limits::default(), &mut (), |ctx| {
                Ok((ctx.solve(&alone, keep)?, ctx.last.reads))
            })
            .unwrap();
        assert!(bits(&with) == bits(&without), "sharing changed a number ({storage:?})");
        // Without sharing every closed-form value counted was read.
        assert_eq!(without.stats().closed_form_evaluations, reads);
    }
    (shared, repeated)
}

#[test]
fn repeated_stages_and_rows_are_shared_bit_for_bit() {
    use crate::domains::{ChefWorld, CountChefWorld};
    let solvers = [
        ExactSolver::new(HumanModel::literal(Boltzmann::new(5.0).unwrap())),
        ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap())),
        ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(0.7).unwrap())),
        ExactSolver::new(HumanModel::pedagogic(Rational)),
        ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()))
            .with_selection(Selection::UniformStart)
            .unwrap(),
        ExactSolver::new(HumanModel::irl_baseline(Boltzmann::new(5.0).unwrap(), 0.95).unwrap()),
    ];
    let chef = CompiledGame::new(&ChefWorld::paper().with_horizon(5).unwrap()).unwrap();
    let twice = CompiledGame::new(&Twice(CountChefWorld::table1(), true)).unwrap();
    for solver in &solvers {
        // Seed ChefWorld's actions that do not apply are the same as waiting.
        let (shared, repeated) = shares_nothing_but_work(&chef, solver);
        assert!(shared > 0 && repeated > 0);
        let (shared, repeated) = shares_nothing_but_work(&twice, solver);
        assert!(shared > 0 && repeated > 0);
    }
    let enumerated =
        ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap())).with_selection(Selection::Enumerated);
    let small = CompiledGame::new(&ChefWorld::paper().with_horizon(3).unwrap()).unwrap();
    shares_nothing_but_work(&small, &enumerated.unwrap());
}

#[cfg(feature = "proptest")]
#[test]
fn random_games_with_repeated_actions_share_bit_for_bit() {
    use proptest::strategy::{Strategy, ValueTree};
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let games = crate::testing::random_game(
        &crate::testing::RandomGameConfig::default().with_horizon(4).with_objectives(3).with_discounting(true),
    );
    let solver = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(2.0).unwrap()));
    for i in 0..40 {
        let game = games.new_tree(&mut runner).unwrap().current();
        shares_nothing_but_work(&CompiledGame::new(&game).unwrap(), &solver);
        let (shared, repeated) =
            shares_nothing_but_work(&CompiledGame::new(&Twice(game, i % 2 == 0)).unwrap(), &solver);
        assert!(shared > 0 && (repeated > 0 || i % 2 == 1));
    }
}

#[test]
fn a_terminal_start_has_no_root() {
    struct Done;
    impl CirlGame for Done {
        type State = ();
        type HumanAction = ();
        type RobotAction = ();
        type Objective = u8;
        type Reward = f64;
        fn initial_state(&self) {}
        fn objectives(&self) -> Vec<u8> {
            vec![0]
        }
        fn prior(&self) -> Vec<f64> {
            vec![1.0]
        }
        fn human_actions(&self, _: &()) -> Vec<()> {
            vec![]
        }
        fn robot_actions(&self, _: &()) -> Vec<()> {
            vec![]
        }
        fn transition(&self, _: &(), _: &(), _: &()) -> Vec<((), f64)> {
            vec![]
        }
        fn reward(&self, _: &(), _: &(), _: &(), _: &u8) -> f64 {
            0.0
        }
        fn is_terminal(&self, _: &()) -> bool {
            true
        }
        fn discount(&self) -> f64 {
            1.0
        }
        fn horizon(&self) -> Option<usize> {
            Some(3)
        }
    }
    let sol = ExactSolver::new(HumanModel::pedagogic(Rational))
        .solve(&CompiledGame::new(&Done).unwrap(), Run::default())
        .unwrap();
    assert_eq!(sol.root(), None);
    assert_eq!(sol.expected_value(), 0.0);
    assert!(sol.reachable().is_empty());
    let t = sol.tables().clone();
    assert!(matches!(sol.decide(0, t.initial_state(), t.prior()), Err(Error::OutsideStateSpace { .. })));
}
