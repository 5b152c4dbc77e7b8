//! Criterion benchmark of the Rust vector environment: one `VecEnv::step` of 1024 copies
//! of seed ChefWorld against the pedagogic human at β = 5 (no belief view, the first
//! action each copy's mask allows), as `python/bench/env_throughput.py` steps it from
//! Python. Two layouts of her literal table (her fallback off the equilibrium's path):
//! one table shared by the copies behind an `Arc`, as the Python binding gives them, and a
//! copy each.
//!
//! Run: `cargo bench -p cirl-bench --bench env`

use std::sync::Arc;
use std::time::Duration;

use cirl::env::{Batch, VecEnv};
use cirl::eval::humans::Equilibrium;
use cirl::prelude::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

const N: usize = 1024;

fn env(c: &mut Criterion) {
    let mut g = c.benchmark_group("vector env");
    g.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(N as u64));
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    let tree = Arc::new(ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap());
    let table = Arc::new(LiteralHuman::new(game.tables(), &beta).unwrap());
    for (name, shared) in [("one shared table", true), ("a table per copy", false)] {
        let fallback = || if shared { Arc::clone(&table) } else { Arc::new(LiteralHuman::clone(&table)) };
        let mut env = VecEnv::new(&game, N, |_| Equilibrium::shared(Arc::clone(&tree), fallback()), 0).unwrap();
        let width = env.robot_actions().len();
        let (mut s, mut t, mut h, mut r) = (vec![0; N], vec![0; N], vec![0; N], vec![0.0; N]);
        let (mut term, mut trunc, mut masks) = (vec![false; N], vec![false; N], vec![false; N * width]);
        let mut batch = Batch {
            states: &mut s,
            turns: &mut t,
            last_human: &mut h,
            rewards: &mut r,
            terminated: &mut term,
            truncated: &mut trunc,
            masks: Some(&mut masks),
            beliefs: None,
            features: None,
        };
        env.reset(&mut batch).unwrap();
        let mut actions = vec![0i64; N];
        g.bench_function(BenchmarkId::new("1024 copies of seed ChefWorld, pedagogic β=5, one step", name), |b| {
            b.iter(|| {
                let m = batch.masks.as_deref().unwrap();
                for (i, a) in actions.iter_mut().enumerate() {
                    *a = m[i * width..(i + 1) * width].iter().position(|&x| x).unwrap_or(0) as i64;
                }
                env.step(&actions, &mut batch).unwrap();
            })
        });
    }
    g.finish();
}

criterion_group!(benches, env);
criterion_main!(benches);
