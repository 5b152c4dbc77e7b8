//! A human policy given as data (`LiteralHuman::from_policy`, `HumanModel::given`): the
//! literal human's own table given back is that human in every solver, bit for bit; a
//! deterministic human gives a value computed by hand; bad tables get typed errors.

mod common;

use cirl::Error;
use cirl::domains::Buttons;
use cirl::eval::{closed_loop, evaluate_against, humans, seeded};
use cirl::game::{CirlGame, RobotActionId, Tables};
use cirl::human::{LiteralHuman, RuleId};
use cirl::prelude::*;
use cirl::solver::{Budget, GridSolver, PlanSolver, PointBasedSolver, Pomcp, Solution};

/// The policy of `table` given back as data, row by row through the game's labels.
fn given_from<G: CirlGame>(game: &CompiledGame<G>, table: &LiteralHuman, per_turn: bool) -> LiteralHuman {
    LiteralHuman::from_policy(game, per_turn, |t, s, r, th| {
        let s = game.state_id(s).unwrap();
        let r = game.robot_action_id(s, r).unwrap().unwrap();
        let th = game.objective_id(th).unwrap().index();
        table.policy(t, s, r).unwrap().column(th).iter().copied().collect()
    })
    .unwrap()
}

fn bits(v: &nalgebra::DVector<f64>) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every solver's values for `human` on `game` (exact and plans only with a horizon).
fn all_values(game: &Arc<Tables>, human: &HumanModel) -> Vec<Vec<u64>> {
    let run = Run::default;
    let mut out = Vec::new();
    if game.horizon().is_some() {
        out.push(bits(ExactSolver::new(human.clone()).solve(game, run()).unwrap().values()));
        out.push(bits(PlanSolver::new(human.clone()).solve(game, run()).unwrap().values()));
    }
    let grid = GridSolver::new(human.clone()).with_resolution(4).unwrap();
    out.push(bits(grid.solve(game, run()).unwrap().values()));
    out.push(bits(PointBasedSolver::new(human.clone()).with_points(8).unwrap().solve(game, run()).unwrap().values()));
    out
}

use std::sync::Arc;

/// The law: the literal Boltzmann human's table, given as data (per turn, or stationary
/// in a game without a horizon), gives the same bits as `HumanModel::literal` in the
/// exact, plan, grid and point-based solvers and in a seeded POMCP search, on Table 1,
/// on Table 1 without a horizon and on the button game.
#[test]
fn the_literal_table_given_back_is_the_literal_human_bit_for_bit() {
    let beta = Boltzmann::new(5.0).unwrap();
    let stationary = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let check = |tables: &Arc<Tables>, given: LiteralHuman| {
        let literal = HumanModel::literal(beta);
        let human = HumanModel::given(given);
        assert_ne!(human, literal);
        assert_eq!(all_values(tables, &human), all_values(tables, &literal));
        let pomcp = |h: &HumanModel| {
            let p = Pomcp::new(h.clone()).with_budget(Budget::Simulations(300)).unwrap().with_seed(7);
            common::search_bits(
                &p.search(&**tables, 0, tables.initial_state(), tables.prior(), Run::default()).unwrap(),
            )
        };
        assert_eq!(pomcp(&human), pomcp(&literal));
    };
    for w in [CountChefWorld::table1(), stationary] {
        let game = CompiledGame::new(&w).unwrap();
        let table = LiteralHuman::new(game.tables(), &beta).unwrap();
        let per_turn = game.tables().horizon().is_some();
        let given = given_from(&game, &table, per_turn);
        assert!(given.is_given() && given.depends_on_turn() == per_turn);
        // The policy is the rule's, bit for bit, and Q and V are the same definition.
        let s0 = game.tables().initial_state();
        assert_eq!(
            given.policy(0, s0, RobotActionId::new(1)).unwrap(),
            table.policy(0, s0, RobotActionId::new(1)).unwrap()
        );
        if per_turn {
            assert_eq!(given.value(0, s0).unwrap(), table.value(0, s0).unwrap());
            assert_eq!(given.q(1, s0, RobotActionId::new(0)).unwrap(), table.q(1, s0, RobotActionId::new(0)).unwrap());
        } else {
            // Value iteration for a fixed policy converges to the same V within its tolerance.
            assert!((given.value(0, s0).unwrap() - table.value(0, s0).unwrap()).amax() < 1e-8);
        }
        check(game.tables(), given);
    }
    let buttons = CompiledGame::new(&Buttons::new(0.1).unwrap()).unwrap();
    let table = LiteralHuman::new(buttons.tables(), &beta).unwrap();
    check(buttons.tables(), given_from(&buttons, &table, true));
}

