"""Independent finite-horizon value of Shah et al.'s assistance games.

Re-implements each game's dynamics (read from the env files, not imported) and
enumerates the belief tree: the state s is fully observed, the belief is over
theta only.  Timing, as the code's reduction defines it: at step t the robot
picks aR_t; the human picks aH_t ~ piH(. | s_t, aR_t, theta) (it sees the
robot's *current* action); s_{t+1} ~ T(. | s_t, aH_t, aR_t); reward
r(s_t, aH_t, aR_t, s_{t+1}, theta); the robot sees (s_{t+1}, aH_t) before aR_{t+1}.
Value = max E[sum_{t<H} gamma^t r_t] at t=0, belief = prior.
usage: tree.py GAME PARAMS_JSON [H]  (H defaults to the env's horizon)
"""
import json, sys, functools
import numpy as np

def redblue():
    def T(s, aH, aR):
        h, r = s
        nh = 1 if h == 0 else (h if h >= 2 else aH + 2)
        nr = r if r >= 1 else (aR + 1) % 3
        return {(nh, nr): 1.0}
    def R(s, aH, aR, s2, th):
        h, r = s; x = 0.0
        if h == 1 and ((th == 'red' and aH == 0) or (th == 'blue' and aH == 1)): x += 1
        if r == 0 and ((th == 'red' and aR == 0) or (th == 'blue' and aR == 1)): x += 1
        return x
    def piH(s, aR, th):
        return 1 if (s[0] == 1 and th == 'blue') else 0
    return dict(s0=(0, 0), thetas=['red', 'blue'], prior=[.5, .5], nAR=3, T=T, R=R,
                piH=piH, gamma=0.9, H=4)

def worms(two_phase=False, discount=0.99):
    INIT, CLEAN, WORMY, COMPOST, TRASH, PIE = range(6)
    NOOP, GET, TCOMP, TTRASH, MAKE, QUERY = range(6)
    tr = {(INIT, GET): {CLEAN: .8, WORMY: .2}, (CLEAN, MAKE): {PIE: 1.}, (WORMY, TCOMP): {COMPOST: 1.},
          (WORMY, TTRASH): {TRASH: 1.}, (COMPOST, MAKE): {PIE: 1.}, (TRASH, MAKE): {PIE: 1.}}
    T = lambda s, aH, aR: tr.get((s, aR), {s: 1.0})
    def R(s, aH, aR, s2, th):
        x = 0.0
        if s == s2: pass
        elif (s2 == COMPOST and th != 'compost') or (s2 == TRASH and th != 'trash'): x -= 2
        elif s2 == PIE: x += 2
        if aR == QUERY: x -= 0.1
        return x
    def piH(s, aR, th):
        if aR == QUERY and not (two_phase and s != INIT):
            return 1 if th == 'compost' else 2
        return 0
    return dict(s0=INIT, thetas=['compost', 'trash'], prior=[.5, .5], nAR=6, T=T, R=R,
                piH=piH, gamma=discount, H=4)

def mealchoice(feedback_time=3, horizon=6):
    NOOP, C1, C2, Q = range(4)
    def T(s, aH, aR):
        w, t = s
        if t >= horizon: return {s: 1.0}
        if aR in (NOOP, Q): nw = w
        elif w == 'dough': nw = 'apple' if aR == C1 else 'blueberry'
        else: nw = {'flour': 'dough', 'apple': 'end', 'blueberry': 'end', 'end': 'end'}[w]
        return {(nw, t + 1): 1.0}
    def R(s, aH, aR, s2, th):
        x = -0.1 if aR == Q else 0.0
        if s2[0] == 'end' and s[0] != 'end': x += 2.0 if s[0] == th else -1.0
        return x
    def piH(s, aR, th):
        return ('apple' if th == 'apple' else 'blue') if (s[1] >= feedback_time and aR == Q) else 'noop'
    return dict(s0=('flour', 0), thetas=['apple', 'blueberry'], prior=[.875, .125], nAR=4, T=T, R=R,
                piH=piH, gamma=0.99, H=horizon)

