"""cirl.gym: Gymnasium's checker, episodes against the exact values, determinism, next-step
autoreset, and typed errors."""

import math

import numpy as np
import pytest

import cirl

gymnasium = pytest.importorskip("gymnasium", reason="gymnasium is not installed (pip install 'cirl[rl]')")
import cirl.gym  # noqa: E402

BETA = 5.0


def table1():
    return cirl.Game.builtin("table1")


def test_gymnasium_checks_the_environment():
    from gymnasium.utils.env_checker import check_env

    for belief in (None, cirl.Human.literal(BETA)):
        env = cirl.gym.Env(table1(), cirl.Human.pedagogic(BETA), belief=belief)
        check_env(env, skip_render_check=True)
    check_env(cirl.gym.Env(cirl.Game.builtin("chefworld"), "uniform"), skip_render_check=True)


@pytest.mark.parametrize("name", ["table1", "chefworld"])
def test_the_pragmatic_robot_earns_the_exact_value(name):
    # The robot decides from the belief of its own model (the view under the pedagogic
    # human it assumes, which the human plays): the mean return of the episodes estimates
    # the solution's exact value (0.9727 on Table 1, the paper's CIRL cell at β = 5).
    game = cirl.Game.builtin(name)
    human = cirl.Human.pedagogic(BETA)
    sol = cirl.solve(game, human)
    env = cirl.gym.Env(game, human, belief=human, seed=3)
    index = {a: i for i, a in enumerate(env.robot_actions)}
    states = game.states
    returns = []
    for _ in range(2000):
        obs, _ = env.reset()
        ret, disc, done = 0.0, 1.0, False
        while not done:
            d = sol.decide(obs["turn"], states[obs["state"]], obs["belief"])
            obs, r, term, trunc, _ = env.step(index[d.robot_action])
            ret += disc * r
            disc *= env.discount
            done = term or trunc
        returns.append(ret)
    mean, se = np.mean(returns), np.std(returns) / math.sqrt(len(returns))
    assert abs(mean - sol.expected) <= 4 * max(se, 1e-4), (mean, sol.expected, se)


def test_the_same_seed_gives_the_same_episodes():
    def run():
        env = cirl.gym.VectorEnv(cirl.Game.builtin("chefworld"), cirl.Human.pedagogic(BETA), num_envs=16, seed=7)
        obs, info = env.reset()
        trace = []
        rng = np.random.default_rng(0)
        for _ in range(30):
            masks = info["action_mask"]
            actions = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
            obs, r, term, trunc, info = env.step(actions)
            trace.append((obs["state"].tolist(), obs["last_human"].tolist(), r.tolist(), term.tolist()))
        return trace

    assert run() == run()


def test_copies_reset_on_the_step_after_their_episode_ends():
    env = cirl.gym.VectorEnv(table1(), cirl.Human.literal(BETA), num_envs=3)
    obs, info = env.reset(seed=2)
    horizon = table1().horizon
    for k in range(1, 2 * (horizon + 1) + 1):
        obs, r, term, trunc, info = env.step(info["action_mask"].argmax(axis=1))
        if k % (horizon + 1) == 0:
            assert (obs["turn"] == 0).all() and (r == 0).all() and not term.any()
        else:
            assert (obs["turn"] == k % (horizon + 1)).all()
            assert term.all() == (k % (horizon + 1) == horizon)


def test_bad_steps_raise_typed_errors():
    env = cirl.gym.Env(table1(), cirl.Human.literal(BETA))
    obs, info = env.reset(seed=0)
    with pytest.raises(cirl.InvalidInputError):
        env.step(len(env.robot_actions))
    with pytest.raises(cirl.InvalidInputError):
        env.step(-1)
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(int(info["action_mask"].argmax()))
        done = term or trunc
    with pytest.raises(cirl.InvalidInputError, match="reset"):
        env.step(0)
    with pytest.raises(cirl.ParameterError):
        cirl.gym.VectorEnv(table1(), cirl.Human.literal(BETA), num_envs=0)
    with pytest.raises(cirl.BudgetExceededError):
        cirl.gym.VectorEnv(table1(), cirl.Human.literal(BETA), num_envs=2**60)
    with pytest.raises(cirl.ParameterError):
        cirl.gym.Env(table1(), "stubborn")
    with pytest.raises(cirl.ParameterError):
        cirl.gym.Env(table1(), cirl.Human.irl(BETA))
    vec = cirl.gym.VectorEnv(table1(), cirl.Human.literal(BETA), num_envs=2)
    vec.reset()
    with pytest.raises(cirl.GameError):
        vec.step(np.zeros(3, dtype=np.int64))