/// A query: at turn 0 the robot waits and the human answers `A`, `B` or `?`; at turn 1
/// the robot picks an object and is paid 1 for the human's own (θ ∈ {A, B}, prior ½, ½).
struct Query;
impl CirlGame for Query {
    type State = &'static str;
    type HumanAction = char;
    type RobotAction = char;
    type Objective = char;
    type Reward = f64;
    fn initial_state(&self) -> &'static str {
        "ask"
    }
    fn objectives(&self) -> Vec<char> {
        vec!['A', 'B']
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, s: &&'static str) -> Vec<char> {
        if *s == "ask" { vec!['A', 'B', '?'] } else { vec!['-'] }
    }
    fn robot_actions(&self, s: &&'static str) -> Vec<char> {
        if *s == "ask" { vec!['w'] } else { vec!['A', 'B'] }
    }
    fn transition(&self, s: &&'static str, _: &char, _: &char) -> Vec<(&'static str, f64)> {
        vec![(if *s == "ask" { "pick" } else { "done" }, 1.0)]
    }
    fn reward(&self, s: &&'static str, _: &char, r: &char, th: &char) -> f64 {
        f64::from(u8::from(*s == "pick" && r == th))
    }
    fn is_terminal(&self, s: &&'static str) -> bool {
        *s == "done"
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(2)
    }
}

/// The truthful human: she answers her θ with probability 1, never `?`.
fn truthful(_: usize, s: &&'static str, _: &char, th: &char) -> Vec<f64> {
    match (*s, th) {
        ("ask", 'A') => vec![1.0, 0.0, 0.0],
        ("ask", _) => vec![0.0, 1.0, 0.0],
        _ => vec![1.0],
    }
}

/// By hand: the truthful answer reveals θ, so the robot picks her object, V = 1 for each θ;
/// the answer `?` has probability 0 under both θ (the zero-evidence rule keeps the
/// belief on that branch, whose weight is 0). A human who always says `A` tells nothing:
/// the posterior stays (½, ½), the robot's tie goes to its first action `A`, V = (1, 0).
#[test]
fn a_deterministic_human_gives_the_value_computed_by_hand() {
    let game = CompiledGame::new(&Query).unwrap();
    let given = LiteralHuman::from_policy(&game, false, truthful).unwrap();
    // V_lit(ask; θ) = 1: her answer is a point mass, and the robot knowing θ picks it.
    assert_eq!(given.value(0, game.tables().initial_state()).unwrap().as_slice(), &[1.0, 1.0]);
    let human = HumanModel::given(given.clone());
    for values in all_values(game.tables(), &human) {
        assert_eq!(values, bits(&nalgebra::DVector::from_vec(vec![1.0, 1.0])));
    }
    let pomcp = Pomcp::new(human.clone()).with_budget(Budget::Simulations(200)).unwrap().with_seed(1);
    let t = game.tables();
    let s = pomcp.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap();
    assert_eq!(s.value, 1.0);
    let says_a =
        LiteralHuman::from_policy(&game, false, |_, s, _, _| if *s == "ask" { vec![1.0, 0.0, 0.0] } else { vec![1.0] });
    let sol = ExactSolver::new(HumanModel::given(says_a.unwrap())).solve(&game, Run::default()).unwrap();
    assert_eq!(sol.values().as_slice(), &[1.0, 0.0]);
    // Two given humans are equal exactly when their numbers are.
    assert_eq!(human, HumanModel::given(LiteralHuman::from_policy(&game, false, truthful).unwrap()));
    assert!(matches!(given.rule(), RuleId::Given(_)));
}

