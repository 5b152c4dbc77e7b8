"""Steps per second of cirl.gym's environments on seed ChefWorld against the pedagogic
human at β = 5, without the belief observation: the vectorised environment
(``VectorEnv``, N copies stepped in one call, Gymnasium's next-step autoreset) and the
single one (``Env``). The learner takes the first action each state allows.

Run: ``python python/bench/env_throughput.py [--num-envs 1024] [--steps 300]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import cirl
import cirl.gym


def vector(num_envs: int, steps: int) -> float:
    env = cirl.gym.VectorEnv(cirl.Game.builtin("chefworld"), cirl.Human.pedagogic(5.0), num_envs=num_envs, seed=1)
    _, info = env.reset()
    start = time.perf_counter()
    for _ in range(steps):
        _, _, _, _, info = env.step(info["action_mask"].argmax(axis=1))
    return steps * num_envs / (time.perf_counter() - start)


def single(steps: int) -> float:
    env = cirl.gym.Env(cirl.Game.builtin("chefworld"), cirl.Human.pedagogic(5.0), seed=1)
    _, info = env.reset()
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(int(info["action_mask"].argmax()))
        if terminated or truncated:
            _, info = env.reset()
    return steps / (time.perf_counter() - start)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--num-envs", type=int, default=1024)
    p.add_argument("--steps", type=int, default=300, help="vector steps (each steps every copy)")
    a = p.parse_args()
    v = max(vector(a.num_envs, a.steps) for _ in range(3))
    s = max(single(100_000) for _ in range(3))
    print(f"VectorEnv, N = {a.num_envs}: {v:,.0f} steps/s (best of 3)")
    print(f"Env: {s:,.0f} steps/s (best of 3)")


if __name__ == "__main__":
    main()
