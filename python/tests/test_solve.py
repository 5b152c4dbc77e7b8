"""Values: the paper's Table 1, the Rust API's answers on several games, games from
arrays and from callables, numpy shapes, pickling, the GIL."""

import json
import math
import pickle
import subprocess
import threading

import numpy as np
import pytest

import cirl

BETAS = [1.0, 2.5, 5.0, math.inf]
PAPER_CIRL = [0.2916, 0.7026, 0.9727, 1.0000]  # the paper's Table 1, CIRL row
PAPER_IRL = [0.2351, 0.3783, 0.4555, 0.7083]  # the paper's Table 1, IRL row


def test_table1_cirl_row_matches_the_paper():
    game = cirl.Game.builtin("table1")
    for beta, paper in zip(BETAS, PAPER_CIRL):
        sol = cirl.solve(game, cirl.Human.pedagogic(beta))
        assert abs(sol.expected - paper) < 1e-4, (beta, sol.expected)
        assert sol.converged


def test_table1_irl_row_matches_the_paper():
    game = cirl.Game.load(str(cirl_root() / "games" / "table1.json"))
    got = [cirl.solve(game, cirl.Human.irl(b, gamma_h=0.95)).expected for b in BETAS]
    assert np.allclose(got, PAPER_IRL, atol=1e-4), got


def test_the_centre_rule_agrees_with_the_default_to_1e_9():
    # Each memo entry's value at its cell's centre instead of at the first belief that
    # reached it: values within 1e-9 of the default rule's.
    game = cirl.Game.builtin("chefworld:seed", horizon=7)
    human = cirl.Human.pedagogic(5.0)
    first = cirl.solve(game, human)
    centre = cirl.solve(game, human, memo_belief="centre")
    assert np.allclose(centre.values, first.values, rtol=0, atol=1e-9)
    with pytest.raises(TypeError):
        cirl.solve(game, human, parallel=True)  # type: ignore[call-arg]
    for bad in [{"memo_belief": "middle"}, {"memo_belief": "centre", "solver": "grid"}]:
        with pytest.raises(cirl.errors.ParameterError):
            cirl.solve(game, human, **bad)


def cirl_root():
    import pathlib

    return pathlib.Path(__file__).resolve().parents[2]


CASES = [
    ("games/table1.json", "pedagogic", "5", "tree"),
    ("games/table1.json", "literal", "2.5", "tree"),
    ("games/table1.json", "irl", "rational", "tree"),
    ("games/table1.json", "pedagogic", "2.5", "plans"),
    ("games/table1.json", "pedagogic", "2.5", "grid"),
    ("games/seed-chefworld.json", "pedagogic", "5", "tree"),
    ("games/seed-chefworld.json", "literal", "1", "tree"),
    ("games/buttons.json", "pedagogic", "rational", "tree"),
    ("chefworld:counts?recipes=0,2,1;1,0,2&cap=2&horizon=3", "pedagogic", "2.5", "tree"),
    ("games/table1.json", "pedagogic", "5", "pomcp"),
]


@pytest.mark.parametrize("spec,kind,beta,solver", CASES)
def test_same_values_as_the_rust_api(root, cirl_tool, spec, kind, beta, solver):
    out = subprocess.run(
        [cirl_tool, "solve", spec, "--human", kind, "--beta", beta, "--solver", solver, "--json", "--quiet",
         "--simulations", "20000"],
        cwd=root, check=True, capture_output=True, text=True,
    ).stdout
    rust = json.loads(out)
    if spec.startswith("games/"):
        game = cirl.Game.load(str(root / spec))
    else:
        name, _, query = spec.partition("?")
        game = cirl.Game.builtin(name, **dict(kv.split("=") for kv in query.split("&")))
    sol = cirl.solve(game, cirl.Human(kind, beta=beta if beta == "rational" else float(beta)), solver,
                     simulations=20000)
    assert sol.expected == rust["expected"]  # bit for bit
    assert sol.by_objective == rust["values"]
    assert list(game.objectives) == list(rust["values"])


