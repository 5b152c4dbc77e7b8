"""Bad input raises the crate's typed errors as `cirl.errors` exceptions (ValueError
subclasses), with the crate's messages, kinds and fields."""

import json
import math
import pathlib

import numpy as np
import pytest

import cirl
from cirl import errors


def tiny(**over):
    d = {"format": "cirl-game/1", "objectives": ["a", "b"], "prior": [0.5, 0.5], "discount": 1.0, "horizon": 1,
         "states": [{"name": "s", "human_actions": ["x"], "robot_actions": ["a", "b"],
                     "next": "end", "rewards": [{"robot": "a", "objective": "a", "reward": 1.0},
                                                 {"robot": "b", "objective": "b", "reward": 1.0}]},
                    {"name": "end", "terminal": True}]}
    d.update(over)
    return d


def test_a_valid_tiny_game_solves():
    assert cirl.solve(cirl.Game.from_dict(tiny()), cirl.Human.literal(1.0)).expected == 0.5


def test_game_file_errors_name_the_line_and_path(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(tiny(prior=[0.5, 0.6]), indent=1))
    with pytest.raises(errors.GameFileError) as e:
        cirl.Game.load(str(p))
    assert isinstance(e.value, ValueError) and isinstance(e.value, cirl.CirlError)
    assert e.value.path == "$.prior" and e.value.line > 1 and e.value.file == str(p)
    assert "sum to 1.1" in str(e.value)
    with pytest.raises(errors.GameFileError):
        cirl.Game.load(str(tmp_path / "missing.json"))
    with pytest.raises(errors.GameFileError):
        cirl.Game.from_json("{not json")


@pytest.mark.parametrize("over,needle", [
    ({"objectives": []}, "objectives"),
    ({"prior": [0.5, float("nan")]}, "prior"),
    ({"prior": [-0.5, 1.5]}, "prior"),
    ({"discount": 1.5}, "discount"),
    ({"horizon": None}, "horizon"),
])
def test_bad_games_raise_game_errors(over, needle):
    with pytest.raises(errors.GameError) as e:
        cirl.Game.from_dict(tiny(**over))
    assert needle in str(e.value).lower()


def test_arrays_that_are_not_a_game():
    t = np.zeros((2, 1, 1, 2))
    t[0, 0, 0, 1] = 1.0
    t[1, 0, 0, 1] = 1.0
    r = np.zeros((2, 1, 1, 2))
    one = {"human_actions": 1, "robot_actions": 1}
    ok = cirl.Game.from_arrays(t, r, [0.5, 0.5], horizon=1, **one)
    assert ok.num_states == 2
    with pytest.raises(errors.ParameterError):
        cirl.Game.from_arrays(t[0], r, [0.5, 0.5], horizon=1, **one)  # wrong rank
    with pytest.raises(errors.ParameterError):
        cirl.Game.from_arrays(t, r, [0.5, 0.3, 0.2], horizon=1, **one)  # Θ disagrees
    bad = t.copy()
    bad[0, 0, 0, 1] = 0.7
    with pytest.raises(errors.GameError) as e:
        cirl.Game.from_arrays(bad, r, [0.5, 0.5], horizon=1, **one)
    assert e.value.kind == "NotADistribution" and abs(e.value.details["sum"] - 0.7) < 1e-12
    neg = t.copy()
    neg[0, 0, 0, 0], neg[0, 0, 0, 1] = -0.5, 1.5
    with pytest.raises(errors.GameError):
        cirl.Game.from_arrays(neg, r, [0.5, 0.5], horizon=1, **one)
    nan_r = r.copy()
    nan_r[0, 0, 0, 0] = math.nan
    with pytest.raises(errors.GameError):
        cirl.Game.from_arrays(t, nan_r, [0.5, 0.5], horizon=1, **one)
    with pytest.raises(errors.GameError):
        cirl.Game.from_arrays(t, r, [0.5, 0.4], horizon=1, **one)  # prior not a distribution
    with pytest.raises(errors.ParameterError) as e:
        cirl.Game.from_arrays(t, r, [0.5, 0.5], discount=-0.1, horizon=1, **one)
    assert e.value.details["name"] == "discount"
    with pytest.raises(errors.ParameterError):
        cirl.Game.from_arrays([[1, 2], [3]], r, [0.5, 0.5], **one)  # ragged


