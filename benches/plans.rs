//! Criterion benchmarks of the conditional-plan solvers (issue targets: Table 1 by
//! conditional plans in < 50 ms; count ChefWorld with 6 objectives, 5 ingredients and
//! horizon 3 in < 1 min), and the scaling table of docs/performance.md: the belief-tree
//! solver vs conditional-plan VI vs the coordinator baseline on
//! `CountChefWorld::scaling(n, k)`, rational human.
//!
//! Run: `cargo bench -p cirl-bench --bench plans` (add `--features rayon` for the parallel backups).

use std::hint::black_box;
use std::time::Duration;

use cirl::prelude::*;
use cirl::solver::{CoordinatorSolver, PlanSolver, PointBasedSolver};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

fn table1(c: &mut Criterion) {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let rules: Vec<std::sync::Arc<dyn ChoiceRule>> = vec![
        std::sync::Arc::new(Boltzmann::new(1.0).unwrap()),
        std::sync::Arc::new(Boltzmann::new(2.5).unwrap()),
        std::sync::Arc::new(Boltzmann::new(5.0).unwrap()),
        std::sync::Arc::new(Rational),
    ];
    c.bench_function("table1_plans/all 8 cells", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for rule in &rules {
                for kind in [HumanKind::Literal, HumanKind::Pedagogic] {
                    let h = HumanModel::new(kind, rule.clone());
                    total += PlanSolver::new(h).solve(black_box(&game), Run::default()).unwrap().expected_value();
                }
            }
            total
        })
    });
}

fn scaling(c: &mut Criterion) {
    let r = HumanModel::pedagogic(Rational);
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    for n in 3..=5 {
        for k in 2..=6 {
            let game = CompiledGame::new(&CountChefWorld::scaling(n, k).unwrap()).unwrap();
            let id = format!("{n} ingredients, {k} objectives");
            g.bench_with_input(BenchmarkId::new("tree", &id), &game, |b, game| {
                b.iter(|| ExactSolver::new(r.clone()).solve(game, Run::default()).unwrap().expected_value())
            });
            g.bench_with_input(BenchmarkId::new("plans", &id), &game, |b, game| {
                b.iter(|| PlanSolver::new(r.clone()).solve(game, Run::default()).unwrap().expected_value())
            });
            g.bench_with_input(BenchmarkId::new("coordinator", &id), &game, |b, game| {
                b.iter(|| {
                    CoordinatorSolver::new(r.clone()).unwrap().solve(game, Run::default()).unwrap().expected_value()
                })
            });
        }
    }
    g.finish();
}

fn target(c: &mut Criterion) {
    let game = CompiledGame::new(&CountChefWorld::scaling(5, 6).unwrap()).unwrap();
    let beta = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
    let mut g = c.benchmark_group("target 6 objectives 5 ingredients h3");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    g.bench_function("plans β=5", |b| {
        b.iter(|| PlanSolver::new(beta.clone()).solve(&game, Run::default()).unwrap().expected_value())
    });
    g.bench_function("pbvi β=5", |b| {
        b.iter(|| PointBasedSolver::new(beta.clone()).solve(&game, Run::default()).unwrap().expected_value())
    });
    g.bench_function("tree β=5", |b| {
        b.iter(|| ExactSolver::new(beta.clone()).solve(&game, Run::default()).unwrap().expected_value())
    });
    g.finish();
}

criterion_group!(benches, table1, scaling, target);
criterion_main!(benches);
