"""cirl.pettingzoo: PettingZoo's API test, the turn order and what each agent sees, and
typed errors."""

import numpy as np
import pytest

import cirl

pytest.importorskip("pettingzoo", reason="pettingzoo is not installed (pip install 'cirl[rl]')")
import cirl.pettingzoo  # noqa: E402


@pytest.mark.parametrize("name", ["table1", "chefworld"])
def test_pettingzoo_checks_the_environment(name):
    from pettingzoo.test import api_test

    api_test(cirl.pettingzoo.env(cirl.Game.builtin(name)), num_cycles=200)


def test_the_robot_acts_then_the_human_seeing_its_action_and_the_objective():
    game = cirl.Game.builtin("table1")
    env = cirl.pettingzoo.env(game, seed=4)
    thetas = set()
    for episode in range(40):
        env.reset(seed=episode)
        total, turns = 0.0, 0
        while env.agents:
            agent = env.agent_selection
            obs, reward, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            mask = obs["action_mask"]
            a = int(np.flatnonzero(mask)[-1])
            if agent == "human":
                state, turn, theta, robot = obs["observation"]
                assert robot == robot_action and turn == turns
                thetas.add(int(theta))
                turns += 1
            else:
                robot_action = a
            env.step(a)
            if agent == "human":
                total += env.rewards["robot"]
                assert env.rewards["robot"] == env.rewards["human"]
        assert turns == game.horizon
    # θ is drawn from the (uniform) prior: over 40 episodes every objective shows up.
    assert thetas == set(range(len(game.objectives)))


def test_bad_actions_raise_typed_errors():
    env = cirl.pettingzoo.env(cirl.Game.builtin("chefworld"))
    env.reset(seed=0)
    obs, *_ = env.last()
    with pytest.raises(cirl.InvalidInputError):
        env.step(len(obs["action_mask"]))
    env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    obs, *_ = env.last()
    with pytest.raises(cirl.InvalidInputError):
        env.step(len(obs["action_mask"]) + 3)


def test_the_seed_at_construction_or_first_reset_gives_the_same_objectives():
    game = cirl.Game.builtin("table1")

    def thetas(env, seed=None):
        out = []
        env.reset(seed=seed)
        for _ in range(8):
            env.step(int(np.flatnonzero(env.observe("robot")["action_mask"])[0]))
            out.append(int(env.observe("human")["observation"][2]))
            env.reset()
        return out

    assert thetas(cirl.pettingzoo.env(game, seed=3)) == thetas(cirl.pettingzoo.env(game), seed=3)
    # Unseeded: fresh entropy (eight draws of four objectives agree by chance 1 in 65,536).
    assert thetas(cirl.pettingzoo.env(game)) != thetas(cirl.pettingzoo.env(game))


def test_a_cap_on_turns_truncates_a_game_without_a_horizon():
    import json

    d = json.loads(cirl.Game.builtin("table1").to_json())
    d.pop("horizon", None)
    d["discount"] = 0.9
    endless = cirl.Game.from_dict(d)
    env = cirl.pettingzoo.env(endless, seed=0, max_turns=3)
    env.reset()
    turns, ends = 0, set()
    while env.agents:
        obs, _, term, trunc, _ = env.last()
        if term or trunc:
            ends.add((term, trunc))
            env.step(None)
            continue
        if env.agent_selection == "human":
            turns += 1
        env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    # Cut at 3 turns, unless a terminal state came first.
    assert ends == {(False, True)} and turns == 3 or ends == {(True, False)} and turns < 3, (ends, turns)
    with pytest.raises(cirl.GameError):
        cirl.pettingzoo.env(endless)


def test_bad_seeds_raise_parameter_errors():
    game = cirl.Game.builtin("table1")
    with pytest.raises(cirl.ParameterError, match="seed"):
        cirl.pettingzoo.env(game, seed=-5)
    env = cirl.pettingzoo.env(game, seed=1)
    with pytest.raises(cirl.ParameterError, match="seed"):
        env.reset(seed=2**64)
