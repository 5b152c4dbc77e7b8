"""cirl.fit_beta: the literal human's β from logged play (the crate's human::fit_beta)."""

import math

import numpy as np
import pytest

import cirl


def episodes(beta: float, n: int, seed: int):
    """Closed-loop episodes of the literal robot against the literal human of `beta` on
    Table 1, θ drawn from the (uniform) prior."""
    game = cirl.Game.builtin("table1")
    sol = cirl.solve(game, cirl.Human.literal(5.0))
    rng = np.random.default_rng(seed)
    thetas = rng.integers(0, len(game.objectives), n)
    return game, [sol.closed_loop(game.objectives[k], human="literal", beta=beta, seed=seed * 1000 + i) for i, k in enumerate(thetas)]


def test_the_fit_is_the_maximum_of_its_profile_and_its_interval_holds_it():
    game, eps = episodes(1.0, 200, 0)
    fit = cirl.fit_beta(game, eps)
    assert fit.steps == sum(len(e.steps) for e in eps) and fit.episodes == 200
    assert 0 < fit.beta < math.inf and fit.lower <= fit.beta <= fit.upper
    assert fit.profile.shape[1] == 2 and fit.log_likelihood >= fit.profile[:, 1].max() - 1e-9
    # ℓ at either end of the interval is 3.8415/2 below the maximum (the LR rule).
    at = dict(zip(fit.profile[:, 0].tolist(), fit.profile[:, 1].tolist()))
    for end in (fit.lower, fit.upper):
        assert fit.log_likelihood - at[end] == pytest.approx(3.841458820694124 / 2, abs=1e-3)
    # The same data as (objective, steps) tuples is the same fit, to the bit.
    tuples = [(e.objective, [(s.turn, s.state, s.robot_action, s.human_action) for s in e.steps]) for e in eps]
    again = cirl.fit_beta(game, tuples)
    assert (again.beta, again.lower, again.upper) == (fit.beta, fit.lower, fit.upper)
    # Forgetting θ marginalizes it: a likelihood no larger than with θ known.
    blind = cirl.fit_beta(game, [(None, steps) for _, steps in tuples])
    assert blind.log_likelihood <= fit.log_likelihood + 1e-9


def test_bad_logs_raise_typed_errors():
    game, eps = episodes(5.0, 3, 1)
    with pytest.raises(cirl.GameError):
        cirl.fit_beta(game, [])
    step = eps[0].steps[0]
    with pytest.raises(cirl.InvalidInputError):
        cirl.fit_beta(game, [(None, [(0, "no such state", step.robot_action, step.human_action)])])
    with pytest.raises(cirl.InvalidInputError):
        cirl.fit_beta(game, [(None, [(0, step.state, "no such action", step.human_action)])])
    with pytest.raises(cirl.InvalidInputError):
        cirl.fit_beta(game, [("no such recipe", [(0, step.state, step.robot_action, step.human_action)])])
    with pytest.raises(cirl.InvalidInputError):
        cirl.fit_beta(game, [(None, [(game.horizon, step.state, step.robot_action, step.human_action)])])
    for turn in (-1, 2**70, np.int64(-1)):
        with pytest.raises(cirl.InvalidInputError, match="turn"):
            cirl.fit_beta(game, [(None, [(turn, step.state, step.robot_action, step.human_action)])])
