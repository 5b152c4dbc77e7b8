//! JSON round trips (feature `serde`) of every serializable type, and hostile JSON as
//! typed errors. `serde_json` needs its `float_roundtrip` feature for the floats to come
//! back bit for bit.

mod common;

use cirl::belief::{Belief, SimplexGrid};
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::eval::{Evaluation, evaluate, most_likely_episode, seeded};
use cirl::game::{CompileOptions, CompiledGame, Episode, Tables, TabularGame, Trajectory};
use cirl::human::{HumanModel, Rational, RuleSpec};
use cirl::pedagogic::{FixedPointOptions, Selection, Start};
use cirl::prelude::{Policy, Solution, Solver};
use cirl::proptest::strategy::{Strategy, ValueTree};
use cirl::robot::Decision;
use cirl::solver::Run;
use cirl::solver::{
    Budget, CoordinatorSolver, ExactSolver, GridSolution, GridSolver, Node, PlanSolution, PlanSolver, PointBasedSolver,
    Pomcp, Pruning, Search, SweepOptions, Termination, TreeSolution,
};
use cirl::testing::{RandomGameConfig, random_game};
use common::pedagogic;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fmt::Debug;

/// Serializes, deserializes, and checks the value comes back equal.
fn round_trip<T: Serialize + DeserializeOwned + PartialEq + Debug>(value: &T) -> String {
    let text = serde_json::to_string(value).unwrap();
    let back: T = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text:.300}"));
    assert_eq!(&back, value);
    text
}

fn table1() -> CompiledGame<CountChefWorld> {
    CompiledGame::new(&CountChefWorld::table1()).unwrap()
}

#[test]
fn solutions_round_trip_and_decide_as_before() {
    let game = table1();
    let t = game.tables();
    let tree = ExactSolver::new(pedagogic(2.5)).solve(&game, Run::default()).unwrap();
    round_trip(&tree);
    let back: TreeSolution = serde_json::from_str(&serde_json::to_string(&tree).unwrap()).unwrap();
    // The memo is rebuilt: every node is found again.
    for n in tree.nodes() {
        assert!(back.lookup(n.turn, n.state, &n.belief).unwrap().is_some());
    }
    assert_eq!(
        back.decide(0, t.initial_state(), t.prior()).unwrap(),
        tree.decide(0, t.initial_state(), t.prior()).unwrap()
    );
    let grid = GridSolver::new(pedagogic(2.5)).with_resolution(4).unwrap().solve(&game, Run::default()).unwrap();
    round_trip(&grid);
    let back: GridSolution = serde_json::from_str(&serde_json::to_string(&grid).unwrap()).unwrap();
    let odd = Belief::new(vec![0.1, 0.2, 0.3, 0.4]).unwrap();
    assert_eq!(back.decide(0, t.initial_state(), &odd).unwrap(), grid.decide(0, t.initial_state(), &odd).unwrap());
    for plans in [
        PlanSolver::new(pedagogic(2.5)).solve(&game, Run::default()).unwrap(),
        PointBasedSolver::new(pedagogic(2.5)).solve(&game, Run::default()).unwrap(),
        CoordinatorSolver::new(pedagogic(f64::INFINITY)).unwrap().solve(&game, Run::default()).unwrap(),
    ] {
        round_trip(&plans);
        let back: PlanSolution = serde_json::from_str(&serde_json::to_string(&plans).unwrap()).unwrap();
        assert_eq!(back.expected_value(), plans.expected_value());
    }
    let search = Pomcp::new(pedagogic(5.0))
        .with_budget(Budget::Simulations(2000))
        .unwrap()
        .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())
        .unwrap();
    round_trip(&search);
    let back: Search = serde_json::from_str(&serde_json::to_string(&search).unwrap()).unwrap();
    assert_eq!(back.human_frequencies(), search.human_frequencies());
}

