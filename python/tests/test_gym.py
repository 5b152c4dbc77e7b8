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


def trace(env, steps=30, seed=None):
    """The states, human actions and rewards of `steps` steps with random allowed actions."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = []
    for _ in range(steps):
        masks = np.atleast_2d(info["action_mask"])
        actions = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
        single = masks.shape[0] == 1 and not isinstance(env, cirl.gym.VectorEnv)
        step = env.step(int(actions[0]) if single else actions)
        obs, r, term, trunc, info = step
        if single and (term or trunc):
            obs, info = env.reset()
        out.append((np.ravel(obs["state"]).tolist(), np.ravel(obs["last_human"]).tolist(), np.ravel(r).tolist()))
    return out


def test_seeds_give_the_same_episodes_and_no_seed_fresh_ones():
    game = cirl.Game.builtin("chefworld")
    human = cirl.Human.pedagogic(BETA)
    vec = lambda **kw: cirl.gym.VectorEnv(game, human, num_envs=16, **kw)  # noqa: E731
    # A seed at construction or at the first reset: the same episodes.
    assert trace(vec(seed=7)) == trace(vec(seed=7)) == trace(vec(), seed=7)
    assert trace(cirl.gym.Env(game, human, seed=3)) == trace(cirl.gym.Env(game, human), seed=3)
    # No seed: fresh entropy, so two environments differ.
    assert trace(vec()) != trace(vec())
    # Copy i is not seed + i: seed 1's copies' objectives are not seed 0's shifted by one
    # (under seed + i they were, reset after reset).
    def objectives(seed):
        env = vec(seed=seed)
        out = []
        for _ in range(6):
            env.reset()
            out.append(env._core.env.objectives())
        return out

    a, b = objectives(0), objectives(1)
    assert [x[1:] for x in a] != [x[:-1] for x in b]
    # One seed per copy: copy i starts as a single environment reset with seeds[i].
    seeds = list(range(100, 116))
    assert trace(vec(), seed=seeds) == trace(vec(seed=5), seed=seeds)
    many = vec()
    many.reset(seed=seeds[:16])
    for i in (0, 5):
        one = cirl.gym.Env(game, human)
        one.reset(seed=seeds[i])
        assert one._core.env.objectives()[0] == many._core.env.objectives()[i]
    with pytest.raises(cirl.ParameterError):
        vec().reset(seed=[1, 2])


def test_the_single_environment_plays_the_episodes_of_one_vector_copy():
    # Env steps one copy by its own call; VectorEnv(num_envs=1) through its arrays. With
    # the same seed and actions they give the same episodes, beliefs and masks, bit for
    # bit (the vector copy resets on the step after an episode ends, Env on reset()).
    game = cirl.Game.builtin("chefworld")
    human = cirl.Human.pedagogic(BETA)
    one = cirl.gym.Env(game, human, seed=11, belief=human)
    vec = cirl.gym.VectorEnv(game, human, num_envs=1, seed=11, belief=human)
    obs, info = one.reset()
    vobs, vinfo = vec.reset()
    rng = np.random.default_rng(0)
    episodes = 0
    for _ in range(400):
        for key in ("state", "turn", "last_human", "belief"):
            assert np.array_equal(np.asarray(obs[key]), vobs[key][0]), key
        assert np.array_equal(info["action_mask"], vinfo["action_mask"][0])
        assert np.array_equal(one.action_masks(), info["action_mask"])
        a = int(rng.choice(np.flatnonzero(info["action_mask"])))
        obs, r, term, trunc, info = one.step(a)
        vobs, vr, vterm, vtrunc, vinfo = vec.step(np.array([a]))
        assert (r, term, trunc) == (vr[0], vterm[0], vtrunc[0])
        if term or trunc:
            episodes += 1
            obs, info = one.reset()
            vobs, _, _, _, vinfo = vec.step(np.array([0]))
    assert episodes > 50
    # The mask handed out is the caller's: writing into it changes nothing of the env's.
    info["action_mask"][:] = False
    assert one.action_masks().any()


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
    for huge in (2**63, 2**64, -(2**70), np.uint64(2**63)):
        with pytest.raises(cirl.InvalidInputError):
            env.step(huge)

    # A Python human's own exception reaches the caller as it is, even an OverflowError.
    def overflowing(turn, state, robot, objective, actions):
        raise OverflowError("math range error")

    human_env = cirl.gym.Env(table1(), overflowing, seed=0)
    _, first = human_env.reset()
    with pytest.raises(OverflowError, match="math range"):
        human_env.step(int(first["action_mask"].argmax()))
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


def tree_table(game, sol):
    """The table (turn, state, last human) of the solution's robot actions along its
    reachable nodes, the first allowed action elsewhere."""
    import json

    d = json.loads(sol.to_json())
    core = cirl._cirl.VecEnv(game, "uniform", 1)
    robot, human = core.robot_actions(), core.human_actions()
    states = game.states
    table = np.full((game.horizon, len(states), len(human) + 1), -1, dtype=np.int64)
    stack = [(d["root"], 0)]
    while stack:
        i, last = stack.pop()
        n = d["nodes"][i]
        label = states[n["state"]]
        table[n["turn"], n["state"], last] = robot.index(game.robot_actions(label)[n["robot_action"]])
        for c in n["children"]:
            if c["node"] is not None:
                stack.append((c["node"], human.index(game.human_actions(label)[c["human_action"]]) + 1))
    for s, label in enumerate(states):
        acts = game.robot_actions(label)
        table[:, s, :] = np.where(table[:, s, :] < 0, robot.index(acts[0]) if acts else 0, table[:, s, :])
    return table


@pytest.mark.parametrize("name", ["table1", "chefworld"])
def test_a_policy_that_copies_the_tree_is_certified_optimal(name):
    # Its exact value is the solver's (0.9727 on Table 1, the paper's CIRL cell at β = 5).
    game = cirl.Game.builtin(name)
    human = cirl.Human.pedagogic(BETA)
    sol = cirl.solve(game, human)
    v = cirl.evaluate_policy(game, tree_table(game, sol), human)
    assert abs(v.value - sol.expected) < 1e-12 and abs(v.optimum - sol.expected) < 1e-12
    assert abs(v.gap) < 1e-12
    assert abs(float(np.dot(game.prior, v.values)) - v.value) < 1e-12
    # The first allowed action everywhere, as a callable: worse, by a certified gap.
    first = cirl.evaluate_policy(game, lambda obs, mask: int(np.flatnonzero(mask)[0]), human)
    assert first.gap > 0.01
    literal = cirl.evaluate_policy(game, tree_table(game, sol), cirl.Human.literal(BETA))
    assert literal.optimum == pytest.approx(cirl.solve(game, cirl.Human.literal(BETA)).expected, abs=1e-12)
    assert cirl.evaluate_policy(game, tree_table(game, sol), "uniform").optimum is None


def test_bad_policies_raise_typed_errors():
    game = table1()
    human = cirl.Human.literal(BETA)
    with pytest.raises(cirl.InvalidInputError, match="99 at turn 0, state 0"):
        cirl.evaluate_policy(game, lambda obs, mask: 99, human)
    with pytest.raises(cirl.InvalidInputError):
        cirl.evaluate_policy(game, np.full((2, game.num_states, 5), 99, dtype=np.int64), human)
    with pytest.raises(cirl.GameError):
        cirl.evaluate_policy(game, np.zeros((1, 2, 3), dtype=np.int64), human)
    with pytest.raises(cirl.InvalidInputError, match="expected the index"):
        cirl.evaluate_policy(game, lambda obs, mask: float("nan"), human)

    def raises(obs, mask):
        raise RuntimeError("the learner failed")

    with pytest.raises(RuntimeError, match="the learner failed"):
        cirl.evaluate_policy(game, raises, human)


def test_a_python_human_plays_in_the_environment():
    # She always takes her last action; the observation shows it, and a function that
    # raises or returns no distribution stops the step with its own error.
    game = table1()

    def last(turn, state, robot, objective, actions):
        return [0.0] * (len(actions) - 1) + [1.0]

    env = cirl.gym.Env(game, last)
    obs, info = env.reset(seed=0)
    obs, *_ = env.step(int(info["action_mask"].argmax()))
    state_before = game.states[0]
    assert env.human_actions[obs["last_human"] - 1] == game.human_actions(state_before)[-1]

    def raises(*args):
        raise RuntimeError("her model failed")

    env = cirl.gym.Env(game, raises)
    _, info = env.reset(seed=0)
    with pytest.raises(RuntimeError, match="her model failed"):
        env.step(int(info["action_mask"].argmax()))
    env = cirl.gym.Env(game, lambda *args: [0.5, 0.6, 0.0, 0.0])
    _, info = env.reset(seed=0)
    with pytest.raises(cirl.GameError):
        env.step(int(info["action_mask"].argmax()))
    with pytest.raises(cirl.UnsupportedError):
        cirl.evaluate_policy(game, lambda obs, mask: int(np.flatnonzero(mask)[0]), last)


def test_stochastic_policies_are_certified_exactly():
    # The uniform distribution over the allowed actions gets its exact value, within
    # 4 standard errors of a seeded estimate of the same policy (the belief observation
    # forces the estimate); a point mass is its deterministic table, to the bit; and a
    # policy that mixes two tables at the first turn only is worth the mixture of their
    # values (they agree at every later turn, so the episodes split at the root).
    game = table1()
    human = cirl.Human.pedagogic(BETA)
    sol = cirl.solve(game, human)
    uniform = cirl.evaluate_policy(game, lambda obs, mask: mask / mask.sum(), human)
    assert uniform.exact and uniform.std_error is None and uniform.values is not None
    assert uniform.value < sol.expected and uniform.gap == pytest.approx(sol.expected - uniform.value)
    est = cirl.evaluate_policy(game, lambda obs, mask: mask / mask.sum(), human, belief="uniform", episodes=4000, seed=1)
    assert not est.exact and abs(est.value - uniform.value) <= 4 * est.std_error, (est.value, uniform.value)

    def first(obs, mask):
        return int(np.flatnonzero(mask)[0])

    def last(obs, mask):
        return int(np.flatnonzero(mask)[-1])

    a = cirl.policies.tabulate(game, first)
    assert a.dtype == np.int64
    one_hot = cirl.policies.tabulate(game, lambda obs, mask: np.eye(len(mask))[first(obs, mask)])
    assert one_hot.dtype == np.float64 and one_hot.shape == a.shape + (len(mask_of(game)),)
    assert cirl.evaluate_policy(game, one_hot, human).value == cirl.evaluate_policy(game, a, human).value
    b = a.copy()
    b[0] = cirl.policies.tabulate(game, last)[0]
    mixed = cirl.policies.tabulate(
        game, lambda obs, mask: 0.3 * np.eye(len(mask))[first(obs, mask)] + 0.7 * np.eye(len(mask))[last(obs, mask)]
        if obs["turn"] == 0 else first(obs, mask)
    )
    va, vb = cirl.evaluate_policy(game, a, human).value, cirl.evaluate_policy(game, b, human).value
    assert va != vb
    assert cirl.evaluate_policy(game, mixed, human).value == pytest.approx(0.3 * va + 0.7 * vb, abs=1e-12)


def mask_of(game):
    """The union of the game's robot actions (the width of a stochastic table)."""
    return cirl.gym.Env(game, "uniform").robot_actions


