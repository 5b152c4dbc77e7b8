"""A sweep over β × prior × human model, distributed over a Ray cluster.

Each cell is one `ray.remote` task that solves Table 1's count ChefWorld (or any game
file or built-in game) exactly and returns plain data. The game crosses the process
boundary by pickling (`cirl.Game.__reduce__` writes its game file through serde); each
result is a dict of floats. The sweep's rows are identical to the same sweep run serially
(`--check`).

Run it on this machine (Ray starts a local cluster with 2 workers), from any directory:

    python python/examples/ray_sweep.py --num-cpus 2 --check
    python python/examples/ray_sweep.py --game games/buttons.json --priors '0.5,0.5;0.9,0.1'

The priors default to the uniform one and, for each of the first two objectives, one that
weighs it twice as much as each other objective. The tasks' functions travel with the tasks (pickled by value), so a
worker needs `cirl` but not this file: importing the module from another folder works too.

On a real cluster, start the head and the workers, then point the script at the head:

    ray start --head --port=6379                 # on the head machine
    ray start --address=HEAD_IP:6379             # on every worker machine
    python python/examples/ray_sweep.py --address HEAD_IP:6379   # or --address auto on a node

Every worker needs `cirl` installed (`pip install ./python`) in the same Python version.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

import cirl

BETAS = (1.0, 2.5, 5.0, math.inf)
HUMANS = ("pedagogic", "literal", "irl")

Cell = Tuple[float, Tuple[float, ...], str]


def default_priors(k: int) -> List[Tuple[float, ...]]:
    """The uniform prior over `k` objectives and, for each of the first two objectives, the
    prior with twice the weight of each other objective on it (0.4, 0.2, 0.2, 0.2 for
    k = 4)."""
    uniform = tuple([1.0 / k] * k)
    heavy = 2.0 / (k + 1)
    rest = 1.0 / (k + 1)
    tilted = [tuple(heavy if j == i else rest for j in range(k)) for i in range(min(k, 2)) if k > 1]
    return [uniform, *tilted]


def parse_priors(text: str, k: int) -> List[Tuple[float, ...]]:
    """Priors written `p1,p2,...;q1,q2,...`, each with `k` entries (one per objective)."""
    priors = []
    for part in text.split(";"):
        p = tuple(float(x) for x in part.split(","))
        if len(p) != k:
            raise SystemExit(f"--priors: {part!r} has {len(p)} entries, but the game has {k} objectives")
        priors.append(p)
    return priors


def cells(betas: Iterable[float], priors: Iterable[Sequence[float]], humans: Iterable[str] = HUMANS) -> List[Cell]:
    """Every (β, prior, human model) cell, in a fixed order."""
    return [(b, tuple(p), h) for b in betas for p in priors for h in humans]


def solve_cell(game: cirl.Game, cell: Cell) -> Dict[str, Any]:
    """One cell: the exact solve of `game` at the cell's prior, for a robot that assumes
    the cell's human model. Plain data, so that it pickles anywhere."""
    beta, prior, kind = cell
    sol = cirl.solve(game.with_prior(list(prior)), cirl.Human(kind, beta=beta))
    return {
        "beta": beta,
        "prior": list(prior),
        "human": kind,
        "expected": sol.expected,
        "values": sol.values.tolist(),
        "converged": sol.converged,
    }


def sweep_serial(game: cirl.Game, grid: List[Cell]) -> List[Dict[str, Any]]:
    """The sweep in this process, cell after cell."""
    return [solve_cell(game, c) for c in grid]


def sweep_ray(game: cirl.Game, grid: List[Cell]) -> List[Dict[str, Any]]:
    """The sweep as one Ray task per cell, rows in the grid's order. Ray must be
    initialised (`ray.init`)."""
    import ray
    import ray.cloudpickle

    # Ship this module's functions with the tasks, so that a worker does not need to
    # import it (the file may live in a folder the workers do not have on their path). Run
    # as a script, the module is __main__, which is pickled by value anyway.
    module = sys.modules.get(__name__)
    if module is not None and __name__ != "__main__":
        ray.cloudpickle.register_pickle_by_value(module)  # type: ignore[no-untyped-call]
    task = ray.remote(solve_cell)
    game_ref = ray.put(game)  # pickled once, shared by every task
    return ray.get([task.remote(game_ref, c) for c in grid])


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--game", default="table1", help="a game file, or a built-in game (default: table1)")
    ap.add_argument("--betas", default="1,2.5,5,rational", help="β values, comma-separated (rational for ∞)")
    ap.add_argument("--priors", default=None, help="priors 'p1,p2,...;q1,q2,...' (default: see the docs)")
    ap.add_argument("--address", default=None, help="a Ray cluster's address (HEAD_IP:6379, or auto)")
    ap.add_argument("--num-cpus", type=int, default=None, help="workers of the local cluster (no --address)")
    ap.add_argument("--check", action="store_true", help="also run the sweep serially and compare every row")
    args = ap.parse_args(argv)

    import ray

    game = cirl.Game.load(args.game) if args.game.endswith(".json") else cirl.Game.builtin(args.game)
    k = len(game.objectives)
    priors = parse_priors(args.priors, k) if args.priors else default_priors(k)
    betas = [math.inf if b.strip() == "rational" else float(b) for b in args.betas.split(",")]
    grid = cells(betas, priors)
    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False)
    t0 = time.perf_counter()
    rows = sweep_ray(game, grid)
    t_ray = time.perf_counter() - t0
    print(f"{len(rows)} cells on Ray ({ray.cluster_resources().get('CPU', 0):.0f} CPUs) in {t_ray:.2f} s")
    print(f"{'beta':>6} {'prior':<24} {'human':<10} {'expected':>9}")
    for r in rows:
        prior = ",".join(f"{p:g}" for p in r["prior"])
        print(f"{r['beta']:>6g} {prior:<24} {r['human']:<10} {r['expected']:>9.4f}")
    ray.shutdown()
    if args.check:
        serial = sweep_serial(game, grid)
        if serial != rows:
            print("the Ray sweep differs from the serial sweep", file=sys.stderr)
            return 1
        print("identical to the serial sweep, bit for bit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