def count_chefworld():
    """Table 1's count ChefWorld written as Python callables (docs/semantics.md): three
    ingredients, cap 2, two turns; each turn both may add one ingredient or wait; reward 1
    on entering the recipe, -100 on going over a cap (ruined, terminal)."""
    recipes = [(0, 2, 1), (1, 0, 2), (2, 1, 1), (2, 0, 2)]
    actions = ["wait", 0, 1, 2]

    def step(s, h, r):
        if s == "ruined":
            return s
        n = list(s)
        for a in (r, h):
            if a != "wait":
                n[a] += 1
        return "ruined" if max(n) > 2 else tuple(n)

    def reward(s, h, r, theta):
        n = step(s, h, r)
        if s == "ruined":
            return 0.0
        if n == "ruined":
            return -100.0
        return float(s != theta and n == theta)

    return cirl.Game.from_callables(
        initial_state=(0, 0, 0),
        objectives=recipes,
        prior=[0.25] * 4,
        human_actions=lambda s: actions,
        robot_actions=lambda s: actions,
        transition=lambda s, h, r: {step(s, h, r): 1.0},  # a dict {s': p} (or (s', p) pairs)
        reward=reward,
        is_terminal=lambda s: s == "ruined",
        discount=1.0,
        horizon=2,
    )


def test_a_game_from_callables_solves_as_the_builtin():
    game = count_chefworld()
    builtin = cirl.Game.builtin("table1")
    assert game.num_states == builtin.num_states == 28
    assert game.objectives == [(0, 2, 1), (1, 0, 2), (2, 1, 1), (2, 0, 2)]
    for beta in BETAS:
        mine = cirl.solve(game, cirl.Human.pedagogic(beta))
        theirs = cirl.solve(builtin, cirl.Human.pedagogic(beta))
        assert np.allclose(mine.values, theirs.values, atol=1e-12, rtol=0)
    sol = cirl.solve(game, cirl.Human.pedagogic(5.0))
    assert abs(sol.expected - 0.9727) < 5e-5  # the paper's Table 1, β = 5
    # Episodes come back in the user's own objects.
    ep = sol.most_likely_episode((2, 0, 2))
    assert ep.objective == (2, 0, 2)
    assert ep.steps[0].state == (0, 0, 0) and ep.steps[0].robot_action == 2
    assert ep.final_state == (2, 0, 2)
    assert game.robot_actions((0, 0, 0)) == ["wait", 0, 1, 2]
    step = sol.most_likely_episode((0, 2, 1)).steps[1]
    d = sol.decide(turn=1, state=step.state, belief=step.belief)
    assert d.state == step.state == (0, 1, 1) and d.robot_action == step.robot_action == 1
    # A game from callables pickles with its labels.
    back = pickle.loads(pickle.dumps(game))
    assert back.states == game.states and back.objectives == game.objectives
    assert cirl.solve(back, cirl.Human.pedagogic(5.0)).expected == sol.expected


def test_a_local_game_from_callables_is_the_whole_game_from_its_root():
    # Ingredient counts capped at 40 instead of 2: 41^3 states, most of them never
    # reached in two turns. `turn=0` compiles only what two turns reach from the start.
    recipes = [(0, 2, 1), (1, 0, 2)]
    actions = ["wait", 0, 1, 2]

    def step(s, h, r):
        n = list(s)
        for a in (r, h):
            if a != "wait":
                n[a] = min(n[a] + 1, 40)
        return tuple(n)

    def game(**local):
        return cirl.Game.from_callables(
            initial_state=(0, 0, 0),
            objectives=recipes,
            prior=[0.5, 0.5],
            human_actions=lambda s: actions,
            robot_actions=lambda s: actions,
            transition=lambda s, h, r: {step(s, h, r): 1.0},
            reward=lambda s, h, r, theta: float(step(s, h, r) == theta),
            horizon=2,
            **local,
        )

    whole, local = game(), game(turn=0)
    # Two turns reach the counts with at most four ingredients: C(4 + 3, 3) = 35.
    assert local.num_states == 35 and local.horizon == 2
    h = cirl.Human.pedagogic(5.0)
    assert cirl.solve(local, h).expected == cirl.solve(whole, h).expected
    a = cirl.solve(local, h, "pomcp", simulations=2000, seed=3)
    b = cirl.solve(whole, h, "pomcp", simulations=2000, seed=3)
    assert (a.expected, a.std_error, a.robot_action) == (b.expected, b.std_error, b.robot_action)
    # From a state of turn 1, one turn is left.
    one = cirl.Game.from_callables(
        (0, 1, 0), recipes, [0.5, 0.5], lambda s: actions, lambda s: actions,
        lambda s, h, r: {step(s, h, r): 1.0}, lambda s, h, r, theta: float(step(s, h, r) == theta),
        horizon=2, turn=1,
    )
    # The counts with at most two more ingredients, the root among them: C(2 + 3, 3) = 10.
    assert one.horizon == 1 and one.num_states == 10
    with pytest.raises(cirl.errors.ParameterError):
        game(turn=2)