def test_belief_policies_get_estimates_within_their_error():
    # The pragmatic robot deciding from the belief view gets an estimate within 4 standard
    # errors of its exact value (the solver's, 0.9727: the paper's CIRL cell at β = 5).
    game = table1()
    human = cirl.Human.pedagogic(BETA)
    sol = cirl.solve(game, human)
    index = {a: i for i, a in enumerate(cirl.gym.Env(game, human).robot_actions)}

    def pragmatic(obs, mask):
        return index[sol.decide(obs["turn"], game.states[obs["state"]], obs["belief"]).robot_action]

    v = cirl.evaluate_policy(game, pragmatic, human, belief=human, episodes=4000, seed=2)
    assert abs(v.value - sol.expected) <= 4 * v.std_error + 1e-9, (v.value, sol.expected, v.std_error)
    assert v.optimum == pytest.approx(sol.expected)
    for bad in ([2.0, -1.0, 0.0, 0.0], [0.5, 0.5], [float("nan"), 1.0, 0.0, 0.0], ["a", "b", "c", "d"]):
        with pytest.raises(cirl.InvalidInputError, match="distribution"):
            cirl.evaluate_policy(game, lambda obs, mask, bad=bad: bad, human, episodes=10)
        with pytest.raises(cirl.InvalidInputError, match="distribution"):
            cirl.evaluate_policy(game, lambda obs, mask, bad=bad: bad, human, belief=human, episodes=10)
    with pytest.raises(cirl.ParameterError):
        cirl.evaluate_policy(game, pragmatic, human, belief=human, episodes=0)


