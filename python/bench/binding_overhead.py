"""The binding's overhead: one exact solve and one POMCP search through Python, against
the same work in Rust (criterion's `table1/CIRL beta 5` and `pomcp/10000 simulations,
β=5/table1` in `benches/`).

    python python/bench/binding_overhead.py [--rust-tree-ms X --rust-pomcp-ms Y]

It prints the median time per call over repeated calls (after a warm-up), and, given the
criterion medians, the overhead. `docs/performance.md` records a run.
"""

from __future__ import annotations

import argparse
import statistics
import time

import cirl


def median_ms(f, repeats: int) -> float:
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
    game = cirl.Game.builtin("table1")
    human = cirl.Human.pedagogic(5.0)
    tree = median_ms(lambda: cirl.solve(game, human).expected, a.repeats)
    pomcp = median_ms(lambda: cirl.solve(game, human, "pomcp", simulations=10_000).expected, max(20, a.repeats // 10))
    for name, py, rust in [("exact solve, Table 1, β = 5", tree, a.rust_tree_ms), ("POMCP, 10000 simulations, β = 5", pomcp, a.rust_pomcp_ms)]:
        line = f"{name}: Python {py:.3f} ms"
        if rust:
            line += f", Rust {rust:.3f} ms, overhead {100 * (py - rust) / rust:+.1f} %"
        print(line)


if __name__ == "__main__":
    main()
