#!/usr/bin/env python3
"""Fast keeper kicks (the ball moving over 1 m/cycle after a keeper's kick), alone or with a
taker kicking in the same cycle, split by how far the ball leaves from the direction of every
other keeper (10 degrees), and where the ball goes next: another keeper's or a taker's kickable
area first, out of the region within 40 cycles, or neither.
Usage: deflected.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections, math
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace, q, d, KA
tr = Trace(sys.argv[1], sys.argv[2])
K, T = tr.K, tr.T


def off(v, w):
    a = math.atan2(v[1], v[0]) - math.atan2(w[1], w[0])
    return abs(math.degrees((a + math.pi) % (2*math.pi) - math.pi))


angles = collections.defaultdict(list); ends = collections.Counter()
for t in tr.valid:
    ks = [k for k in K if tr.kicked(t, k)]; ts = [x for x in T if tr.kicked(t, x)]
    mv = (tr.ball(t)[0] - tr.ball(t-1)[0], tr.ball(t)[1] - tr.ball(t-1)[1])
    if not ks or math.hypot(*mv) < 1.0:
        continue
    cat = 'with a taker' if ts else 'alone'
    b = tr.ball(t-1)
    m = min(off(mv, (tr.pos(t, k)[0] - b[0], tr.pos(t, k)[1] - b[1])) for k in K if k not in ks)
    angles[cat].append(m)
    e = tr.epi[t]; r = 'neither'
    for w in range(t+1, min(e[1], t+40, len(tr.rows))):
        bb = tr.ball(w)
        if any(d(tr.pos(w, x), bb) < KA for x in T) and (w > t+1 or not ts):
            r = 'taker'; break
        if any(d(tr.pos(w, k), bb) < KA for k in K if k not in ks):
            r = 'keeper'; break
    else:
        if e[3] == 'o' and e[1] < t+40:
            r = 'out'
    ends[cat, 'off > 10' if m > 10 else 'on', r] += 1
for cat in ('alone', 'with a taker'):
    xs = angles[cat]
    print(f"{cat:12s} n {len(xs)} degrees off the nearest keeper direction q {q(xs)}")
    for side in ('on', 'off > 10'):
        n = sum(v for (c, s, _), v in ends.items() if c == cat and s == side)
        print(f"   {side:8s} n {n:5d}", {r: round(v/n, 3) for (c, s, r), v in sorted(ends.items()) if c == cat and s == side})
