//! Property tests against hostile input:
//!
//! - random hostile games (NaN, infinite, huge and tiny numbers, wrong sums, empty sets,
//!   long and absurd horizons) through every public entry point: none panics, and every
//!   `Ok` value is finite;
//! - a bounded fuzz of the `.pomdp` reader over mutations of exported files (5 000 cases,
//!   25 000 with `CIRL_FULL_TESTS=1`):
//!   it never panics, and every model it accepts is written back by `to_cassandra` to a
//!   text that reads back to the same model.
//!
//! Both run under small [`Limits`] so that each case is quick; the budgets themselves are
//! what stops the large cases.

mod common;

use cirl::eval::{closed_loop, evaluate, humans, most_likely_episode, rollout, seeded};
use cirl::game::{CirlGame, CompileOptions, CompiledGame};
use cirl::human::{Boltzmann, HumanModel, LiteralHuman, Rational};
use cirl::limits::Limits;
use cirl::pomdp::{Names, Pomdp};
use cirl::prelude::{Solution, Solver};
use cirl::robot::BeliefRobot;
use cirl::solver::Run;
use cirl::solver::{Budget, CoordinatorSolver, ExactSolver, GridSolver, PlanSolver, PointBasedSolver, Pomcp};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// A fixed seed, so that CI runs the same cases every time; set `PROPTEST_RNG_SEED` to
/// explore others.
fn seed() -> RngSeed {
    match ProptestConfig::default().rng_seed {
        RngSeed::Random => RngSeed::Fixed(20_261_216),
        chosen => chosen,
    }
}

/// The budget of every case: 64 MiB and 10^5 steps.
fn limits() -> Limits {
    Limits::default().with_memory(64 << 20).unwrap().with_work(100_000).unwrap()
}

/// A small game built from hostile numbers: states `0..n` and a terminal state `n`;
/// tables indexed cyclically into the drawn vectors. Its transitions and prior are
/// distributions unless a [`Corruption`] breaks one rule.
#[derive(Debug, Clone)]
struct Hostile {
    n: usize,
    nh: usize,
    nr: usize,
    nt: usize,
    rewards: Vec<f64>,
    weights: Vec<f64>,
    successors: Vec<usize>,
    support: usize,
    discount: f64,
    horizon: Option<usize>,
    corruption: Corruption,
}

/// One broken rule, or none.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Corruption {
    None,
    NanReward,
    InfiniteReward,
    NegativeProbability,
    WrongSum,
    NanPrior,
    ShortPrior,
    NoHumanActions,
    EmptySupport,
}

impl CirlGame for Hostile {
    type State = usize;
    type HumanAction = usize;
    type RobotAction = usize;
    type Objective = usize;
    type Reward = f64;
    fn initial_state(&self) -> usize {
        0
    }
    fn objectives(&self) -> Vec<usize> {
        (0..self.nt).collect()
    }
    fn prior(&self) -> Vec<f64> {
        match self.corruption {
            Corruption::NanPrior => vec![f64::NAN; self.nt],
            Corruption::ShortPrior => vec![1.0; self.nt.saturating_sub(1)],
            _ => vec![1.0 / self.nt as f64; self.nt],
        }
    }
    fn human_actions(&self, s: &usize) -> Vec<usize> {
        if self.corruption == Corruption::NoHumanActions && *s == 0 { vec![] } else { (0..self.nh).collect() }
    }
    fn robot_actions(&self, _: &usize) -> Vec<usize> {
        (0..self.nr).collect()
    }
    fn transition(&self, s: &usize, h: &usize, r: &usize) -> Vec<(usize, f64)> {
        if self.corruption == Corruption::EmptySupport {
            return vec![];
        }
        let base = s * 7 + h * 3 + r;
        let w: Vec<f64> = (0..self.support).map(|k| self.weights[(base + 2 * k) % self.weights.len()]).collect();
        let total: f64 = w.iter().sum();
        (0..self.support)
            .map(|k| {
                let next = self.successors[(base + k) % self.successors.len()] % (self.n + 1);
                let mut p = w[k] / total;
                if k == 0 {
                    match self.corruption {
                        Corruption::NegativeProbability => p = -p,
                        Corruption::WrongSum => p += 0.25,
                        _ => {}
                    }
                }
                (next, p)
            })
            .collect()
    }
    fn reward(&self, s: &usize, h: &usize, r: &usize, th: &usize) -> f64 {
        match self.corruption {
            Corruption::NanReward if *s == 0 => f64::NAN,
            Corruption::InfiniteReward if *s == 0 => f64::INFINITY,
            _ => self.rewards[(s * 13 + h * 5 + r * 3 + th) % self.rewards.len()],
        }
    }
    fn is_terminal(&self, s: &usize) -> bool {
        *s == self.n
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
}

fn hostile_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(1e308),
        1 => Just(-1e308),
        1 => Just(5e-324),
        1 => Just(-1e-300),
        2 => Just(0.0),
        2 => Just(1.0),
        4 => -10.0..10.0f64,
    ]
}

