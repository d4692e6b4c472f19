#!/usr/bin/env python3
"""Contested balls (a keeper and a taker both within kickable distance) and the takers around
them, for comparing a trace of ours with the reference trace (2026-12-22):
1. the last kick before each episode end (keeper, taker or both) by end reason;
2. contested spells: how the ball leaves them, and how many end taken while still contested;
3. contested cycles: who kicks (keeper, taker, both) and how often the ball stays contested;
4. a taker within kickable distance: what it does next (kick, dash, turn), nearest or not;
5. the second taker's lag behind the first (distance to the ball, second minus first) in
   play after an episode's first 60 cycles, by the first taker's distance.
Usage: contests.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, d
tr = Trace(sys.argv[1], sys.argv[2])
rows = tr.rows


def state(u):
    b = tr.ball(u)
    k = any(d(tr.pos(u, x), b) < KA for x in tr.K)
    t = any(d(tr.pos(u, x), b) < KA for x in tr.T)
    return 'C' if k and t else 'K' if k else 'T' if t else 'F'


eps = [e for e in tr.eps if e[1] < len(rows)]
n_play = len(tr.valid)
print(f"{len(eps)} episodes, {n_play} play cycles")
# 1. the last kick before the end
last = collections.Counter()
for (s, e, _, r) in eps:
    who = 'none'
    if (kick := tr.last_kick(s, e)) is not None:
        _, ks, ts = kick
        who = 'both' if ks and ts else 'keeper' if ks else 'taker'
    last[(r, who)] += 1
print("1. last kick before the end, share of episodes:",
      {f"{r} after {w}": round(v / len(eps), 3) for (r, w), v in sorted(last.items())})
# 2. contested spells
valid = set(tr.valid)
exits = collections.Counter()
spells = 0
for t in tr.valid:
    u = t - 1
    if state(u) != 'C' or (u - 1 in valid and tr.epi[u - 1] == tr.epi[u] and state(u - 1) == 'C'):
        continue
    e = tr.epi[u]
    w = u
    while w + 1 < e[1] and state(w) == 'C':
        w += 1
    spells += 1
    exits['still contested at the end: ' + e[3] if state(w) == 'C' else 'to ' + state(w)] += 1
print(f"2. contested spells {spells} ({spells / n_play * 1000:.1f} per 1000 cycles):",
      {k: round(v / spells, 3) for k, v in sorted(exits.items())})
# 3. contested cycles
cyc = collections.Counter()
for t in tr.valid:
    u = t - 1
    if state(u) != 'C':
        continue
    b = tr.ball(u)
    kk = any(tr.kicked(t, x) for x in tr.K if d(tr.pos(u, x), b) < KA)
    tk = any(tr.kicked(t, x) for x in tr.T if d(tr.pos(u, x), b) < KA)
    who = 'both kick' if kk and tk else 'keeper kicks' if kk else 'taker kicks' if tk else 'nobody'
    cyc[who] += 1
    cyc[(who, tr.epi[t] == tr.epi[u] and state(t) == 'C')] += 1
tot = sum(cyc[w] for w in ('both kick', 'keeper kicks', 'taker kicks', 'nobody'))
print("3. contested cycles", tot, {w: f"{cyc[w] / tot:.3f} (stays contested {cyc[(w, True)] / cyc[w]:.2f})"
                                   for w in ('both kick', 'keeper kicks', 'taker kicks', 'nobody') if cyc[w]})
# 4. takers within kickable distance
near = collections.Counter()
for t in tr.valid:
    u = t - 1
    b = tr.ball(u)
    dist = {x: d(tr.pos(u, x), b) for x in tr.T}
    first = min(tr.T, key=lambda x: dist[x])
    kn = any(d(tr.pos(u, k), b) < KA for k in tr.K)
    for x in tr.T:
        if dist[x] >= KA:
            continue
        key = ('nearest' if x == first else 'other') + (', keeper in reach' if kn else ', alone')
        near[key] += 1
        near[(key, tr.command(t, x))] += 1
print("4. a taker in reach of the ball, its next command:")
for key in sorted(k for k in near if isinstance(k, str)):
    n = near[key]
    print(f"   {key}: {n}", {a: round(near[(key, a)] / n, 3) for a in ('kicks', 'dashes', 'turns', 'none')})
# 5. the second taker's lag
lag = collections.defaultdict(list)
for t in tr.valid:
    u = t - 1
    if u - tr.epi[u][0] < 60:
        continue
    b = tr.ball(u)
    ts = sorted(tr.T, key=lambda x: d(tr.pos(u, x), b))
    d0 = d(tr.pos(u, ts[0]), b)
    band = 'first in reach' if d0 < KA else 'first < 3 m' if d0 < 3 else 'first < 6 m' if d0 < 6 else None
    if band:
        lag[band].append(round(d(tr.pos(u, ts[1]), b) - d0, 2))
print("5. second taker's lag behind the first (m), q10 q25 q50 q75 q90:",
      {k: q(v) for k, v in sorted(lag.items())})
