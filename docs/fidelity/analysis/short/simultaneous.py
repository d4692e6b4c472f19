#!/usr/bin/env python3
"""Kicks of a keeper and a taker in one cycle, and what the episodes that end out ended with.
Counts only executed kicks (the trace counters' meaning: rcssserver's `Player::kick` counts a
kick only when the ball is kickable; our traces do too since 2026-12-22, before which they
counted kicks sent at a ball out of reach).
Usage: simultaneous.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace, q, d
tr = Trace(sys.argv[1], sys.argv[2])
K, T, epi, ball = tr.K, tr.T, tr.epi, tr.ball
n_play = len(tr.valid)


def kickers(t):
    return [k for k in K if tr.kicked(t, k)], [x for x in T if tr.kicked(t, x)]


def speed(t):
    return d(ball(t), ball(t-1))


both = [t for t in tr.valid if all(kickers(t))]
after = [speed(t) for t in both]
out25 = sum(epi[t][3] == 'o' and epi[t][1] - t <= 25 for t in both)
print(f"keeper and taker kicking at once: {1000*len(both)/n_play:.2f} per 1000 play cycles "
      f"(n {len(both)}); ball speed after q {q(after)}, under 0.5 m/cycle "
      f"{sum(s < 0.5 for s in after)/len(after):.3f}; episode ending out within 25 cycles "
      f"{out25/len(both):.3f}")

# After a fast (> 1 m/cycle) keeper kick, alone or with a taker's: what comes next.
nxt = collections.defaultdict(collections.Counter)
for t in tr.valid:
    ks, ts = kickers(t)
    if not ks or speed(t) <= 1.0:
        continue
    e, res = epi[t], 'none'
    for u in range(t + 1, min(e[1] + 1, len(tr.rows))):
        if u == e[1]:
            res = 'ends ' + e[3]
            break
        ku, tu = kickers(u)
        if ku or tu:
            res = 'keeper kicks' if ku else 'taker kicks'
            break
    nxt['with a taker' if ts else 'alone'][res] += 1
for c, r in sorted(nxt.items()):
    m = sum(r.values())
    print(f"fast keeper kick {c:12s} {1000*m/n_play:6.2f} per 1000 play cycles, next: "
          + ", ".join(f"{k} {v/m:.3f}" for k, v in sorted(r.items())))

# Episodes that end out, by the last executed kick before the end.
last = collections.Counter()
outs = [e for e in tr.eps if e[3] == 'o' and e[1] < len(tr.rows)]
for e in outs:
    c = 'no kick'
    for t in range(e[1] - 1, e[0], -1):
        ks, ts = kickers(t)
        if ks or ts:
            c = ('keeper' if ks else '') + ('+' if ks and ts else '') + ('taker' if ts else '')
            c += ', fast' if speed(t) > 1.0 else ', slow'
            break
    last[c] += 1
ends = [e for e in tr.eps if e[1] < len(tr.rows)]
print(f"episodes {len(ends)}, out {len(outs)/len(ends):.3f}; outs per 1000 play cycles "
      f"{1000*len(outs)/n_play:.2f}, by the last kick:")
for c, m in last.most_common():
    print(f"  {c:20s} {m/len(outs):.3f}  ({1000*m/n_play:.2f} per 1000 play cycles)")
