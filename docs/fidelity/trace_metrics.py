#!/usr/bin/env python3
"""Mechanism metrics from a cycle-by-cycle Takeaway trace (format of
/work/shared/reference/rcssserver/ta3_4v3_40x40.trace.csv.gz) plus its .kwy episode file.
Usage: trace_metrics.py TRACE.csv[.gz] EPISODES.kwy [--hold 10]
Row t = state after step t; a counter that rises from row t-1 to t = command executed in step t
(decided from row t-1). Episode (start,end) from the .kwy; row `end` already shows the reset."""
import sys, math, collections
from trace_io import KA, Trace, q, d
args = sys.argv[1:]; hold = 10.0
if '--hold' in args: i = args.index('--hold'); hold = float(args[i+1]); del args[i:i+2]
tr = Trace(args[0], args[1])
rows, H, K, T, P, eps, ends, epi = tr.rows, tr.H, tr.K, tr.T, tr.P, tr.eps, tr.ends, tr.epi
pos, ball, bvel, cnt = tr.pos, tr.ball, tr.bvel, tr.cnt
ang = lambda v: math.atan2(v[1], v[0])
def nd(a):
    while a > math.pi: a -= 2*math.pi
    while a < -math.pi: a += 2*math.pi
    return a
valid = tr.valid
kicks = {(t, p): d(ball(t-1), ball(t)) for t in valid for p in P if cnt(t, p, 'kicks') > cnt(t-1, p, 'kicks')}
holder, takernear = tr.holder, tr.taker_near
def truepass(t, p):
    if kicks.get((t, p), 0) <= 1.0 or t+2 >= len(rows) or epi[t+2] != epi[t-1]: return None
    if d(ball(t+2), pos(t+2, p)) < 2.0: return None
    b0 = ball(t-1); b1 = ball(t); dv = (b1[0]-b0[0], b1[1]-b0[1]); best = None
    for k in K:
        if k == p: continue
        kp = pos(t-1, k); a = math.degrees(abs(nd(ang((kp[0]-b0[0], kp[1]-b0[1])) - ang(dv))))
        if best is None or a < best[0]: best = (a, k, d(b0, kp))
    return best
play = len(valid)
kk = [v for (t, p), v in kicks.items() if p in K]
print(f"setup {len(K)} keepers vs {len(T)} takers, {len(eps)} episodes, {play} play cycles")
print(f"keeper kick commands per s {len(kk)/play*10:.2f}; leave speed q {q(kk)}; share >1 m/cycle {sum(v>1 for v in kk)/len(kk):.2f}")
print("tackles:", {p: int(cnt(len(rows)-1, p, 'tackles')-cnt(0, p, 'tackles')) for p in P})
tsp = [d(pos(t, x), pos(t-1, x)) for t in valid for x in T]
print(f"taker displacement per cycle q {q(tsp)} (stored post-decay velocity = 0.4 x this)")
# spells and passes
spells = []; cur = None
for t in valid:
    h = holder(t-1)
    if cur and (h != cur['k'] or epi[t-1] != cur['ep']): spells.append(cur); cur = None
    if h and cur is None: cur = dict(k=h, start=t, ep=epi[t-1], end='lost')
    if cur:
        tp = truepass(t, h)
        if tp:
            cur.update(end='pass', dur=t-cur['start']+1, tgt=tp[1], err=tp[0], dist=tp[2], sp=kicks[(t, h)],
                       nt=min(d(pos(t-1, h), pos(t-1, x)) for x in T), t=t)
            spells.append(cur); cur = None
ps = [s for s in spells if s['end'] == 'pass']
print(f"true passes {len(ps)}: per s {len(ps)/play*10:.2f}, per episode {len(ps)/len(eps):.1f}")
print(f"  cycles holder-kickable -> pass kick q {q([s['dur'] for s in ps])} mean {sum(s['dur'] for s in ps)/len(ps):.1f}")
print(f"  pass speed q {q([s['sp'] for s in ps])}; distance q {q([s['dist'] for s in ps])}; dir error deg q {q([s['err'] for s in ps])}")
print(f"  nearest taker to passer at pass q {q([s['nt'] for s in ps])}; share > hold {sum(s['nt']>hold for s in ps)/len(ps):.2f}")
oc = collections.Counter(); fl = []; run = []
for s in ps:
    t, k, tgt, e = s['t'], s['k'], s['tgt'], s['ep']; r = None
    for u in range(t, e[1]):
        if u >= len(rows): break
        h = holder(u)
        if takernear(u): r = 'taker first' if not h else 'taker+keeper'; break
        if h and h != k:
            r = 'intended' if h == tgt else 'other keeper'
            if r == 'intended': fl.append(u-t); run.append(d(pos(t-1, tgt), pos(u, tgt)))
            break
        if h == k and u > t+2: r = 'back to passer'; break
    oc[r or ('out' if e[3] == 'o' else 'end')] += 1
