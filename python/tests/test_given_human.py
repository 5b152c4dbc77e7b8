"""A human policy given as data (cirl.Human.given): as an array, a callable or the game
file's own section, the same human; a value computed by hand; typed errors."""

import json
import math

import numpy as np
import pytest

import cirl
from cirl.errors import GameError, GameFileError, ParameterError, UnsupportedError

# The query game: at "ask" the robot waits and the human answers A, B or ?; at "pick" the
# robot picks an object and is paid 1 for the human's own (θ ∈ {A, B}, prior ½, ½).
QUERY = {
    "format": "cirl-game/2",
    "objectives": ["A", "B"],
    "horizon": 2,
    "states": [
        {"name": "ask", "human_actions": ["A", "B", "?"], "robot_actions": ["w"], "next": "pick"},
        {
            "name": "pick",
            "human_actions": ["-"],
            "robot_actions": ["A", "B"],
            "next": "done",
            "rewards": [
                {"robot": "A", "objective": "A", "reward": 1},
                {"robot": "B", "objective": "B", "reward": 1},
            ],
        },
        {"name": "done", "terminal": True},
    ],
}
TRUTHFUL_ROWS = [
    {"state": "ask", "objective": "A", "policy": {"A": 1}},
    {"state": "ask", "objective": "B", "policy": [0, 1, 0]},
    {"state": "pick", "policy": [1]},
]


def query(rows=None):
    data = dict(QUERY)
    if rows is not None:
        data["human_policy"] = {"rows": rows}
    return cirl.Game.from_json(json.dumps(data), "query.json")


def truthful(turn, state, robot_action, objective, human_actions):
    if state == "ask":
        return [1.0 if a == objective else 0.0 for a in human_actions]
    return [1.0]


def truthful_array(game):
    """policy[s, a_R, θ, a_H], zero-padded to 2 robot and 3 human actions."""
    states = game.states
    p = np.zeros((len(states), 2, 2, 3))
    p[states.index("ask"), 0, 0, 0] = 1.0  # θ = A answers A
    p[states.index("ask"), 0, 1, 1] = 1.0  # θ = B answers B
    p[states.index("pick"), :, :, 0] = 1.0
    return p


def test_a_truthful_human_reveals_her_objective_by_hand():
    # By hand: her answer is a point mass on θ, so the robot picks her object: V = 1 per θ.
    # The answer "?" has probability 0 under both θ (the zero-evidence rule keeps the
    # belief on that branch of weight 0).
    game = query(TRUTHFUL_ROWS)
    humans = [
        cirl.Human.given(game),
        cirl.Human.given(game, truthful),
        cirl.Human.given(game, truthful_array(game)),
    ]
    for human in humans:
        assert human.kind == "given"
        for solver in ["tree", "plans", "pbvi", "grid"]:
            sol = cirl.solve(game, human, solver)
            assert sol.values.tolist() == [1.0, 1.0], solver
        assert cirl.solve(game, human, "pomcp", simulations=200).expected == 1.0
    # A human who always says A tells nothing: the robot's tie goes to its first action A.
    says_a = lambda t, s, r, o, actions: [1.0, 0.0, 0.0] if s == "ask" else [1.0]
    assert cirl.solve(game, cirl.Human.given(game, says_a)).values.tolist() == [1.0, 0.0]


def test_the_given_human_plays_in_the_closed_loop():
    game = query(TRUTHFUL_ROWS)
    sol = cirl.solve(game, cirl.Human.given(game))
    ep = sol.closed_loop("B", human="given")
    assert ep.steps[0].human_action == "B" and ep.discounted_return == 1.0
    assert sol.simulate(human="given", episodes=20).mean == 1.0
    assert sol.evaluate(human="given").expected == 1.0
    with pytest.raises(ParameterError):
        sol.simulate()  # a given human has no β for a literal simulated human
    with pytest.raises(ParameterError):
        cirl.solve(game, cirl.Human.literal(2.0)).simulate(human="given")


def test_a_human_given_per_turn_is_refused_by_a_stationary_solve():
    game = cirl.Game.builtin("table1")
    per_turn = lambda t, s, r, o, actions: [1.0 if i == t else 0.0 for i in range(len(actions))]
    human = cirl.Human.given(game, per_turn, per_turn=True)
    cirl.solve(game, human, "grid")  # a horizon: the grid sweeps turns
    array = np.zeros((2, game.num_states, 4, 4, 4))
    with pytest.raises(GameError):  # every row of a real state is zero: not a distribution
        cirl.Human.given(game, array)
    with pytest.raises(UnsupportedError):
        import pickle

        pickle.dumps(human)


