#!/usr/bin/env python3
"""Pass reception: after a keeper kick leaving faster than 1.5 m/cycle, how fast the player that next reaches the ball closes on where it meets it, cycle by cycle; and how often a taker gets there first.
Usage: receive.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, T, K, epi = tr.rows, tr.T, tr.K, tr.epi
pos, ball, kicked = tr.pos, tr.ball, tr.kicked
valid = set(tr.valid)
prog = collections.defaultdict(list); n = 0; tfirst = 0
for t in tr.valid:
    kk = [k for k in K if kicked(t, k)]
    if not kk or d(ball(t), ball(t-1)) < 1.5: continue
    p = kk[0]
    # the first player within KA after t (up to 20 cycles)
    rec = None
    for w in range(t+1, min(t+20, len(rows))):
        if w not in valid: break
        near = [x for x in K + T if d(pos(w, x), ball(w)) < KA and x != p]
        if near: rec = (w, min(near, key=lambda x: d(pos(w, x), ball(w)))); break
    if not rec: continue
    w, r = rec
    n += 1
    if r in T: tfirst += 1; continue
    target = ball(w)
    # receiver's approach speed toward the reception point per cycle after the kick
    for j in range(1, 7):
        a = t + j
        if a > w: break
        before = d(pos(a-1, r), target); after = d(pos(a, r), target)
        prog[j].append(before - after)
print(f"passes {n}, taker first {tfirst/n:.3f}")
for j in sorted(prog): print(f"  cycle {j} after kick: receiver closes on reception point by mean {mean(prog[j])} m (n {len(prog[j])}), q {q(prog[j])}")