/// The closed loop and the exact evaluator play the given table as a simulated human.
#[test]
fn the_given_table_plays_in_the_closed_loop() {
    let game = CompiledGame::new(&Query).unwrap();
    let given = LiteralHuman::from_policy(&game, false, truthful).unwrap();
    let sol = ExactSolver::new(HumanModel::given(given.clone())).solve(&game, Run::default()).unwrap();
    let mut human = humans::Literal::new(given.clone());
    let ep = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut human, &'B', None, &mut seeded(3)).unwrap();
    assert_eq!(ep.steps[0].human_action, 'B');
    assert_eq!(ep.discounted_return, 1.0);
    let eval = evaluate_against(&game, &sol, &humans::Literal::new(given)).unwrap();
    assert_eq!(eval.expected, 1.0);
}

/// A human given per turn on a game of horizon 2: the grid and point-based solvers take
/// it there (they sweep turns), and refuse it, typed, on the game without a horizon,
/// whose sweeps are stationary. A stationary table of another horizon is refused too.
#[test]
fn a_human_given_per_turn_is_refused_by_a_stationary_solve() {
    let w = CountChefWorld::table1().with_discount(0.9, Some(2)).unwrap();
    let game = CompiledGame::new(&w).unwrap();
    let per_turn = LiteralHuman::from_policy(&game, true, |t, _, _, _| {
        let mut row = vec![0.0; 4];
        row[t] = 1.0;
        row
    })
    .unwrap();
    assert!(per_turn.depends_on_turn());
    let human = HumanModel::given(per_turn);
    GridSolver::new(human.clone()).solve(&game, Run::default()).unwrap();
    let endless = game.with_horizon(None).unwrap();
    let grid = GridSolver::new(human.clone()).solve(&endless, Run::default()).unwrap_err();
    let point = PointBasedSolver::new(human.clone()).solve(&endless, Run::default()).unwrap_err();
    for e in [grid, point] {
        assert!(matches!(e, Error::Unsupported { what, .. } if what.contains("depends on the turn")), "{e}");
    }
    // A stationary table computed for horizon 2 is not the human of the endless game (its
    // Q and V are those of two turns).
    let uniform = HumanModel::given(LiteralHuman::from_policy(&game, false, |_, _, _, _| vec![0.25; 4]).unwrap());
    let e = GridSolver::new(uniform).solve(&endless, Run::default()).unwrap_err();
    assert!(matches!(e, Error::Unsupported { what, .. } if what.contains("another horizon")), "{e}");
    // Per turn in a game without a horizon cannot even be built.
    let e = LiteralHuman::from_policy(&endless, true, |_, _, _, _| vec![0.25; 4]).unwrap_err();
    assert!(matches!(e, Error::MissingHorizon { .. }), "{e}");
    // Another game's table.
    let other = CompiledGame::new(&Query).unwrap();
    let e = ExactSolver::new(HumanModel::given(LiteralHuman::from_policy(&other, false, truthful).unwrap()))
        .solve(&game, Run::default())
        .unwrap_err();
    assert!(matches!(e, Error::WrongGame { .. }), "{e}");
    // What needs a rule refuses a given human.
    assert!(matches!(
        HumanModel::given(LiteralHuman::from_policy(&other, false, truthful).unwrap())
            .with_literal_model(cirl::human::LiteralModel::team_optimal(0.9).unwrap()),
        Err(Error::Unsupported { .. })
    ));
    assert!(cirl::solver::CoordinatorSolver::new(human.clone()).is_err());
    assert!(ExactSolver::new(human).with_selection(cirl::pedagogic::Selection::UniformStart).is_err());
}