#[test]
fn nodes_decisions_episodes_and_statistics_round_trip() {
    let game = table1();
    let tree = ExactSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    let node = tree.node(tree.root().unwrap()).unwrap();
    round_trip::<Node>(node);
    round_trip::<Decision>(&node.decision());
    round_trip(tree.stats());
    round_trip::<Termination>(tree.termination());
    round_trip::<Evaluation>(&evaluate(&game, &tree).unwrap());
    let ep: Episode<CountChefWorld> = most_likely_episode(&game, &tree, &vec![2, 0, 2]).unwrap();
    round_trip(&ep);
    let rolled = cirl::eval::rollout(&game, &tree, &vec![0, 2, 1], &mut seeded(1)).unwrap();
    round_trip(&rolled);
    let grid = GridSolver::new(pedagogic(5.0)).with_resolution(4).unwrap().solve(&game, Run::default()).unwrap();
    round_trip(&grid.stats());
    let pb = PointBasedSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    round_trip(pb.point_stats().unwrap());
    round_trip(&pb.steps()[0]);
    round_trip(&pb.root_plan().unwrap().clone());
    let search = Pomcp::new(pedagogic(5.0))
        .with_budget(Budget::Simulations(500))
        .unwrap()
        .search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())
        .unwrap();
    round_trip(&search.actions[0]);
}

#[test]
fn options_models_tables_beliefs_and_games_round_trip() {
    round_trip(&FixedPointOptions::default().with_tolerance(1e-10).unwrap().with_damping(0.5).unwrap().strict(true));
    round_trip(&SweepOptions::default().with_max_sweeps(7).unwrap());
    round_trip(&CompileOptions::default().with_max_states(99));
    for s in [Selection::PayoffDominant, Selection::LiteralStart, Selection::UniformStart] {
        round_trip(&s);
    }
    round_trip(&Start::Uniform);
    round_trip(&Pruning::None);
    round_trip(&Budget::Simulations(5));
    round_trip(&Budget::Time(std::time::Duration::from_millis(3)));
    for spec in [RuleSpec::Rational, RuleSpec::Boltzmann { beta: 2.5 }, RuleSpec::EpsilonGreedy { epsilon: 0.1 }] {
        round_trip(&spec);
    }
    let text = round_trip(&pedagogic(5.0));
    assert!(text.contains("pedagogic") && text.contains("boltzmann"), "{text}");
    let text = round_trip(&cirl::pedagogic::EquilibriumOptions::default().with_selection(Selection::UniformStart));
    assert!(text.contains("uniform-start"), "{text}");
    round_trip(&HumanModel::literal(Rational));
    round_trip(&HumanModel::irl_baseline(Rational, 0.95).unwrap());
    // A model serialized without its literal variant reads as the time-indexed one.
    let old = r#"{"kind":"literal","rule":{"rule":"rational"}}"#;
    let back: HumanModel = serde_json::from_str(old).unwrap();
    assert_eq!(back.literal_model(), cirl::human::LiteralModel::TimeIndexed);
    round_trip::<Tables>(&table1().tables().as_ref().clone());
    round_trip(&Belief::new(vec![0.25, 0.75]).unwrap());
    round_trip(&SimplexGrid::new(3, 4).unwrap());
    let mut runner = cirl::proptest::test_runner::TestRunner::deterministic();
    let strategy = random_game(&RandomGameConfig::default());
    for _ in 0..20 {
        let g: TabularGame = strategy.new_tree(&mut runner).unwrap().current();
        round_trip(&g);
    }
}

