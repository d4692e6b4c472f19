"""Initial phase of each episode: holder, diagonal keeper, first pass, takers arriving.
usage: initial_phase.py TRACE.csv[.gz] EPISODES.kwy"""
import sys, gzip, csv, math, collections
tr, kwy = sys.argv[1], sys.argv[2]
op = gzip.open if tr.endswith('.gz') else open
rows = {}
with op(tr, 'rt') as f:
    r = csv.reader(f); hdr = next(r)
    idx = {h: i for i, h in enumerate(hdr)}
    for row in r:
        rows[int(row[0])] = [float(x) for x in row]
K = sorted({h.split('_')[0] for h in hdr if h.startswith('k') and h.endswith('_x')})
T = sorted({h.split('_')[0] for h in hdr if h.startswith('t') and h.endswith('_x')})
def P(row, p): return (row[idx[p+'_x']], row[idx[p+'_y']])
def B(row): return (row[idx['ball_x']], row[idx['ball_y']])
def d(a, b): return math.hypot(a[0]-b[0], a[1]-b[1])
eps = []
for l in open(kwy):
    if l.startswith('#') or not l.strip(): continue
    p = l.split('\t'); eps.append((int(p[1]), int(p[2]), int(p[3]), p[4].strip()))
out = []
for (s, e, dur, o) in eps:
    if s not in rows or e not in rows: continue
    r0 = rows[s]
    hold = min(K, key=lambda k: d(P(r0, k), B(r0)))
    diag = max(K, key=lambda k: d(P(r0, k), P(r0, hold)))
    first_pass = None; t10 = None; tkick = None; mind = 1e9; dd = {}
    for c in range(s+1, e):
        r, rp = rows[c], rows[c-1]
        hp = P(r, hold)
        if t10 is None and min(d(P(r, t), hp) for t in T) < 10: t10 = c - s
        if tkick is None and min(d(P(r, t), B(r)) for t in T) < 1.085: tkick = c - s
        if first_pass is None:
            kicked = r[idx[hold+'_kicks']] > rp[idx[hold+'_kicks']]
            sp = math.hypot(r[idx['ball_vx']], r[idx['ball_vy']]) / 0.94  # logged post-decay
            if kicked and sp > 1.2:
                r6 = rows.get(min(c+6, e-1))
                if d(B(r6), P(r, hold)) > 5: first_pass = c - s
        rel = c - s
        if rel in (1, 10, 20, 25, 28, 32): dd[rel] = d(P(r, hold), P(r, diag))
        if (t10 is None or rel <= t10): mind = min(mind, d(P(r, hold), P(r, diag)))
    passed_before = first_pass is not None and (tkick is None or first_pass < tkick)
    out.append(dict(s=s, dur=dur, o=o, hold=hold, diag=diag, fp=first_pass, t10=t10, tk=tkick,
                    passed=passed_before, mind=mind, dd=dd, d0=d(P(r0, hold), P(r0, diag))))
n = len(out)
print(f"{n} episodes, keepers {K}, takers {T}")
def q(v, qs=(0.1, 0.5, 0.9)):
    v = sorted(x for x in v if x is not None)
    return [round(v[int(x*(len(v)-1))], 1) for x in qs] if v else None
print("first taker <10m of holder (cycle) q10/50/90:", q([x['t10'] for x in out]))
print("first taker kickable (cycle):", q([x['tk'] for x in out]))
print("holder's first pass (cycle):", q([x['fp'] for x in out]))
np_ = [x for x in out if not x['passed']]
print(f"holder never passes before a taker reaches the ball: {len(np_)}/{n} ({100*len(np_)/n:.0f}%)")
print("  their durations:", sorted(x['dur'] for x in np_)[:40], collections.Counter(x['o'] for x in np_))
short = [x for x in out if x['dur'] < 55]
print(f"episodes < 55 cycles: {len(short)}; of them holder never passed first: {sum(1 for x in short if not x['passed'])}")
print("by holder:", {h: (sum(1 for x in out if x['hold']==h and not x['passed']), sum(1 for x in out if x['hold']==h)) for h in K})
print("dist holder-diag at reset q10/50/90:", q([x['d0'] for x in out]))
for c in (10, 20, 25, 28, 32):
    print(f"dist holder-diag at cycle {c}: passed q10/50/90 {q([x['dd'].get(c) for x in out if x['passed']])}  not passed {q([x['dd'].get(c) for x in np_])}")
print("min dist holder-diag before first taker<10m: passed", q([x['mind'] for x in out if x['passed']]), "not passed", q([x['mind'] for x in np_]))
if len(sys.argv) > 3:
    for x in out[:int(sys.argv[3])]: print(x)
