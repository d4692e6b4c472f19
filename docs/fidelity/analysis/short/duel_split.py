#!/usr/bin/env python3
"""Duels at the holder (trace_io.duel_starts) split by the first cycle: holder kick fast/slow/none, taker kicking too, and how each ends.
Usage: duel_split.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, T, K, epi = tr.rows, tr.T, tr.K, tr.epi
pos, ball, kicked, tkick = tr.pos, tr.ball, tr.kicked, tr.taker_near
starts = tr.duel_starts()
tab = collections.defaultdict(collections.Counter)
for u, h in starts:
    e = epi[u]
    out = None
    for w in range(u, min(u+6, e[1], len(rows)-1)):
        if d(ball(w+1), ball(w)) > 1.0 and not tkick(w+1): out = out or 'esc'
    if e[3] == 't' and e[1]-u <= 8: out = 'taken'
    out = out or 'other'
    if u+1 >= len(rows) or epi[u+1] != e: cat = 'end'
    elif not kicked(u+1, h): cat = 'nokick' + ('+tk' if any(kicked(u+1,x) for x in T) else '')
    else:
        s = d(ball(u+1), ball(u))
        tk = any(kicked(u+1, x) for x in T)
        cat = ('fast' if s > 1 else 'slow') + ('+tk' if tk else '')
    tab[cat][out] += 1
n = len(starts)
for c in sorted(tab):
    m = sum(tab[c].values())
    print(f"{c:10s} {m/n:.3f}  ", {k: round(v/m, 2) for k, v in sorted(tab[c].items())})