#[test]
fn a_user_rule_has_no_serialized_form_and_says_so() {
    #[derive(Debug)]
    struct Mine;
    impl cirl::human::ChoiceRule for Mine {
        fn policy(&self, _: &cirl::human::ChoiceContext, q: &[f64], out: &mut [f64]) {
            cirl::human::softmax(1.0, q, out);
        }
    }
    let e = serde_json::to_string(&HumanModel::pedagogic(Mine)).unwrap_err();
    assert!(e.to_string().contains("user's rule"), "{e}");
    // A grid solution keeps its rule, so it shares the limit; the tree keeps none.
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(2).unwrap()).unwrap();
    let grid = GridSolver::new(HumanModel::pedagogic(Mine)).solve(&game, Run::default()).unwrap();
    assert!(serde_json::to_string(&grid).is_err());
    let tree = ExactSolver::new(HumanModel::pedagogic(Mine)).solve(&game, Run::default()).unwrap();
    round_trip(&tree);
}

#[test]
fn hostile_json_is_a_typed_error_not_a_panic() {
    let tables = table1().tables().as_ref().clone();
    let text = serde_json::to_string(&tables).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let corrupt = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = value.clone();
        f(&mut v);
        serde_json::from_value::<Tables>(v).is_err()
    };
    // A next state out of range, a transition that is not a distribution, a wrong count,
    // a changed reward (the fingerprint no longer fits), a prior that is not a
    // distribution, γ out of range, a start state out of range, a cut offset table.
    assert!(corrupt(&|v| v["trans_next"][0] = 999.into()));
    assert!(corrupt(&|v| v["trans_prob"][0] = 0.5.into()));
    assert!(corrupt(&|v| v["n_human"][0] = 7.into()));
    assert!(corrupt(&|v| v["rewards"][3] = 0.5.into()));
    assert!(corrupt(&|v| v["prior"] = serde_json::json!([[0.5, 0.5, 0.5, 0.5], 4, null])));
    assert!(corrupt(&|v| v["discount"] = 1.5.into()));
    assert!(corrupt(&|v| v["initial"] = 1000.into()));
    value["pair_offset"] = serde_json::json!([0]);
    assert!(serde_json::from_value::<Tables>(value).is_err());
    // Beliefs, options and grids are validated too.
    assert!(serde_json::from_str::<Belief>("[0.5, 0.6]").is_err());
    assert!(
        serde_json::from_str::<FixedPointOptions>(
            r#"{"tolerance":0.0,"max_iterations":5,"damping":1.0,"strict":false}"#
        )
        .is_err()
    );
    assert!(serde_json::from_str::<SweepOptions>(r#"{"tolerance":1e-9,"max_sweeps":0,"strict":false}"#).is_err());
    assert!(serde_json::from_str::<SimplexGrid>(r#"{"objectives":20,"resolution":100}"#).is_err());
    // 0.2's form of a human, with the selection that is now the solver's, is refused.
    let e = serde_json::from_str::<HumanModel>(
        r#"{"kind":"pedagogic","rule":{"rule":"rational"},"selection":"uniform-start","fixed_point":{"tolerance":1e-12,"max_iterations":500,"damping":1.0,"strict":false}}"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("unknown field `selection`"), "{e}");
    // A solution whose node points past the end, or a trajectory of another game.
    let game = table1();
    let tree = ExactSolver::new(pedagogic(1.0)).solve(&game, Run::default()).unwrap();
    let mut v = serde_json::to_value(&tree).unwrap();
    v["root"] = 1_000_000.into();
    assert!(serde_json::from_value::<TreeSolution>(v).is_err());
    // A node whose human policy has a negative likelihood loads, but a robot reading it
    // refuses to move its belief with it: a belief stays a distribution.
    let mut v = serde_json::to_value(&tree).unwrap();
    let policy = &mut v["nodes"][0]["human_policy"];
    let n = policy[0].as_array().unwrap().len();
    let mut data: Vec<f64> = policy[0].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    data[0] = 1.5;
    data[1] = -0.5;
    policy[0] = serde_json::json!(data);
    assert_eq!(n, data.len());
    {
        use cirl::robot::Robot;
        let bad = serde_json::from_value::<TreeSolution>(v).unwrap();
        let t: &cirl::game::Tables = game.tables();
        let s0 = t.initial_state();
        let mut robot = cirl::robot::BeliefRobot::new(&bad);
        robot.reset(&t).unwrap();
        robot.act(&mut { t }, 0, s0).unwrap();
        let h = cirl::game::HumanActionId::new(1);
        let e = robot.observe(&t, 0, s0, h, s0).unwrap_err();
        assert!(matches!(e, cirl::Error::InvalidProbability { value: -0.5, .. }), "{e}");
        assert!(robot.belief().iter().all(|p| p >= 0.0));
    }
    let chef = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let traj: Trajectory = serde_json::from_value(serde_json::json!({
        "objective": 0, "steps": [], "final_state": 0, "final_belief": [0.5, 0.5],
        "discounted_return": 0.0, "probability": 1.0, "fingerprint": chef.tables().fingerprint()
    }))
    .unwrap();
    assert!(chef.episode(&traj).is_ok());
    assert!(matches!(game.episode(&traj), Err(cirl::Error::WrongGame { .. })));
}

/// `doc` with one number replaced, chosen by `rng` among hostile values: the mutations of a
/// serialized document that reach past the parser's own checks.
fn mutate(doc: &str, rng: &mut cirl::eval::SimRng) -> String {
    use cirl::rand::RngExt;
    let spans: Vec<(usize, usize)> = {
        let b = doc.as_bytes();
        let mut v = Vec::new();
        let mut i = 0;
        while i < b.len() {
            if b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
                let start = i;
                i += 1;
                while i < b.len() && (b[i].is_ascii_digit() || b"-+.eE".contains(&b[i])) {
                    i += 1;
                }
                v.push((start, i));
            } else {
                i += 1;
            }
        }
        v
    };
    let (a, b) = spans[rng.random_range(0..spans.len())];
    const HOSTILE: [&str; 12] =
        ["0", "1", "2", "-1", "3", "18446744073709551615", "4294967295", "1e308", "-1e308", "0.5", "1.5", "100"];
    format!("{}{}{}", &doc[..a], HOSTILE[rng.random_range(0..HOSTILE.len())], &doc[b..])
}

/// Deserializing `n` mutations of `value`'s JSON never panics: each is a value or a typed
/// error.
fn survives_mutations<T: Serialize + DeserializeOwned>(value: &T, n: usize, seed: u64) -> usize {
    let doc = serde_json::to_string(value).unwrap();
    let mut rng = seeded(seed);
    let mut refused = 0;
    for k in 0..n {
        let bad = mutate(&doc, &mut rng);
        match std::panic::catch_unwind(|| serde_json::from_str::<T>(&bad).is_err()) {
            Ok(e) => refused += usize::from(e),
            Err(_) => panic!("mutation {k} of seed {seed} panicked:\n{bad}"),
        }
    }
    refused
}

#[test]
fn mutated_documents_are_values_or_errors_never_panics() {
    let game = table1();
    let tree = ExactSolver::new(pedagogic(2.5)).solve(&game, Run::default()).unwrap();
    let grid = GridSolver::new(pedagogic(2.5)).with_resolution(3).unwrap().solve(&game, Run::default()).unwrap();
    let plans = PlanSolver::new(pedagogic(2.5)).solve(&game, Run::default()).unwrap();
    // At least 3,000 mutations per type; 12,000 with CIRL_FULL_TESTS=1.
    let n = common::cases(3000, 12_000) as usize;
    // What counts is that none panics. A changed table entry breaks the fingerprint and is
    // refused; a changed value of a solution may be a valid document, and is kept.
    assert!(survives_mutations::<Tables>(game.tables(), n, 1) > n / 2);
    assert!(survives_mutations::<TreeSolution>(&tree, n, 2) > 0);
    assert!(survives_mutations::<GridSolution>(&grid, n, 3) > 0);
    assert!(survives_mutations::<PlanSolution>(&plans, n, 4) > 0);
}