/// Every bad table is a typed error naming the row in the game's labels.
#[test]
fn bad_tables_get_typed_errors() {
    let game = CompiledGame::new(&Query).unwrap();
    let bad = |row: Vec<f64>| {
        LiteralHuman::from_policy(&game, false, |_, s, _, th| {
            if *s == "ask" && *th == 'B' { row.clone() } else { truthful(0, s, &'w', th) }
        })
        .unwrap_err()
    };
    let e = bad(vec![0.5, 0.2, 0.2]);
    assert!(
        matches!(&e, Error::NotADistribution { context: Some(c), .. } if c.contains("\"ask\"") && c.contains("'B'")),
        "{e}"
    );
    let e = bad(vec![f64::NAN, 1.0, 0.0]);
    assert!(matches!(&e, Error::InvalidProbability { index: 0, .. }), "{e}");
    let e = bad(vec![-0.5, 1.5, 0.0]);
    assert!(matches!(&e, Error::InvalidProbability { index: 0, .. }), "{e}");
    let e = bad(vec![0.5, 0.5]);
    assert!(
        matches!(&e, Error::AxisMismatch { expected: 3, found: 2, context: Some(c), .. } if c.contains("'w'")),
        "{e}"
    );
    // The dense table: the wrong length, then a bad row inside it.
    // Rows: ask × w × {A, B} of 3 entries, pick × {A, B} × {A, B} of 1.
    let mut dense = vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0];
    assert!(LiteralHuman::from_table(&game, false, &dense).is_ok());
    let e = LiteralHuman::from_table(&game, false, &dense[1..]).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { expected: 10, found: 9, .. }), "{e}");
    dense[9] = 0.0;
    let e = LiteralHuman::from_table(&game, false, &dense).unwrap_err();
    assert!(matches!(&e, Error::NotADistribution { context: Some(c), .. } if c.contains("\"pick\"")), "{e}");
    // The tables count on the game's memory budget, before the policy is asked for.
    let small = game.clone().with_limits(cirl::limits::Limits::default().with_memory(64).unwrap());
    let mut asked = 0;
    let e = LiteralHuman::from_policy(&small, false, |t, s, r, th| {
        asked += 1;
        truthful(t, s, r, th)
    })
    .unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { .. }), "{e}");
    assert_eq!(asked, 0);
    // Moved to a game of other states or actions: refused, not read out of shape.
    let own = LiteralHuman::from_table(&game, false, &{
        let mut d = dense.clone();
        d[9] = 1.0;
        d
    })
    .unwrap();
    let buttons = CompiledGame::new(&Buttons::new(0.0).unwrap()).unwrap();
    let e = own.given_on(&buttons).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { .. }), "{e}");
}

/// The query game as a game file, with `section` as its `human_policy`.
fn query_file(section: &str) -> String {
    format!(
        r#"{{
  "format": "cirl-game/2",
  "objectives": ["A", "B"],
  "horizon": 2,
  "states": [
    {{"name": "ask", "human_actions": ["A", "B", "?"], "robot_actions": ["w"], "next": "pick"}},
    {{"name": "pick", "human_actions": ["-"], "robot_actions": ["A", "B"], "next": "done",
      "rewards": [{{"robot": "A", "objective": "A", "reward": 1}}, {{"robot": "B", "objective": "B", "reward": 1}}]}},
    {{"name": "done", "terminal": true}}
  ],
  "human_policy": {section}
}}"#
    )
}

/// The file's truthful human (by name, by array, a row for every robot action and
/// objective of "pick") is the Rust one: the same table, the same value 1.
#[test]
fn a_game_file_gives_its_own_human() {
    let section = r#"{"rows": [
        {"state": "ask", "objective": "A", "policy": {"A": 1}},
        {"state": "ask", "objective": "B", "policy": [0, 1, 0]},
        {"state": "pick", "policy": [1]}
    ]}"#;
    let file = cirl::spec::file::parse("query.json", &query_file(section)).unwrap();
    let human = file.human.expect("the file has a human_policy section");
    let game = CompiledGame::new(&Query).unwrap();
    let rust = LiteralHuman::from_policy(&game, false, truthful).unwrap();
    // Same dynamics, so the same fingerprint, and the same numbers: the same given human.
    assert_eq!(human.rule(), rust.rule());
    let sol = ExactSolver::new(HumanModel::given(human)).solve(&file.game, Run::default()).unwrap();
    assert_eq!(sol.values().as_slice(), &[1.0, 1.0]);
    // Without the section there is no human.
    let plain = query_file("null");
    assert!(cirl::spec::file::parse("query.json", &plain).unwrap().human.is_none());
}

