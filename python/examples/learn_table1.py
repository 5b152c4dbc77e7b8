"""Learn a robot policy in cirl.gym with a Q table, and certify it exactly.

The learner sees the environment's observation without the belief, (turn, state, the
human's last action), and keeps a Q table over it, masked to each state's actions. It
learns by Monte Carlo control: each episode explores at one turn at most (less and less
often), and each cell from that turn on moves towards the return that followed, which was
the greedy policy's.
Bootstrapped targets (Q-learning) stall here at the literal robot's value on seed
ChefWorld: the pedagogic human teaches only while the robot stays on her equilibrium's
path, which the observation does not show, so the observation is not a Markov state. It
trains against the pedagogic human at β = 5 (the exact equilibrium's human) on Table 1 and
on seed ChefWorld, in a vectorised environment stepped in Rust. Every few thousand episodes
its greedy policy's exact value is computed by enumeration (cirl.evaluate_policy) and
printed beside the exact optimum (0.9727 on Table 1, the paper's CIRL cell) and the
literal robot's value against the same human (the IRL baseline). The learning curve is
drawn as an SVG.

Run: ``python python/examples/learn_table1.py [--episodes 60000] [--svg curve.svg]``.
"""

from __future__ import annotations

import argparse
import math
from typing import List, Tuple

import numpy as np

import cirl
import cirl.gym

BETA = 5.0


