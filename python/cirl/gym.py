"""Every cirl game as a Gymnasium environment, stepped in Rust.

The robot is the learner; the human is simulated (``cirl.Human.literal(β)``, the exact
pedagogic equilibrium ``cirl.Human.pedagogic(β)``, ``"uniform"``, or a Python function
``human(turn, state, robot_action, objective, human_actions) -> probabilities`` in the
game's labels, called with the GIL at every turn) and knows the true objective θ, drawn from the game's prior at each reset. A step plays one turn: the robot's
action ``a_R``, her answer ``a_H ~ π_H(· | t, s, a_R; θ)``, nature's next state, and the
reward ``r(s, a_H, a_R; θ)`` (undiscounted: the learner applies its own γ; the game's is
``env.discount``).

Observations are a ``Dict``:

- ``"state"``: the state's index, ``Discrete(num_states)``;
- ``"turn"``: the turn, ``Discrete(horizon + 1)``;
- ``"last_human"``: 0 at the first turn, else 1 + the index of her last action in
  ``env.human_actions``, ``Discrete(len(human_actions) + 1)``;
- ``"belief"`` (with ``belief=``): the robot's exact Bayesian belief over Θ (eq. 2) under
  the model ``belief`` (a ``cirl.Human`` or ``"uniform"``), ``Box(0, 1, (|Θ|,))``;
- ``"features"`` (with ``features=``): ``features(state)`` of the game's state label, a
  fixed number of float32s, computed once for every state when the environment is built.

The action space is ``Discrete(len(env.robot_actions))``: action ``i`` is the i-th robot
action of the union of the game's robot actions, in the game's order. A state's own
actions are its mask: ``env.action_masks()`` (what sb3-contrib's ``MaskablePPO`` reads)
and ``info["action_mask"]``. An action outside the mask raises
:class:`cirl.InvalidInputError`, as does a step after the episode ended.

The episode ends (``terminated``) in a terminal state or at the game's horizon; the turn
is part of the observation, so the horizon is part of the task, not a time limit.

>>> import cirl, cirl.gym
>>> env = cirl.gym.Env(cirl.Game.builtin("table1"), cirl.Human.pedagogic(5.0))
>>> obs, info = env.reset(seed=1)
>>> obs["turn"], env.robot_actions
(0, ['wait', 'add 0', 'add 1', 'add 2'])
>>> done = False
>>> while not done:  # the first action each state allows
...     obs, reward, terminated, truncated, info = env.step(int(info["action_mask"].argmax()))
...     done = terminated or truncated
>>> obs["turn"]
2
"""

from __future__ import annotations

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import operator
import secrets

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space

from . import _cirl
from .errors import InvalidInputError, ParameterError

__all__ = ["Env", "VectorEnv"]

_HumanSpec = Union[_cirl.Human, str, Callable[[int, Any, Any, Any, List[Any]], Sequence[float]]]
# The model of the human behind the belief observation.
_ModelSpec = Union[_cirl.Human, str]


def _seed(seed: Any) -> int:
    """A seed as the generators take it: an integer in [0, 2^64), or ``ParameterError``."""
    try:
        s = operator.index(seed)
    except TypeError:
        s = -1
    if isinstance(seed, (bool, np.bool_)) or not 0 <= s < 2**64:
        raise ParameterError(f"a seed must be an integer in [0, 2^64), not {seed!r}", "InvalidParameter", {})
    return s


def _index(action: Any) -> int:
    """An action as an int64 index, or ``InvalidInputError`` (a bool, a float or an int
    past int64 is not one; a negative one is refused where it is played)."""
    try:
        if isinstance(action, (bool, np.bool_)):
            raise TypeError
        a = operator.index(action)
    except TypeError:
        raise InvalidInputError(
            f"the action must be an integer index into robot_actions, not {action!r}", "BadAction", {}
        ) from None
    if not -(2**63) <= a < 2**63:
        raise InvalidInputError(f"the action {a} is not an index into robot_actions", "BadAction", {})
    return a


