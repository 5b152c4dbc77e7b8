"""`cirl.GenerativeGame`: POMCP on a game of Python functions that is read only as far as
the search needs it (the crate's `GenerativeGame` and `Pomcp::search_generative`; the
crate's tests compare it with the compiled search bit for bit)."""

from __future__ import annotations

import math

import pytest

import cirl
from cirl import errors

RECIPES = [(0, 2, 1), (1, 0, 2)]
ACTIONS = ["wait", 0, 1, 2]


def counts(cap=None, horizon=2, discount=1.0, calls=None):
    """Count ChefWorld on 3 ingredients, each agent adding one per turn; without a cap the
    counts have no bound."""

    def step(s, h, r):
        n = list(s)
        for a in (r, h):
            if a != "wait":
                n[a] = n[a] + 1 if cap is None else min(n[a] + 1, cap)
        return tuple(n)

    def transition(s, h, r):
        if calls is not None:
            calls.append((s, h, r))
        return {step(s, h, r): 1.0}

    return cirl.GenerativeGame(
        initial_state=(0, 0, 0),
        objectives=RECIPES,
        prior=[0.5, 0.5],
        human_actions=lambda s: ACTIONS,
        robot_actions=lambda s: ACTIONS,
        transition=transition,
        reward=lambda s, h, r, theta: float(step(s, h, r) == theta),
        discount=discount,
        horizon=horizon,
    )


def fields(s):
    return (s.robot_action, s.value, s.std_error, s.visits, s.means, s.simulations, s.tree_nodes)


def test_a_search_reads_only_what_it_needs_and_answers_in_the_users_objects():
    calls = []
    game = counts(calls=calls)
    assert (game.num_states, game.num_expanded, game.num_pairs_read) == (1, 0, 0)
    h = cirl.Human.pedagogic(5.0)
    s = game.search(h, simulations=3000, seed=3)
    assert isinstance(s, cirl.Search)
    assert s.state == (0, 0, 0) and s.turn == 0 and s.simulations == 3000
    assert s.robot_actions == ACTIONS and s.robot_action in ACTIONS
    assert sum(s.visits) == 3000 and s.value == s.means[ACTIONS.index(s.robot_action)]
    # Two turns: the search stands on the root and on states of turn 1, the counts with at
    # most two ingredients (C(2 + 3, 3) = 10); each pair's transition is called once.
    assert 1 <= game.num_expanded <= 10
    assert game.num_pairs_read == len(calls) == len(set(calls)) <= 10 * 16
    assert game.objectives == RECIPES and game.prior == [0.5, 0.5]
    # The same search again on the cache, and on a fresh game: the same numbers.
    again = game.search(h, simulations=3000, seed=3)
    fresh = counts().search(h, simulations=3000, seed=3)
    assert fields(again) == fields(s) == fields(fresh)
    assert len(calls) == game.num_pairs_read  # nothing read twice
    # From a state of turn 1, with another belief, and a rational human.
    s1 = game.search(cirl.Human.pedagogic(math.inf), simulations=500, state=(1, 0, 0), turn=1, belief=[0.9, 0.1])
    assert s1.state == (1, 0, 0) and s1.turn == 1 and sum(s1.visits) == 500
    assert "GenerativeGame(states=" in repr(game)


def test_games_that_cannot_be_compiled():
    h = cirl.Human.pedagogic(2.0)
    # No cap on the counts: a compile would stop at its state limit (test_errors.py).
    game = counts(cap=None, horizon=6)
    s = game.search(h, simulations=2000, seed=1)
    assert s.simulations == 2000 and game.num_expanded < 2000
    # No horizon either: discounted, searched to the depth where 0.5^d < 1e-3 (d = 10).
    endless = counts(cap=None, horizon=None, discount=0.5)
    s = endless.search(h, simulations=300, rollout="none")
    assert s.simulations == 300
    assert endless.search(h, simulations=300, max_depth=3).simulations == 300


