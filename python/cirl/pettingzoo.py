"""Every cirl game as a two-agent PettingZoo AEC environment, stepped in Rust.

Both sides are agents, in the game's own turn order: at each turn the ``"robot"`` acts,
then the ``"human"`` acts, seeing the robot's action and the true objective θ (drawn from
the prior at each reset), and the game moves on. The game is cooperative: both agents get
the reward ``r(s, a_H, a_R; θ)`` of the turn, when the human has acted. Conventions can be
learned from both sides.

Each agent's observation is a dict with ``"observation"``, an int64 vector, and
``"action_mask"``, an int8 mask over its action space (the union of that side's actions
over the states, in the game's order):

- robot: ``[state, turn, last_human]``, ``last_human`` 0 at the first turn, else 1 + the
  index of her last action in ``env.human_actions``;
- human: ``[state, turn, objective, robot_action]``, the robot's action of this turn.

The episode ends for both in a terminal state or at the horizon (``terminations``), or
at ``max_turns`` (``truncations``).

>>> import cirl, cirl.pettingzoo
>>> env = cirl.pettingzoo.env(cirl.Game.builtin("table1"))
>>> env.reset(seed=0)
>>> env.agent_selection
'robot'
"""

from __future__ import annotations

import operator
import secrets
from typing import Any, Dict, List, Optional

import numpy as np
from gymnasium import spaces
from pettingzoo import AECEnv  # type: ignore[import-untyped]

from . import _cirl
from .errors import InvalidInputError
from .gym import _seed

__all__ = ["CirlAEC", "env"]


def env(game: _cirl.Game, *, seed: Optional[int] = None, max_turns: Optional[int] = None) -> CirlAEC:
    """The two-agent environment of ``game``, its generators seeded with ``seed`` (default
    fresh entropy; ``reset(seed=...)`` seeds again), its episodes cut (``truncations``)
    after ``max_turns`` turns if given: for a game without a horizon, or to shorten one."""
    return CirlAEC(game, seed=seed, max_turns=max_turns)


class CirlAEC(AECEnv):  # type: ignore[misc]
    """The robot and the human of ``game`` as the agents of an AEC environment."""

    metadata: Dict[str, Any] = {"name": "cirl_v0", "render_modes": [], "is_parallelizable": False}

    def __init__(self, game: _cirl.Game, *, seed: Optional[int] = None, max_turns: Optional[int] = None) -> None:
        super().__init__()
        self._seed = secrets.randbits(63) if seed is None else _seed(seed)
        self._fresh = True  # the first reset without a seed starts from this seed
        self._core = _cirl.VecEnv(game, "agent", 1, self._seed, None, max_turns)
        self._game = game
        self.robot_actions: List[Any] = self._core.robot_actions()
        self.human_actions: List[Any] = self._core.human_actions()
        self.discount: float = game.discount
        n, t, nr, nh = game.num_states, self._core.max_turns, len(self.robot_actions), len(self.human_actions)
        nt = len(game.objectives)
        self.possible_agents = ["robot", "human"]
        self._observation_spaces = {
            "robot": spaces.Dict(
                {
                    "observation": spaces.MultiDiscrete([n, t + 1, nh + 1]),
                    "action_mask": spaces.Box(0, 1, (nr,), dtype=np.int8),
                }
            ),
            "human": spaces.Dict(
                {
                    "observation": spaces.MultiDiscrete([n, t + 1, nt, nr]),
                    "action_mask": spaces.Box(0, 1, (nh,), dtype=np.int8),
                }
            ),
        }
        self._action_spaces = {"robot": spaces.Discrete(nr), "human": spaces.Discrete(nh)}
        self._a = np.zeros(1, dtype=np.int64)
        self._robot_action = 0
        self.agents: List[str] = []

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space[Any]:
        return self._action_spaces[agent]

    def reset(self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> None:
        if seed is None and self._fresh:
            seed = self._seed
        self._fresh = False
        self._core.reset(None if seed is None else _seed(seed))
        self._robot_action = 0
        self.agents = list(self.possible_agents)
        self.rewards = {a: 0.0 for a in self.agents}
        self._cumulative_rewards = {a: 0.0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos: Dict[str, Dict[str, Any]] = {a: {} for a in self.agents}
        self.agent_selection = "robot"

    def observe(self, agent: str) -> Dict[str, np.ndarray]:
        c = self._core
        states, turns, last, masks = c.states, c.turns, c.last_human, c.masks
        if agent == "robot":
            obs = np.array([states[0], turns[0], last[0] + 1], dtype=np.int64)
            mask = masks[0].astype(np.int8)
        else:
            theta = self._core.objectives()[0]
            obs = np.array([states[0], turns[0], theta, self._robot_action], dtype=np.int64)
            mask = np.array(self._core.human_mask(0), dtype=np.int8)
        done = self.terminations.get(agent, False) or self.truncations.get(agent, False)
        if done:
            mask = np.zeros_like(mask)
        return {"observation": obs, "action_mask": mask}

    def step(self, action: Any) -> None:
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        try:
            a = operator.index(action)
        except TypeError:
            raise InvalidInputError(f"the action must be an integer index, not {action!r}", "BadAction", {}) from None
        self._cumulative_rewards[agent] = 0.0
        if agent == "robot":
            mask = self._core.masks[0]
            if not 0 <= a < len(mask) or not mask[a]:
                allowed = np.flatnonzero(mask).tolist()
                raise InvalidInputError(
                    f"robot action {a} is not allowed in this state (allowed: {allowed})", "IdOutOfRange", {}
                )
            self._robot_action = a
            self.rewards = {x: 0.0 for x in self.agents}
            self.agent_selection = "human"
        else:
            self._core.set_human_action(0, a)
            self._a[0] = self._robot_action
            self._core.step(self._a)
            r = float(self._core.rewards[0])
            term, trunc = self._core.terminated, self._core.truncated
            self.rewards = {x: r for x in self.agents}
            for x in self.agents:
                self.terminations[x] = bool(term[0])
                self.truncations[x] = bool(trunc[0])
            self.agent_selection = "robot"
        self._accumulate_rewards()

    def render(self) -> None:
        return None

    def close(self) -> None:
        return None
