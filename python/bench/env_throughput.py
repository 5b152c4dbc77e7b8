"""Steps per second of cirl.gym's environments on seed ChefWorld against the pedagogic
human at β = 5, without the belief observation, beside a plain-Python implementation of
the same environment in the same form: the vectorised environment (``VectorEnv``, N
copies stepped in one call, next-step autoreset) against a Python loop over N plain
copies, and the single environment (``Env``) against one plain copy in ``Env``'s form (a
dict observation, the mask in ``info``, a reset after each episode). The learner takes the
first action each state allows. It also times an environment of that form in Python that
does no work, and the learner's loop alone around a step that returns one prebuilt tuple:
the most that any single environment can reach in this loop.

The plain environment reads the same compiled tables and the same exact solution (from
their JSON) and plays the same human: her equilibrium policy while the robot follows the
solution's path, the time-indexed literal Boltzmann human after it leaves it
(``docs/semantics.md``). ``--check`` also compares the two environments' mean returns
under a random policy, within 4 standard errors.

Run: ``python python/bench/env_throughput.py [--num-envs 1024] [--steps 300] [--check]``.

OpenBLAS runs with one thread (``OPENBLAS_NUM_THREADS=1`` unless it is set): its idle
worker threads spin after a call, and on a 2-core machine they take a core from whichever
side is being timed, about halving both.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import time
from typing import Any, Dict, List, Optional, Tuple

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads OpenBLAS

import numpy as np  # noqa: E402

import cirl
import cirl.gym

BETA = 5.0


class Plain:
    """N copies of the environment in plain Python (lists, dicts, ``random``)."""

    def __init__(self, game: cirl.Game, num_envs: int, seed: int) -> None:
        sol = cirl.solve(game, cirl.Human.pedagogic(BETA))
        d = json.loads(sol.to_json())
        t = d["tables"]
        self.nt: int = t["num_objectives"]
        self.terminal: List[bool] = t["terminal"]
        self.nh: List[int] = t["n_human"]
        self.nr: List[int] = t["n_robot"]
        self.pair: List[int] = t["pair_offset"]
        self.rewards: List[float] = t["rewards"]
        self.toff: List[int] = t["trans_offset"]
        self.tnext: List[int] = t["trans_next"]
        self.tprob: List[float] = t["trans_prob"]
        self.prior: List[float] = t["prior"]
        self.gamma: float = t["discount"]
        self.horizon: int = t["horizon"]
        self.s0: int = t["initial"]
        self.nodes: List[Dict[str, Any]] = d["nodes"]
        self.root: int = d["root"]
        core = cirl._cirl.VecEnv(game, "uniform", 1)
        robot, human = core.robot_actions(), core.human_actions()
        states = game.states
        # Each state's actions as union indices, and back.
        self.robot_global = [[robot.index(a) for a in game.robot_actions(x)] for x in states]
        self.human_global = [[human.index(a) for a in game.human_actions(x)] for x in states]
        self.robot_local = [{g: i for i, g in enumerate(row)} for row in self.robot_global]
        self.width = len(robot)
        self.literal = self._literal()
        self.rng = random.Random(seed)
        n = num_envs
        self.n = n
        self.theta = [0] * n
        self.state = [0] * n
        self.turn = [0] * n
        self.last = [-1] * n
        self.node: List[Optional[int]] = [None] * n
        self.ended = [False] * n
        for i in range(n):
            self._reset(i)

    def _q(self, s: int, r: int, h: int, th: int) -> float:
        return self.rewards[(self.pair[s] + r * self.nh[s]) * self.nt + th * self.nh[s] + h]

    def _literal(self) -> List[List[List[List[List[float]]]]]:
        """``pi[t][s][r][θ]``: the literal human's policy over the state's human actions."""
        ns = len(self.terminal)
        v = [[0.0] * self.nt for _ in range(ns)]
        out: List[List[List[List[List[float]]]]] = [[] for _ in range(self.horizon)]
        for t in range(self.horizon - 1, -1, -1):
            vt = [[0.0] * self.nt for _ in range(ns)]
            pit: List[List[List[List[float]]]] = []
            for s in range(ns):
                rows: List[List[List[float]]] = []
                if self.terminal[s]:
                    pit.append(rows)
                    continue
                for r in range(self.nr[s]):
                    per: List[List[float]] = []
                    for th in range(self.nt):
                        q = []
                        for h in range(self.nh[s]):
                            p = self.pair[s] + r * self.nh[s] + h
                            cont = sum(
                                self.tprob[k] * v[self.tnext[k]][th] for k in range(self.toff[p], self.toff[p + 1])
                            )
                            q.append(self._q(s, r, h, th) + self.gamma * cont)
                        m = max(q)
                        e = [math.exp(BETA * (x - m)) for x in q]
                        z = sum(e)
                        pi = [x / z for x in e]
                        per.append(pi)
                        vt[s][th] = max(vt[s][th] if r else -math.inf, sum(a * b for a, b in zip(pi, q)))
                    rows.append(per)
                pit.append(rows)
            out[t] = pit
            v = vt
        return out

    def _draw(self, weights: List[float]) -> int:
        u, acc = self.rng.random() * sum(weights), 0.0
        for i, w in enumerate(weights):
            acc += w
            if u < acc:
                return i
        return len(weights) - 1

    def _reset(self, i: int) -> None:
        self.theta[i] = self._draw(self.prior)
        self.state[i], self.turn[i], self.last[i], self.node[i] = self.s0, 0, -1, self.root
        self.ended[i] = False

    def step_one(self, i: int, action: int) -> Tuple[float, bool]:
        """Copy i's step (or its reset after an ended episode): (reward, terminated)."""
        if self.ended[i]:
            self._reset(i)
            return 0.0, False
        s, t, th = self.state[i], self.turn[i], self.theta[i]
        r = self.robot_local[s].get(action)
        if r is None:
            raise ValueError(f"action {action} is not allowed in state {s}")
        node_id = self.node[i]
        node = self.nodes[node_id] if node_id is not None else None
        if node is not None and node["robot_action"] == r and node["state"] == s:
            data, nh, _ = node["human_policy"]
            pi = data[th * nh : (th + 1) * nh]
        else:
            node = None
            pi = self.literal[t][s][r][th]
        h = self._draw(pi)
        p = self.pair[s] + r * self.nh[s] + h
        k = self.toff[p] + self._draw(self.tprob[self.toff[p] : self.toff[p + 1]])
        nxt = self.tnext[k]
        reward = self._q(s, r, h, th)
        self.node[i] = None
        if node is not None:
            for c in node["children"]:
                if c["human_action"] == h and c["next_state"] == nxt:
                    self.node[i] = c["node"]
        self.last[i] = self.human_global[s][h]
        self.state[i], self.turn[i] = nxt, t + 1
        done = self.terminal[nxt] or self.turn[i] >= self.horizon
        self.ended[i] = done
        return reward, done

    def mask(self, i: int) -> np.ndarray:
        m = np.zeros(self.width, dtype=bool)
        if self.ended[i]:
            m[:] = True
        else:
            m[self.robot_global[self.state[i]]] = True
        return m

    def step(self, actions: np.ndarray) -> Tuple[Dict[str, np.ndarray], np.ndarray, np.ndarray, Dict[str, np.ndarray]]:
        """Every copy's step, in the vector environment's form."""
        rewards, term = np.zeros(self.n), np.zeros(self.n, dtype=bool)
        for i in range(self.n):
            rewards[i], term[i] = self.step_one(i, int(actions[i]))
        obs = {
            "state": np.array(self.state),
            "turn": np.array(self.turn),
            "last_human": np.array(self.last) + 1,
        }
        return obs, rewards, term, {"action_mask": np.stack([self.mask(i) for i in range(self.n)])}


