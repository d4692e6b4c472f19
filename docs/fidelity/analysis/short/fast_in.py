#!/usr/bin/env python3
"""Fast balls (over 1.5 m/cycle) reaching a taker, no keeper at the ball: how often the taker kicks at once, by cycles since the last keeper kick.
Usage: fast_in.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, T, K, epi = tr.rows, tr.T, tr.K, tr.epi
pos, ball, kicked = tr.pos, tr.ball, tr.kicked
valid = set(tr.valid)
c = collections.Counter(); ex = collections.defaultdict(list)
for t in tr.valid:
    u = t - 1
    if u not in valid or u-1 not in valid: continue
    if any(d(pos(u, k), ball(u)) < KA for k in K): continue
    near = [x for x in T if d(pos(u, x), ball(u)) < KA]
    if not near: continue
    x = min(near, key=lambda x: d(pos(u, x), ball(u)))
    if d(pos(u-1, x), ball(u-1)) < KA: continue
    if d(ball(u), ball(u-1)) < 1.5: continue
    # cycles since the last keeper kick (kick in step w-1 -> w): age = u - w + 1
    age = None
    for w in range(u, max(u-12, 1), -1):
        if any(kicked(w, k) for k in K): age = u - w + 1; break
    a = str(age) if age is not None and age <= 4 else '>4'
    kk = kicked(t, x)
    c[a, kk] += 1
    ex[a, kk].append(round(d(pos(u, x), ball(u)), 2))
for a in ('1', '2', '3', '4', '>4'):
    n = c[a, True] + c[a, False]
    if n: print(f"kick age {a:3s} n={n:4d} taker kicks {c[a, True]/n:.3f}  dist of misses q {q(ex[a, False])}  of kicks q {q(ex[a, True])}")