def signal_arrays():
    """Two turns: first the human shows one of two signs while the robot waits, then the
    robot guesses the objective (reward 1 if right). States 0 (start), 1, 2 (after sign
    0/1), 3 (done, terminal)."""
    S, H, R, T = 4, 2, 2, 2
    trans = np.zeros((S, H, R, S))
    rew = np.zeros((S, H, R, T))
    for h in range(H):
        for r in range(R):
            trans[0, h, r, 1 + h] = 1.0
            for s in (1, 2):
                trans[s, h, r, 3] = 1.0
                rew[s, h, r, r] = 1.0  # the robot's action r is its guess of θ
    trans[3, :, :, 3] = 1.0
    return trans, rew


def test_a_game_from_arrays_matches_the_same_game_as_a_dict():
    trans, rew = signal_arrays()
    terminal = [False, False, False, True]
    sets = {"human_actions": 2, "robot_actions": 2}
    arrays = cirl.Game.from_arrays(trans, rew, prior=[0.3, 0.7], horizon=2, terminal=terminal, **sets)
    states = []
    for s in range(3):
        states.append({
            "name": str(s), "human_actions": ["h0", "h1"], "robot_actions": ["r0", "r1"],
            "transitions": [
                {"human": f"h{h}", "robot": f"r{r}", "next": {str(n): p for n, p in enumerate(trans[s, h, r]) if p > 0}}
                for h in range(2) for r in range(2)
            ],
            "rewards": [
                {"human": f"h{h}", "robot": f"r{r}", "objective": f"o{o}", "reward": rew[s, h, r, o]}
                for h in range(2) for r in range(2) for o in range(2) if rew[s, h, r, o] != 0
            ],
        })
    states.append({"name": "3", "terminal": True})
    d = {"format": "cirl-game/2", "objectives": ["o0", "o1"], "prior": [0.3, 0.7], "discount": 1.0,
         "horizon": 2, "states": states}
    as_dict = cirl.Game.from_dict(d)
    for human in [cirl.Human.pedagogic(2.0), cirl.Human.literal(2.0), cirl.Human.pedagogic(math.inf)]:
        a, b = cirl.solve(arrays, human), cirl.solve(as_dict, human)
        assert a.expected == b.expected and np.array_equal(a.values, b.values)
    # A rational human's signs are worth nothing to the literal start (both signs have the
    # same Q), so the default selection finds babbling: the robot guesses the prior's mode
    # (0.7). Enumerating the conventions finds the separating one: always right.
    assert cirl.solve(arrays, cirl.Human.pedagogic(math.inf)).expected == 0.7
    assert cirl.solve(arrays, cirl.Human.pedagogic(math.inf, selection="enumerated")).expected == 1.0
    # Nested lists work as well as arrays.
    lists = cirl.Game.from_arrays(trans.tolist(), rew.tolist(), prior=[0.3, 0.7], horizon=2, terminal=terminal, **sets)
    assert cirl.solve(lists, cirl.Human.pedagogic(2.0)).expected == cirl.solve(arrays, cirl.Human.pedagogic(2.0)).expected


def test_arrays_and_callables_take_the_actions_in_one_order():
    # Three human actions and two robot actions, and a reward and a transition that tell
    # them apart: the arrays are indexed [s, a_H, a_R, ...] exactly as the callables are
    # called (s, a_H, a_R, ...). In 0.2 the arrays were [s, a_R, a_H, ...].
    H, R, T = 3, 2, 2

    def reward(s, h, r, o):
        return 0.0 if s != 0 else float(h == o) + 0.5 * float(r == o) + 0.1 * h * r

    def transition(s, h, r):
        return {1: 1.0} if s == 0 and (h + r) % 2 == 0 else {2: 1.0}

    trans = np.zeros((3, H, R, 3))
    rew = np.zeros((3, H, R, T))
    for h in range(H):
        for r in range(R):
            for s, p in ({0: transition(0, h, r)} | {1: {1: 1.0}, 2: {2: 1.0}}).items():
                for n, q in p.items():
                    trans[s, h, r, n] = q
            rew[0, h, r] = [reward(0, h, r, o) for o in range(T)]
    arrays = cirl.Game.from_arrays(trans, rew, [0.4, 0.6], horizon=1, terminal=[False, True, True],
                                   human_actions=H, robot_actions=R, states=["0", "1", "2"])
    callables = cirl.Game.from_callables(
        0, [0, 1], [0.4, 0.6], lambda s: [0, 1, 2] if s == 0 else [], lambda s: [0, 1] if s == 0 else [],
        transition, reward, horizon=1, is_terminal=lambda s: s != 0)
    for human in [cirl.Human.pedagogic(2.0), cirl.Human.literal(2.0)]:
        a, b = cirl.solve(arrays, human), cirl.solve(callables, human)
        assert np.array_equal(a.values, b.values)
        assert np.array_equal(a.decide().human_policy, b.decide().human_policy)
        assert a.decide().human_policy.shape == (H, T)