fn hostile_game() -> impl Strategy<Value = Hostile> {
    let corruption = prop_oneof![
        12 => Just(Corruption::None),
        1 => Just(Corruption::NanReward),
        1 => Just(Corruption::InfiniteReward),
        1 => Just(Corruption::NegativeProbability),
        1 => Just(Corruption::WrongSum),
        1 => Just(Corruption::NanPrior),
        1 => Just(Corruption::ShortPrior),
        1 => Just(Corruption::NoHumanActions),
        1 => Just(Corruption::EmptySupport),
    ];
    (
        (1usize..4, 1usize..4, 1usize..4, 1usize..4),
        prop::collection::vec(hostile_number(), 1..6),
        prop::collection::vec(prop_oneof![Just(1e-300), Just(1.0), 0.01..1.0f64], 1..6),
        prop::collection::vec(0usize..5, 1..6),
        1usize..4,
        prop_oneof![6 => Just(1.0), 2 => Just(0.9), 1 => Just(0.0), 1 => Just(1.5), 1 => Just(f64::NAN)],
        prop_oneof![
            1 => Just(None),
            1 => Just(Some(0)),
            6 => Just(Some(1)),
            6 => Just(Some(3)),
            1 => Just(Some(1_000)),
            1 => Just(Some(1 << 40)),
            1 => Just(Some(usize::MAX))
        ],
        corruption,
    )
        .prop_map(|((n, nh, nr, nt), rewards, weights, successors, support, discount, horizon, corruption)| {
            Hostile { n, nh, nr, nt, rewards, weights, successors, support, discount, horizon, corruption }
        })
}

/// Fails the case if an `Ok` value is not finite.
fn finite(what: &str, v: f64) -> std::result::Result<(), TestCaseError> {
    prop_assert!(v.is_finite(), "{what} returned Ok({v})");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(1024, 4096), failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

    #[test]
    fn no_public_entry_point_panics_on_a_hostile_game(
        game in hostile_game(),
        beta in prop_oneof![Just(1e-300), Just(0.5), Just(5.0), Just(1e300), Just(f64::NAN), Just(-1.0)],
    ) {
        let Ok(g) = CompiledGame::with_options(&game, CompileOptions::default().with_limits(limits())) else {
            return Ok(());
        };
        let t = g.tables();
        let boltzmann = Boltzmann::new(beta);
        let _ = LiteralHuman::new(t, &Rational);
        let mut humans_ = vec![HumanModel::literal(Rational), HumanModel::pedagogic(Rational)];
        if let Ok(b) = boltzmann {
            humans_.push(HumanModel::pedagogic(b));
        }
        for human in humans_ {
            if let Ok(sol) = ExactSolver::new(human.clone()).solve(&g, Run::default()) {
                finite("ExactSolver", sol.expected_value())?;
                if let Ok(ev) = evaluate(&g, &sol) {
                    finite("evaluate", ev.expected)?;
                }
                if let Ok(ep) = rollout(&g, &sol, &0, &mut seeded(3)) {
                    finite("rollout", ep.discounted_return)?;
                }
                let _ = most_likely_episode(&g, &sol, &0);
                let mut robot = BeliefRobot::new(sol);
                let _ = closed_loop(&g, &mut robot, &mut humans::Uniform, &0, Some(5), &mut seeded(4));
            }
            if let Ok(sol) = GridSolver::new(human.clone()).with_resolution(2).unwrap().solve(&g, Run::default()) {
                finite("GridSolver", sol.expected_value())?;
            }
            if let Ok(sol) = PlanSolver::new(human.clone()).solve(&g, Run::default()) {
                finite("PlanSolver", sol.expected_value())?;
            }
            if let Ok(sol) = PointBasedSolver::new(human.clone()).solve(&g, Run::default()) {
                finite("PointBasedSolver", sol.expected_value())?;
            }
            let pomcp = Pomcp::new(human).with_budget(Budget::Simulations(50)).unwrap();
            if let Ok(s) = pomcp.search(&g, 0, g.tables().initial_state(), g.tables().prior(), Run::default()) {
                finite("Pomcp", s.value)?;
            }
        }
        if let Ok(sol) = CoordinatorSolver::new(HumanModel::pedagogic(Rational)).unwrap().solve(&g, Run::default()) {
            finite("CoordinatorSolver", sol.expected_value())?;
        }
        for pomdp in [Pomdp::literal(t, &Rational, &Names::indices(t)), Pomdp::coordinator(t, &Names::indices(t))].into_iter().flatten() {
            let text = pomdp.to_cassandra();
            prop_assert!(text.is_ok(), "an exported model is writable: {:?}", text.err());
            let text = text.unwrap();
            let bad = text.split_whitespace().find(|w| w.parse::<f64>().is_ok_and(|v| !v.is_finite()));
            prop_assert!(bad.is_none(), "a non-finite number is written: {:?}", bad);
            let back = Pomdp::parse(&text, &limits());
            if let Ok(back) = back {
                prop_assert!(same_model(&back, &pomdp), "the reader gives back the written model");
                if let Ok(v) = back.value(3, &limits()) {
                    finite("Pomdp::value", v)?;
                }
            }
        }
    }
}

