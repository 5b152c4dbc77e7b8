//! Golden data: every solver's values, selected equilibria, node counts and seeded Monte
//! Carlo outputs on the test games, bit for bit.
//!
//! The reference file `tests/golden/values.txt` was written by 0.2.0 (tag `v0.2.0`). Each
//! line is `key = values`, with every `f64` in Rust's shortest round-trip form, so two
//! equal lines mean equal bits. A change that alters values on purpose regenerates the
//! file in the same commit, with `CIRL_BLESS=1 cargo test --release --features proptest --test golden`, and
//! says why.

mod common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Arc;

use cirl::domains::{Buttons, ChefWorld, CountChefWorld};
use cirl::eval::humans::{Equilibrium, Literal};
use cirl::eval::{
    closed_loop, estimate, evaluate, evaluate_against, evaluate_best_response, most_likely_episode, rollout, seeded,
};
use cirl::game::{CirlGame, CompiledGame, Episode, GenerativeGame, Tables, TabularGame, Views};
use cirl::human::{HumanKind, LiteralHuman};
use cirl::limits::Limits;
use cirl::nalgebra::{DMatrix, DVector};
use cirl::pedagogic::{Enumeration, Selection};
use cirl::pomdp::{Names, Pomdp};
use cirl::prelude::{Solution, Solver};
use cirl::robot::BeliefRobot;
use cirl::solver::Run;
use cirl::solver::{
    Budget, CoordinatorSolver, ExactSolver, GridSolver, MemoBelief, NodeStorage, PlanSolver, PointBasedSolver, Pomcp,
    PomcpRobot, Pruning, TreeSolution,
};
use common::{Toy, human, literal, pedagogic, rule, search_bits};

const BETAS: [f64; 4] = [1.0, 2.5, 5.0, f64::INFINITY];

/// The recorded lines, by key.
#[derive(Default)]
struct Golden(BTreeMap<String, String>);

impl Golden {
    fn put(&mut self, key: impl Into<String>, value: impl Into<String>) {
        let key = key.into();
        assert!(self.0.insert(key.clone(), value.into()).is_none(), "key {key} twice");
    }
}

fn f(x: f64) -> String {
    format!("{x:?}")
}

/// An error by its variant only: its message may change, the failure may not.
fn error(e: &cirl::Error) -> String {
    let debug = format!("{e:?}");
    format!("error {}", debug.split([' ', '{', '(']).next().unwrap_or_default())
}

fn vf(v: &[f64]) -> String {
    v.iter().map(|x| f(*x)).collect::<Vec<_>>().join(" ")
}

fn dv(v: &DVector<f64>) -> String {
    vf(v.as_slice())
}

/// FNV-1a over 64-bit words: a digest of many numbers, bit-exact.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn floats(&mut self, xs: &[f64]) {
        self.word(xs.len() as u64);
        for x in xs {
            self.word(x.to_bits());
        }
    }
    fn matrix(&mut self, m: &DMatrix<f64>) {
        self.word(m.nrows() as u64);
        self.floats(m.as_slice());
    }
}

/// Every reachable node of a belief-tree solution, in the solution's order: its turn,
/// state, belief, action, robot values, human policy, Q, value and children.
fn tree_digest(sol: &TreeSolution) -> String {
    let mut h = Fnv::new();
    let reach = sol.reachable();
    for id in &reach {
        let n = sol.node(*id).unwrap();
        h.word(n.turn as u64);
        h.word(n.state.index() as u64);
        h.floats(n.belief.as_slice());
        h.word(n.robot_action.index() as u64);
        h.floats(n.robot_values.as_slice());
        h.matrix(&n.human_policy);
        h.matrix(&n.q);
        h.floats(n.value.as_slice());
        h.word(n.nonconverged as u64);
        h.word(n.children.len() as u64);
    }
    format!("{} {:016x}", reach.len(), h.0)
}

fn exact(g: &mut Golden, key: &str, solver: &ExactSolver, t: &Arc<Tables>) {
    let sol = solver.solve(t, Run::default()).unwrap();
    let s = sol.stats();
    g.put(format!("{key}/values"), dv(sol.values()));
    g.put(format!("{key}/expected"), f(sol.expected_value()));
    g.put(
        format!("{key}/stats"),
        format!(
            "nodes {} memo {:?} closed {} runs {} iterations {} nonconverged {} {}",
            s.nodes,
            s.memo_nodes_by_turn,
            s.closed_form_evaluations,
            s.fixed_point_runs,
            s.fixed_point_iterations,
            s.nonconverged_runs,
            s.nonconverged_nodes
        ),
    );
    g.put(format!("{key}/tree"), tree_digest(&sol));
}

