#!/usr/bin/env python3
"""Contested spells (a keeper and a taker both within kickable distance, consecutive rows of
one episode) by how far the ball is from the region's edge when the spell begins, and how they
end (2026-12-24): the episode ending out or taken within 20 cycles of the spell's last row, or
the ball getting away; with the spell's length in cycles. Says whether the missing outs are
contests at the edge or contests anywhere that end otherwise.
Usage: contest_edges.py TRACE.csv[.gz] EPISODES.kwy [FIELD] (trace_io.py's conventions; FIELD
the region's side in metres, 40 by default)."""
import sys, os, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, d
tr = Trace(sys.argv[1], sys.argv[2])
half = float(sys.argv[3]) / 2 if len(sys.argv) > 3 else 20.0
n_play = len(tr.valid)


def contested(u):
    b = tr.ball(u)
    return any(d(tr.pos(u, k), b) < KA for k in tr.K) and any(d(tr.pos(u, x), b) < KA for x in tr.T)


spells, u, rows = [], 1, len(tr.rows)
while u < rows:
    if tr.epi[u] and contested(u) and not contested(u - 1):
        s, e = u, tr.epi[u]
        while u + 1 < rows and tr.epi[u + 1] == e and contested(u + 1):
            u += 1
        b = tr.ball(s)
        edge = half - max(abs(b[0]), abs(b[1]))
        spells.append((edge, e[3] if e[1] - u <= 20 else 'away', u - s + 1))
    u += 1
print(f"contested spells {len(spells)} ({1000 * len(spells) / n_play:.2f} per 1000 play cycles)")
for lo, hi in ((0, 4), (4, 6), (6, 10), (10, half + 1)):
    s = [x for x in spells if lo <= x[0] < hi]
    c = collections.Counter(x[1] for x in s)
    n = max(1, len(s))
    print(f"ball {lo:g}-{hi:g} m from the edge: n {len(s):4d}, out {c['o'] / n:.3f}, taken {c['t'] / n:.3f}, "
          f"away {c['away'] / n:.3f}; length q10 q25 q50 q75 q90 {q([x[2] for x in s])}")
