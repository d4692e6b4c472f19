#!/usr/bin/env python3
"""Duels at the holder (trace_io.duel_starts) split by the first cycle: holder kick fast/slow/none, taker kicking too, and how each ends.
Usage: duel_split.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace
tr = Trace(sys.argv[1], sys.argv[2])
starts = tr.duel_starts()
tab = collections.defaultdict(collections.Counter)
for u, h in starts:
    tab[tr.duel_first_cycle(u, h)][tr.duel_outcome(u)] += 1
n = len(starts)
for c in sorted(tab):
    m = sum(tab[c].values())
    print(f"{c:10s} {m/n:.3f}  ", {k: round(v/m, 2) for k, v in sorted(tab[c].items())})