def test_builtins_take_their_keys_as_python_values():
    a = cirl.Game.builtin("chefworld:counts", recipes=[[0, 2, 1], [1, 0, 2]], cap=2, horizon=3)
    b = cirl.Game.builtin("chefworld:counts", recipes="0,2,1;1,0,2", cap="2", horizon="3")
    assert a.objectives == b.objectives == ["0,2,1", "1,0,2"] and a.num_states == b.num_states
    c = cirl.Game.builtin("chefworld:seed", recipes=["salad", "soup"], prior=[0.8, 0.2])
    assert c.objectives == ["salad", "soup"] and c.prior.tolist() == [0.8, 0.2]
    with pytest.raises(cirl.ParameterError):
        cirl.Game.builtin("table1", prior="0.25,0.25,0.25,0.25&horizon=9")
    # Hostile values: nesting deeper than a list of lists, and an endless iterator.
    deep: list = [0.25]
    for _ in range(100_000):
        deep = [deep]
    with pytest.raises(cirl.ParameterError, match="not deeper"):
        cirl.Game.builtin("table1", prior=deep)
    import itertools

    with pytest.raises(cirl.ParameterError, match="more than"):
        cirl.Game.builtin("table1", prior=itertools.count())


def test_numpy_shapes():
    game = cirl.Game.builtin("table1")
    sol = cirl.solve(game, cirl.Human.pedagogic(5.0))
    assert isinstance(sol.values, np.ndarray) and sol.values.shape == (4,) and sol.values.dtype == np.float64
    assert game.prior.shape == (4,)
    d = sol.decide()
    assert d.human_policy.shape == (4, 4)  # (A_H, Θ)
    assert np.allclose(d.human_policy.sum(axis=0), 1.0)  # each column a distribution
    assert d.robot_values.shape == (4,) and d.belief.shape == (4,) and d.values.shape == (4,)
    assert d.robot_action == "add 2"
    assert float(d.robot_values.max()) == d.expected
    ev = sol.evaluate()
    assert ev.values.shape == (4,) and abs(ev.expected - sol.expected) < 1e-9
    ep = sol.rollout("2,0,2", seed=3)
    assert ep.belief_in_truth.shape == (len(ep.steps) + 1,)
    est = sol.simulate(human="pedagogic", episodes=300, seed=1)
    assert est.returns.shape == (300,) and abs(est.mean - est.returns.mean()) < 1e-12
    # The simulated equilibrium human plays what the robot assumes: the estimate agrees
    # with the exact value within 4 standard errors.
    assert abs(est.mean - sol.expected) < 4 * est.std_error
    p = cirl.solve(game, cirl.Human.pedagogic(5.0), "pomcp", simulations=5000)
    assert p.values.shape == (4,) and isinstance(p.values, np.ma.MaskedArray)


def test_the_same_seed_gives_the_same_results():
    game = cirl.Game.builtin("table1")
    h = cirl.Human.pedagogic(5.0)
    a = cirl.solve(game, h, "pomcp", simulations=3000, seed=7)
    b = cirl.solve(game, h, "pomcp", simulations=3000, seed=7)
    assert a.expected == b.expected and a.std_error == b.std_error
    sol = cirl.solve(game, h)
    x, y = sol.simulate(episodes=100, seed=4), sol.simulate(episodes=100, seed=4)
    assert np.array_equal(x.returns, y.returns)
    r = cirl.PomcpRobot(game, cirl.Human.literal(5.0), simulations=300, seed=2)
    assert np.array_equal(r.simulate(episodes=5, seed=1).returns, r.simulate(episodes=5, seed=1).returns)
    # POMCP's simulated human has no equilibrium to select: a selection is refused.
    with pytest.raises(cirl.errors.ParameterError, match="selection"):
        cirl.PomcpRobot(game, cirl.Human.pedagogic(5.0, selection="uniform"), simulations=300)
    with pytest.raises(cirl.errors.ParameterError, match="selection"):
        cirl.solve(game, cirl.Human.pedagogic(5.0, selection="uniform"), "pomcp", simulations=300)



