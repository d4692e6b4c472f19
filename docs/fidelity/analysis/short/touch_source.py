#!/usr/bin/env python3
"""Where taker touches come from in the steady state (episodes older than 100 cycles): a duel at the holder, a recent keeper kick (fast or slow ball; after a slow kick, keeper near or far), or none; and how often each ends taken.
Usage: touch_source.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2]); T0 = int(sys.argv[3]) if len(sys.argv) > 3 else 100
rows, T, K, epi = tr.rows, tr.T, tr.K, tr.epi
pos, ball, kicked = tr.pos, tr.ball, tr.kicked
valid = set(tr.valid)
tn = lambda t: any(d(pos(t, x), ball(t)) < KA for x in T)
kn = lambda t: any(d(pos(t, k), ball(t)) < KA for k in K)
cnt = collections.Counter(); taken = collections.Counter(); cyc = 0
for t in tr.valid:
    if t - epi[t][0] < T0: continue
    cyc += 1
    if not tn(t) or (t-1 in valid and tn(t-1)) or t-1 not in valid: continue
    # source: keeper had it last cycle; else last keeper kick age and speed
    if kn(t-1): src = 'duel (keeper at ball before)'
    else:
        age = None
        for w in range(t, max(t-30, epi[t][0]), -1):
            if any(kicked(w, k) for k in K): age = t - w; break
        sp = d(ball(t), ball(t-1))
        src = ('pass/kick <=15 cyc ago' if age is not None and age <= 15 else 'no keeper kick in 15') + (', ball fast' if sp > 1 else ', ball slow')
        if age is not None and age <= 15 and sp <= 1:
            w = t - age
            ks = d(ball(w), ball(w-1))
            kd = min(d(pos(t, k), ball(t)) for k in K)
            src += (' [kick fast' if ks > 1.5 else ' [kick slow') + (', keeper<3m]' if kd < 3 else ', keeper>=3m]')
    cnt[src] += 1
    e = epi[t]
    if e[3] == 't' and e[1] - t <= 10: taken[src] += 1
for s in sorted(cnt): print(f"{s:42s} per 1000 cyc {1000*cnt[s]/cyc:6.2f}  ends taken {taken[s]/cnt[s]:.2f}")
