"""Certify a learned robot: the exact value of a policy of the environment's observation,
beside the exact optimum.

A policy of ``cirl.gym``'s observation without the belief, ``(turn, state, last_human)``,
is a table: :func:`evaluate_policy` asks a callable policy for its answer at every
observation once (an action, or a distribution over actions), and enumerates every episode
of that table against the simulated human exactly, every action the policy may take
included (``cirl::eval::evaluate_robot`` of a ``cirl::env::TableRobot``). A policy of the
belief observation gets a seeded Monte Carlo estimate with its standard error.

>>> import numpy as np, cirl
>>> game = cirl.Game.builtin("table1")
>>> first = lambda obs, mask: int(np.flatnonzero(mask)[0])   # the first allowed action
>>> v = cirl.evaluate_policy(game, first, cirl.Human.pedagogic(5.0))
>>> round(v.optimum, 4), v.value < v.optimum
(0.9727, True)
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _cirl
from .results import PolicyValue

__all__ = ["evaluate_policy", "tabulate"]

Policy = Callable[[Dict[str, Any], np.ndarray], Any]


def tabulate(
    game: _cirl.Game, policy: Policy, *, features: Optional[Callable[[Any], Sequence[float]]] = None
) -> np.ndarray:
    """The table ``[turn, state, last_human]`` of ``policy(obs, mask)``, asked once at every
    observation of a non-terminal state (``obs`` as ``cirl.gym``'s, without the belief, with
    ``"features"`` when ``features`` is given; ``mask`` the state's action mask over the
    union of robot actions). Terminal states' entries are 0 and never read.

    A deterministic policy gives an int64 table of action indices. A policy that answers
    with a distribution anywhere gives a float64 table ``[turn, state, last_human,
    action]`` of distributions over the union of robot actions (an index answer is its
    point mass there). Raises ``ParameterError`` for a game without a horizon and
    ``InvalidInputError`` for an answer that is neither an action index nor a
    distribution over the state's allowed actions. An index outside the state's mask is
    kept, and is an error only if an episode plays it."""
    from .errors import ParameterError

    horizon = game.horizon
    if horizon is None:
        raise ParameterError("a policy table needs a game with a horizon", "MissingHorizon", {})
    env = _cirl.VecEnv(game, "uniform", 1)
    nh, na = len(env.human_actions()), len(env.robot_actions())
    states = game.states
    table = np.zeros((horizon, len(states), nh + 1), dtype=np.int64)
    probs: Optional[np.ndarray] = None
    for s, label in enumerate(states):
        if game.is_terminal(label):
            continue
        mask = np.array(env.state_mask(s), dtype=bool)
        extra = {} if features is None else {"features": np.asarray(features(label), dtype=np.float32)}
        for t in range(horizon):
            for h in range(nh + 1):
                obs = {"state": s, "turn": t, "last_human": h, **extra}
                a = policy(obs, mask)
                if isinstance(a, (list, tuple)) or (isinstance(a, np.ndarray) and a.ndim > 0):
                    if probs is None:
                        probs = _point_masses(table, na)
                    probs[t, s, h] = _distribution(a, obs, mask)
                    continue
                # An index outside the mask is kept: it is an error only if an episode
                # plays it (a learner's table may hold anything where none does).
                table[t, s, h] = _index(a, obs)
                if probs is not None:
                    probs[t, s, h] = _point_masses(table[t, s, h], na)
    return table if probs is None else probs


def _point_masses(table: np.ndarray, na: int) -> np.ndarray:
    """The point masses of ``table``'s action indices over ``na`` actions (an index outside
    the union has none: its row sums to 0 and is an error if it is played)."""
    out: np.ndarray = (np.asarray(table)[..., None] == np.arange(na)).astype(np.float64)
    return out


def _index(a: Any, obs: Dict[str, Any]) -> int:
    """The policy's answer ``a`` as an integer, or ``InvalidInputError``."""
    from .errors import InvalidInputError

    if isinstance(a, np.ndarray) and a.ndim == 0:
        a = a[()]  # what an SB3 model's predict returns for one observation
    if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)):
        raise InvalidInputError(
            f"the policy returned {a!r} at {obs}: expected the index of an action", "BadAction", {"obs": obs}
        )
    return int(a)


def _action(a: Any, obs: Dict[str, Any], mask: np.ndarray) -> int:
    """The policy's answer ``a`` as an allowed action index, or ``InvalidInputError``."""
    from .errors import InvalidInputError

    i = _index(a, obs)
    if not 0 <= i < len(mask) or not mask[i]:
        allowed = np.flatnonzero(mask).tolist()
        raise InvalidInputError(
            f"the policy chose action {i} at {obs}, which its state does not allow (allowed: {allowed})",
            "BadAction",
            {"obs": obs, "action": i},
        )
    return i


