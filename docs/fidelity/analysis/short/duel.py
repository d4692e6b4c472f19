#!/usr/bin/env python3
"""Duels at the holder: what happens when a taker first reaches the ball a keeper holds.
Usage: duel.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, T, epi = tr.rows, tr.T, tr.epi
pos, ball, kicked, tkick = tr.pos, tr.ball, tr.kicked, tr.taker_near
starts = tr.duel_starts()
res = collections.Counter(); kicks = []; firstk = collections.Counter(); tdist = []; near_n = []
for u, h in starts:
    e = epi[u]
    # next 6 rows: holder kicks, and outcome
    nk = 0; out = None; fk = None
    for w in range(u, min(u+6, e[1], len(rows)-1)):
        if kicked(w+1, h): nk += 1; fk = fk if fk is not None else w-u
        if d(ball(w+1), ball(w)) > 1.0 and not tkick(w+1): out = out or 'ball escaped fast'
    if e[3] == 't' and e[1]-u <= 8: out = 'taken'
    res[out or 'other'] += 1; kicks.append(nk); firstk[fk] += 1
    # takers within kickable at u and holder distance to ball
    near_n.append(sum(d(pos(u, x), ball(u)) < KA for x in T))
    tdist.append(round(d(pos(u, h), ball(u)), 2))
n = sum(res.values())
print("contested starts", n, {k: round(v/n, 3) for k, v in res.most_common()})
print("  holder kicks in next 6 cycles q", q(kicks), "mean", mean(kicks), " first kick at (cycles after):", dict(sorted(((str(k), v) for k, v in firstk.items()))))
print("  takers kickable at start", collections.Counter(near_n), " holder-ball dist q", q(tdist))
# The holder's kick in the duel's first cycle.
first = [(u, h) for u, h in starts if u+1 < len(rows) and epi[u+1] == epi[u] and kicked(u+1, h)]
both = collections.Counter(); sp_alone = []; sp_both = []
for u, h in first:
    tk = any(kicked(u+1, x) for x in T)
    s = d(ball(u+1), ball(u))
    both['taker kicked too' if tk else 'holder alone'] += 1
    (sp_both if tk else sp_alone).append(round(s, 2))
print("first-cycle holder kicks:", dict(both), " ball move after: alone q", q(sp_alone), " both q", q(sp_both))
still = collections.Counter(); angs = []; angs_still = []
for u, h in first:
    if u+2 >= len(rows) or epi[u+2] != epi[u]: continue
    mv = (ball(u+1)[0]-ball(u)[0], ball(u+1)[1]-ball(u)[1])
    if math.hypot(*mv) < 1: continue
    x = min(T, key=lambda x: d(pos(u, x), ball(u)))
    tv = (pos(u, x)[0]-ball(u)[0], pos(u, x)[1]-ball(u)[1])
    a = abs(math.degrees(math.atan2(mv[1], mv[0]) - math.atan2(tv[1], tv[0]))) % 360; a = min(a, 360-a)
    s = tkick(u+1) or tkick(u+2)
    still['taker kickable again' if s else 'clear'] += 1
    angs.append(round(a))
    if s: angs_still.append(round(a))
print("fast first kicks:", dict(still), " angle kick vs taker q", q(angs), " of those caught", q(angs_still))