/// Every bad section is a file error naming the path and line of what is wrong.
#[test]
fn bad_human_policy_sections_are_file_errors() {
    let pick = r#"{"state": "pick", "policy": [1]}"#;
    let case = |rows: &str, path: &str, words: &str| {
        let text = query_file(&format!(r#"{{"rows": [{rows}, {pick}]}}"#));
        let e = cirl::spec::file::parse("query.json", &text).err().expect("a bad section is refused");
        assert_eq!(e.path, path, "{e}");
        assert!(e.message.contains(words), "{e}");
        assert!(e.line > 1, "{e}");
    };
    // Not a distribution, a negative entry, the wrong length, a name that is not an action.
    case(r#"{"state": "ask", "policy": [0.5, 0.2, 0.2]}"#, "$.human_policy.rows[0].policy", "not 1");
    case(r#"{"state": "ask", "policy": [-0.5, 1.5, 0]}"#, "$.human_policy.rows[0].policy[0]", "not a finite number");
    case(
        r#"{"state": "ask", "policy": [0.5, 0.5]}"#,
        "$.human_policy.rows[0].policy",
        "2 probabilities for the state's 3",
    );
    case(r#"{"state": "ask", "policy": {"C": 1}}"#, "$.human_policy.rows[0].policy.C", "no human action is named");
    case(r#"{"state": "ask", "policy": ["x", 1, 0]}"#, "$.human_policy.rows[0].policy[0]", "not a number");
    case(r#"{"state": "nowhere", "policy": [1, 0, 0]}"#, "$.human_policy.rows[0].state", "no state is named");
    case(r#"{"state": "done", "policy": [1]}"#, "$.human_policy.rows[0].state", "terminal");
    case(r#"{"state": "ask", "turn": 0, "policy": [1, 0, 0]}"#, "$.human_policy.rows[0].turn", "per_turn is false");
    // A missing (s, a_R, θ): θ = B at "ask" is given by no row.
    case(
        r#"{"state": "ask", "objective": "A", "policy": [1, 0, 0]}"#,
        "$.human_policy.rows",
        "state \"ask\", robot action \"w\", objective \"B\"",
    );
    // A NaN is not JSON: the file does not parse, at its line.
    let text = query_file(r#"{"rows": [{"state": "ask", "policy": [NaN, 1, 0]}, {"state": "pick", "policy": [1]}]}"#);
    let e = cirl::spec::file::parse("query.json", &text).err().unwrap();
    assert!(e.line > 1 && e.path.starts_with("$.human_policy"), "{e}");
    // Per turn, every turn must be given, and the turn must be before the horizon.
    let per_turn = |rows: &str| query_file(&format!(r#"{{"per_turn": true, "rows": [{rows}, {pick}]}}"#));
    let e = cirl::spec::file::parse("q.json", &per_turn(r#"{"state": "ask", "turn": 0, "policy": [1, 0, 0]}"#))
        .err()
        .unwrap();
    assert!(e.message.contains("at turn 1"), "{e}");
    let e = cirl::spec::file::parse("q.json", &per_turn(r#"{"state": "ask", "turn": 2, "policy": [1, 0, 0]}"#))
        .err()
        .unwrap();
    assert_eq!(e.path, "$.human_policy.rows[0].turn", "{e}");
    assert!(cirl::spec::file::parse("q.json", &per_turn(r#"{"state": "ask", "policy": [1, 0, 0]}"#)).is_ok());
    // A policy per turn for a huge horizon is refused by the memory budget before its
    // rows are expanded.
    let huge =
        per_turn(r#"{"state": "ask", "policy": [1, 0, 0]}"#).replace(r#""horizon": 2"#, r#""horizon": 1000000000000"#);
    let e = cirl::spec::file::parse("q.json", &huge).err().unwrap();
    assert!(e.path.starts_with("$.human_policy") && e.message.contains("limit 4294967296"), "{e}");
}

/// An answer with probability 0 under every θ: the robot assumes the truthful human, and
/// the human it meets always answers `?`. The crate's off-path rule keeps the belief
/// (`Belief::update_or_keep`), so the robot stays at the prior (½, ½) and its tie goes to
/// its first action `A`: V = (1, 0), by hand, in the exact evaluation and the closed loop.
#[test]
fn an_answer_impossible_under_every_objective_keeps_the_belief() {
    let game = CompiledGame::new(&Query).unwrap();
    let assumed = LiteralHuman::from_policy(&game, false, truthful).unwrap();
    let sol = ExactSolver::new(HumanModel::given(assumed)).solve(&game, Run::default()).unwrap();
    let asks =
        |_: usize, s: &&'static str, _: &char, _: &char| if *s == "ask" { vec![0.0, 0.0, 1.0] } else { vec![1.0] };
    let question = LiteralHuman::from_policy(&game, false, asks).unwrap();
    let eval = evaluate_against(&game, &sol, &humans::Literal::new(question.clone())).unwrap();
    assert_eq!(eval.values.as_slice(), &[1.0, 0.0]);
    let mut human = humans::Literal::new(question);
    let ep = closed_loop(&game, &mut BeliefRobot::new(&sol), &mut human, &'B', None, &mut seeded(0)).unwrap();
    assert_eq!((ep.steps[0].human_action, ep.steps[1].robot_action, ep.discounted_return), ('?', 'A', 0.0));
    assert_eq!(ep.final_belief, vec![('A', 0.5), ('B', 0.5)]);
}

/// A replanning POMCP robot that assumes the given human plays her in the closed loop.
#[test]
fn a_pomcp_robot_plans_with_the_given_human() {
    let game = CompiledGame::new(&Query).unwrap();
    let given = LiteralHuman::from_policy(&game, false, truthful).unwrap();
    let planner = Pomcp::new(HumanModel::given(given.clone())).with_budget(Budget::Simulations(200)).unwrap();
    let mut robot = cirl::solver::PomcpRobot::new(planner, 5);
    for theta in ['A', 'B'] {
        let mut human = humans::Literal::new(given.clone());
        let ep = closed_loop(&game, &mut robot, &mut human, &theta, None, &mut seeded(2)).unwrap();
        assert_eq!((ep.steps[1].robot_action, ep.discounted_return), (theta, 1.0));
    }
}

/// The law: a given human written into a game file's `human_policy` section
/// (`spec::file::write`) reads back as the same human, to the bit (the same `RuleId`, a
/// hash of every probability), per turn or not, with rows that depend on the robot's
/// action and on θ (Table 1's literal Boltzmann table given back) and rows that do not.
#[cfg(feature = "spec")]
#[test]
fn a_given_human_written_to_a_file_reads_back_to_the_bit() {
    use cirl::spec::{BuiltIn, file};
    let game = BuiltIn::named("table1").unwrap().compile().unwrap();
    let literal = LiteralHuman::new(game.tables(), &Boltzmann::new(5.0).unwrap()).unwrap();
    for per_turn in [true, false] {
        let given = given_from(&game, &literal, per_turn);
        let text = file::write(&game, Some(&given)).unwrap();
        let read = file::parse("table1.json", &text).unwrap();
        assert_eq!(read.human.as_ref().unwrap().rule(), given.rule(), "per turn {per_turn}");
        assert_eq!(read.human.unwrap().depends_on_turn(), per_turn);
    }
    // A human of another game is refused.
    let buttons = BuiltIn::named("buttons").unwrap().compile().unwrap();
    let other = given_from(&buttons, &LiteralHuman::new(buttons.tables(), &Rational).unwrap(), false);
    assert!(matches!(file::write(&game, Some(&other)), Err(Error::WrongGame { .. })));
}