/// `back` is `p`, but for the expected rewards, which the reader sums again over the
/// outcomes where a reward depends on them (the export summed them over the human's
/// actions): equal within 1e-12 of the largest reward they sum.
fn same_model(back: &Pomdp, p: &Pomdp) -> bool {
    let scale = |a: usize, s: usize| {
        p.outcome_reward[a][s].iter().fold(p.reward[a][s].abs(), |m, r| m.max(r.abs())).max(f64::MIN_POSITIVE)
    };
    let close = back.reward.len() == p.reward.len()
        && back.reward.iter().enumerate().all(|(a, row)| {
            row.len() == p.reward[a].len()
                && row
                    .iter()
                    .enumerate()
                    .all(|(s, &r)| r == p.reward[a][s] || (r - p.reward[a][s]).abs() <= 1e-12 * scale(a, s))
        });
    let mut exact = back.clone();
    exact.reward = p.reward.clone();
    close && exact == *p
}

/// The files the reader fuzz mutates: two exports of the test game and a hand-written
/// model that uses every form of the grammar.
fn seeds() -> Vec<String> {
    let t = common::tables(&common::Toy::default());
    let hand = "# a hand-written model\n# horizon: 3\ndiscount: 0.95\nvalues: cost\nstates: left right-1 far_2\n\
                actions: 2\nobservations: hear see\nstart: include_me_not\nstart: 0.2 0.3 0.5\n\
                T: a0 identity\nT: a1 : left 0.1 0.2 0.7\nT: a1 : right-1 uniform\nT: a1 : far_2 : * 0.0\n\
                T: a1 : far_2 : left 1.0\nO: * uniform\nO: a1 : far_2 : see 1.0\nO: a1 : far_2 : hear 0.0\n\
                O: a0\n1.0 0.0\n0.5 0.5\n0.0 1.0\nR: * : * : * : * 1.0\nR: a1 : left : far_2 : see -2.5\n\
                R: * : 1 : * : hear 3.0 # a trailing comment\n";
    vec![
        cirl::pomdp::Pomdp::literal(&t, &Rational, &Names::indices(&t)).unwrap().to_cassandra().unwrap(),
        cirl::pomdp::Pomdp::coordinator(&t, &Names::indices(&t)).unwrap().to_cassandra().unwrap(),
        hand.replace("start: include_me_not\n", ""),
    ]
}

/// Words and lines the mutations put in.
const WORDS: [&str; 24] = [
    "0",
    "1",
    "18446744073709551615",
    "99999999999999999999999",
    "-1",
    "1e400",
    "NaN",
    "inf",
    "*",
    ":",
    "uniform",
    "identity",
    "states",
    "T",
    "strat",
    "#",
    "0.5",
    "1e-320",
    "a",
    "s0",
    "états",
    "left",
    "",
    "\u{0}",
];
const LINES: [&str; 12] = [
    "T: * : * : * 0.5",
    "T: * uniform",
    "O: * : * : * 1.0",
    "R: * : * : * : * 1e308",
    "R: * : * : * : * -1e308",
    "states: 40000",
    "states: 0",
    "observations: 3",
    "start: uniform",
    "discount: 1.0",
    "values: cost",
    "# horizon: 18446744073709551615",
];

