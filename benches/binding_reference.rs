//! The Rust side of the Python binding's overhead benchmark
//! (`python/bench/binding_overhead.py`): the same two calls, timed the same way (the
//! median wall-clock time of repeated calls after a warm-up), so the two medians compare
//! directly. Criterion's `table1/CIRL beta 5` and `pomcp/10000 simulations, β=5/table1`
//! measure the same work with criterion's own estimator.
//!
//! `cargo bench -p cirl-bench --bench binding_reference`
//!
//! With `-- --calls N` it only makes N exact solves (`-- --calls N pomcp`: N searches; no
//! timing), for counting the
//! instructions of one call under `valgrind --tool=callgrind` (the count of N = 110 minus
//! the count of N = 10, over 100): a measure the machine's noise does not move.

use std::hint::black_box;
use std::time::Instant;

use cirl::prelude::*;
use cirl::solver::{Budget, Pomcp};

fn median_ms(mut f: impl FnMut() -> f64, repeats: usize) -> f64 {
    for _ in 0..(repeats / 10).max(3) {
        black_box(f());
    }
    let mut times: Vec<f64> = (0..repeats)
        .map(|_| {
            let t = Instant::now();
            black_box(f());
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[repeats / 2] * 1e3
}

fn main() {
    // `cargo bench` passes `--bench`; `--calls N` is the only flag read.
    let args: Vec<String> = std::env::args().collect();
    let calls = args.iter().position(|a| a == "--calls").and_then(|i| args.get(i + 1)?.parse::<usize>().ok());
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let human = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
    let tree = ExactSolver::new(human.clone());
    let t = game.tables().clone();
    let pomcp = Pomcp::new(human).with_budget(Budget::Simulations(10_000)).unwrap().with_seed(0);
    if let Some(n) = calls {
        let search = args.last().is_some_and(|a| a == "pomcp");
        let total: f64 = (0..n)
            .map(|_| match search {
                true => pomcp.search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value,
                false => tree.solve(&game, Run::default()).unwrap().expected_value(),
            })
            .sum();
        println!("{n} calls, mean value {:.4}", total / n as f64);
        return;
    }
    let tree_ms = median_ms(|| tree.solve(&game, Run::default()).unwrap().expected_value(), 1000);
    let pomcp_ms = median_ms(|| pomcp.search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap().value, 100);
    println!("exact solve, Table 1, β = 5: Rust {tree_ms:.3} ms");
    println!("POMCP, 10000 simulations, β = 5: Rust {pomcp_ms:.3} ms");
    println!("(python python/bench/binding_overhead.py --rust-tree-ms {tree_ms:.3} --rust-pomcp-ms {pomcp_ms:.3})");
}