def greedy(q: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """The masked argmax of Q over the last axis (``masks`` broadcast to ``q``)."""
    best: np.ndarray = np.where(masks, q, -np.inf).argmax(axis=-1)
    return best


def learn(
    name: str, episodes: int, num_envs: int, seed: int, checkpoints: int
) -> Tuple[List[Tuple[int, float]], float, float, float]:
    game = cirl.Game.builtin(name)
    human = cirl.Human.pedagogic(BETA)
    env = cirl.gym.VectorEnv(game, human, num_envs=num_envs, seed=seed)
    horizon, ns = game.horizon, game.num_states
    nh, na = len(env.human_actions) + 1, len(env.robot_actions)
    assert horizon is not None
    # Each state's mask, for the greedy table (a state's mask is the same at every turn).
    index = {a: i for i, a in enumerate(env.robot_actions)}
    state_masks = np.zeros((ns, na), dtype=bool)
    for s, label in enumerate(game.states):
        for a in game.robot_actions(label):
            state_masks[s, index[a]] = True
        if not state_masks[s].any():
            state_masks[s] = True  # a terminal state: never played
    q = np.ones((horizon, ns, nh, na))  # optimistic: the rewards here are at most 1
    visits = np.zeros_like(q)
    rng = np.random.default_rng(seed)
    gamma = game.discount

    def table() -> np.ndarray:
        return greedy(q, state_masks[None, :, None, :])

    obs, info = env.reset(seed=seed)
    ended = np.zeros(num_envs, dtype=bool)
    # Each copy's episode so far: its cells (turn, state, last human, action) and rewards.
    trail = np.zeros((num_envs, horizon, 4), dtype=np.int64)
    rewards = np.zeros((num_envs, horizon))
    # Each episode explores at one turn at most, drawn at its start (-1: none): the
    # pedagogic human teaches only while the robot stays on her equilibrium's path, so an
    # exploring step changes what the rest of the episode shows.
    explore_at = np.full(num_envs, -1)

    def draw(which: np.ndarray, eps: float) -> None:
        n = int(which.sum())
        turns = rng.integers(0, horizon, n)
        explore_at[which] = np.where(rng.random(n) < eps, turns, -1)

    draw(np.ones(num_envs, dtype=bool), 1.0)
    done_episodes, curve = 0, []
    every = max(1, episodes // checkpoints)
    next_check = every
    while done_episodes < episodes:
        t, s, h, mask = obs["turn"], obs["state"], obs["last_human"], info["action_mask"]
        eps = max(0.2, 1.0 - done_episodes / (0.5 * episodes))
        explore = explore_at == t
        noise = np.where(mask, rng.random(mask.shape), -1.0).argmax(axis=1)
        # A copy that has just ended shows its final turn (= the horizon); its action is
        # ignored (the step resets it), so any row of Q will do.
        actions = np.where(explore, noise, greedy(q[np.minimum(t, horizon - 1), s, h], mask))
        obs, reward, term, trunc, info = env.step(actions)
        live = ~ended  # a copy that ended last step was reset by this one: nothing to learn
        rows = np.flatnonzero(live)
        k = t[rows]
        trail[rows, k] = np.stack([t[rows], s[rows], h[rows], actions[rows]], axis=1)
        rewards[rows, k] = reward[rows]
        stop = term | trunc
        # Monte Carlo: at an episode's end, each of its cells from the exploring turn on
        # (all of them if it did not explore) moves towards the discounted return from it,
        # which then followed the greedy policy. No bootstrapping: the human's answers
        # depend on the robot's whole path, which the observation does not show.
        for c in np.flatnonzero(stop & live):
            n = int(t[c]) + 1
            ret = 0.0
            for j in range(n - 1, max(int(explore_at[c]), 0) - 1, -1):
                ret = rewards[c, j] + gamma * ret
                cell = tuple(trail[c, j])
                visits[cell] += 1.0
                q[cell] += (ret - q[cell]) / visits[cell] ** 0.6
        ended = stop
        draw(ended, eps)
        done_episodes += int(stop.sum())
        if done_episodes >= next_check:
            curve.append((done_episodes, cirl.evaluate_policy(game, table(), human).value))
            next_check += every
    final = cirl.evaluate_policy(game, table(), human)
    literal = cirl.solve(game, cirl.Human.literal(BETA)).evaluate("pedagogic", BETA).expected
    assert final.optimum is not None
    return curve, final.value, final.optimum, literal


def svg(curves: List[Tuple[str, List[Tuple[int, float]], float, float]], path: str) -> None:
    """Each game's learning curve (exact value of the greedy policy by episodes), with
    its optimum and the literal robot's value as dashed lines."""
    w, h, left, right, top, bottom = 640, 400, 60, 30, 30, 50
    xs = max(x for _, c, _, _ in curves for x, _ in c)
    low = min(min(v for _, c, _, _ in curves for _, v in c), min(l for *_, l in curves))
    lo, hi = math.floor(low * 20) / 20, 1.0  # ticks every 0.05

    def sx(x: float) -> float:
        return left + (w - left - right) * x / xs

    def sy(y: float) -> float:
        return top + (h - top - bottom) * (hi - y) / (hi - lo)

    colours = ["#1f77b4", "#d62728"]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="DejaVu Sans" font-size="12">']
    out.append(f'<rect width="{w}" height="{h}" fill="white"/>')
    out.append(f'<text x="{w / 2}" y="18" text-anchor="middle" font-size="14">Learning against the pedagogic human (β = 5): exact value of the greedy policy</text>')
    for k in range(round((hi - lo) * 20) + 1):
        y = lo + 0.05 * k
        out.append(f'<line x1="{left}" x2="{w - right}" y1="{sy(y):.1f}" y2="{sy(y):.1f}" stroke="#eee"/>')
        out.append(f'<text x="{left - 6}" y="{sy(y) + 4:.1f}" text-anchor="end">{y:.2f}</text>')
    step = 10 ** math.floor(math.log10(xs / 5))
    step *= next(m for m in (1, 2, 5, 10) if xs / (step * m) <= 6)
    for k in range(int(xs // step) + 1):
        x = k * step
        out.append(f'<text x="{sx(x):.1f}" y="{h - bottom + 18}" text-anchor="middle">{int(x):,}</text>')
    out.append(f'<text x="{(left + w - right) / 2}" y="{h - 12}" text-anchor="middle">episodes</text>')
    out.append(f'<line x1="{left}" x2="{left}" y1="{top}" y2="{h - bottom}" stroke="black"/>')
    out.append(f'<line x1="{left}" x2="{w - right}" y1="{h - bottom}" y2="{h - bottom}" stroke="black"/>')
    for (name, curve, optimum, literal), colour in zip(curves, colours):
        pts = " ".join(f"{sx(x):.1f},{sy(v):.1f}" for x, v in curve)
        out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for value, dash in ((optimum, "6,3"), (literal, "2,3")):
            out.append(
                f'<line x1="{left}" x2="{w - right}" y1="{sy(value):.1f}" y2="{sy(value):.1f}" '
                f'stroke="{colour}" stroke-dasharray="{dash}"/>'
            )
    for k, ((name, _, _, _), colour) in enumerate(zip(curves, colours)):
        y = h - bottom - 70 + 16 * k
        out.append(f'<line x1="{w - 330}" x2="{w - 305}" y1="{y}" y2="{y}" stroke="{colour}" stroke-width="2"/>')
        out.append(f'<text x="{w - 298}" y="{y + 4}">{name}</text>')
    y = h - bottom - 70 + 16 * len(curves)
    out.append(f'<text x="{w - 330}" y="{y + 4}" fill="#555">dashed: exact optimum; dotted: literal robot</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=60_000)
    p.add_argument("--num-envs", type=int, default=256)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--svg", default=None, help="write the learning curve here")
    p.add_argument("--check", action="store_true", help="fail unless Table 1's value is within 0.01 of the optimum")
    a = p.parse_args()
    curves = []
    for name in ("table1", "chefworld"):
        curve, value, optimum, literal = learn(name, a.episodes, a.num_envs, a.seed, 30)
        gap = optimum - value
        gap = 0.0 if abs(gap) < 1e-12 else gap  # the same policy, up to rounding
        print(f"{name}: learned {value:.4f}, optimum {optimum:.4f}, literal robot {literal:.4f}, gap {gap:.4f}")
        curves.append((name, curve, optimum, literal))
        if a.check and name == "table1" and gap > 0.01:
            raise SystemExit(f"table1: the learned policy is {gap:.4f} below the optimum")
    if a.svg:
        svg(curves, a.svg)
        print("wrote", a.svg)


if __name__ == "__main__":
    main()