#[derive(Debug, Clone)]
enum Mutation {
    ReplaceWord(usize, usize, usize),
    DeleteLine(usize),
    DuplicateLine(usize),
    InsertLine(usize, usize),
    Truncate(usize, usize),
    SwapLines(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<usize>(), 0..WORDS.len()).prop_map(|(l, w, k)| Mutation::ReplaceWord(l, w, k)),
        2 => any::<usize>().prop_map(Mutation::DeleteLine),
        2 => any::<usize>().prop_map(Mutation::DuplicateLine),
        2 => (any::<usize>(), 0..LINES.len()).prop_map(|(l, k)| Mutation::InsertLine(l, k)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(l, c)| Mutation::Truncate(l, c)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
    ]
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for m in mutations {
        if lines.is_empty() {
            lines.push(String::new());
        }
        let n = lines.len();
        match *m {
            Mutation::ReplaceWord(l, w, k) => {
                let mut words: Vec<String> = lines[l % n].split(' ').map(str::to_string).collect();
                let i = w % words.len();
                words[i] = WORDS[k].to_string();
                lines[l % n] = words.join(" ");
            }
            Mutation::DeleteLine(l) => {
                lines.remove(l % n);
            }
            Mutation::DuplicateLine(l) => {
                let line = lines[l % n].clone();
                lines.insert(l % n, line);
            }
            Mutation::InsertLine(l, k) => lines.insert(l % (n + 1), LINES[k].to_string()),
            Mutation::Truncate(l, c) => {
                let line = &mut lines[l % n];
                let cut = line.char_indices().map(|(i, _)| i).nth(c % (line.chars().count() + 1)).unwrap_or(line.len());
                line.truncate(cut);
            }
            Mutation::SwapLines(a, b) => lines.swap(a % n, b % n),
        }
    }
    lines.join("\n") + "\n"
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(5000, 25_000), failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

    #[test]
    fn the_reader_never_panics_and_reads_back_what_it_writes(
        seed in 0usize..3,
        mutations in prop::collection::vec(mutation(), 0..6),
    ) {
        let seeds = seeds();
        let text = mutate(&seeds[seed], &mutations);
        if let Ok(model) = Pomdp::parse(&text, &limits()) {
            let written = model.to_cassandra();
            prop_assert!(written.is_ok(), "a model the reader accepts is writable: {:?}", written.err());
            let written = written.unwrap();
            let back = Pomdp::parse(&written, &limits());
            prop_assert!(back.as_ref() == Ok(&model), "round trip: {:?}\nfrom\n{written}", back.err());
        }
    }
}

#[test]
fn the_hand_written_seed_reads_as_intended() {
    let p = Pomdp::parse(&seeds()[2], &cirl::limits::Limits::default()).unwrap();
    assert_eq!(p.states, ["left", "right-1", "far_2"]);
    assert_eq!(p.actions, ["a0", "a1"]);
    assert_eq!(p.horizon, Some(3));
    assert_eq!(p.start, [0.2, 0.3, 0.5]);
    // a1 from far_2: the wildcard clears the row, the entry after it sets left.
    assert_eq!(p.transitions[1][2], vec![(0, 1.0)]);
    assert_eq!(p.observation[1][2], vec![(1, 1.0)]);
    assert_eq!(p.observation[0][1], vec![(0, 0.5), (1, 0.5)]);
    // Costs: R = −(Σ T·O·r). (a0, left): T = left, O(a0, left) = hear: 3.0 (state 1 is
    // right-1, so the hear line does not apply to left) → the base 1.0.
    assert_eq!(p.reward[0][0], -1.0);
    // (a0, right-1): T = right-1, O = (0.5, 0.5); hear pays 3, see the base 1.
    assert!((p.reward[0][1] + 2.0).abs() < 1e-15, "{}", p.reward[0][1]);
    // (a1, left): T = (0.1, 0.2, 0.7); only (far_2, see) pays −2.5, O(a1, far_2) = see.
    let want = -(0.1 * 1.0 + 0.2 * 1.0 + 0.7 * -2.5);
    assert!((p.reward[1][0] - want).abs() < 1e-15, "{} vs {want}", p.reward[1][0]);
    assert_eq!(Pomdp::parse(&p.to_cassandra().unwrap(), &cirl::limits::Limits::default()).unwrap(), p);
}
