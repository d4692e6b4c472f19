#!/usr/bin/env python3
"""Takers' first touches per 100 s of play, by what came before, and how often they end the episode.
Usage: touch.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, K, T, epi, valid = tr.rows, tr.K, tr.T, tr.epi, tr.valid
pos, ball, kicked, holder, tkick = tr.pos, tr.ball, tr.kicked, tr.holder, tr.taker_near
play = len(valid)
S = play/10.0
# taker touch events: rows where some taker kickable, previous row not
ev = collections.Counter(); ends = collections.Counter()
for t in valid:
    u = t-1
    if tkick(u) and not tkick(u-1) and epi[u-1] == epi[u]:
        # what was before: scan back for last keeper-kickable row and the ball speed when it left
        lk = next((w for w in range(u-1, epi[u][0]-1, -1) if holder(w)), None)
        if lk is None: kind = 'no keeper before'
        elif lk == u-1: kind = 'from holder (contested)'
        else:
            sp = d(ball(lk+1), ball(lk)); kind = 'after fast leave' if sp > 1 else 'after slow leave'
        ev[kind] += 1
        # does the episode end 't' within the next 8 cycles without a keeper kickable?
        e = epi[u]; endt = e[3] == 't' and e[1] - u <= 8 and not any(holder(w) and not tkick(w) for w in range(u, min(e[1], len(rows))))
        ends[kind] += endt
print(f"play {S:.0f} s; taker first-touch events per 100 s:", {k: round(v/S*100, 2) for k, v in ev.most_common()})
print("  share of them ending the episode (taken):", {k: round(ends[k]/v, 2) for k, v in ev.most_common()})
passes = sum(1 for t in valid if holder(t-1) and not holder(t) and not tkick(t) and d(ball(t), ball(t-1)) > 1 and epi[t]==epi[t-1])
print(f"  fast leaves per 100 s {passes/S*100:.1f}")
