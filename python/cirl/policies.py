"""Certify a learned robot: the exact value of a policy of the environment's observation,
beside the exact optimum.

A policy of ``cirl.gym``'s observation without the belief, ``(turn, state, last_human)``,
is a table: :func:`evaluate_policy` asks a callable policy for its action at every
observation once, and enumerates every episode of that table against the simulated
human exactly (``cirl::eval::evaluate_robot`` of a ``cirl::env::TableRobot``).

>>> import numpy as np, cirl
>>> game = cirl.Game.builtin("table1")
>>> first = lambda obs, mask: int(np.flatnonzero(mask)[0])   # the first allowed action
>>> v = cirl.evaluate_policy(game, first, cirl.Human.pedagogic(5.0))
>>> round(v.optimum, 4), v.value < v.optimum
(0.9727, True)
"""

from __future__ import annotations

from typing import Any, Callable, Dict, Union

import numpy as np

from . import _cirl
from .results import PolicyValue

__all__ = ["evaluate_policy", "tabulate"]

Policy = Callable[[Dict[str, int], np.ndarray], int]


def tabulate(game: _cirl.Game, policy: Policy) -> np.ndarray:
    """The table ``[turn, state, last_human]`` of ``policy(obs, mask)``, asked once at every
    observation of a non-terminal state (``obs`` as ``cirl.gym``'s, without the belief;
    ``mask`` the state's action mask over the union of robot actions). Terminal states'
    entries are 0 and never read. Raises ``ParameterError`` for a game without a horizon."""
    env = _cirl.VecEnv(game, "uniform", 1)
    robot, human = env.robot_actions(), env.human_actions()
    horizon = game.horizon
    if horizon is None:
        from .errors import ParameterError

        raise ParameterError("a policy table needs a game with a horizon", "MissingHorizon", {})
    states = game.states
    table = np.zeros((horizon, len(states), len(human) + 1), dtype=np.int64)
    index = {a: i for i, a in enumerate(robot)}
    for s, label in enumerate(states):
        if game.is_terminal(label):
            continue
        mask = np.zeros(len(robot), dtype=bool)
        mask[[index[a] for a in game.robot_actions(label)]] = True
        for t in range(horizon):
            for h in range(len(human) + 1):
                obs = {"state": s, "turn": t, "last_human": h}
                table[t, s, h] = _action(policy(obs, mask), obs, mask)
    return table


def _action(a: Any, obs: Dict[str, int], mask: np.ndarray) -> int:
    """The policy's answer ``a`` as an allowed action index, or ``InvalidInputError``."""
    from .errors import InvalidInputError

    if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)):
        raise InvalidInputError(
            f"the policy returned {a!r} at {obs}: expected the index of an action", "BadAction", {"obs": obs}
        )
    if not 0 <= int(a) < len(mask) or not mask[int(a)]:
        allowed = np.flatnonzero(mask).tolist()
        raise InvalidInputError(
            f"the policy chose action {int(a)} at {obs}, which its state does not allow (allowed: {allowed})",
            "BadAction",
            {"obs": obs, "action": int(a)},
        )
    return int(a)


def evaluate_policy(
    game: _cirl.Game, policy: Union[Policy, np.ndarray], human: Union[_cirl.Human, str]
) -> PolicyValue:
    """The exact value of ``policy`` (a callable ``policy(obs, mask) -> action``, or its
    table from :func:`tabulate`) against the simulated ``human`` (``cirl.Human.literal(β)``,
    ``cirl.Human.pedagogic(β)`` or ``"uniform"``), with the exact optimum for the same human
    model and the gap. Raises ``InvalidInputError`` for an answer that is not an allowed
    action index (NaN, a float, an action outside its state's mask), ``GameError`` for a
    table of the wrong shape; an exception the policy raises propagates."""
    table = policy if isinstance(policy, np.ndarray) else tabulate(game, policy)
    value, values, optimum = _cirl.evaluate_table(game, np.ascontiguousarray(table, dtype=np.int64), human)
    gap = None if optimum is None else optimum - value
    return PolicyValue(value=value, values=np.asarray(values), optimum=optimum, gap=gap)


