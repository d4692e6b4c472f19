"""Replay the initial holder's world-model bookkeeping of the other players (sight only) on a
trace's true positions, with the keepaway framework's rules, and measure how often the holder is
unsure of some player (keeperStateVars -> 0, 'clueless' hold) through the pressure window.

Rules (upstream: tjpalmer/keepaway player/WorldModelUpdate.cc processLastSeeMessage,
mapUnknownPlayers, WorldModel.cc getFirstEmptySpotInSet, getMaxTraveledDistance; rcssserver
VisualSenderPlayerV1 unum/team far lengths 20/40 and 40/60):
  * a see in 2 of 3 cycles (random phase); confidence 1 - age/100, threshold 0.88;
  * the reset wipes all confidences;
  * sighting distance log-quantised (step 0.1 in ln d), direction to 1 degree;
  * team missing with p=(d-40)/20, else number missing with p=(d-20)/20 (clamped);
  * named -> its slot; unnamed with team -> nearest confident (>=0.88) same-team slot not seen
    this cycle within min(7.5, age*1.05+2) m, else the FIRST slot (by number, not me) with
    conf <= 0.88 (which may be the wrong player; slots above the real team size are phantoms);
    no team -> nearest confident slot of either team under the same tolerance, else first empty
    opponent slot when d<3 or (dmin - maxTravel) > 10;
  * HEAR=1: a teammate's OurPos also refreshes the sender's slot (what aarl does: one random
    teammate within 50 m per cycle, conf 0.99); HEAR=0: upstream (decodeStr gets the
    listener's own number, so WMOurPos::process updates the listener itself -> ignored).
Not modelled: removeGhosts, belief motion between sights, the twin deletion, OppPos.
usage: holder_wm_replay.py TRACE.csv[.gz] EPISODES.kwy [draws]"""
import sys, gzip, csv, math, random
tr, kwy = sys.argv[1], sys.argv[2]
draws = int(sys.argv[3]) if len(sys.argv) > 3 else 20
import os
WIN = int(os.environ.get("WIN", "6"))
op = gzip.open if tr.endswith('.gz') else open
rows = {}
with op(tr, 'rt') as f:
    r = csv.reader(f); hdr = next(r); idx = {h: i for i, h in enumerate(hdr)}
    for row in r: rows[int(row[0])] = [float(x) for x in row]
K = sorted({h.split('_')[0] for h in hdr if h.startswith('k') and h.endswith('_x')})
T = sorted({h.split('_')[0] for h in hdr if h.startswith('t') and h.endswith('_x')})
def P(row, p): return (row[idx[p+'_x']], row[idx[p+'_y']])
def B(row): return (row[idx['ball_x']], row[idx['ball_y']])
def d(a, b): return math.hypot(a[0]-b[0], a[1]-b[1])
eps = []
for l in open(kwy):
    if l.startswith('#') or not l.strip(): continue
    p = l.split('\t'); eps.append((int(p[1]), int(p[2]), int(p[3]), p[4].strip()))
def clamp(x): return max(0.0, min(1.0, x))
def qpoint(o, t):
    dx, dy = t[0]-o[0], t[1]-o[1]; dd = math.hypot(dx, dy)
    qd = round(math.exp(round(math.log(dd+1e-10)/0.1)*0.1)/0.1)*0.1
    a = round(math.degrees(math.atan2(dy, dx)))
    return (o[0]+qd*math.cos(math.radians(a)), o[1]+qd*math.sin(math.radians(a)))
NSLOT = 11
def run(hear, rng, s, e):
    r0 = rows[s]
    hold = min(K, key=lambda k: d(P(r0, k), B(r0)))
    me = int(hold[1:])
    t10 = None
    for c in range(s+1, e):
        if min(d(P(rows[c], t), P(rows[c], hold)) for t in T) < 10: t10 = c; break
    if t10 is None: return None
    # slots: ('k', n) / ('t', n) -> [pos, lastSeen]
    NEVER = -10**9
    slot = {(side, n): [None, NEVER] for side in 'kt' for n in range(1, NSLOT+1)}
    phase = rng.randrange(3)
    def conf(key, c): return max(0.0, 1 - (c - slot[key][1]) / 100)
    sure_hist = {}
    for c in range(s+1, min(e, t10+WIN+1)):
        row = rows[c]; mp = P(row, hold)
        if c % 3 != phase:
            unknown = []
            for side, names in (('k', K), ('t', T)):
                for nm in names:
                    if side == 'k' and nm == hold: continue
                    tp = P(row, nm); dist = d(tp, mp); sp = qpoint(mp, tp)
                    if rng.random() < clamp((dist-40)/20): unknown.append((None, sp, dist))
                    elif rng.random() < clamp((dist-20)/20): unknown.append((side, sp, dist))
                    else: slot[(side, int(nm[1:]))] = [sp, c]
            for side, sp, dist in unknown:   # mapUnknownPlayers
                best, bd = None, 1e9
                for key, (pos, ls) in slot.items():
                    if side is not None and key[0] != side: continue
                    if key == ('k', me) or pos is None: continue
                    if conf(key, c) >= 0.88 and ls != c:
                        dd = d(pos, sp)
                        if dd < bd: best, bd = key, dd
                if best is not None and bd < 7.5 and bd < (c - slot[best][1])*1.05 + 2:
                    slot[best] = [sp, c]; continue
                tgt = side if side is not None else ('t' if (dist < 3 or (best is not None and bd - (c - slot[best][1])*1.05 > 10) or best is None) else None)
                if tgt is None: continue
                for n in range(1, NSLOT+1):
                    key = (tgt, n)
                    if key == ('k', me): continue
                    if conf(key, c) <= 0.88:
                        slot[key] = [sp, c]; break
        if hear:
            mates = [k for k in K if k != hold and d(P(row, k), mp) <= 50]
            if mates:
                j = rng.choice(mates)
                slot[('k', int(j[1:]))] = [P(rows[c-1], j), c-1]
        need = [('k', int(k[1:])) for k in K if k != hold] + [('t', int(t[1:])) for t in T]
        sure_hist[c] = all(conf(key, c) >= 0.88 for key in need)
        unsure = [key for key in need if conf(key, c) < 0.88]
        sure_hist[(c, 'u')] = unsure
    window = [sure_hist[c] for c in range(t10, min(e, t10+WIN+1)) if c in sure_hist]
    # upstream passes a median 2 (q90 5) cycles after pressure: clueless = unsure in the whole window
    clueless = not any(window)
    first_unsure = sure_hist.get((t10, 'u'), [])
    return hold, clueless, first_unsure
for hear in (0, 1):
    rng = random.Random(7)
    n = 0; cl = 0; byh = {}; who = {}
    for (s, e, dur, o) in eps:
        if s not in rows or e - s < 20: continue
        for _ in range(draws):
            res = run(hear, rng, s, e)
            if res is None: continue
            h, c_, u = res
            n += 1; cl += c_
            a = byh.setdefault(h, [0, 0]); a[0] += c_; a[1] += 1
            for key in u: who[key] = who.get(key, 0) + 1
    print(f"HEAR={hear}: holder clueless through cycles t10..t10+{WIN} in {100*cl/n:.1f}% of {n//draws} episodes x {draws} draws")
    print("   by holder:", {h: f"{100*a[0]/a[1]:.0f}%" for h, a in sorted(byh.items())})
    print("   unsure objects at t10 (count over draws):", dict(sorted(who.items())))