class _Core:
    """N copies of the game in Rust and the numpy arrays they are stepped into."""

    def __init__(
        self,
        game: _cirl.Game,
        human: _HumanSpec,
        num_envs: int,
        seed: Optional[int],
        belief: Optional[_ModelSpec],
        features: Optional[Callable[[Any], Sequence[float]]] = None,
        max_turns: Optional[int] = None,
    ) -> None:
        if isinstance(human, str) and human == "agent":
            raise ParameterError(
                'human="agent" is the two-agent form: use cirl.pettingzoo.env', "InvalidParameter", {}
            )
        # The user's features of each state, computed once (a function of the state alone),
        # and checked before the copies are built.
        self.features: Optional[np.ndarray] = None
        if features is not None:
            rows = [np.asarray(features(x), dtype=np.float32).reshape(-1) for x in game.states]
            if len({r.shape for r in rows}) != 1 or not all(np.isfinite(r).all() for r in rows):
                raise ParameterError(
                    "features must return the same number of finite floats for every state",
                    "InvalidParameter",
                    {},
                )
            self.features = np.stack(rows)
        # No seed: fresh entropy, so that unseeded environments differ (Gymnasium's rule).
        self.seed = secrets.randbits(63) if seed is None else _seed(seed)
        self.env = _cirl.VecEnv(game, human, num_envs, self.seed, belief, max_turns)
        # The first reset without a seed starts from the seed given here, as a reset with
        # it would (construction has already started an episode).
        self.fresh = True
        self.game = game
        self.robot_actions: List[Any] = self.env.robot_actions()
        self.human_actions: List[Any] = self.env.human_actions()
        # The arrays the Rust copies are written into (they stay the same objects).
        e = self.env
        self.states, self.turns, self.last_human = e.states, e.turns, e.last_human
        self.rewards, self.terminated, self.truncated, self.masks = e.rewards, e.terminated, e.truncated, e.masks
        self.beliefs = e.beliefs

    def seed_of(self, seed: Any) -> Any:
        """The seed of a reset: the one given, or at the first reset the construction's
        (construction has already started an episode with it)."""
        if seed is None and self.fresh:
            seed = self.seed
        self.fresh = False
        return seed

    def with_features(self, obs: Dict[str, Any]) -> Dict[str, Any]:
        """One copy's observation with its state's features, if the environment has them."""
        if self.features is not None:
            obs["features"] = self.features[obs["state"]].copy()
        return obs

    def reset(self, seed: Optional[Union[int, List[int]]]) -> None:
        seed = self.seed_of(seed)
        if isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [_seed(x) for x in seed]
            if len(seeds) != len(self.states):
                raise ParameterError(
                    f"{len(seeds)} seeds for {len(self.states)} copies: give one per copy, or one int",
                    "InvalidParameter",
                    {},
                )
            self.env.reset(seeds=seeds)
        else:
            self.env.reset(None if seed is None else _seed(seed))

    def step(self, actions: Any) -> None:
        a = np.asarray(actions)
        if not np.issubdtype(a.dtype, np.integer):
            raise InvalidInputError(
                f"actions must be integer indices into robot_actions, not {a.dtype} {actions!r}", "BadAction", {}
            )
        self.env.step(np.ascontiguousarray(a, dtype=np.int64).reshape(-1))

    def observation_space(self) -> spaces.Dict:
        horizon = self.env.max_turns
        d: Dict[str, spaces.Space[Any]] = {
            "state": spaces.Discrete(self.game.num_states),
            "turn": spaces.Discrete(horizon + 1),
            "last_human": spaces.Discrete(len(self.human_actions) + 1),
        }
        if self.beliefs is not None:
            d["belief"] = spaces.Box(0.0, 1.0, (len(self.game.objectives),), dtype=np.float64)
        if self.features is not None:
            # Every state's features are known: the box is their range.
            f = self.features
            d["features"] = spaces.Box(f.min(axis=0), f.max(axis=0), (f.shape[1],), dtype=np.float32)
        return spaces.Dict(d)

    def observations(self) -> Dict[str, Any]:
        """Every copy's observation, batched."""
        obs: Dict[str, Any] = {
            "state": self.states.copy(),
            "turn": self.turns.copy(),
            "last_human": self.last_human + 1,
        }
        if self.beliefs is not None:
            obs["belief"] = self.beliefs.copy()
        if self.features is not None:
            obs["features"] = self.features[self.states]
        return obs


