"""Train Stable-Baselines3's MaskablePPO in cirl.gym, and certify the learned robot exactly.

The same task as ``learn_table1.py``: the robot learns against the pedagogic human at
β = 5 (the exact equilibrium's human) on Table 1 and on seed ChefWorld, observing
(turn, state, the human's last action) through ``cirl.gym.Env``'s Dict space, which
SB3's ``MultiInputPolicy`` one-hot encodes. The action mask reaches the learner through
``Env.action_masks()``, as sb3-contrib reads it. After training, both of the network's
policies are certified with ``cirl.evaluate_policy``: its greedy policy (the most likely
action) and its stochastic policy (the network's distribution, enumerated exactly), beside
the exact optimum (0.9727 on Table 1, the paper's CIRL cell) and the literal robot's value
against the same human (the IRL baseline).

Needs torch, stable-baselines3 and sb3-contrib (not part of ``cirl[rl]``; CI does not run
this example). Run: ``python python/examples/ppo_table1.py [--steps 200000] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Callable, Dict

import gymnasium
import numpy as np
import torch
from sb3_contrib import MaskablePPO
from stable_baselines3.common.vec_env import DummyVecEnv

import cirl
import cirl.gym

BETA = 5.0


def train(name: str, steps: int, seed: int, num_envs: int) -> None:
    game = cirl.Game.builtin(name)
    human = cirl.Human.pedagogic(BETA)
    def make(i: int) -> Callable[[], gymnasium.Env[Any, Any]]:
        return lambda: cirl.gym.Env(game, human, seed=seed * 1000 + i)

    envs = DummyVecEnv([make(i) for i in range(num_envs)])
    model = MaskablePPO(
        "MultiInputPolicy",
        envs,
        gamma=game.discount,
        n_steps=256,
        batch_size=256,
        ent_coef=0.01,
        seed=seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    seconds = time.perf_counter() - start

    def distribution(obs: Dict[str, Any], mask: np.ndarray) -> np.ndarray:
        tensor, _ = model.policy.obs_to_tensor({k: np.asarray(v) for k, v in obs.items()})
        with torch.no_grad():
            dist = model.policy.get_distribution(tensor, action_masks=mask[None, :])
        assert isinstance(dist.distribution, torch.distributions.Categorical)
        p = dist.distribution.probs[0].double().numpy()
        p[~mask] = 0.0
        out: np.ndarray = p / p.sum()
        return out

    def greedy(obs: Dict[str, Any], mask: np.ndarray) -> int:
        return int(np.argmax(np.where(mask, distribution(obs, mask), -1.0)))

    det = cirl.evaluate_policy(game, greedy, human)
    sto = cirl.evaluate_policy(game, distribution, human)
    literal = cirl.solve(game, cirl.Human.literal(BETA)).evaluate("pedagogic", BETA).expected
    assert det.optimum is not None
    assert det.exact and sto.exact and det.gap is not None and sto.gap is not None
    print(
        f"{name}: {steps} steps in {seconds:.0f} s; greedy {det.value:.4f} (gap {det.gap:.1e}), "
        f"stochastic {sto.value:.4f} (gap {sto.gap:.1e}), optimum {det.optimum:.4f}, literal robot {literal:.4f}"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=200_000)
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--game", choices=["table1", "chefworld", "both"], default="both")
    a = p.parse_args()
    torch.set_num_threads(1)
    for name in ("table1", "chefworld") if a.game == "both" else (a.game,):
        train(name, a.steps, a.seed, a.num_envs)


if __name__ == "__main__":
    main()
