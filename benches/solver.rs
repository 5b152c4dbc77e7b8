//! Criterion benchmarks of the exact solver (issue targets: all of Table 1 in < 10 ms,
//! seed ChefWorld at horizon 4, β = 5, pedagogic in < 30 ms; release, one core).
//!
//! Run: `cargo bench --bench solver`

use std::hint::black_box;

use cirl::prelude::*;
use criterion::{Criterion, criterion_group, criterion_main};

fn betas() -> [Rationality; 4] {
    [
        Rationality::boltzmann(1.0).unwrap(),
        Rationality::boltzmann(2.5).unwrap(),
        Rationality::boltzmann(5.0).unwrap(),
        Rationality::rational(),
    ]
}

fn table1(c: &mut Criterion) {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let mut g = c.benchmark_group("table1");
    g.bench_function("all 8 cells", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for beta in betas() {
                for model in [HumanModel::Literal, HumanModel::Pedagogic] {
                    total += ExactSolver::new(model, beta).solve(black_box(&game)).unwrap().expected_value();
                }
            }
            total
        })
    });
    g.bench_function("CIRL beta 5", |b| {
        let s = ExactSolver::pedagogic(Rationality::boltzmann(5.0).unwrap());
        b.iter(|| s.solve(black_box(&game)).unwrap().expected_value())
    });
    g.finish();
}

fn seed_chefworld(c: &mut Criterion) {
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let beta = Rationality::boltzmann(5.0).unwrap();
    let mut g = c.benchmark_group("seed chefworld h4 beta 5");
    g.sample_size(30);
    g.bench_function("pedagogic", |b| {
        let s = ExactSolver::pedagogic(beta);
        b.iter(|| s.solve(black_box(&game)).unwrap().expected_value())
    });
    g.bench_function("literal", |b| {
        let s = ExactSolver::literal(beta);
        b.iter(|| s.solve(black_box(&game)).unwrap().expected_value())
    });
    g.bench_function("compile", |b| b.iter(|| CompiledGame::new(black_box(&ChefWorld::paper())).unwrap()));
    g.finish();
}

criterion_group!(benches, table1, seed_chefworld);
criterion_main!(benches);