class Env(gymnasium.Env):
    """One episode at a time of ``game`` against the simulated ``human``.

    - ``human``: ``cirl.Human.literal(β)``, ``cirl.Human.pedagogic(β)`` (the exact
      equilibrium, solved once), ``"uniform"`` or a Python function (see the module), whose
      exceptions propagate from ``reset`` or ``step``;
    - ``seed``: the first episode's (default fresh entropy); ``reset(seed=...)`` seeds again;
    - ``belief``: the model of the human whose exact belief is part of the observation;
    - ``features``: a function of the state label, the observation's ``"features"``;
    - ``max_turns``: cut episodes after that many turns (``truncated``), for a game without
      a horizon or to shorten one.
    """

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        game: _cirl.Game,
        human: _HumanSpec,
        *,
        seed: Optional[int] = None,
        belief: Optional[_ModelSpec] = None,
        features: Optional[Callable[[Any], Sequence[float]]] = None,
        max_turns: Optional[int] = None,
    ) -> None:
        self._core = _Core(game, human, 1, seed, belief, features, max_turns)
        self.observation_space = self._core.observation_space()
        self.action_space = spaces.Discrete(len(self._core.robot_actions))
        self.discount: float = game.discount
        self.robot_actions = self._core.robot_actions
        self.human_actions = self._core.human_actions
        self._done = True
        # One copy stepped by the core's own single step (it returns the whole tuple).
        self._step = self._core.env.step_one
        self._state = 0

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, Any], Dict[str, Any]]:
        super().reset(seed=None if seed is None else _seed(seed))
        obs, info = self._core.env.reset_one(self._core.seed_of(seed))
        self._done = False
        self._state = obs["state"]
        return self._core.with_features(obs), info

    def step(self, action: Any) -> Tuple[Dict[str, Any], float, bool, bool, Dict[str, Any]]:
        if self._done:
            raise InvalidInputError(
                "the episode has ended: call reset() before the next step", "EpisodeOver", {}
            )
        if type(action) is not int or not -(2**63) <= action < 2**63:
            action = _index(action)
        obs, reward, terminated, truncated, info = self._step(action)
        self._done = terminated or truncated
        self._state = obs["state"]
        return self._core.with_features(obs), reward, terminated, truncated, info

    def action_masks(self) -> np.ndarray:
        """The current state's mask over ``robot_actions`` (all true once the episode ended)."""
        if self._done:
            return np.ones(len(self.robot_actions), dtype=bool)
        return np.array(self._core.env.state_mask(self._state), dtype=bool)

    def objective(self) -> Any:
        """The true objective of the current episode (the game's label)."""
        return self._core.env.objective_labels()[self._core.env.objectives()[0]]


class VectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of ``game`` against the simulated ``human``, stepped in one call
    in Rust with the GIL released. Copy ``i`` is seeded with ``cirl::env::copy_seed(seed,
    i)`` (a mix of the two; no seed: fresh entropy); a list of seeds given to ``reset``
    seeds copy ``i`` as a single environment reset with ``seed[i]``. A copy whose
    episode ended is reset on its next step, whose action is ignored (Gymnasium's
    next-step autoreset): that step returns the new episode's first observation, reward
    0 and neither flag. ``infos["action_mask"]`` has each copy's mask."""

    metadata: Dict[str, Any] = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        game: _cirl.Game,
        human: _HumanSpec,
        num_envs: int = 1,
        *,
        seed: Optional[int] = None,
        belief: Optional[_ModelSpec] = None,
        features: Optional[Callable[[Any], Sequence[float]]] = None,
        max_turns: Optional[int] = None,
    ) -> None:
        self._core = _Core(game, human, num_envs, seed, belief, features, max_turns)
        self.num_envs = num_envs
        self.single_observation_space = self._core.observation_space()
        self.single_action_space = spaces.Discrete(len(self._core.robot_actions))
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.discount: float = game.discount
        self.robot_actions = self._core.robot_actions
        self.human_actions = self._core.human_actions

    def reset(
        self, *, seed: Optional[Union[int, List[int]]] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, Any], Dict[str, Any]]:
        self._core.reset(seed)
        return self._core.observations(), {"action_mask": self._core.masks.copy()}

    def step(self, actions: Any) -> Tuple[Dict[str, Any], np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        c = self._core
        c.step(actions)
        return (
            c.observations(),
            c.rewards.copy(),
            c.terminated.copy(),
            c.truncated.copy(),
            {"action_mask": c.masks.copy()},
        )

    def action_masks(self) -> np.ndarray:
        """Each copy's mask over ``robot_actions``, one row per copy."""
        masks: np.ndarray = self._core.masks.copy()
        return masks
