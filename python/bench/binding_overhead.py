"""The binding's overhead: one exact solve and one POMCP search through Python, against
the same work in Rust, timed the same way by `benches/binding_reference.rs`:

    cargo bench -p cirl-bench --bench binding_reference      # prints the command below with its numbers
    python python/bench/binding_overhead.py --rust-tree-ms X --rust-pomcp-ms Y

It prints the median time per call over repeated calls (after a warm-up), and, given the
criterion estimates, the difference. On a shared 2-core VM both sides move by ±20 % from
run to run, so it also measures the binding's fixed cost directly: a whole `cirl.solve`
call on a one-state game, whose Rust solve is negligible, bounds what the binding adds to
any solve. `docs/performance.md` records the runs.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Callable

import cirl


def median_ms(f: Callable[[], object], repeats: int) -> float:
    for _ in range(max(3, repeats // 10)):
        f()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rust-tree-ms", type=float, default=None)
    ap.add_argument("--rust-pomcp-ms", type=float, default=None)
    ap.add_argument("--repeats", type=int, default=200)
    a = ap.parse_args()
    tiny = cirl.Game.from_arrays([[[[0.0, 1.0]]], [[[0.0, 1.0]]]], [[[[1.0, 0.0]]], [[[0.0, 0.0]]]], [0.5, 0.5], horizon=1,
                                human_actions=1, robot_actions=1)
    game = cirl.Game.builtin("table1")
    human = cirl.Human.pedagogic(5.0)
    floor = median_ms(lambda: cirl.solve(tiny, human).expected, 20 * a.repeats)
    print(f"a whole cirl.solve call on a one-state game (the binding's fixed cost, bounded): {floor * 1e3:.1f} µs")
    tree = median_ms(lambda: cirl.solve(game, human).expected, a.repeats)
    pomcp = median_ms(lambda: cirl.solve(game, human, "pomcp", simulations=10_000).expected, max(20, a.repeats // 10))
    for name, py, rust in [("exact solve, Table 1, β = 5", tree, a.rust_tree_ms), ("POMCP, 10000 simulations, β = 5", pomcp, a.rust_pomcp_ms)]:
        line = f"{name}: Python {py:.3f} ms (fixed cost {100 * floor / py:.1f} % of it)"
        if rust:
            line += f", Rust {rust:.3f} ms, overhead {100 * (py - rust) / rust:+.1f} %"
        print(line)


if __name__ == "__main__":
    main()