class PlainEnv:
    """One plain copy in ``Env``'s form: a dict of ints as the observation, the mask in
    ``info``."""

    def __init__(self, game: cirl.Game, seed: int) -> None:
        self.p = Plain(game, 1, seed)
        self.masks = [np.isin(np.arange(self.p.width), row) for row in self.p.robot_global]
        self.ended = np.ones(self.p.width, dtype=bool)

    def _obs(self) -> Dict[str, int]:
        p = self.p
        return {"state": p.state[0], "turn": p.turn[0], "last_human": p.last[0] + 1}

    def reset(self) -> Tuple[Dict[str, int], Dict[str, np.ndarray]]:
        self.p._reset(0)
        return self._obs(), {"action_mask": self.masks[self.p.state[0]].copy()}

    def step(self, action: int) -> Tuple[Dict[str, int], float, bool, bool, Dict[str, np.ndarray]]:
        reward, done = self.p.step_one(0, action)
        mask = self.ended.copy() if done else self.masks[self.p.state[0]].copy()
        return self._obs(), reward, done, False, {"action_mask": mask}


class Floor:
    """The cheapest environment in ``Env``'s form written in Python: constant answers,
    fresh dicts and a fresh mask at each step, episodes of the game's horizon (which is
    how long every episode of this learner lasts on seed ChefWorld)."""

    def __init__(self, game: cirl.Game) -> None:
        self.mask = np.ones(len(cirl._cirl.VecEnv(game, "uniform", 1).robot_actions()), dtype=bool)
        self.horizon = game.horizon or 1
        self.turn = 0

    def reset(self) -> Tuple[Dict[str, int], Dict[str, np.ndarray]]:
        self.turn = 0
        return {"state": 0, "turn": 0, "last_human": 0}, {"action_mask": self.mask.copy()}

    def step(self, action: int) -> Tuple[Dict[str, int], float, bool, bool, Dict[str, np.ndarray]]:
        self.turn += 1
        done = self.turn >= self.horizon
        return {"state": 0, "turn": self.turn, "last_human": 0}, 0.0, done, False, {"action_mask": self.mask.copy()}


