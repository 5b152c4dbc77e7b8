"""The Ray sweep example on a local cluster gives the serial sweep's rows exactly."""

import importlib.util
import pathlib
import shutil
import sys

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'cirl[ray]')")

import cirl  # noqa: E402

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "ray_sweep.py"


def load_example(path=EXAMPLE, name="ray_sweep"):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod  # as `import` does
    spec.loader.exec_module(mod)
    return mod


def test_ray_sweep_matches_the_serial_sweep(tmp_path):
    ex = load_example()
    game = cirl.Game.builtin("table1")
    grid = ex.cells(ex.BETAS, ex.default_priors(4))
    assert len(grid) == 36
    # 0.2's example had Table 1's priors built in, so a game without 4 objectives failed,
    # and its workers had to import the example's module. A copy in another folder, under
    # another name, on a game of 2 objectives: the tasks carry their functions.
    elsewhere = tmp_path / "somewhere" / "my_sweep.py"
    elsewhere.parent.mkdir()
    shutil.copy(EXAMPLE, elsewhere)
    other = load_example(elsewhere, "my_sweep")
    buttons = cirl.Game.builtin("buttons")
    assert len(buttons.objectives) == 2
    small = other.cells([1.0, 5.0], other.parse_priors("0.5,0.5;0.9,0.1", 2), ["pedagogic", "literal"])
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        distributed = ex.sweep_ray(game, grid)
        small_rows = other.sweep_ray(buttons, small)
    finally:
        ray.shutdown()
    serial = ex.sweep_serial(game, grid)
    assert distributed == serial
    assert small_rows == other.sweep_serial(buttons, small) and len(small_rows) == 8
    # The uniform-prior pedagogic row is Table 1's CIRL row.
    cirl_row = [r["expected"] for r in serial if r["human"] == "pedagogic" and r["prior"] == [0.25] * 4]
    assert [round(v, 4) for v in cirl_row] == [0.2916, 0.7026, 0.9727, 1.0]
