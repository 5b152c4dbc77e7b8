"""Run Shah et al.'s exact VI or PBVI (solver.py, unchanged) on one game, built
the way their run.py builds it, and print one JSON line.

value          = max over their alpha vectors of alpha . b0 (b0 = their initial
                 belief): the solver's own estimate of E[sum_t gamma^t r_t].
backups        = number of Bellman backups behind that value (exact VI: H; PBVI:
                 max_iter * min(30, H) = 3H, alphas carried across iterations).
policy_value_H = exact expected sum_{t<H} gamma^t r_t of their POMDPPolicy played
                 as run.py plays it (episode stops at t = H), by branch enumeration.
Solver progress (their prints) goes to stderr.
usage: driver.py GAME PARAMS_JSON SOLVER [SEED]   (SEED: np.random.seed, as run.py)"""
import json, sys, time, contextlib
import numpy as np
import assistance_games.envs as envs
from assistance_games.solver import pbvi, exact_vi
from assistance_games.utils import force_dense
from assistance_games.core import (ReducedAssistancePOMDPWithMatrices,
    ReducedFullyObservableDeterministicAssistancePOMDPWithMatrices)

GAMES = {'redblue': envs.RedBlue, 'worms': envs.WormyApples,
         'mealchoice': envs.MealChoice, 'wardrobe': envs.Wardrobe}

def build(game, params):
    env = GAMES[game](**params)
    # same choice as run.py
    if env.fully_observable and env.deterministic:
        return ReducedFullyObservableDeterministicAssistancePOMDPWithMatrices(env)
    return ReducedAssistancePOMDPWithMatrices(env)

def policy_value_exact(pomdp, policy, steps):
    """Exact expected sum_{t<steps} disc^t r_t of policy.predict, the way run.py's
    run_environment plays it (episode ends when t >= horizon), by enumerating branches."""
    T = pomdp.get_transition_matrix(); R = pomdp.get_reward_matrix()
    succ = {}
    Tc = T.coords if hasattr(T, 'coords') else np.array(np.nonzero(T))
    Tv = T.data if hasattr(T, 'data') else T[tuple(Tc)]
    Rd = {}
    if hasattr(R, 'coords'):
        for (s, a, s2), r in zip(R.coords.T, R.data): Rd[s, a, s2] = r
    for (s, a, s2), p in zip(Tc.T, Tv):
        if p > 0: succ.setdefault((s, a), []).append((s2, p))
    O = force_dense(pomdp.get_observation_matrix()); g = pomdp.discount
    b0 = pomdp.numpy_initial_state_distribution()
    total = 0.0
    stack = []   # (prob, true state, obs, policy state, t, discount)
    for s in np.nonzero(b0)[0]:
        for o in np.nonzero(O[s])[0]:
            stack.append((b0[s] * O[s, o], s, o, None, 0, 1.0))
    while stack:
        p, s, o, st, t, d = stack.pop()
        if t >= steps or p == 0: continue
        a, st2 = policy.predict(o, st)
        st2 = force_dense(st2)
        for s2, q in succ.get((s, int(a)), []):
            q = p * q
            r = Rd.get((s, int(a), s2), 0.0) if Rd else R[s, a, s2]
            total += q * d * r
            for o2 in np.nonzero(O[s2])[0]:
                stack.append((q * O[s2, o2], s2, o2, st2, t + 1, d * g))
    return total

def main():
    game, params, solver = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3]
    seed = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    with contextlib.redirect_stdout(sys.stderr):   # solver progress -> stderr
        t0 = time.time()
        pomdp = build(game, params)
        t_build = time.time() - t0
        np.random.seed(seed)          # run.py seeds numpy the same way
        t0 = time.time()
        pol = {'exact': exact_vi, 'pbvi': pbvi}[solver](pomdp, seed=seed)
        secs = time.time() - t0
        b0 = pomdp.numpy_initial_state_distribution()
        vals = pol.alpha_vectors @ b0
        value = float(vals.max())
        act0 = pol.alpha_actions[int(np.argmax(vals))]   # None for the initial zero alpha
        act0 = None if act0 is None else int(act0)
        H = pomdp.horizon
        out = dict(game=game, params=params, solver=solver,
            seed=seed if solver == 'pbvi' else None, value=round(value, 10),
            horizon=H, discount=pomdp.discount,
            backups=H if solver == 'exact' else 3 * min(30, H), n_alphas=len(vals), first_action=act0,
            nS=pomdp.get_num_states(), seconds=round(secs, 3), build_seconds=round(t_build, 3))
        print(json.dumps(out), file=sys.stderr, flush=True)
        t0 = time.time()
        out['policy_value_H'] = round(policy_value_exact(pomdp, pol, H), 10)
        out['rollout_seconds'] = round(time.time() - t0, 3)
    print(json.dumps(out), flush=True)

if __name__ == '__main__':
    main()