fn episode<G: CirlGame>(ep: &Episode<G>) -> String {
    let mut out = String::new();
    for s in &ep.steps {
        write!(out, "{:?}/{:?}/{}; ", s.robot_action, s.human_action, f(s.reward)).unwrap();
    }
    write!(
        out,
        "return {} p {} truth {}",
        f(ep.discounted_return),
        f(ep.probability.unwrap()),
        vf(&ep.belief_in_truth())
    )
    .unwrap();
    out
}

fn toy_discounted() -> Toy {
    Toy { discount: 0.8, horizon: Some(4), prior: vec![0.9, 0.1], ..Toy::default() }
}

fn small_counts() -> CountChefWorld {
    CountChefWorld::new(2, 1, vec![vec![1, 0], vec![0, 1], vec![1, 1]], 2).unwrap()
}

/// Random games from `cirl::testing`'s strategy, drawn by proptest's deterministic runner.
fn random_games() -> Vec<TabularGame> {
    use cirl::testing::{RandomGameConfig, random_game};
    use proptest::strategy::{Strategy, ValueTree};
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let configs = [
        RandomGameConfig::default(),
        RandomGameConfig::default().with_states(4).with_objectives(3).with_horizon(3),
        RandomGameConfig::default().with_discounting(true).with_successors(2),
    ];
    configs.iter().map(|c| random_game(c).new_tree(&mut runner).unwrap().current()).collect()
}

/// The games of the belief-tree and plan solvers, by name.
fn games() -> Vec<(&'static str, Arc<Tables>)> {
    let mut out = vec![
        ("table1", common::tables(&CountChefWorld::table1())),
        ("seed-h3", common::tables(&ChefWorld::paper().with_horizon(3).unwrap())),
        ("toy", common::tables(&Toy::default())),
        ("toy-discounted", common::tables(&toy_discounted())),
        ("buttons", common::tables(&Buttons::new(0.0).unwrap())),
        ("buttons-salient", common::tables(&Buttons::new(0.01).unwrap())),
        ("counts-small", common::tables(&small_counts())),
    ];
    for (name, game) in ["random-0", "random-1", "random-2"].into_iter().zip(random_games()) {
        out.push((name, common::tables(&game)));
    }
    out
}

/// The exact solvers of every human model and selection, by name.
fn solvers() -> Vec<(String, ExactSolver)> {
    let mut out = Vec::new();
    for beta in BETAS {
        out.push((format!("literal-{beta}"), ExactSolver::new(literal(beta))));
        for sel in [Selection::PayoffDominant, Selection::LiteralStart, Selection::UniformStart] {
            let solver = ExactSolver::new(pedagogic(beta)).with_selection(sel).unwrap();
            out.push((format!("pedagogic-{sel:?}-{beta}"), solver));
        }
    }
    out
}

fn record_exact(g: &mut Golden) {
    for (name, t) in games() {
        for (hname, solver) in solvers() {
            exact(g, &format!("exact/{name}/{hname}"), &solver, &t);
        }
    }
    // The paper's seed ChefWorld at its own horizon, the memo rules and node storage.
    let seed = common::tables(&ChefWorld::paper());
    let table1 = common::tables(&CountChefWorld::table1());
    for beta in [1.0, 5.0] {
        exact(g, &format!("exact/seed/pedagogic-{beta}"), &ExactSolver::new(pedagogic(beta)), &seed);
        let centre = ExactSolver::new(pedagogic(beta)).with_memo_belief(MemoBelief::Centre);
        exact(g, &format!("exact/seed/pedagogic-{beta}-centre"), &centre, &seed);
        exact(g, &format!("exact/table1/pedagogic-{beta}-centre"), &centre, &table1);
        let all = ExactSolver::new(pedagogic(beta)).with_storage(NodeStorage::All);
        exact(g, &format!("exact/table1/pedagogic-{beta}-all-nodes"), &all, &table1);
    }
    exact(g, "exact/seed/literal-5", &ExactSolver::new(literal(5.0)), &seed);
    let seed8 = common::tables(&ChefWorld::paper().with_horizon(8).unwrap());
    exact(g, "exact/seed-h8/pedagogic-5", &ExactSolver::new(pedagogic(5.0)), &seed8);
    let centre = ExactSolver::new(pedagogic(5.0)).with_memo_belief(MemoBelief::Centre);
    exact(g, "exact/seed-h8/pedagogic-5-centre", &centre, &seed8);
    for (name, t) in [("table1", &table1), ("buttons", &common::tables(&Buttons::new(0.0).unwrap()))] {
        for beta in [2.5, 5.0] {
            let en = ExactSolver::new(pedagogic(beta)).with_selection(Selection::Enumerated).unwrap();
            exact(g, &format!("exact/{name}/pedagogic-enumerated-{beta}"), &en, t);
        }
    }
}

