#!/usr/bin/env python3
"""Cycles in which a keeper and a taker both kick: the ball's acceleration (v_t/0.94 - v_{t-1})
when it ends free, its move, and which body it ends inside when the move overlaps one (ball
within 0.405 m of a player's centre: a collision, rcssserver `Stadium::collisions`).
Usage: kick_collisions.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections, math
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace, q, d
tr = Trace(sys.argv[1], sys.argv[2])
K, T = tr.K, tr.T
hits = collections.Counter(); acc = []; moves = []
for t in tr.valid:
    ks = [k for k in K if tr.kicked(t, k)]; ts = [x for x in T if tr.kicked(t, x)]
    if not ks or not ts:
        continue
    moves.append(d(tr.ball(t), tr.ball(t-1)))
    hit = [p for p in K + T if d(tr.pos(t, p), tr.ball(t)) < 0.405]
    if not hit:
        v0, v1 = tr.bvel(t-1), tr.bvel(t)
        acc.append(math.hypot(v1[0]/0.94 - v0[0], v1[1]/0.94 - v0[1]))
        hits['none'] += 1
    else:
        p = hit[0]
        hits['the kicking taker' if p in ts else 'the kicking keeper' if p in ks
             else 'another taker' if p in T else 'another keeper'] += 1
n = len(moves)
print(f"keeper and taker kicking at once: n {n}; ball move q {q(moves)}; acceleration when free q {q(acc)}")
print("  ends inside", {k: round(v/n, 3) for k, v in hits.most_common()})
