//! Export to Cassandra's `.pomdp` format, the reader, and re-solving what was read.

mod common;

use std::sync::Arc;

use cirl::Error;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::{CirlGame, CompiledGame, Tables};
use cirl::limits::Limits;
use cirl::pomdp::{Names, Pomdp};
use cirl::prelude::{Solution, Solver};
use cirl::solver::Run;
use cirl::solver::{CoordinatorSolver, ExactSolver};
use common::{Toy, literal, pedagogic, rule, tables};

fn games() -> Vec<Arc<Tables>> {
    vec![
        tables(&CountChefWorld::table1()),
        tables(&Toy::default()),
        tables(&Toy { discount: 0.8, horizon: Some(3), prior: vec![0.9, 0.1], ..Toy::default() }),
        tables(&ChefWorld::paper().with_horizon(2).unwrap()),
    ]
}

/// Every number in the body has digits on both sides of the point, an optional exponent,
/// and no more characters than the shortest form that reads back exactly (at most 24);
/// every name is a name of the format, `[A-Za-z][A-Za-z0-9_-]*`.
fn check_grammar(text: &str) {
    let is_name = |w: &str| {
        w.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.is_empty()) {
        let (key, rest) = line.split_once(':').expect("every line is `key: …`");
        match key {
            "values" => assert_eq!(rest.trim(), "reward"),
            "states" | "actions" | "observations" => {
                assert!(rest.split_whitespace().all(is_name), "{line}");
            }
            _ => {
                for w in rest.split_whitespace().filter(|w| *w != ":" && *w != "*") {
                    if is_name(w) {
                        continue;
                    }
                    let (mantissa, exp) = w.split_once('e').unwrap_or((w, "0"));
                    let (a, b) =
                        mantissa.trim_start_matches('-').split_once('.').unwrap_or_else(|| panic!("{w} in {line}"));
                    let digits = |d: &str| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit());
                    assert!(digits(a) && digits(b) && digits(exp.trim_start_matches('-')), "{w}");
                    assert!(w.len() <= 24, "{w} is longer than the shortest round-trip form");
                }
            }
        }
    }
}

/// `back` is `p`, but for the expected rewards, which the reader sums again over the
/// outcomes (`Σ_s' T·r(s')` where the export summed `Σ_aH π·r`): equal within 1e-12.
fn same_model(back: &Pomdp, p: &Pomdp) -> bool {
    let close = back.reward.iter().flatten().zip(p.reward.iter().flatten()).all(|(a, b)| (a - b).abs() <= 1e-12);
    let mut exact = back.clone();
    exact.reward = p.reward.clone();
    close && exact == *p
}

#[test]
fn the_coordinator_pomdp_round_trips_and_re_solves_to_the_same_value() {
    for (gi, t) in games().iter().enumerate() {
        let p = Pomdp::coordinator(t, &Names::indices(t)).unwrap();
        let text = p.to_cassandra().unwrap();
        check_grammar(&text);
        let back = Pomdp::parse(&text, &cirl::limits::Limits::default()).unwrap();
        assert!(back == p, "game {gi}: the reader gives back the written model");
        let h = back.horizon().expect("the file notes the horizon");
        assert_eq!(Some(h), t.horizon());
        let coord = CoordinatorSolver::new(pedagogic(f64::INFINITY)).unwrap().solve(t, Run::default()).unwrap();
        let v = back.value(h, &Limits::default()).unwrap();
        assert!((v - coord.expected_value()).abs() < 1e-12, "game {gi}: {v} vs {}", coord.expected_value());
    }
}

#[test]
fn the_literal_pomdp_round_trips_and_re_solves_to_the_literal_value() {
    for (gi, t) in games().iter().enumerate() {
        for beta in [1.0, 5.0, f64::INFINITY] {
            let p = Pomdp::literal(t, rule(beta).as_ref(), &Names::indices(t)).unwrap();
            let text = p.to_cassandra().unwrap();
            check_grammar(&text);
            let back = Pomdp::parse(&text, &cirl::limits::Limits::default()).unwrap();
            assert!(same_model(&back, &p), "game {gi}");
            let tree = ExactSolver::new(literal(beta)).solve(t, Run::default()).unwrap();
            // The time is in the state, so any horizon ≥ H gives the same value.
            let h = back.horizon().unwrap();
            let v = back.value(h, &Limits::default()).unwrap();
            assert!((v - tree.expected_value()).abs() < 1e-12, "game {gi}, β = {beta}");
            assert!((back.value(h + 2, &Limits::default()).unwrap() - v).abs() < 1e-12);
        }
    }
}

#[test]
fn terminal_states_absorb_with_zero_reward_and_discount_one_gets_a_horizon_note() {
    let t = tables(&CountChefWorld::table1());
    let p = Pomdp::coordinator(&t, &Names::indices(&t)).unwrap();
    let text = p.to_cassandra().unwrap();
    assert!(text.contains("# horizon: 2\n"));
    assert!(text.lines().any(|l| l.starts_with("# discount 1: solve with a finite horizon of 2 steps")));
    let ruined = t.states().find(|&s| t.is_terminal(s).unwrap()).unwrap().index();
    for th in 0..t.num_objectives() {
        let i = ruined * t.num_objectives() + th;
        for a in 0..p.actions.len() {
            assert_eq!(p.transitions[a][i], vec![(i, 1.0)]);
            assert_eq!(p.reward[a][i], 0.0);
        }
    }
    // A discounted game without a horizon has no horizon note.
    let w = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let g = CompiledGame::new(&w).unwrap();
    let text = Pomdp::coordinator(g.tables(), &Names::indices(g.tables())).unwrap().to_cassandra().unwrap();
    assert!(!text.contains("# horizon:") && text.contains("discount: 0.9\n"));
}