def test_bad_policies_get_typed_errors():
    game = query()
    good = truthful_array(game)
    with pytest.raises(ParameterError):
        cirl.Human.given(game)  # no human_policy section
    bad = good.copy()
    bad[0, 0, 0, :] = [0.5, 0.2, 0.2]
    with pytest.raises(GameError, match="not a distribution"):
        cirl.Human.given(game, bad)
    bad = good.copy()
    bad[0, 0, 0, 0] = math.nan
    with pytest.raises(GameError, match="invalid probability"):
        cirl.Human.given(game, bad)
    bad = good.copy()
    bad[0, 1, 0, 0] = 0.5  # padding: "ask" has one robot action
    with pytest.raises(GameError, match="padding"):
        cirl.Human.given(game, bad)
    with pytest.raises(GameError, match="axis"):
        cirl.Human.given(game, good[:, :, :, :2])  # the wrong shape
    with pytest.raises(GameError):
        cirl.Human.given(game, good[0])  # three axes
    with pytest.raises(GameError, match="human actions"):
        cirl.Human.given(game, lambda t, s, r, o, actions: [1.0])  # the wrong length
    with pytest.raises(GameError, match="invalid probability"):
        cirl.Human.given(game, lambda t, s, r, o, actions: [math.nan] + [1.0] * (len(actions) - 1))

    def raising(*args):
        raise KeyError("mine")

    with pytest.raises(KeyError, match="mine"):
        cirl.Human.given(game, raising)
    # In a file: a missing (s, a_R, θ) and a row that is not a distribution, with the line.
    with pytest.raises(GameFileError, match="objective \"B\""):
        query(TRUTHFUL_ROWS[:1] + TRUTHFUL_ROWS[2:])
    with pytest.raises(GameFileError) as e:
        query([{"state": "ask", "policy": [0.5, 0.2, 0.2]}, TRUTHFUL_ROWS[2]])
    assert e.value.path == "$.human_policy.rows[0].policy"


def test_a_callable_policy_sees_the_users_objects():
    # The query game from callables: states, actions and objectives are Python objects.
    game = cirl.Game.from_callables(
        initial_state=("ask",),
        objectives=[1, 2],
        prior=[0.5, 0.5],
        human_actions=lambda s: [1, 2, None] if s == ("ask",) else ["-"],
        robot_actions=lambda s: ["w"] if s == ("ask",) else [1, 2],
        transition=lambda s, h, r: {("pick",) if s == ("ask",) else ("done",): 1.0},
        reward=lambda s, h, r, theta: float(s == ("pick",) and r == theta),
        is_terminal=lambda s: s == ("done",),
        horizon=2,
    )
    seen = set()

    def truthful_objects(turn, state, robot_action, objective, human_actions):
        seen.add((state, robot_action, objective))
        return [1.0 if a == objective else 0.0 for a in human_actions] if state == ("ask",) else [1.0]

    human = cirl.Human.given(game, truthful_objects)
    assert (("ask",), "w", 2) in seen and (("pick",), 1, 1) in seen
    # By hand, as for the file's query game: the answer reveals θ, V = 1 per θ.
    assert cirl.solve(game, human).values.tolist() == [1.0, 1.0]


def test_a_solve_without_a_human_takes_the_games_own():
    # RedBlue's own human (Shah et al.'s hand-written one) shows her colour at the fork:
    # the robot waits for it and earns γ + γ² = 1.71, by hand.
    redblue = cirl.Game.builtin("redblue")
    sol = cirl.solve(redblue)
    assert sol.human.kind == "given"
    assert abs(sol.expected - 1.71) < 1e-12
    assert sol.expected == cirl.solve(redblue, cirl.Human.given(redblue)).expected
    # A game without a human of its own takes the tool's default, pedagogic at β = 5.
    table1 = cirl.Game.builtin("table1")
    assert cirl.solve(table1).expected == cirl.solve(table1, cirl.Human("pedagogic", beta=5)).expected


def test_the_games_own_human_survives_json_and_pickling():
    import pickle

    redblue = cirl.Game.builtin("redblue")
    want = repr(cirl.Human.given(redblue))  # names the table by the hash of its numbers
    for again in (cirl.Game.from_json(redblue.to_json()), pickle.loads(pickle.dumps(redblue))):
        assert repr(cirl.Human.given(again)) == want
        assert cirl.solve(again).expected == cirl.solve(redblue).expected


def test_the_assistance_games_of_shah_et_al_come_with_their_human():
    # Wormy apples, two-phase: she answers only at the start, so the robot asks first and
    # earns −0.1 + 0.8·2γ² + 0.2·2γ³ (γ = 0.99), by hand.
    wormy = cirl.Game.builtin("wormy-apples", two_phase=True)
    sol = cirl.solve(wormy)
    assert sol.human.kind == "given"
    assert abs(sol.expected - (-0.1 + 0.8 * 2 * 0.99**2 + 0.2 * 2 * 0.99**3)) < 1e-12
    # Meal choice with her back at time 4, too late to ask: the robot guesses apple and
    # serves it at time 2, (0.875·2 − 0.125·1)·γ², by hand.
    meal = cirl.Game.builtin("meal-choice", feedback_time=4)
    assert abs(cirl.solve(meal).expected - 1.625 * 0.99**2) < 1e-12
    # Wardrobe: the code's optimal human, (γ⁸ + γ⁴ + 2γ⁶)/4 at γ = 0.7 (tests/wardrobe.rs).
    wardrobe = cirl.Game.builtin("wardrobe")
    assert abs(cirl.solve(wardrobe).expected - (0.7**8 + 0.7**4 + 2 * 0.7**6) / 4) < 1e-12
    with pytest.raises(ParameterError):
        cirl.Game.builtin("wormy-apples", two_phase="yes")
    with pytest.raises(ParameterError):
        cirl.Game.builtin("meal-choice", feedback_time=7)