def test_a_pomcp_robot_can_reuse_its_tree():
    game = cirl.Game.builtin("chefworld:seed")
    h = cirl.Human.pedagogic(5.0)
    plain = cirl.PomcpRobot(game, h, simulations=1000, seed=3)
    reuse = cirl.PomcpRobot(game, h, simulations=1000, seed=3, reuse_tree=True)
    assert reuse.reuse_tree and not plain.reuse_tree
    a, b = reuse.simulate(episodes=20, seed=5), reuse.simulate(episodes=20, seed=5)
    # Deterministic, and a different robot from the one that starts every search empty.
    assert np.array_equal(a.returns, b.returns)
    assert not np.array_equal(a.returns, plain.simulate(episodes=20, seed=5).returns)


def test_misspecified_evaluation():
    game = cirl.Game.builtin("table1")
    sol = cirl.solve(game, cirl.Human.pedagogic(5.0))
    lit = sol.evaluate(human="literal")
    # Docs/research.md: the pedagogic robot loses against a literal human.
    assert lit.expected < sol.expected
    assert abs(sol.evaluate(human="pedagogic").expected - sol.expected) < 1e-9


def test_pickling_round_trips():
    game = cirl.Game.builtin("chefworld:seed", prior=[0.2, 0.8])
    for solver in ["tree", "plans", "grid", "pomcp"]:
        sol = cirl.solve(game, cirl.Human.pedagogic(5.0), solver, simulations=2000)
        back = pickle.loads(pickle.dumps(sol))
        assert back.expected == sol.expected and back.solver == solver
        assert back.robot_action == sol.robot_action
    h = pickle.loads(pickle.dumps(cirl.Human.irl(2.5, gamma_h=0.9)))
    assert (h.kind, h.beta, h.gamma_h) == ("irl", 2.5, 0.9)
    assert pickle.loads(pickle.dumps(cirl.Human.pedagogic(math.inf))).beta == math.inf
    g = pickle.loads(pickle.dumps(game))
    assert g.states == game.states and np.array_equal(g.prior, game.prior)


def test_the_gil_is_released_during_a_solve():
    """While a solve runs in one thread, Python code runs in another."""
    game = cirl.Game.builtin("chefworld:seed", horizon=8)
    done = threading.Event()
    result = {}

    def work():
        result["v"] = cirl.solve(game, cirl.Human.pedagogic(5.0)).expected
        done.set()

    t = threading.Thread(target=work)
    ticks = 0
    t.start()
    while not done.is_set():
        ticks += 1
    t.join()
    assert ticks > 10_000, ticks  # a held GIL would leave this loop stalled for the whole solve
    # Solves in parallel threads give the serial answers.
    games = [cirl.Game.builtin("table1").with_prior(p) for p in ([0.4, 0.2, 0.2, 0.2], [0.1, 0.3, 0.3, 0.3])]
    serial = [cirl.solve(g, cirl.Human.pedagogic(2.5)).expected for g in games]
    out = [None, None]
    threads = [threading.Thread(target=lambda i=i: out.__setitem__(i, cirl.solve(games[i], cirl.Human.pedagogic(2.5)).expected)) for i in range(2)]
    [x.start() for x in threads]
    [x.join() for x in threads]
    assert out == serial


def test_progress_reports_reach_the_end():
    game = cirl.Game.builtin("chefworld:seed", horizon=6)
    seen = []
    sol = cirl.solve(game, cirl.Human.pedagogic(5.0), "grid", resolution=8, progress=seen.append)
    assert seen and seen[-1]["unit"] == "turns" and seen[-1]["done"] == seen[-1]["total"] == 6
    assert [p["done"] for p in seen] == sorted(p["done"] for p in seen)
    quiet = cirl.solve(game, cirl.Human.pedagogic(5.0), "grid", resolution=8)
    assert quiet.expected == sol.expected

    def boom(p):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        cirl.solve(game, cirl.Human.pedagogic(5.0), "grid", resolution=8, progress=boom)


def test_the_default_pomcp_budget_is_the_tools(root, cirl_tool):
    # 100 000 simulations, as `cirl solve --solver pomcp` without --simulations.
    out = subprocess.run([cirl_tool, "solve", "table1", "--solver", "pomcp", "--json", "--quiet"],
                         cwd=root, check=True, capture_output=True, text=True).stdout
    sol = cirl.solve(cirl.Game.builtin("table1"), cirl.Human.pedagogic(5.0), "pomcp")
    assert sol.termination.startswith("100000 simulations"), sol.termination
    assert sol.expected == json.loads(out)["expected"]