def test_arrays_in_another_order_name_their_axes():
    # Three human actions, two robot actions: 0.2 took (S, A_R, A_H, ...) and read these
    # arrays the other way round without a word.
    S, H, R = 2, 3, 2
    t = np.zeros((S, H, R, S))
    t[:, :, :, 1] = 1.0
    r = np.arange(S * H * R * 2, dtype=float).reshape((S, H, R, 2))
    sets = {"human_actions": ["x", "y", "z"], "robot_actions": 2}
    game = cirl.Game.from_arrays(t, r, [0.5, 0.5], horizon=1, **sets)
    assert game.human_actions("0") == ["x", "y", "z"] and game.robot_actions("0") == ["r0", "r1"]
    swapped_t, swapped_r = np.swapaxes(t, 1, 2), np.swapaxes(r, 1, 2)
    with pytest.raises(errors.ParameterError) as e:
        cirl.Game.from_arrays(swapped_t, r, [0.5, 0.5], horizon=1, **sets)
    assert str(e.value) == (
        "from_arrays: transition axis 1 (human actions) has length 2, expected 3; the layout is "
        "transition[s, a_H, a_R, s'] (shape [2, 2, 3, 2]), and 2 is the number of robot actions: "
        "are the action axes swapped?"
    )
    with pytest.raises(errors.ParameterError) as e:
        cirl.Game.from_arrays(t, swapped_r, [0.5, 0.5], horizon=1, **sets)
    assert "reward axis 1 (human actions) has length 2, expected 3" in str(e.value)
    assert "reward[s, a_H, a_R, θ]" in str(e.value)
    with pytest.raises(errors.ParameterError) as e:
        cirl.Game.from_arrays(t, r[:, :, :1], [0.5, 0.5], horizon=1, **sets)
    assert str(e.value).startswith("from_arrays: reward axis 2 (robot actions) has length 1, expected 2;")
    assert "swapped" not in str(e.value)
    with pytest.raises(errors.ParameterError) as e:
        cirl.Game.from_arrays(t, r, [0.5, 0.5, 0.0], horizon=1, **sets)
    assert "reward axis 3 (objectives) has length 2, expected 3" in str(e.value)
    with pytest.raises(errors.ParameterError) as e:
        cirl.Game.from_arrays(t[0], r, [0.5, 0.5], horizon=1, **sets)
    assert "transition has 3 axes (shape [3, 2, 2]), expected 4" in str(e.value)
    # The action sets are required: without them the shape could not be checked.
    with pytest.raises(TypeError, match="human_actions"):
        cirl.Game.from_arrays(t, r, [0.5, 0.5], horizon=1, robot_actions=2)


def test_bad_parameters():
    game = cirl.Game.builtin("table1")
    for beta in [0.0, -1.0, math.nan, "fast"]:
        with pytest.raises(errors.ParameterError):
            cirl.Human.pedagogic(beta)
    with pytest.raises(errors.ParameterError):
        cirl.Human("stubborn", beta=1.0)
    with pytest.raises(errors.ParameterError):
        cirl.Human.pedagogic(1.0, selection="best")
    with pytest.raises(errors.ParameterError):
        cirl.Human.irl(1.0, gamma_h=1.5)
    with pytest.raises(errors.ParameterError):
        cirl.solve(game, cirl.Human.pedagogic(1.0), "magic")
    with pytest.raises(errors.ParameterError):
        cirl.solve(game, cirl.Human.pedagogic(1.0), "grid", resolution=0)
    with pytest.raises(errors.ParameterError):
        cirl.Game.builtin("pizza")
    with pytest.raises(errors.ParameterError):
        cirl.Game.builtin("chefworld:seed", flavour="salty")
    with pytest.raises(errors.GameError):
        game.with_prior([1.0, 0.0])


