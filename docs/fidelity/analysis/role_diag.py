# Which role (adjacent / diagonal / centre keeper) the holder is unsure of at t10, HEAR=0.
import sys, runpy, random, math
sys.argv = ['x', sys.argv[1], sys.argv[2], '1']
src = open('holder_wm_replay.py').read().split("for hear in (0, 1):")[0]
g = {}; exec(compile(src, 'replay', 'exec'), g)
rows, eps, K, T, P, B, d, run = g['rows'], g['eps'], g['K'], g['T'], g['P'], g['B'], g['d'], g['run']
rng = random.Random(3); cnt = {}; n = 0
for (s, e, dur, o) in eps:
    if s not in rows or e - s < 20: continue
    r0 = rows[s]; hold = min(K, key=lambda k: d(P(r0, k), B(r0)))
    others = sorted([k for k in K if k != hold], key=lambda k: d(P(r0, k), P(r0, hold)))
    role = {}
    for k in others:
        dd = d(P(r0, k), P(r0, hold)); role[int(k[1:])] = 'centre' if dd < 30 else ('adjacent' if dd < 45 else 'diagonal')
    for _ in range(10):
        res = run(0, rng, s, e)
        if res is None: continue
        n += 1
        for key in res[2]:
            nm = role.get(key[1], 'taker') if key[0] == 'k' else 'taker'
            cnt[nm] = cnt.get(nm, 0) + 1
print(n, {k: f"{100*v/n:.0f}%" for k, v in cnt.items()})