def test_features_of_the_state_label_join_the_observation():
    from gymnasium.utils.env_checker import check_env

    game = table1()

    def counts(state):  # "a,b,c" counts of Table 1's ingredients, or -1 when ruined
        return [float(x) for x in state.split(",")] if "," in state else [-1.0, -1.0, -1.0]

    env = cirl.gym.Env(game, cirl.Human.literal(BETA), features=counts)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    for _ in range(2):
        assert obs["features"].tolist() == counts(game.states[obs["state"]])
        obs, *_, info = env.step(int(info["action_mask"].argmax()))
    vec = cirl.gym.VectorEnv(game, cirl.Human.literal(BETA), num_envs=3, features=counts)
    obs, _ = vec.reset(seed=0)
    assert obs["features"].shape == (3, 3)
    with pytest.raises(cirl.ParameterError):
        cirl.gym.Env(game, cirl.Human.literal(BETA), features=lambda s: [float("nan")])
    with pytest.raises(cirl.ParameterError):
        cirl.gym.Env(game, cirl.Human.literal(BETA), features=lambda s: [1.0] * len(s))


def test_actions_must_be_integers_and_the_human_simulated():
    game = table1()
    env = cirl.gym.Env(game, cirl.Human.literal(BETA), seed=0)
    env.reset()
    with pytest.raises(cirl.InvalidInputError, match="integer"):
        env.step(1.9)
    vec = cirl.gym.VectorEnv(game, cirl.Human.literal(BETA), num_envs=2, seed=0)
    vec.reset()
    with pytest.raises(cirl.InvalidInputError, match="integer"):
        vec.step(np.array([1.7, 2.2]))
    with pytest.raises(cirl.InvalidInputError):
        vec.step(np.array([0, -1]))
    with pytest.raises(cirl.ParameterError, match="pettingzoo"):
        cirl.gym.Env(game, "agent")


