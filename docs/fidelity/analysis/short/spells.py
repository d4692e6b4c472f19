#!/usr/bin/env python3
"""Spells of taker possession (the referee's take counter running): how many end taken, by where the nearest keeper was when they began.
Usage: spells.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, T, K, epi = tr.rows, tr.T, tr.K, tr.epi
pos, ball = tr.pos, tr.ball
# simulate the referee counter on rows; a spell = from counter 0->1 until reset or end
spells = []; cur = None; cnt = 0
for t in range(1, len(rows)):
    e = epi[t]
    if e is None or t == e[0]:
        cnt = 0; cur = None; continue
    tn = any(d(pos(t, x), ball(t)) < KA for x in T)
    kn = any(d(pos(t, k), ball(t)) < KA for k in K)
    if tn:
        if cnt == 0: cur = {'start': t, 'kdist': [], 'tkn': 0, 'both': 0}
        cnt += 1
        cur['kdist'].append(min(d(pos(t, k), ball(t)) for k in K)); cur['both'] += kn
        if cnt >= 4 and t+1 < len(rows) and (t+1 in tr.ends or epi[t+1] != e):
            cur['end'] = 'taken'; spells.append(cur); cur = None; cnt = 0
    elif kn:
        if cur: cur['end'] = 'reset'; spells.append(cur); cur = None
        cnt = 0
c = collections.Counter(s['end'] for s in spells)
print('spells', dict(c), 'taken share', round(c['taken']/max(1,sum(c.values())), 3))
for end in ('taken', 'reset'):
    ss = [s for s in spells if s['end'] == end]
    print(end, 'first-cycle nearest keeper dist q', q([s['kdist'][0] for s in ss]), 'len q', q([len(s['kdist']) for s in ss]), 'any both', mean([1 if s['both'] else 0 for s in ss]))
print('spells per episode', round(len(spells)/len(tr.eps), 2))
for lab, f in (('keeper within KA at start', lambda s: s['kdist'][0] < KA), ('keeper 1.085-3 m', lambda s: KA <= s['kdist'][0] < 3), ('keeper >3 m', lambda s: s['kdist'][0] >= 3)):
    ss = [s for s in spells if f(s)]
    print(f"{lab:28s} n/ep={len(ss)/len(tr.eps):.2f} taken share={mean([1 if s['end']=='taken' else 0 for s in ss])}")
