#!/usr/bin/env python3
"""How open the holder's teammates are at the start of a duel (true positions): the hand-coded
pass score 4 x nearest-taker distance + smallest angle against the hold score 90.
Usage: duel_open.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace, q, d
tr = Trace(sys.argv[1], sys.argv[2])
K, T, pos = tr.K, tr.T, tr.pos
def ang(at, a, b):
    x = math.atan2(a[1]-at[1], a[0]-at[0]) - math.atan2(b[1]-at[1], b[0]-at[0])
    x = (x + math.pi) % (2*math.pi) - math.pi
    return abs(math.degrees(x))
best=[]; nd=[]; over=0; n=0; mk=[]
for u, h in tr.duel_starts():
    hp = pos(u, h); sc = []
    for k in K:
        if k == h: continue
        kp = pos(u, k)
        dmin = min(d(kp, pos(u, x)) for x in T)
        amin = min(ang(hp, kp, pos(u, x)) for x in T)
        sc.append(4*dmin + amin); nd.append(dmin)
    b = max(sc); best.append(round(b)); n += 1; over += b > 90
    # the most open teammate's nearest-taker distance
    mk.append(round(max(min(d(pos(u,k), pos(u,x)) for x in T) for k in K if k != h), 1))
print(f"duel starts {n}: best pass score (true positions) > 90 in {over/n:.2f}; best score q {q(best)}; teammates' nearest-taker dist q {q(nd)}; most open teammate's q {q(mk)}")