fn record_equilibria(g: &mut Golden) {
    let games: Vec<(&str, CompiledGame<Buttons>)> = vec![
        ("buttons", CompiledGame::new(&Buttons::new(0.0).unwrap()).unwrap()),
        ("buttons-salient", CompiledGame::new(&Buttons::new(0.01).unwrap()).unwrap()),
    ];
    let table1 = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    // One set of equilibria per robot action.
    let put = |g: &mut Golden, key: String, sets: &[cirl::pedagogic::Equilibria]| {
        let mut h = Fnv::new();
        let mut values = Vec::new();
        for set in sets {
            values.push(format!(
                "<runs {} iterations {} nonconverged {}>",
                set.runs,
                set.iterations,
                set.nonconverged.len()
            ));
        }
        for e in sets.iter().flat_map(|s| &s.equilibria) {
            h.matrix(&e.policy);
            h.matrix(&e.q);
            h.floats(e.value.as_slice());
            values.push(format!(
                "[{} | {} info {} entropy {} {:?} starts {}]",
                dv(&e.value),
                f(e.expected),
                f(e.information),
                f(e.entropy),
                e.signalling,
                e.starts.len()
            ));
        }
        g.put(
            format!("{key}/count"),
            sets.iter().map(|s| s.equilibria.len().to_string()).collect::<Vec<_>>().join(" "),
        );
        g.put(format!("{key}/digest"), format!("{:016x}", h.0));
        g.put(format!("{key}/list"), values.join(" "));
    };
    for beta in [1.0, 2.5, 5.0] {
        let solver = ExactSolver::new(pedagogic(beta));
        for (name, game) in &games {
            let root = solver.root_equilibria(game, &Enumeration::default()).unwrap();
            put(g, format!("equilibria/{name}/{beta}"), &root);
        }
        let root = solver.root_equilibria(&table1, &Enumeration::default()).unwrap();
        put(g, format!("equilibria/table1/{beta}"), &root);
        let seeded = Enumeration::default().with_seed(12).with_random_starts(6).unwrap();
        let root = solver.root_equilibria(&table1, &seeded).unwrap();
        put(g, format!("equilibria/table1/{beta}-seed12"), &root);
    }
}

fn record_plans(g: &mut Golden) {
    let small = ["table1", "seed-h3", "toy", "toy-discounted", "counts-small", "buttons"];
    for (name, t) in games().into_iter().filter(|(n, _)| small.contains(n)) {
        for beta in BETAS {
            for (hname, h) in [("pedagogic", pedagogic(beta)), ("literal", literal(beta))] {
                let key = format!("plans/{name}/{hname}-{beta}");
                let plans = |s: cirl::Result<cirl::solver::PlanSolution>| match s {
                    Ok(sol) => format!("{} plans {}", dv(sol.values()), sol.num_plans()),
                    Err(e) => error(&e),
                };
                g.put(format!("{key}/pruned"), plans(PlanSolver::new(h.clone()).solve(&t, Run::default())));
                let all = PlanSolver::new(h.clone()).with_pruning(Pruning::None);
                g.put(format!("{key}/unpruned"), plans(all.solve(&t, Run::default())));
                g.put(format!("{key}/point-based"), plans(PointBasedSolver::new(h.clone()).solve(&t, Run::default())));
            }
            if beta.is_infinite() {
                let coord = CoordinatorSolver::new(pedagogic(beta)).unwrap().solve(&t, Run::default());
                let line = match coord {
                    Ok(c) => format!("{} plans {}", dv(c.values()), c.num_plans()),
                    Err(e) => error(&e),
                };
                g.put(format!("coordinator/{name}"), line);
            }
        }
    }
}