print("  pass outcome shares", {k: round(v/len(ps), 3) for k, v in oc.most_common()})
print(f"  flight cycles q {q(fl)}; receiver run distance q {q(run)}")
# episode ends
ec = collections.Counter()
for e in eps:
    if e[3] != 't' or e[1] > len(rows): continue
    lastk = next((t for t in range(e[1]-1, e[0]-1, -1) if holder(t)), None)
    if lastk is None: ec['no keeper touch'] += 1; continue
    ec['taken from holder' if takernear(lastk) else 'after ball left keeper'] += 1
print("taken-episode mechanism", dict(ec))
# episode start
fa = collections.Counter(); fd = []; fk = []; t10 = []; delay = []; nopass = 0; n = 0
nopass_by = collections.Counter(); holders = collections.Counter()
for e in eps[1:]:
    s, en = e[0], e[1]
    if en >= len(rows): continue
    for p in P:
        a = 'kick' if (s+1, p) in kicks else 'dash' if cnt(s+1, p, 'dashes') > cnt(s, p, 'dashes') else 'turn' if cnt(s+1, p, 'turns') > cnt(s, p, 'turns') else 'none'
        fa[(p[0], a)] += 1
        fd.append(next((t-s for t in range(s+1, min(en, s+30)) if cnt(t, p, 'dashes') > cnt(t-1, p, 'dashes')), 99))
    h0 = min(K, key=lambda k: d(pos(s, k), ball(s)))
    k1 = next((t-s for t in range(s+1, en) if (t, h0) in kicks), None)
    if k1: fk.append(k1)
    tt = next((t for t in range(s, en) if holder(t) == h0 and min(d(pos(t, h0), pos(t, x)) for x in T) < hold), None)
    if tt is None: continue
    n += 1; t10.append(tt-s)
    fp = None
    for t in range(s+1, en):
        if holder(t-1) == h0 and truepass(t, h0): fp = t; break
        if takernear(t) or (holder(t) and holder(t) != h0): break
    if fp: delay.append(fp-tt)
    else: nopass += 1; nopass_by[h0] += 1
    holders[h0] += 1
print("first step after reset (role, action):", dict(sorted(fa.items())))
# who the third taker marks, by the initial holder's number (it depends on the number order
# the framework breaks ties in); and initial holders that never passed, by number
if len(T) > 2:
    mk = collections.defaultdict(collections.Counter)
    for e in eps[1:]:
        s = e[0]
        if e[1] >= len(rows) or e[1] - s < 30: continue
        h0 = min(K, key=lambda k: d(pos(s, k), ball(s))); t = s + 25
        far = max(T, key=lambda x: d(pos(t, x), ball(t)))
        near = min(K, key=lambda k: d(pos(t, k), pos(t, far))); p0 = pos(s, near)
        mk[h0]['holder' if near == h0 else 'centre' if abs(p0[0]) < 3 and abs(p0[1]) < 3 else 'corner'] += 1
    print("keeper the third taker marks at cycle 25, by initial holder:", {h: dict(c) for h, c in sorted(mk.items())})
print(f"first dash cycle q {q(fd)}; initial holder first kick cycle q {q(fk)}")
print(f"first taker within hold distance of initial holder at cycle q {q(t10)}; then pass after q {q(delay)} cycles; holder never passed in {nopass}/{n}")
print("  never passed, by initial holder:", {h: f"{nopass_by[h]}/{holders[h]}" for h in sorted(holders)})
dur = [e[2] for e in eps]; print("duration share in [4,6) s:", round(sum(40 <= x < 60 for x in dur)/len(dur), 3))
