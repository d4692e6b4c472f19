#!/usr/bin/env python3
"""The steady state (episodes older than T0 cycles, default 100): endings per 1000 cycles by reason, fast keeper kicks, duels and taker touches. Usage adds an optional T0.
Usage: steady.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2]); T0 = int(sys.argv[3]) if len(sys.argv) > 3 else 100
rows, T, K, epi = tr.rows, tr.T, tr.K, tr.epi
pos, ball, kicked = tr.pos, tr.ball, tr.kicked
# cycles in steady state: episode age >= T0
steady = [t for t in tr.valid if t - epi[t][0] >= T0]
ends = collections.Counter(); n_alive = 0
for e in tr.eps:
    if e[2] > T0: n_alive += 1; ends[e[3]] += 1
cyc = len(steady)
# fast ball leaves (pass-like): ball speed > 1.5 after a keeper kick
passes = sum(1 for t in steady if any(kicked(t, k) for k in K) and d(ball(t), ball(t-1)) > 1.5)
duels = sum(1 for u, h in tr.duel_starts() if u - epi[u][0] >= T0)
# taker within KA first touches (spell starts)
spell = 0; prev = False
for t in steady:
    tn = any(d(pos(t, x), ball(t)) < KA for x in T)
    if tn and not prev: spell += 1
    prev = tn
print(f"episodes alive at {T0}: {n_alive}, ends {dict(ends)}, steady cycles {cyc}")
print(f"per 1000 steady cycles: ends {1000*sum(ends.values())/cyc:.2f} (t {1000*ends['t']/cyc:.2f}, o {1000*ends['o']/cyc:.2f}), fast keeper kicks {1000*passes/cyc:.1f}, duels {1000*duels/cyc:.2f}, taker touches {1000*spell/cyc:.2f}")
