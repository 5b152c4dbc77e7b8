"""cirl.equilibria: the root's equilibria of the pedagogic human, as the crate lists them."""

import numpy as np
import pytest

import cirl


def test_buttons_has_a_babbling_and_two_separating_equilibria():
    # The paper's §4 button game at β = 5 (the crate's ExactSolver::root_equilibria
    # doctest lists the same kinds in the same order).
    game = cirl.Game.builtin("buttons")
    (wait,) = cirl.equilibria(game, cirl.Human.pedagogic(5.0))
    assert wait.robot_action == "wait"
    assert [e.signalling for e in wait.equilibria] == ["pooling", "separating", "separating"]
    pooling, a, b = wait.equilibria
    assert pooling.information == pytest.approx(0.0, abs=1e-9) and "literal" in pooling.starts
    # The two conventions mirror each other: the same value and information.
    assert a.expected == pytest.approx(b.expected, abs=1e-12) and a.information > 0.9
    assert a.expected > pooling.expected
    for e in wait.equilibria:
        assert e.policy.shape == (2, 2)
        np.testing.assert_allclose(e.policy.sum(axis=0), 1.0, atol=1e-12)
        assert 0.0 <= e.information <= e.entropy + 1e-12
        assert e.expected == pytest.approx(float(np.dot([0.5, 0.5], e.values)), abs=1e-12)
    assert wait.runs == sum(len(e.starts) for e in wait.equilibria) + len(wait.nonconverged)


def test_table1s_payoff_dominant_equilibrium_is_the_enumerated_solve():
    # The robot's decision under the enumerated selection takes, for each of its actions,
    # the payoff-dominant equilibrium: its value is the best over the root's listing, the
    # paper's CIRL cell (0.9727) at β = 5.
    game = cirl.Game.builtin("table1")
    root = cirl.equilibria(game, cirl.Human.pedagogic(5.0))
    assert [r.robot_action for r in root] == list(game.robot_actions(game.states[0]))
    best = max(e.expected for r in root for e in r.equilibria)
    sol = cirl.solve(game, cirl.Human.pedagogic(5.0, selection="enumerated"))
    assert best == pytest.approx(sol.expected, abs=1e-12)
    assert round(best, 4) == 0.9727
    # The same settings list the same starts.
    again = cirl.equilibria(game, cirl.Human.pedagogic(5.0))
    assert [[e.starts for e in r.equilibria] for r in again] == [[e.starts for e in r.equilibria] for r in root]


def test_bad_settings_raise_typed_errors():
    game = cirl.Game.builtin("table1")
    with pytest.raises(cirl.UnsupportedError, match="literal"):
        cirl.equilibria(game, cirl.Human.literal(5.0))
    with pytest.raises(cirl.ParameterError, match="random_starts"):
        cirl.equilibria(game, cirl.Human.pedagogic(5.0), random_starts=10**8)
    with pytest.raises(cirl.ParameterError, match="tolerance"):
        cirl.equilibria(game, cirl.Human.pedagogic(5.0), tolerance=0.0)
    with pytest.raises(cirl.ParameterError, match="max_conventions"):
        cirl.equilibria(game, cirl.Human.pedagogic(5.0), max_conventions=10**9)