def test_unsupported_and_budget():
    game = cirl.Game.builtin("table1")
    with pytest.raises(errors.UnsupportedError):
        cirl.solve(game, cirl.Human.irl(5.0), "pomcp")
    with pytest.raises(errors.BudgetExceededError) as e:
        cirl.solve(game, cirl.Human.pedagogic(5.0), "grid", resolution=10**6)
    assert e.value.details["needed"] > e.value.details["limit"]
    with pytest.raises(errors.UnsupportedError):
        cirl.solve(game, cirl.Human.pedagogic(5.0), "pomcp", simulations=100).decide()
    sol = cirl.solve(game, cirl.Human.pedagogic(5.0))
    with pytest.raises(errors.BudgetExceededError) as e:
        sol.simulate(episodes=10**9)  # 8e9 bytes of returns, past the 4 GiB budget
    assert "returns" in e.value.details["what"]
    with pytest.raises(errors.BudgetExceededError) as e:
        sol.simulate(episodes=6 * 10**7)  # 1.2e8 turns: within memory, past the 1e8-step work budget
    assert "turns" in e.value.details["what"]



def test_a_huge_broadcast_view_is_refused_before_it_is_read():
    # 0.2 copied np.broadcast_to views in full before any size check: 10^10 entries (80 GB)
    # that the view holds in 8 bytes. The size is checked from the shape first, in a child
    # process whose peak resident set is measured.
    import subprocess
    import sys

    code = """
import resource, numpy as np, cirl
from cirl import errors
n = 100_000
t = np.broadcast_to(np.float64(1.0 / n), (n, 1, 1, n))
r = np.broadcast_to(np.float64(0.0), (n, 1, 1, 2))
try:
    cirl.Game.from_arrays(t, r, [0.5, 0.5], horizon=1, human_actions=1, robot_actions=1)
    print("accepted")
except errors.BudgetExceededError as e:
    print("refused", e.details["what"])
print("peak", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "refused bytes of from_arrays' dense arrays", out.stdout
    peak_kib = int(lines[1].split()[1])
    assert peak_kib < 512 * 1024, f"peak RSS {peak_kib} KiB"


def test_unknown_labels():
    sol = cirl.solve(cirl.Game.builtin("table1"), cirl.Human.pedagogic(5.0))
    with pytest.raises(errors.InvalidInputError) as e:
        sol.most_likely_episode("pizza")
    assert e.value.kind == "Unknown"
    with pytest.raises(errors.InvalidInputError):
        sol.decide(state="9,9,9")
    with pytest.raises(errors.GameError):
        sol.decide(belief=[0.5, 0.5, 0.5, 0.5])  # not a distribution
    with pytest.raises(errors.InvalidInputError):
        sol.decide(turn=5)  # past the horizon
    with pytest.raises(errors.ParameterError):
        sol.decide(belief=np.full((2, 2), 0.25))  # not a vector
    with pytest.raises(errors.GameError):
        sol.decide(belief=[0.5, 0.5])  # the wrong length


def test_exceptions_from_callables_propagate():
    class Boom(Exception):
        pass

    def reward(s, h, r, theta):
        raise Boom("no reward here")

    with pytest.raises(Boom):
        cirl.Game.from_callables(0, ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                                 lambda s, h, r: [(s + 1, 1.0)], reward, horizon=2)
    with pytest.raises(TypeError):  # unhashable states
        cirl.Game.from_callables([0], ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                                 lambda s, h, r: [([0], 1.0)], lambda *a: 0.0, horizon=1)
    with pytest.raises(errors.BudgetExceededError):  # an infinite state space
        cirl.Game.from_callables(0, ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                                 lambda s, h, r: [(s + 1, 1.0)], lambda *a: 0.0, horizon=2)
    with pytest.raises(errors.GameError):  # no actions
        cirl.Game.from_callables(0, ["a"], [1.0], lambda s: [], lambda s: ["y"],
                                 lambda s, h, r: [(0, 1.0)], lambda *a: 0.0, horizon=1)


def test_a_raising_hash_or_eq_stops_the_build_at_once():
    # Each transition makes a new state. With the exception ignored every state looked
    # new, and the compile went on to the state limit; it must stop at the first raise.
    class BadHash:
        def __init__(self, n):
            self.n = n

        def __hash__(self):
            raise ValueError("no hash for state %d" % self.n)

    class BadEq(BadHash):
        def __hash__(self):
            return 0

        def __eq__(self, other):
            raise KeyError("no eq for state %d" % self.n)

    for cls, exc, where in [(BadHash, ValueError, "__hash__"), (BadEq, KeyError, "__eq__")]:
        with pytest.raises(exc) as info:
            cirl.Game.from_callables(cls(0), ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                                     lambda s, h, r: [(cls(s.n + 1), 1.0)], lambda *a: 0.0,
                                     horizon=10**6)
        assert where in str(info.getrepr()), info.getrepr()  # her traceback is kept
    with pytest.raises(TypeError):  # unhashable states, each one new
        cirl.Game.from_callables([0], ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                                 lambda s, h, r: [([s[0] + 1], 1.0)], lambda *a: 0.0, horizon=10**6)


def test_errors_pickle():
    import pickle

    try:
        cirl.Human.pedagogic(-1.0)
    except errors.ParameterError as e:
        back = pickle.loads(pickle.dumps(e))
        assert type(back) is errors.ParameterError and back.kind == e.kind and back.details == e.details
        assert str(back) == str(e)


RUST_TERMS = ["PlanSolver", "Limits::", "`Rational`", "Boltzmann {", "TeamOptimal", "usize", "$.?", "with_", "::"]


def test_messages_name_pythons_arguments_not_rust_types(tmp_path):
    game = cirl.Game.builtin("table1")
    text = (pathlib.Path(__file__).resolve().parents[2] / "games" / "table1.json").read_text()
    as_text = tmp_path / "horizon.json"
    as_text.write_text(text.replace('"horizon": 2', '"horizon": "3"'))
    trailing = tmp_path / "trailing.json"
    trailing.write_text('{"format": "cirl-game/1", "objectives": ["a"],}')
    cases = [
        (lambda: cirl.solve(game, cirl.Human.pedagogic(5.0), "coordinator"), errors.UnsupportedError,
         'use solver="plans"'),
        (lambda: cirl.solve(game, cirl.Human.literal(5.0), "coordinator"), errors.UnsupportedError,
         'use solver="plans"'),
        (lambda: cirl.solve(game, cirl.Human.irl(5.0), "pomcp"), errors.UnsupportedError, "Human.irl"),
        (lambda: cirl.Human.pedagogic(0.0), errors.ParameterError, 'math.inf / "rational"'),
        (lambda: cirl.Human.irl(5.0, gamma_h=2.0), errors.ParameterError, "gamma_h = 2"),
        (lambda: cirl.solve(game, cirl.Human.pedagogic(5.0), "pomcp", simulations=0), errors.ParameterError,
         "simulations = 0"),
        (lambda: cirl.solve(game, cirl.Human.pedagogic(5.0), "grid", resolution=10**7),
         errors.BudgetExceededError, "memory budget of docs/limits.md"),
        (lambda: cirl.Game.load(str(as_text)), errors.GameFileError, "expected a non-negative integer"),
        (lambda: cirl.Game.load(str(trailing)), errors.GameFileError, "at $: trailing comma"),
    ]
    for call, exc, says in cases:
        with pytest.raises(exc) as info:
            call()
        message = str(info.value)
        assert says in message, message
        for rust in RUST_TERMS:
            assert rust not in message, (rust, message)
