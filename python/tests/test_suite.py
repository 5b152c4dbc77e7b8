"""The suite's built-in games from Python: the off-switch game (Hadfield-Menell et al. 2017)."""

import math

import pytest

import cirl


def test_the_off_switch_game_takes_its_utilities_and_prior():
    game = cirl.Game.builtin("off-switch", utilities=[-2.0, 1.0], prior=[0.25, 0.75])
    assert game.objectives == ["U=-2", "U=1"]
    # A rational human makes waiting optimal, worth E[max(U, 0)] (the paper's Theorem 1).
    sol = cirl.solve(game, cirl.Human.literal(math.inf))
    assert sol.robot_action == "wait" and sol.expected == pytest.approx(0.75, abs=1e-12)
    # A noisy human: Q(wait) = E[U·σ(βU)] against Q(act) = E[U] = 0.25 and Q(off) = 0.
    beta = 0.1
    d = cirl.solve(game, cirl.Human.literal(beta)).decide()
    wait = 0.25 * -2.0 / (1 + math.exp(2.0 * beta)) + 0.75 / (1 + math.exp(-beta))
    assert float(d.robot_values[0]) == pytest.approx(wait, abs=1e-12)
    assert d.robot_action == "act" and wait < 0.25
    with pytest.raises(cirl.InvalidInputError):
        cirl.Game.builtin("off-switch", utilities=[1.0, 1.0])
    with pytest.raises(cirl.InvalidInputError):
        cirl.Game.builtin("off-switch", prior=[0.5, 0.5])
