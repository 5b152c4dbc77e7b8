"""The Ray sweep example on a local cluster gives the serial sweep's rows exactly."""

import importlib.util
import pathlib

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'cirl[ray]')")

import cirl  # noqa: E402

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "ray_sweep.py"


def load_example():
    spec = importlib.util.spec_from_file_location("ray_sweep", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_ray_sweep_matches_the_serial_sweep():
    ex = load_example()
    game = cirl.Game.builtin("table1")
    grid = ex.cells()
    assert len(grid) == 36
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        distributed = ex.sweep_ray(game, grid)
    finally:
        ray.shutdown()
    serial = ex.sweep_serial(game, grid)
    assert distributed == serial
    # The uniform-prior pedagogic row is Table 1's CIRL row.
    cirl_row = [r["expected"] for r in serial if r["human"] == "pedagogic" and r["prior"] == [0.25] * 4]
    assert [round(v, 4) for v in cirl_row] == [0.2916, 0.7026, 0.9727, 1.0]