fn record_grid(g: &mut Golden) {
    let seed = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let table1 = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    for beta in [2.0, 5.0, f64::INFINITY] {
        for k in [2, 4, 16] {
            let s = GridSolver::new(pedagogic(beta)).with_resolution(k).unwrap();
            g.put(format!("grid/seed/pedagogic-{beta}-{k}"), dv(s.solve(&seed, Run::default()).unwrap().values()));
            let l = GridSolver::new(literal(beta)).with_resolution(k).unwrap();
            g.put(format!("grid/table1/literal-{beta}-{k}"), dv(l.solve(&table1, Run::default()).unwrap().values()));
        }
    }
    let w = ChefWorld::paper().with_discount(0.9).unwrap();
    let t = Arc::new(CompiledGame::new(&w).unwrap().tables().with_horizon(None).unwrap());
    for sel in [Selection::LiteralStart, Selection::UniformStart] {
        let solver = GridSolver::new(pedagogic(5.0)).with_selection(sel).unwrap().with_resolution(8).unwrap();
        let sol = solver.solve(&t, Run::default()).unwrap();
        g.put(format!("grid/seed-discounted/{sel:?}"), format!("{} {:?}", dv(sol.values()), sol.termination().status));
    }
}

fn record_pomcp(g: &mut Golden) {
    let table1 = common::tables(&CountChefWorld::table1());
    let seed = common::tables(&ChefWorld::paper().with_horizon(3).unwrap());
    for (name, t) in [("table1", &table1), ("seed-h3", &seed)] {
        for (hname, h) in
            [("pedagogic-5", pedagogic(5.0)), ("pedagogic-inf", pedagogic(f64::INFINITY)), ("literal-2", literal(2.0))]
        {
            for seed_value in [0, 3] {
                let p = Pomcp::new(h.clone()).with_budget(Budget::Simulations(5000)).unwrap().with_seed(seed_value);
                let s = p.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap();
                g.put(format!("pomcp/{name}/{hname}/seed{seed_value}"), search_bits(&s));
            }
        }
        let p = Pomcp::new(pedagogic(5.0))
            .with_exploration(0.5)
            .unwrap()
            .with_literal_prior(3.0)
            .unwrap()
            .with_budget(Budget::Simulations(3000))
            .unwrap();
        g.put(
            format!("pomcp/{name}/options"),
            search_bits(&p.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap()),
        );
    }
}

fn record_eval(g: &mut Golden) {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let seed = CompiledGame::new(&ChefWorld::paper()).unwrap();
    for beta in [2.5, 5.0] {
        let cirl = ExactSolver::new(pedagogic(beta)).solve(&game, Run::default()).unwrap();
        let irl = ExactSolver::new(literal(beta)).solve(&game, Run::default()).unwrap();
        let lit = LiteralHuman::new(game.tables(), rule(beta).as_ref()).unwrap();
        let key = format!("eval/table1/{beta}");
        let e = evaluate(&game, &cirl).unwrap();
        g.put(format!("{key}/forward"), format!("{} {} {}", dv(&e.values), f(e.expected), e.episodes));
        let e = evaluate_against(&game, &irl, &Equilibrium::new(&cirl, lit.clone())).unwrap();
        g.put(format!("{key}/irl-vs-pedagogic"), format!("{} {}", dv(&e.values), e.episodes));
        let e = evaluate_against(&game, &cirl, &Literal::new(lit.clone())).unwrap();
        g.put(format!("{key}/cirl-vs-literal"), format!("{} {}", dv(&e.values), e.episodes));
        let e = evaluate_best_response(&game, &cirl, rule(beta).as_ref()).unwrap();
        g.put(format!("{key}/best-response"), format!("{} {}", dv(&e.values), e.episodes));
        for (i, theta) in game.objectives().iter().enumerate() {
            g.put(format!("{key}/likely/{i}"), episode(&most_likely_episode(&game, &cirl, theta).unwrap()));
            g.put(format!("{key}/rollout/{i}"), episode(&rollout(&game, &cirl, theta, &mut seeded(i as u64)).unwrap()));
            let ep = closed_loop(
                &game,
                &mut BeliefRobot::new(irl.clone()),
                &mut Equilibrium::new(&cirl, lit.clone()),
                theta,
                None,
                &mut seeded(10 + i as u64),
            )
            .unwrap();
            g.put(format!("{key}/closed-loop/{i}"), episode(&ep));
        }
        let mut robot = BeliefRobot::new(cirl.clone());
        let e =
            estimate(&game, &mut robot, &mut Equilibrium::new(&cirl, lit.clone()), 500, None, &mut seeded(3)).unwrap();
        g.put(format!("{key}/estimate"), format!("{} {:?}", f(e.mean), e.std_error.map(f)));
        let planner = Pomcp::new(pedagogic(beta)).with_budget(Budget::Simulations(500)).unwrap();
        let mut robot = PomcpRobot::new(planner.clone(), 1);
        let e = estimate(&game, &mut robot, &mut Literal::new(lit.clone()), 20, None, &mut seeded(4)).unwrap();
        g.put(format!("{key}/pomcp-estimate"), format!("{} {:?}", f(e.mean), e.std_error.map(f)));
        let theta = &game.objectives()[1];
        // On a game read as the episode goes: the searches and the literal human's policies
        // come from the subgame below each state (0.2's `local_closed_loop`).
        let mut lazy = GenerativeGame::new(CountChefWorld::table1()).unwrap();
        let (mut robot, mut human) = (PomcpRobot::new(planner.clone(), 2), Literal::shared_rule(rule(beta)));
        let ep = closed_loop(&mut lazy, &mut robot, &mut human, theta, None, &mut seeded(5)).unwrap();
        g.put(format!("{key}/local-closed-loop"), episode(&ep));
    }
    let cirl = ExactSolver::new(pedagogic(5.0)).solve(&seed, Run::default()).unwrap();
    for (i, theta) in seed.objectives().iter().enumerate() {
        g.put(format!("eval/seed/likely/{i}"), episode(&most_likely_episode(&seed, &cirl, theta).unwrap()));
    }
    let wrong = seed.with_prior(vec![0.2, 0.8]).unwrap();
    let sol = ExactSolver::new(pedagogic(5.0)).solve(&wrong, Run::default()).unwrap();
    let soup = &wrong.objectives()[0];
    g.put("eval/figure1", episode(&most_likely_episode(&wrong, &sol, soup).unwrap()));
}