def evaluate_policy(
    game: _cirl.Game,
    policy: Union[Policy, np.ndarray],
    human: Union[_cirl.Human, str],
    *,
    belief: Optional[Union[_cirl.Human, str]] = None,
    features: Optional[Callable[[Any], Sequence[float]]] = None,
    episodes: int = 10_000,
    seed: int = 0,
) -> PolicyValue:
    """The value of ``policy`` against the simulated ``human`` (``cirl.Human.literal(β)``,
    ``cirl.Human.pedagogic(β)`` or ``"uniform"``), with the exact optimum for the same human
    model and the gap.

    ``policy`` is a table from :func:`tabulate`, or a callable ``policy(obs, mask)`` that
    returns an action index or a distribution over the union of robot actions; ``obs`` is
    ``cirl.gym``'s, with ``belief=`` and ``features=`` as there. A policy of the observation
    without the belief is certified exactly, by enumerating every episode (and, for a
    distribution, every action it may take), where that fits the work and memory budgets.
    Otherwise (a ``belief=`` observation, or a game too large to enumerate) the value is
    the mean discounted return of ``episodes`` episodes of a ``cirl.gym.VectorEnv`` seeded
    with ``seed`` (the same number of episodes from every copy), with its standard error. The optimum is ``None``
    where the exact solver passes its budget.

    Raises ``InvalidInputError`` for an answer that is neither an allowed action index nor
    a distribution over the allowed actions (NaN, a float, an action outside its state's
    mask), ``GameError`` for a table of the wrong shape; an exception the policy raises
    propagates.
    """
    from .errors import BudgetExceededError, ParameterError

    if episodes < 1:
        raise ParameterError(f"episodes must be at least 1, not {episodes}", "InvalidParameter", {})
    if belief is None:
        try:
            table = policy if isinstance(policy, np.ndarray) else tabulate(game, policy, features=features)
            dtype = np.float64 if table.ndim == 4 else np.int64
            value, values, optimum = _cirl.evaluate_table(game, np.ascontiguousarray(table, dtype=dtype), human)
            gap = None if optimum is None else optimum - value
            return PolicyValue(value=value, values=np.asarray(values), optimum=optimum, gap=gap)
        except BudgetExceededError:
            pass
    if isinstance(policy, np.ndarray):
        table = policy

        def policy(obs: Dict[str, Any], mask: np.ndarray) -> Any:
            return table[obs["turn"], obs["state"], obs["last_human"]]

    mean, se = _estimate(game, policy, human, belief, features, episodes, seed)
    try:
        optimum = _cirl.solve(game, human).expected if isinstance(human, _cirl.Human) else None
    except BudgetExceededError:
        optimum = None
    gap = None if optimum is None else optimum - mean
    return PolicyValue(value=mean, values=None, optimum=optimum, gap=gap, exact=False, std_error=se, episodes=episodes)


def _estimate(
    game: _cirl.Game,
    policy: Policy,
    human: Union[_cirl.Human, str],
    belief: Optional[Union[_cirl.Human, str]],
    features: Optional[Callable[[Any], Sequence[float]]],
    episodes: int,
    seed: int,
) -> Tuple[float, float]:
    """The mean discounted return of ``episodes`` episodes, the same number (within one)
    from every copy so that short episodes are not favoured, and its standard error."""
    from .gym import VectorEnv

    n = min(256, episodes)
    quota = [episodes // n + (1 if i < episodes % n else 0) for i in range(n)]
    env = VectorEnv(game, human, num_envs=n, seed=seed, belief=belief, features=features)
    rng = np.random.default_rng(seed)
    obs, info = env.reset()
    returns: List[float] = []
    done = np.zeros(n, dtype=int)
    acc, disc = np.zeros(n), np.ones(n)
    ended = np.zeros(n, dtype=bool)
    while (done < quota).any():
        # A copy that has just ended (its action is ignored) or met its quota plays its
        # first allowed action: any action outside the mask is refused.
        actions = info["action_mask"].argmax(axis=1).astype(np.int64)
        for i in range(n):
            if ended[i] or done[i] >= quota[i]:
                continue
            o = {k: (v[i] if k in ("belief", "features") else int(v[i])) for k, v in obs.items()}
            actions[i] = _sample(policy(o, info["action_mask"][i]), o, info["action_mask"][i], rng)
        obs, reward, term, trunc, info = env.step(actions)
        live = ~ended
        acc[live] += disc[live] * reward[live]
        disc[live] *= game.discount
        stop = (term | trunc) & live
        for k in np.flatnonzero(stop).tolist():
            if done[k] < quota[k]:
                returns.append(float(acc[k]))
                done[k] += 1
        acc[stop], disc[stop] = 0.0, 1.0
        ended = stop
    r = np.asarray(returns)
    return float(r.mean()), float(r.std(ddof=1) / math.sqrt(len(r))) if len(r) > 1 else 0.0


def _sample(a: Any, obs: Dict[str, Any], mask: np.ndarray, rng: np.random.Generator) -> int:
    """An action from the policy's answer: an index, or a draw from a distribution."""
    if (isinstance(a, (int, np.integer)) and not isinstance(a, (bool, np.bool_))) or (
        isinstance(a, np.ndarray) and a.ndim == 0
    ):
        return _action(a, obs, mask)
    p = _distribution(a, obs, mask)
    return int(rng.choice(len(p), p=p / p.sum()))


def _distribution(a: Any, obs: Dict[str, Any], mask: np.ndarray) -> np.ndarray:
    """The policy's answer as a distribution over the union of robot actions, checked."""
    from .errors import InvalidInputError

    try:
        p = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        p = np.full(1, np.nan)
    if p.shape != mask.shape or not np.all(np.isfinite(p)) or (p < 0).any() or abs(p.sum() - 1.0) > 1e-9:
        raise InvalidInputError(
            f"the policy returned {a!r} at {obs}: expected an action index or a distribution over "
            f"the {len(mask)} robot actions",
            "BadAction",
            {"obs": obs},
        )
    if (p[~mask] > 0).any():
        raise InvalidInputError(
            f"the policy's distribution at {obs} puts mass on actions its state does not allow",
            "BadAction",
            {"obs": obs},
        )
    return p