/// Two states with different numbers of human actions.
struct Uneven;
impl CirlGame for Uneven {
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
        vec![0.5, 0.5]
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
    fn reward(&self, s: &u8, h: &u8, r: &u8, th: &u8) -> f64 {
        f64::from(u8::from(*s == 1 && r == th)) + 0.1 * f64::from(u8::from(*s == 0 && h == th))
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

#[test]
fn state_dependent_action_sets() {
    let g = CompiledGame::new(&Uneven).unwrap();
    // The coordinator's observation must be readable from the end state: refused.
    assert!(matches!(Pomdp::coordinator(g.tables(), &Names::indices(g.tables())), Err(Error::Unsupported { .. })));
    // The literal POMDP puts the human action in the state; a missing robot action acts
    // as the state's last one, which adds no option, so the value is unchanged.
    let p = Pomdp::parse(
        &Pomdp::literal(g.tables(), rule(2.0).as_ref(), &Names::indices(g.tables())).unwrap().to_cassandra().unwrap(),
        &cirl::limits::Limits::default(),
    )
    .unwrap();
    let tree = ExactSolver::new(literal(2.0)).solve(&g, Run::default()).unwrap();
    assert!((p.value(2, &Limits::default()).unwrap() - tree.expected_value()).abs() < 1e-12);
}

#[test]
fn the_reader_reports_bad_input_with_its_line() {
    let good = "discount: 0.9\nvalues: reward\nstates: a b\nactions: 1\nobservations: 1\nstart: 0.5 0.5\nT: * identity\nO: * uniform\n";
    assert!(Pomdp::parse(good, &cirl::limits::Limits::default()).is_ok());
    let cases = [
        ("discount: x\n", 1),
        ("discount: 0.9\nvalues: money\n", 2),
        (&good.replace("T: * identity", "T: * : a : c 1.0"), 7),
        (&good.replace("O: * uniform", "O: * : a : 0 1.0\nQ: 1"), 9),
        (&good.replace("start: 0.5 0.5", "start: 0.5"), 6),
    ];
    for (text, line) in cases {
        match Pomdp::parse(text, &cirl::limits::Limits::default()) {
            Err(Error::Parse { line: l, .. }) => assert_eq!(l, line, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
    // Grammatical, but T is not a distribution: the validation error.
    let bad = good.replace("T: * identity", "T: * : a : a 0.5\nT: * : b : b 1.0");
    assert!(matches!(Pomdp::parse(&bad, &cirl::limits::Limits::default()), Err(Error::NotADistribution { .. })));
    // Missing preamble entries.
    assert!(matches!(Pomdp::parse("values: reward\n", &cirl::limits::Limits::default()), Err(Error::Parse { .. })));
    // Costs are negated rewards; `R` with wildcards; a later entry overwrites.
    let costs = good.replace("values: reward", "values: cost") + "R: * : a : * : * 2.0\nR: * : a : * : * 3.0\n";
    let p = Pomdp::parse(&costs, &cirl::limits::Limits::default()).unwrap();
    assert_eq!(p.reward[0], vec![-3.0, 0.0]);
}

#[test]
fn the_export_of_table1_reads_as_a_peer_tool_reads_it() {
    // 0.2 wrote index names (s12, r0, h1_s3), every human action × state as an observation
    // (113), 235-character numbers, and the rewards averaged over the human's action.
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let t = game.tables();
    let beta = 5.0;
    let p = Pomdp::literal(t, rule(beta).as_ref(), &Names::of(&game)).unwrap();
    let text = p.to_cassandra().unwrap();
    check_grammar(&text);
    // The game's names.
    assert_eq!(p.actions, ["Wait", "Add_0", "Add_1", "Add_2"]);
    assert_eq!(p.states[0], "t0_start_Counts_0_0_0_th0_2_1");
    assert!(p.observations.contains(&"Add_0_Ruined".to_string()), "{:?}", &p.observations[..8]);
    // Only observations that some transition produces.
    for (o, name) in p.observations.iter().enumerate() {
        let produced = (0..p.actions.len()).any(|a| {
            p.transitions[a]
                .iter()
                .flatten()
                .any(|&(s2, _)| p.observation[a][s2].iter().any(|&(k, q)| k == o && q > 0.0))
        });
        assert!(produced, "{name} is listed but never observed");
    }
    assert!(p.observations.len() < 113, "{}", p.observations.len());
    // Rewards per outcome: the game's rewards (1 on completing the recipe, −100 on ruin),
    // never an average.
    let rewards: Vec<f64> =
        text.lines().filter(|l| l.starts_with("R:")).map(|l| l.rsplit(' ').next().unwrap().parse().unwrap()).collect();
    assert!(!rewards.is_empty());
    assert!(rewards.iter().all(|&r| r == 1.0 || r == -100.0), "{rewards:?}");
    // Read back: the same model, and the literal value of the exact solver.
    let back = Pomdp::parse(&text, &Limits::default()).unwrap();
    assert!(same_model(&back, &p));
    let tree = ExactSolver::new(literal(beta)).solve(&game, Run::default()).unwrap();
    let v = back.value(back.horizon().unwrap(), &Limits::default()).unwrap();
    assert!((v - tree.expected_value()).abs() < 1e-12, "{v} vs {}", tree.expected_value());
    // Each outcome's reward averages to the expected reward.
    for (a, per) in back.outcome_reward.iter().enumerate() {
        for (s, r) in per.iter().enumerate().filter(|(_, r)| !r.is_empty()) {
            let mean: f64 = back.transitions[a][s].iter().zip(r).map(|(&(_, q), r)| q * r).sum();
            assert!((mean - back.reward[a][s]).abs() < 1e-12);
        }
    }
}