def test_a_cap_on_turns_truncates_a_game_without_a_horizon():
    game = cirl.Game.builtin("table1").with_prior([0.25, 0.25, 0.25, 0.25])
    d = __import__("json").loads(game.to_json())
    d.pop("horizon", None)
    d["discount"] = 0.9
    endless = cirl.Game.from_dict(d)
    with pytest.raises(cirl.GameError):
        cirl.gym.Env(endless, cirl.Human.literal(BETA))
    env = cirl.gym.Env(endless, "uniform", max_turns=3, seed=0)
    obs, info = env.reset()
    flags = []
    while True:
        obs, r, term, trunc, info = env.step(int(info["action_mask"].argmax()))
        flags.append((term, trunc))
        if term or trunc:
            break
    assert len(flags) <= 3 and (flags[-1] == (False, True) or flags[-1][0])


def test_a_game_of_python_objects_indexes_actions_by_label():
    # State 0 offers robot actions "x" and "y", state 1 "y" and "z": the union is
    # x, y, z, and action "y" has the same index in both states.
    def robot(s):
        return ["x", "y"] if s == 0 else (["y", "z"] if s == 1 else [])

    game = cirl.Game.from_callables(
        0, ["a", "b"], [0.5, 0.5],
        human_actions=lambda s: ["stay", "go"] if s < 2 else [],
        robot_actions=robot,
        transition=lambda s, h, r: [(s + 1, 1.0)],
        reward=lambda s, h, r, o: 1.0 if (r == "y") == (o == "a") else 0.0,
        horizon=2,
        is_terminal=lambda s: s >= 2,
    )
    env = cirl.gym.Env(game, "uniform", seed=0)
    assert env.robot_actions == ["x", "y", "z"]
    obs, info = env.reset()
    assert info["action_mask"].tolist() == [True, True, False]
    obs, r, *_, info = env.step(1)  # "y"
    assert info["action_mask"].tolist() == [False, True, True]
    assert env.human_actions[obs["last_human"] - 1] in ("stay", "go")
    # Always "y": objective a earns 1 a turn, b nothing; the exact value is their mean.
    v = cirl.evaluate_policy(game, lambda obs, mask: 1, "uniform")
    assert v.exact and v.value == pytest.approx(1.0)
    assert v.values.tolist() == pytest.approx([2.0, 0.0])


