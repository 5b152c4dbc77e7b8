//! Criterion benchmarks of the exact solver (issue targets: all of Table 1 in < 10 ms,
//! seed ChefWorld at horizon 4, β = 5, pedagogic in < 30 ms; release, one core).
//!
//! Run: `cargo bench -p cirl-bench --bench solver`

use std::hint::black_box;

use cirl::prelude::*;
use cirl::solver::MemoBelief;
use criterion::{Criterion, criterion_group, criterion_main};

fn humans(kind: HumanKind) -> Vec<HumanModel> {
    let mut out: Vec<HumanModel> = [1.0, 2.5, 5.0]
        .iter()
        .map(|&b| HumanModel::new(kind, std::sync::Arc::new(Boltzmann::new(b).unwrap())))
        .collect();
    out.push(HumanModel::new(kind, std::sync::Arc::new(Rational)));
    out
}

fn table1(c: &mut Criterion) {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let mut g = c.benchmark_group("table1");
    g.bench_function("all 8 cells", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for kind in [HumanKind::Literal, HumanKind::Pedagogic] {
                for human in humans(kind) {
                    total += ExactSolver::new(human).solve(black_box(&game), Run::default()).unwrap().expected_value();
                }
            }
            total
        })
    });
    g.bench_function("CIRL beta 5", |b| {
        let s = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()));
        b.iter(|| s.solve(black_box(&game), Run::default()).unwrap().expected_value())
    });
    g.finish();
}

fn seed_chefworld(c: &mut Criterion) {
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    let mut g = c.benchmark_group("seed chefworld h4 beta 5");
    g.sample_size(30);
    g.bench_function("pedagogic", |b| {
        let s = ExactSolver::new(HumanModel::pedagogic(beta));
        b.iter(|| s.solve(black_box(&game), Run::default()).unwrap().expected_value())
    });
    g.bench_function("literal", |b| {
        let s = ExactSolver::new(HumanModel::literal(beta));
        b.iter(|| s.solve(black_box(&game), Run::default()).unwrap().expected_value())
    });
    g.bench_function("compile", |b| b.iter(|| CompiledGame::new(black_box(&ChefWorld::paper())).unwrap()));
    g.finish();
}

/// Issue 10: the exact solver at longer horizons (the closed-form last turn and the
/// compact memo), in its lean storage and keeping every node.
fn horizons(c: &mut Criterion) {
    let human = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
    let mut g = c.benchmark_group("seed chefworld beta 5 pedagogic");
    g.sample_size(10);
    for h in [6, 8] {
        let game = CompiledGame::new(&ChefWorld::paper().with_horizon(h).unwrap()).unwrap();
        let s = ExactSolver::new(human.clone());
        g.bench_function(format!("horizon {h}"), |b| {
            b.iter(|| s.solve(black_box(&game), Run::default()).unwrap().expected_value())
        });
        // Under the centre memo rule.
        let centre = ExactSolver::new(human.clone()).with_memo_belief(MemoBelief::Centre);
        g.bench_function(format!("horizon {h}, centre"), |b| {
            b.iter(|| centre.solve(black_box(&game), Run::default()).unwrap().expected_value())
        });
    }
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(6).unwrap()).unwrap();
    let s = ExactSolver::new(human).with_storage(cirl::solver::NodeStorage::All);
    g.bench_function("horizon 6, every node kept", |b| {
        b.iter(|| s.solve(black_box(&game), Run::default()).unwrap().expected_value())
    });
    g.finish();
}

criterion_group!(benches, table1, seed_chefworld, horizons);
criterion_main!(benches);