class Constant:
    """A step that returns one prebuilt tuple and never ends: what the learner's loop
    alone costs. No environment, in Python or in Rust, steps faster than this in it."""

    def __init__(self, game: cirl.Game) -> None:
        mask = np.ones(len(cirl._cirl.VecEnv(game, "uniform", 1).robot_actions()), dtype=bool)
        self.out = ({"state": 0, "turn": 0, "last_human": 0}, 0.0, False, False, {"action_mask": mask})

    def reset(self) -> Tuple[Dict[str, int], Dict[str, np.ndarray]]:
        return self.out[0], self.out[4]

    def step(self, action: int) -> Tuple[Dict[str, int], float, bool, bool, Dict[str, np.ndarray]]:
        return self.out


def one_episode_at_a_time(env: Any) -> Any:
    """``env``'s step as ``rate`` calls it, with a reset after each episode (as a
    single-environment learner does)."""

    def step(action: np.ndarray) -> Tuple[Any, ...]:
        out: Tuple[Any, ...] = env.step(int(action))
        if out[2] or out[3]:
            _, info = env.reset()
            return (*out[:4], info)
        return out

    return step


class Timed:
    """An environment's ``step(actions) -> (..., info)`` as the learner calls it, taking
    the first allowed action, with its current mask kept between timings."""

    def __init__(self, step: Any, first_mask: np.ndarray, steps: int, per_call: int) -> None:
        self.step, self.mask, self.steps, self.per_call = step, first_mask, steps, per_call
        self.best = 0.0

    def run(self) -> None:
        """Times ``steps`` calls after a tenth as many untimed ones (which warm the caches
        for this environment, as a learner's loop keeps them); ``best`` is the highest
        rate in steps per second so far."""
        mask = self.mask
        for k in range(self.steps // 10 + self.steps):
            if k == self.steps // 10:
                start = time.perf_counter()
            info = self.step(mask.argmax(axis=-1))[-1]
            mask = info["action_mask"]
        self.best = max(self.best, self.steps * self.per_call / (time.perf_counter() - start))
        self.mask = mask


def best_of(rounds: int, *timed: Timed) -> List[float]:
    """The best rate of each, timed in turn ``rounds`` times (alternating, so that a
    machine whose speed drifts affects every side alike)."""
    for _ in range(rounds):
        for t in timed:
            t.run()
    return [t.best for t in timed]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--num-envs", type=int, default=1024)
    p.add_argument("--steps", type=int, default=300, help="vector steps (each steps every copy)")
    p.add_argument("--check", action="store_true", help="compare the two environments' mean returns")
    a = p.parse_args()
    game = cirl.Game.builtin("chefworld")
    human = cirl.Human.pedagogic(BETA)
    n = a.num_envs

    vec = cirl.gym.VectorEnv(game, human, num_envs=n, seed=1)
    plain = Plain(game, n, 1)
    v, pv = best_of(
        3,
        Timed(vec.step, vec.reset()[1]["action_mask"], a.steps, n),
        Timed(plain.step, np.stack([plain.mask(i) for i in range(n)]), max(1, a.steps // 10), n),
    )

    single = cirl.gym.Env(game, human, seed=1)
    one, floor, constant = PlainEnv(game, 1), Floor(game), Constant(game)
    timed = [Timed(one_episode_at_a_time(e), e.reset()[1]["action_mask"], 100_000, 1) for e in (single, one, floor, constant)]
    s, ps, fs, cs = best_of(3, *timed)

    def uniform(turn: int, state: Any, robot: Any, objective: Any, actions: List[Any]) -> List[float]:
        return [1.0 / len(actions)] * len(actions)

    with_python = cirl.gym.VectorEnv(game, uniform, num_envs=n, seed=1)
    (vp,) = best_of(3, Timed(with_python.step, with_python.reset()[1]["action_mask"], max(1, a.steps // 30), n))
    print(f"VectorEnv, N = {n}: {v:,.0f} steps/s; plain Python, a loop over {n} copies: {pv:,.0f} steps/s ({v / pv:.0f}×)")
    print(f"VectorEnv, N = {n}, a Python human (uniform): {vp:,.0f} steps/s")
    print(f"Env: {s:,.0f} steps/s; plain Python, one copy: {ps:,.0f} steps/s ({s / ps:.1f}×)")
    print(f"an Env in Python that does nothing, in the same loop: {fs:,.0f} steps/s ({fs / ps:.1f}× the plain one)")
    print(f"the loop alone (a step returning one prebuilt tuple): {cs:,.0f} steps/s ({cs / ps:.1f}× the plain one)")

    if a.check:
        # The same environment: mean returns under a random policy agree.
        rng = np.random.default_rng(0)
        episodes = 20_000
        rust = cirl.gym.VectorEnv(game, human, num_envs=256, seed=3)
        py = Plain(game, 256, 3)
        results = []
        for env_step, mask0 in ((rust.step, rust.reset()[1]["action_mask"]), (py.step, np.stack([py.mask(i) for i in range(256)]))):
            returns: List[float] = []
            acc = np.zeros(256)
            mask = mask0
            while len(returns) < episodes:
                choice = np.array([rng.choice(np.flatnonzero(m)) for m in mask])
                out = env_step(choice)
                reward, term, info = out[1], out[2], out[-1]
                acc += reward
                for i in np.flatnonzero(term):
                    returns.append(float(acc[i]))
                    acc[i] = 0.0
                mask = info["action_mask"]
            results.append((np.mean(returns), np.std(returns) / math.sqrt(len(returns))))
        (m1, e1), (m2, e2) = results
        z = abs(m1 - m2) / math.hypot(e1, e2)
        print(f"mean return, random robot: Rust {m1:.4f} ± {e1:.4f}, plain Python {m2:.4f} ± {e2:.4f} (z = {z:.2f})")
        if z > 4:
            raise SystemExit("the two environments differ")


if __name__ == "__main__":
    main()
