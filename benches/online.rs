//! Criterion benchmarks of the belief-grid solver and POMCP (issue 4): POMCP simulations
//! per second on count ChefWorld, the time POMCP takes to come within 0.5 % of the exact
//! value on count ChefWorld with recipes (2,0,2) and (0,2,1), cap 6, γ = 0.95, horizon 2
//! and a rational human (20 000 simulations, from `docs/performance.md`), and the grid
//! solver's time at several resolutions.
//!
//! Run: `cargo bench -p cirl-bench --bench online`

use std::time::Duration;

use cirl::eval::{closed_loop, humans};
use cirl::game::CirlGame;
use cirl::prelude::*;
use cirl::solver::{Budget, GridSolver, Pomcp, PomcpRobot};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

fn pomcp(c: &mut Criterion) {
    let mut g = c.benchmark_group("pomcp");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    let beta = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
    for (name, world) in
        [("table1", CountChefWorld::table1()), ("5 ingredients, 6 objectives", CountChefWorld::scaling(5, 6).unwrap())]
    {
        let game = CompiledGame::new(&world).unwrap();
        let t = game.tables().clone();
        let p = Pomcp::new(beta.clone()).with_budget(Budget::Simulations(10_000)).unwrap();
        g.bench_function(BenchmarkId::new("10000 simulations, β=5", name), |b| {
            b.iter(|| p.search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value)
        });
    }
    let w =
        CountChefWorld::new(3, 6, vec![vec![2, 0, 2], vec![0, 2, 1]], 2).unwrap().with_discount(0.95, Some(2)).unwrap();
    let t = CompiledGame::new(&w).unwrap().tables().clone();
    let p = Pomcp::new(HumanModel::pedagogic(Rational)).with_budget(Budget::Simulations(20_000)).unwrap();
    g.bench_function("within 0.5% of 0.95: (2,0,2) (0,2,1), cap 6, γ=0.95, rational, 20000 simulations", |b| {
        b.iter(|| p.search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value)
    });
    // Issue 10: the authors' default game (5 ingredients, recipes (0,0,2,2,0) and
    // (0,2,0,2,0), γ = 0.95, depth 2), 100 000 simulations.
    let recipes = vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]];
    let w = CountChefWorld::new(5, 2, recipes.clone(), 2).unwrap().with_discount(0.95, Some(2)).unwrap();
    let t = CompiledGame::new(&w).unwrap().tables().clone();
    for (name, human) in
        [("rational", HumanModel::pedagogic(Rational)), ("β=5", HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()))]
    {
        let p = Pomcp::new(human).with_budget(Budget::Simulations(100_000)).unwrap();
        g.bench_function(BenchmarkId::new("authors' default game, 100000 simulations", name), |b| {
            b.iter(|| p.search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value)
        });
    }
    // PomcpRobot in closed loop on the 16,808-state game (cap 6): one episode, 10 000
    // simulations per turn, against the literal human; the robot keeps its literal table.
    let w = CountChefWorld::new(5, 6, recipes, 2).unwrap().with_discount(0.95, Some(2)).unwrap();
    let game = CompiledGame::new(&w).unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    let mut human = humans::Literal::new(LiteralHuman::new(game.tables(), &beta).unwrap());
    let planner = Pomcp::new(HumanModel::pedagogic(beta)).with_budget(Budget::Simulations(10_000)).unwrap();
    let mut robot = PomcpRobot::new(planner, 0);
    let objective = game.objectives()[0].clone();
    let mut rng = cirl::eval::seeded(3);
    g.bench_function("PomcpRobot closed-loop episode, 16808 states", |b| {
        b.iter(|| closed_loop(&game, &mut robot, &mut human, &objective, None, &mut rng).unwrap().discounted_return)
    });
    // The same game's subgame from its initial state (126 states): compiling it and one
    // 10 000-simulation search, against compiling the whole game and the same search.
    let search = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()))
        .with_budget(Budget::Simulations(10_000))
        .unwrap();
    g.bench_function("local game (126 of 16808 states): compile and search", |b| {
        b.iter(|| {
            let local = GenerativeGame::new(&w).unwrap().subgame(StateId::new(0), 0).unwrap();
            let t = local.tables();
            search.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value
        })
    });
    // The closed loop without the whole game: one subgame per turn, for the search and the
    // literal human.
    let (beta, objective) = (Boltzmann::new(5.0).unwrap(), w.objectives()[0].clone());
    let mut rng = cirl::eval::seeded(3);
    g.bench_function("local closed-loop episode (a subgame per turn), 16808-state game", |b| {
        b.iter(|| {
            let mut lazy = GenerativeGame::new(&w).unwrap();
            let (mut robot, mut human) = (PomcpRobot::new(search.clone(), 0), humans::Literal::rule(beta));
            closed_loop(&mut lazy, &mut robot, &mut human, &objective, None, &mut rng).unwrap().discounted_return
        })
    });
    // Issue 10, item 5: the generative game, read as the search stands on its states,
    // against the local game compiled breadth first, with a planner that needs no literal
    // table (uniform rollout, no literal prior), on the 16,808-state game (horizon 2) and
    // on 8 ingredients with up to 20 of each (21^8 states) at horizons 2, 4 and 6.
    let uniform = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()))
        .with_rollout(cirl::solver::Rollout::Uniform)
        .with_literal_prior(0.0)
        .unwrap()
        .with_budget(Budget::Simulations(10_000))
        .unwrap();
    let big = |h: usize| {
        let recipes = vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]];
        CountChefWorld::new(8, 20, recipes, 2).unwrap().with_discount(1.0, Some(h)).unwrap()
    };
    for (name, game) in [
        ("16808 states, horizon 2", w.clone()),
        ("21^8 states, horizon 2", big(2)),
        ("21^8 states, horizon 4", big(4)),
        ("21^8 states, horizon 6", big(6)),
    ] {
        g.bench_function(BenchmarkId::new("generative game: search, uniform rollout", name), |b| {
            b.iter(|| {
                let mut lazy = GenerativeGame::new(&game).unwrap();
                let b0 = lazy.prior().clone();
                uniform.search(&mut lazy, 0, StateId::new(0), &b0, Run::default()).unwrap().value
            })
        });
        g.bench_function(BenchmarkId::new("local game: compile and search, uniform rollout", name), |b| {
            b.iter(|| {
                let local = GenerativeGame::new(&game).unwrap().subgame(StateId::new(0), 0).unwrap();
                let t = local.tables();
                uniform.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value
            })
        });
    }
    g.sample_size(10);
    g.bench_function("whole game (16808 states): compile and search", |b| {
        b.iter(|| {
            let whole = CompiledGame::new(&w).unwrap();
            let t = whole.tables();
            search.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value
        })
    });
    g.finish();
}

fn grid(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let beta = HumanModel::pedagogic(Boltzmann::new(1.0).unwrap());
    for k in [2, 4, 8, 16, 32] {
        let s = GridSolver::new(beta.clone()).with_resolution(k).unwrap();
        g.bench_with_input(BenchmarkId::new("seed ChefWorld h4 β=1", k), &s, |b, s| {
            b.iter(|| s.solve(&game, Run::default()).unwrap().expected_value())
        });
    }
    let w = ChefWorld::paper().with_discount(0.9).unwrap();
    let t = std::sync::Arc::new(CompiledGame::new(&w).unwrap().tables().with_horizon(None).unwrap());
    for k in [4, 8] {
        let human = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
        let s = GridSolver::new(human).with_selection(Selection::LiteralStart).unwrap().with_resolution(k).unwrap();
        g.bench_with_input(BenchmarkId::new("seed ChefWorld γ=0.9 no horizon β=5 literal start", k), &s, |b, s| {
            b.iter(|| s.solve(&t, Run::default()).unwrap().expected_value())
        });
    }
    g.finish();
}

criterion_group!(benches, pomcp, grid);
criterion_main!(benches);