def test_a_step_in_use_is_refused_instead_of_waiting():
    game = table1()
    holder = {}

    def nosy(turn, state, robot, objective, actions):
        holder["env"].objective()  # reads her own environment during its step
        return [1.0 / len(actions)] * len(actions)

    env = cirl.gym.Env(game, nosy, seed=0)
    holder["env"] = env
    _, info = env.reset()
    with pytest.raises(cirl.UnsupportedError, match="in use"):
        env.step(int(info["action_mask"].argmax()))

    # The same through the core's array form, during the single step: refused, not a hang.
    def stepping_the_arrays(turn, state, robot, objective, actions):
        holder["env"]._core.env.step(np.zeros(1, dtype=np.int64))
        return [1.0 / len(actions)] * len(actions)

    env = cirl.gym.Env(game, stepping_the_arrays, seed=0)
    holder["env"] = env
    _, info = env.reset()
    with pytest.raises(cirl.UnsupportedError, match="in use"):
        env.step(int(info["action_mask"].argmax()))


def test_evaluate_policy_takes_features_zero_d_actions_and_tables_with_unplayed_junk():
    game = table1()
    human = cirl.Human.pedagogic(BETA)
    sol = cirl.solve(game, human)
    table = tree_table(game, sol)

    def counts(state):
        return [float(x) for x in state.split(",")] if "," in state else [-1.0] * 3

    def by_features(obs, mask):
        assert obs["features"].shape == (3,)
        return np.array(table[obs["turn"], obs["state"], obs["last_human"]])  # a 0-d array

    v = cirl.evaluate_policy(game, by_features, human, features=counts)
    assert v.exact and abs(v.value - sol.expected) < 1e-12
    # Junk where the table is never played: still certified.
    junk = table.copy()
    junk[1, game.states.index("0,0,0"), :] = 99
    assert abs(cirl.evaluate_policy(game, junk, human).value - sol.expected) < 1e-12


def test_a_step_from_inside_a_step_is_refused_and_a_failed_step_ends_the_episode():
    game = table1()
    holder, calls = {}, {"n": 0}

    def stepping(turn, state, robot, objective, actions):
        holder["env"].step(0)  # steps her own environment during its step
        return [1.0 / len(actions)] * len(actions)

    env = cirl.gym.Env(game, stepping, seed=0)
    holder["env"] = env
    _, info = env.reset()
    with pytest.raises(cirl.UnsupportedError, match="in use"):
        env.step(int(info["action_mask"].argmax()))

    def fails_second(turn, state, robot, objective, actions):
        calls["n"] += 1
        if calls["n"] == 2:
            raise RuntimeError("second call")
        return [1.0 / len(actions)] * len(actions)

    vec = cirl.gym.VectorEnv(game, fails_second, num_envs=2, seed=0)
    _, info = vec.reset()
    with pytest.raises(RuntimeError, match="second call"):
        vec.step(info["action_mask"].argmax(axis=1))
    # Copy 0 moved and copy 1 did not: the next step is refused until a reset.
    with pytest.raises(cirl.UnsupportedError, match="reset"):
        vec.step(info["action_mask"].argmax(axis=1))
    _, info = vec.reset()
    vec.step(info["action_mask"].argmax(axis=1))