def test_bad_input_raises_typed_errors():
    game = counts()
    h = cirl.Human.pedagogic(2.0)
    with pytest.raises(errors.UnsupportedError):
        game.search(cirl.Human.literal(2.0))  # the literal human needs the whole subtree
    with pytest.raises(errors.ParameterError):
        game.search(h, rollout="literal")
    with pytest.raises(errors.ParameterError):
        game.search(h, simulations=0)
    with pytest.raises(errors.ParameterError):
        game.search(h, max_depth=0)
    with pytest.raises(errors.InvalidInputError):
        game.search(h, turn=2)  # at the horizon
    with pytest.raises(errors.GameError):
        game.search(h, belief=[0.5, 0.6])
    with pytest.raises(errors.GameError):
        game.search(h, belief=[1.0])
    assert game.num_expanded == 0  # refused before anything was read
    with pytest.raises(errors.GameError):
        cirl.GenerativeGame((0,), RECIPES, [0.5, 0.4], lambda s: ACTIONS, lambda s: ACTIONS,
                            lambda s, h_, r: [(s, 1.0)], lambda *a: 0.0, horizon=2)
    with pytest.raises(errors.ParameterError):
        cirl.GenerativeGame((0,), RECIPES, [0.5, 0.5], lambda s: ACTIONS, lambda s: ACTIONS,
                            lambda s, h_, r: [(s, 1.0)], lambda *a: 0.0, discount=1.5, horizon=2)

    class Boom(Exception):
        pass

    def reward(s, h_, r, theta):
        if s == 2:
            raise Boom("no reward at 2")
        return 0.0

    # A callable's exception propagates from the search that first reads it.
    deep = cirl.GenerativeGame(0, ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                               lambda s, h_, r: [(s + 1, 1.0)], reward, horizon=5)
    with pytest.raises(Boom):
        deep.search(h, simulations=10)
    shallow = cirl.GenerativeGame(0, ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                                  lambda s, h_, r: [(s + 1, 1.0)], reward, horizon=2)
    assert shallow.search(h, simulations=10).simulations == 10  # never reaches state 2
    # A transition that is not a distribution, met at state 1.
    bad = cirl.GenerativeGame(0, ["a"], [1.0], lambda s: ["x"], lambda s: ["y"],
                              lambda s, h_, r: [(s + 1, 1.0 if s == 0 else 0.5)], lambda *a: 0.0, horizon=3)
    with pytest.raises(errors.GameError) as e:
        bad.search(h, simulations=10)
    assert e.value.kind == "NotADistribution"


def teacher(t, state, robot_action, objective, actions):
    """Mostly adds the first ingredient her recipe still lacks (else waits)."""
    wanted = next((i for i in range(3) if state[i] < objective[i]), "wait")
    return [0.85 if a == wanted else 0.05 for a in actions]


def test_a_closed_loop_reads_on_demand_and_is_deterministic():
    game = counts(horizon=3)
    h = cirl.Human.pedagogic(5.0)
    ep = game.closed_loop(h, teacher, (1, 0, 2), simulations=1500, seed=4)
    assert isinstance(ep, cirl.Episode) and ep.objective == (1, 0, 2)
    assert len(ep.steps) == 3 and ep.steps[0].state == (0, 0, 0)
    assert all(st.robot_action in ACTIONS and st.human_action in ACTIONS for st in ep.steps)
    assert ep.steps[1].state == ep.steps[0].next_state and ep.final_state == ep.steps[-1].next_state
    assert len(ep.belief_in_truth) == 4 and ep.belief_in_truth[0] == 0.5
    assert 0 < ep.probability <= 1
    # The same seed on a fresh game: the same episode.
    again = counts(horizon=3).closed_loop(h, teacher, (1, 0, 2), simulations=1500, seed=4)
    assert [(s.state, s.robot_action, s.human_action) for s in again.steps] == [
        (s.state, s.robot_action, s.human_action) for s in ep.steps
    ]
    assert again.discounted_return == ep.discounted_return and list(again.final_belief) == list(ep.final_belief)
    # Without a horizon, max_turns ends it.
    endless = counts(cap=None, horizon=None, discount=0.9)
    assert len(endless.closed_loop(h, teacher, (0, 2, 1), simulations=200, max_turns=4).steps) == 4
    with pytest.raises(errors.InvalidInputError):
        endless.closed_loop(h, teacher, (0, 2, 1), simulations=200)  # no horizon, no max_turns


def test_closed_loop_errors():
    game = counts(horizon=2)
    h = cirl.Human.pedagogic(2.0)
    with pytest.raises(errors.InvalidInputError):
        game.closed_loop(h, teacher, (9, 9, 9))
    with pytest.raises(errors.GameError):
        game.closed_loop(h, lambda *a: [0.5, 0.5], (1, 0, 2), simulations=50)  # 2 of 4 actions
    with pytest.raises(errors.GameError):
        game.closed_loop(h, lambda *a: [0.5] * 4, (1, 0, 2), simulations=50)  # sums to 2

    class Boom(Exception):
        pass

    def policy(*args):
        raise Boom("no answer")

    with pytest.raises(Boom):
        game.closed_loop(h, policy, (1, 0, 2), simulations=50)
    with pytest.raises(errors.UnsupportedError):
        game.closed_loop(cirl.Human.literal(2.0), teacher, (1, 0, 2))


def test_the_default_search_budget_is_the_tools():
    s = counts(cap=2).search(cirl.Human.pedagogic(5.0), seed=1)
    assert s.simulations == 100_000
