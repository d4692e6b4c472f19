#!/usr/bin/env python3
"""Extra mechanism metrics for a Takeaway trace (reference CSV format) + .kwy.
Usage: mech.py TRACE.csv[.gz] EPISODES.kwy   (reads the trace with ../../trace_io.py)"""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, H, K, T, P, eps, ends, epi, valid = tr.rows, tr.H, tr.K, tr.T, tr.P, tr.eps, tr.ends, tr.epi, tr.valid
pos, ball, cnt, kicked, holder, tkick, ntk = tr.pos, tr.ball, tr.cnt, tr.kicked, tr.holder, tr.taker_near, tr.nearest_taker
play = len(valid)
print(f"{len(K)}v{len(T)}: {len(eps)} episodes, {play} play cycles, mean dur {mean([e[2] for e in eps])/10:.2f} s")
# 1. team possession timeline: per play cycle, state = K (a keeper kickable, no taker), T (taker kickable),
#    F (free ball). Team-possession spell: from first K until first T-kickable row.
st = {}
for t in valid:
    u = t-1; h = holder(u); tk = tkick(u)
    st[u] = 'C' if (h and tk) else 'K' if h else 'T' if tk else 'F'
c = collections.Counter(st.values()); print("row state shares (K keeper only, T taker only, C contested, F free):", {k: round(v/len(st), 3) for k, v in sorted(c.items())})
# 2. keeper holds: spells of consecutive rows a given keeper is kickable with no taker kickable
spells = []; cur = None
for t in valid:
    u = t-1; h = holder(u) if not tkick(u) else None
    if cur and (h != cur[0] or epi[u] != cur[3]): spells.append(cur); cur = None
    if h and cur is None: cur = [h, u, u, epi[u]]
    if cur: cur[2] = u
L = [s[2]-s[1]+1 for s in spells]
print(f"keeper kickable spells {len(spells)}: per s {len(spells)/play*10:.2f}; length q {q(L)} mean {mean(L)}")
# pressure: per spell, cycles kickable with nearest taker < 10 / < 5 / < 3 m
p10 = [sum(ntk(u, s[0]) < 10 for u in range(s[1], s[2]+1)) for s in spells]
p5 = [sum(ntk(u, s[0]) < 5 for u in range(s[1], s[2]+1)) for s in spells]
p3 = [sum(ntk(u, s[0]) < 3 for u in range(s[1], s[2]+1)) for s in spells]
print(f"  rows per spell with taker <10m q {q(p10)} mean {mean(p10)}; <5m mean {mean(p5)}; <3m mean {mean(p3)}")
tot = collections.Counter()
for t in valid:
    u = t-1; h = holder(u)
    if h and not tkick(u):
        n = ntk(u, h); tot['k'] += 1; tot['<10'] += n < 10; tot['<5'] += n < 5; tot['<3'] += n < 3; tot['<2'] += n < 2
print("  keeper-kickable rows:", tot['k'], "share with nearest taker <10/<5/<3/<2 m:", [round(tot[x]/tot['k'], 3) for x in ('<10', '<5', '<3', '<2')])
# how spells end
se = collections.Counter()
for s in spells:
    k, a, b, e = s; u = b+1
    if u >= len(rows) or epi[u] != e: se['episode end'] += 1; continue
    if tkick(u): se['taker reaches (from holder)'] += 1; continue
    if holder(u) and holder(u) != k: se['other keeper'] += 1; continue
    # ball left: by kick speed
    sp = d(ball(u), ball(b)); se['left >1 m/c' if sp > 1 else 'left slow'] += 1
print("  spell ends:", {k: round(v/len(spells), 3) for k, v in se.most_common()})
# 3. free-ball phases after a keeper spell: who gets the ball next
fo = collections.Counter(); fl = []; fd = []
for s in spells:
    k, a, b, e = s; u = b+1
    if u >= len(rows) or epi[u] != e or tkick(u) or holder(u): continue
    r = None
    for w in range(u, e[1]):
        if w >= len(rows): break
        if tkick(w): r = 'taker'; break
        h = holder(w)
        if h: r = 'self' if h == k else 'keeper'; break
    if r is None: r = 'out' if e[3] == 'o' else 'end'
    fo[r] += 1
    if r in ('taker', 'keeper', 'self'): fl.append(w-u)
print("  after the ball left a holder, next touch:", {k: round(v/sum(fo.values()), 3) for k, v in fo.most_common()}, "n", sum(fo.values()), "free cycles q", q(fl))
# 4. receivers missing: fast ball (>1.0) passes within 3 m of a keeper (not passer) but it does not get kickable there
miss = 0; near = 0
for s in spells:
    k, a, b, e = s; u = b+1
    if u >= len(rows) or epi[u] != e or d(ball(u), ball(b)) < 1: continue
    closest = {}
    for w in range(u, min(e[1], u+25, len(rows))):
        for kk in K:
            if kk == k: continue
            dd = d(pos(w, kk), ball(w)); closest[kk] = min(closest.get(kk, 99), dd)
        if tkick(w) or (holder(w) and holder(w) != k): break
    for kk, dd in closest.items():
        if dd < 3:
            near += 1; miss += dd >= KA
print(f"  fast balls passing within 3 m of a keeper: {near}, not kickable for it: {miss} ({miss/max(near,1):.2f})")
# 5. episode ends
eg = collections.Counter(); lastk = []; tend = []
for e in eps:
    if e[1] > len(rows) or e[1] - 1 >= len(rows): continue
    u = e[1]-1; b = ball(u)
    side = 'x' if abs(b[0]) > abs(b[1]) else 'y'
    corner = abs(b[0]) > 14 and abs(b[1]) > 14
    eg[(e[3], 'corner' if corner else 'edge' if max(abs(b[0]), abs(b[1])) > 14 else 'inner')] += 1
    lk = next((w for w in range(u, e[0]-1, -1) if holder(w) and not tkick(w)), None)
    if lk is not None: lastk.append(u-lk)
print("episode end ball place (reason, region: corner = |x|,|y|>14):", dict(sorted(eg.items())))
print("  cycles from last keeper-only kickable row to the end q", q(lastk))
# 6. takers closing: per cycle change of nearest-taker distance to a holder while 2-15 m
cl = []
for t in valid:
    u = t-1; h = holder(u)
    if not h or t >= len(rows) or epi[t] != epi[u]: continue
    for x in T:
        d0 = d(pos(u, x), pos(u, h))
        if 2 < d0 < 15: cl.append(d0 - d(pos(t, x), pos(t, h)))
print("  takers closing on holder (2-15 m) m/cycle q", q(cl))
# 7. cycles from nearest taker < 10 m (entering) to the holder's ball leaving fast, per spell where it happened
lat = []; nolat = 0
for s in spells:
    k, a, b, e = s
    t10 = next((u for u in range(a, b+1) if ntk(u, k) < 10), None)
    if t10 is None: continue
    u = b+1
    if u < len(rows) and epi[u] == e and not tkick(u) and d(ball(u), ball(b)) > 1: lat.append(b+1-t10)
    else: nolat += 1
print(f"  spells with taker <10m: pass after q {q(lat)} mean {mean(lat)}; no fast exit {nolat}/{len(lat)+nolat}")
# 8. possessions per episode: number of keeper spells started by reception from a different keeper