def test_two_threads_stepping_one_environment_get_an_error_not_a_hang():
    import threading

    game = cirl.Game.builtin("chefworld")
    env = cirl.gym.VectorEnv(game, cirl.Human.pedagogic(BETA), num_envs=4096, seed=0)
    _, info = env.reset()
    errors = []

    def run():
        for _ in range(50):
            try:
                env.step(env.action_masks().argmax(axis=1))
            except cirl.UnsupportedError:
                errors.append(1)

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert not any(t.is_alive() for t in threads)


def test_estimates_run_on_games_whose_first_action_is_not_always_allowed():
    # The x/y/z game of Python objects: union action 0 ("x") is not allowed in state 1.
    game = cirl.Game.from_callables(
        0, ["a", "b"], [0.5, 0.5],
        human_actions=lambda s: ["stay", "go"] if s < 2 else [],
        robot_actions=lambda s: ["x", "y"] if s == 0 else (["y", "z"] if s == 1 else []),
        transition=lambda s, h, r: [(s + 1, 1.0)],
        reward=lambda s, h, r, o: 1.0 if (r == "y") == (o == "a") else 0.0,
        horizon=2,
        is_terminal=lambda s: s >= 2,
    )
    # Uniform over 2 actions a turn: "y" half the time, which pays under a, the other
    # action under b: 1/2 a turn either way, 1 over the two turns. Exact, and estimated.
    exact = cirl.evaluate_policy(game, lambda obs, mask: mask / mask.sum(), "uniform")
    assert exact.exact and exact.optimum is None and exact.value == pytest.approx(1.0, abs=1e-12)
    v = cirl.evaluate_policy(game, lambda obs, mask: mask / mask.sum(), "uniform", belief="uniform", episodes=3000, seed=1)
    assert not v.exact and v.optimum is None
    assert abs(v.value - 1.0) < 4 * v.std_error + 1e-9, (v.value, v.std_error)
    # Mass on an action the state does not allow ("x" in state 1), from a callable and
    # from a table (there an error only where an episode plays it).
    off = lambda obs, mask: np.ones(3) / 3  # noqa: E731
    with pytest.raises(cirl.InvalidInputError, match="does not allow"):
        cirl.evaluate_policy(game, off, "uniform")
    probs = np.full((2, game.num_states, 3, 3), 1 / 3)
    probs[0, 0] = [0.0, 1.0, 0.0]  # "y" in state 0, then state 1 (masses off "x" only at turn 0)
    probs[1, 1] = [0.0, 0.5, 0.5]
    assert cirl.evaluate_policy(game, probs, "uniform").value == pytest.approx(1.0, abs=1e-12)
    probs[1, 1] = 1 / 3
    with pytest.raises(cirl.GameError, match="state.s actions"):
        cirl.evaluate_policy(game, probs, "uniform")
    with pytest.raises(cirl.GameError):
        cirl.evaluate_policy(game, np.full((2, game.num_states, 3, 2), 0.5), "uniform")
    # A table with junk where no episode goes: at turn 0 only state 0 is played.
    table = np.full((2, game.num_states, 3), 1, dtype=np.int64)
    table[0, 1, :] = 7
    assert cirl.evaluate_policy(game, table, "uniform").value == pytest.approx(1.0)
    with pytest.raises(cirl.InvalidInputError, match="not an action"):
        cirl.evaluate_policy(game, np.full((2, game.num_states, 3), 7, dtype=np.int64), "uniform")
    env = cirl.gym.Env(game, "uniform", seed=0)
    env.reset()
    with pytest.raises(cirl.InvalidInputError, match="integer"):
        env.step(True)


def test_bad_seeds_raise_parameter_errors():
    game = table1()
    for bad in (-1, 2**64, 1.5, True, "7"):
        with pytest.raises(cirl.ParameterError, match="seed"):
            cirl.gym.Env(game, "uniform", seed=bad)
    env = cirl.gym.VectorEnv(game, "uniform", num_envs=2, seed=0)
    with pytest.raises(cirl.ParameterError, match="seed"):
        env.reset(seed=2**70)
    with pytest.raises(cirl.ParameterError, match="seed"):
        env.reset(seed=[1, -3])
    with pytest.raises(cirl.ParameterError, match="seed"):
        cirl.gym.Env(game, "uniform").reset(seed=-5)