fn record_pomdp(g: &mut Golden) {
    for (name, t) in
        games().into_iter().filter(|(n, _)| ["table1", "toy", "toy-discounted", "counts-small"].contains(n))
    {
        let coord = Pomdp::coordinator(&t, &Names::indices(&t)).unwrap();
        let text = coord.to_cassandra().unwrap();
        let mut h = Fnv::new();
        for b in text.bytes() {
            h.word(u64::from(b));
        }
        let hz = coord.horizon().unwrap_or(6);
        g.put(
            format!("pomdp/{name}/coordinator"),
            format!("{:016x} {}", h.0, f(coord.value(hz, &Limits::default()).unwrap())),
        );
        for beta in [1.0, f64::INFINITY] {
            let lit = Pomdp::literal(&t, rule(beta).as_ref(), &Names::indices(&t)).unwrap();
            let hz = lit.horizon().unwrap_or(6);
            g.put(format!("pomdp/{name}/literal-{beta}"), f(lit.value(hz, &Limits::default()).unwrap()));
        }
    }
}

/// A few kinds of human through the constructor the examples use.
fn record_kinds(g: &mut Golden) {
    let t = common::tables(&CountChefWorld::table1());
    for kind in [HumanKind::Literal, HumanKind::Pedagogic] {
        let sol = ExactSolver::new(human(kind, 5.0)).solve(&t, Run::default()).unwrap();
        g.put(format!("kinds/{kind:?}"), dv(sol.values()));
    }
}

fn render(g: &Golden) -> String {
    let mut out = String::new();
    for (k, v) in &g.0 {
        writeln!(out, "{k} = {v}").unwrap();
    }
    out
}

#[test]
fn every_number_is_the_golden_one() {
    let mut g = Golden::default();
    record_exact(&mut g);
    record_equilibria(&mut g);
    record_plans(&mut g);
    record_grid(&mut g);
    record_pomcp(&mut g);
    record_eval(&mut g);
    record_pomdp(&mut g);
    record_kinds(&mut g);
    let now = render(&g);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/values.txt");
    if std::env::var_os("CIRL_BLESS").is_some() {
        std::fs::write(path, &now).unwrap();
        return;
    }
    let want = std::fs::read_to_string(path).expect("tests/golden/values.txt (CIRL_BLESS=1 writes it)");
    let want: BTreeMap<&str, &str> = want.lines().filter_map(|l| l.split_once(" = ")).collect();
    let got: BTreeMap<&str, &str> = now.lines().filter_map(|l| l.split_once(" = ")).collect();
    let mut diffs = Vec::new();
    for (k, v) in &want {
        match got.get(k) {
            None => diffs.push(format!("missing: {k}")),
            Some(w) if w != v => diffs.push(format!("{k}\n  golden: {v}\n  now:    {w}")),
            _ => {}
        }
    }
    for k in got.keys().filter(|k| !want.contains_key(*k)) {
        diffs.push(format!("new: {k}"));
    }
    assert!(diffs.is_empty(), "{} of {} golden lines differ:\n{}", diffs.len(), want.len(), diffs.join("\n"));
}