def wardrobe(size=3):
    DIRS = [(0, 1), (0, -1), (1, 0), (-1, 0)]          # N S E W, as Direction.INDEX_TO_DIRECTION[:4]
    n = size
    free = lambda p: 0 <= p[0] < n and 0 <= p[1] < n
    def move(obj, d, st):                               # Gridworld.functional_move, W solid
        pos = dict(zip('HRW', st)); p = pos[obj]; q = (p[0] + d[0], p[1] + d[1])
        if not free(q): return st
        for o, op in pos.items():
            if o != obj and op == q and (obj == 'W' or o == 'W'): return st
        pos[obj] = q
        return (pos['H'], pos['R'], pos['W'])
    @functools.lru_cache(None)
    def step(st, aH, aR):
        Hp, Rp, Wp = st; dH, dR = DIRS[aH], DIRS[aR]
        if aH == aR and (Hp[0] + dH[0], Hp[1] + dH[1]) == Wp and (Rp[0] + dR[0], Rp[1] + dR[1]) == Wp:
            st = move('W', dH, st)
        st = move('R', dR, st); st = move('H', dH, st)
        return st
    T = lambda s, aH, aR: {step(s, aH, aR): 1.0}
    R = lambda s, aH, aR, s2, th: 1.0 if (s2[2] == th and s[2] != th) else 0.0
    thetas = [(0, 0), (0, n - 1), (n - 1, 0), (n - 1, n - 1)]
    # human policy: 30 sweeps of joint (aH, aR) value iteration per theta, then argmax
    # (first maximum, joint index aH*4+aR) marginalised over aR -- assistance.py:_compute_human_policy
    cells = [(x, y) for x in range(n) for y in range(n)]
    states = [(h, r, w) for h in cells for r in cells for w in cells]
    idx = {s: i for i, s in enumerate(states)}
    gamma = 0.7
    nxt = np.array([[idx[step(s, a // 4, a % 4)] for a in range(16)] for s in states])
    pol = {}
    for th in thetas:
        rew = np.array([[R(s, 0, 0, states[nxt[i, a]], th) for a in range(16)] for i, s in enumerate(states)])
        V = np.zeros(len(states))
        for _ in range(30):
            Q = rew + (gamma * V)[nxt]
            V = Q.max(axis=1)
        best = Q.argmax(axis=1)
        for i, s in enumerate(states): pol[s, th] = int(best[i] // 4)
    piH = lambda s, aR, th: pol[s, th]
    return dict(s0=((0, 0), (n - 1, 0), (1, 1)), thetas=thetas, prior=[.25] * 4, nAR=4, T=T, R=R,
                piH=piH, gamma=gamma, H=3 * size)

def solve(g, H):
    thetas, T, R, piH, gamma, nAR = g['thetas'], g['T'], g['R'], g['piH'], g['gamma'], g['nAR']
    @functools.lru_cache(None)
    def V(t, s, b):
        if t == H: return 0.0, None
        best, besta = -np.inf, None
        for aR in range(nAR):
            # group thetas by the human's answer (deterministic human in all four games)
            groups = {}
            for k, th in enumerate(thetas):
                if b[k] > 0: groups.setdefault(piH(s, aR, th), []).append(k)
            q = 0.0
            for aH, ks in groups.items():
                pa = sum(b[k] for k in ks)
                b2 = tuple(b[k] / pa if k in ks else 0.0 for k in range(len(thetas)))
                for s2, p in T(s, aH, aR).items():
                    q += p * sum(b[k] * R(s, aH, aR, s2, thetas[k]) for k in ks)
                    q += p * pa * gamma * V(t + 1, s2, b2)[0]
            if q > best + 1e-12: best, besta = q, aR
        return best, besta
    v, a = V(0, g['s0'], tuple(g['prior']))
    return v, a, V.cache_info().currsize

if __name__ == '__main__':
    game, params = sys.argv[1], json.loads(sys.argv[2])
    g = globals()[game](**params)
    H = int(sys.argv[3]) if len(sys.argv) > 3 else g['H']
    v, a, n = solve(g, H)
    print(json.dumps(dict(game=game, params=params, solver='tree', H=H, discount=g['gamma'],
                          value=round(v, 10), first_action=a, nodes=n)))
