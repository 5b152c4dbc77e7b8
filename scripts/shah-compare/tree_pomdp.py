"""Finite-horizon value of *their* reduced POMDP (their T, R, O matrices, built by
their reduction), by exact search of the reachable belief tree -- a check that the
independent re-implementation in tree.py models the same problem.
usage: tree_pomdp.py GAME PARAMS_JSON [H]"""
import json, sys, time, functools, contextlib
import numpy as np
from driver import build
from assistance_games.utils import force_dense

def main():
    game, params = sys.argv[1], json.loads(sys.argv[2])
    t0 = time.time()
    with contextlib.redirect_stdout(sys.stderr):
        pomdp = build(game, params)
    H = int(sys.argv[3]) if len(sys.argv) > 3 else pomdp.horizon
    T, R = pomdp.get_transition_matrix(), pomdp.get_reward_matrix()
    O = force_dense(pomdp.get_observation_matrix()); g = pomdp.discount
    nA = pomdp.get_num_actions()
    succ, Rd = {}, {}
    for (s, a, s2), r in zip(R.coords.T, R.data): Rd[s, a, s2] = r
    for (s, a, s2), p in zip(T.coords.T, T.data):
        if p > 0: succ.setdefault((int(s), int(a)), []).append((int(s2), p))
    obs_of = {}
    def obs(s2):
        if s2 not in obs_of: obs_of[s2] = [(int(o), O[s2, o]) for o in np.nonzero(O[s2])[0]]
        return obs_of[s2]
    @functools.lru_cache(None)
    def V(t, b):            # b: tuple of (state, prob), normalised
        if t == H: return 0.0
        best = -np.inf
        for a in range(nA):
            q = 0.0; nxt = {}
            for s, p in b:
                for s2, pt in succ.get((s, a), []):
                    q += p * pt * Rd.get((s, a, s2), 0.0)
                    for o, po in obs(s2):
                        d = nxt.setdefault(o, {}); d[s2] = d.get(s2, 0.0) + p * pt * po
            for o, d in nxt.items():
                z = sum(d.values())
                b2 = tuple(sorted((s2, round(v / z, 15)) for s2, v in d.items()))
                q += z * g * V(t + 1, b2)
            best = max(best, q)
        return best
    b0 = pomdp.numpy_initial_state_distribution()
    b0 = tuple((int(s), b0[s]) for s in np.nonzero(b0)[0])
    v = V(0, b0)
    print(json.dumps(dict(game=game, params=params, solver='tree_on_their_pomdp', H=H,
        discount=g, value=round(v, 10), nodes=V.cache_info().currsize,
        seconds=round(time.time() - t0, 3))))

if __name__ == '__main__':
    main()
