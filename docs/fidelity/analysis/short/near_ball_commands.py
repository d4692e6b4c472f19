#!/usr/bin/env python3
"""What players do by their distance to the ball (2026-12-24): the share of cycles with an
executed kick, dash or turn, or none, for keepers and takers in reach of the ball, within
2 m, within 4 m and farther. The counters count a kick only when the server executed it, so
'none' next to the ball is mostly a kick sent at a ball the player believed in reach and was not:
how well its world model knows the ball it is about to play.
Usage: near_ball_commands.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, d
tr = Trace(sys.argv[1], sys.argv[2])


for side, players in (('keepers', tr.K), ('takers', tr.T)):
    by = collections.defaultdict(collections.Counter)
    for t in tr.valid:
        for x in players:
            dist = d(tr.pos(t - 1, x), tr.ball(t - 1))
            band = 'in reach' if dist < KA else '< 2 m' if dist < 2 else '< 4 m' if dist < 4 else 'farther'
            by[band][tr.command(t, x)] += 1
    for band in ('in reach', '< 2 m', '< 4 m', 'farther'):
        r = by[band]
        n = sum(r.values())
        print(f"{side:8s} {band:9s} n {n:7d}  " + ' '.join(f"{k} {v / n:.3f}" for k, v in sorted(r.items())))
