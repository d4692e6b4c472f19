#!/usr/bin/env python3
"""Duels at the holder (trace_io.duel_starts) split by what the framework's keeper rule
(HandCodedAgent::handCoded: hold with no taker within 10 m, else pass when a teammate scores
4 x its distance to its nearest taker + the smallest angle teammate-holder-taker over 90)
says on the true positions at the duel's start, then by the holder's first-cycle kick, with
how each ends (as duel_split.py).
Usage: duel_score.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace, d
tr = Trace(sys.argv[1], sys.argv[2])
K, T, ball, pos = tr.K, tr.T, tr.ball, tr.pos


def angle(h, k, t):
    v1, v2 = (k[0]-h[0], k[1]-h[1]), (t[0]-h[0], t[1]-h[1])
    n = math.hypot(*v1) * math.hypot(*v2)
    return math.degrees(math.acos(max(-1, min(1, (v1[0]*v2[0] + v1[1]*v2[1]) / n)))) if n else 0.0


def rule(u):
    hp = pos(u, min(K, key=lambda k: d(pos(u, k), ball(u))))
    if min(d(pos(u, t), hp) for t in T) > 10:
        return 'hold (no taker within 10 m)'
    best = max(4 * min(d(pos(u, t), pos(u, k)) for t in T)
               + min(angle(hp, pos(u, k), pos(u, t)) for t in T) for k in K if pos(u, k) != hp)
    return 'pass scores > 90' if best > 90 else 'hold scores best'


tab = collections.defaultdict(collections.Counter)
for u, h in tr.duel_starts():
    tab[rule(u)][tr.duel_first_cycle(u, h), tr.duel_outcome(u)] += 1
n = sum(sum(c.values()) for c in tab.values())
for r, c in sorted(tab.items()):
    m = sum(c.values())
    ends = collections.Counter()
    for (_, o), v in c.items():
        ends[o] += v
    print(f"{r:28s} {m/n:.3f} (n {m}) ends", {o: round(v/m, 2) for o, v in sorted(ends.items())})
    for f in sorted({f for f, _ in c}):
        k = sum(v for (g, _), v in c.items() if g == f)
        print(f"    first cycle {f:10s} {k/m:.2f}  ends",
              {o: round(v/k, 2) for (g, o), v in sorted(c.items()) if g == f})
