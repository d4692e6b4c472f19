#!/usr/bin/env python3
"""Where the outs come from (2026-12-24): each episode that ends out, by the last kick before
its end (keeper, taker or both in one cycle) and how fast that kick sent the ball ('fast': it
moved over 1 m in the kick's cycle, as trace_io's duel categories), per 1000 play cycles, so a
trace of ours and the reference trace of different lengths compare. Then the ball's acceleration
by who kicked (kicks add up and clip at ball_accel_max 2.7 in rcssserver and in ours, so it says
what the players chose), and where the two players were when a keeper and a taker kicked at once.
Usage: outs_by_last_kick.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections, math
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, d
tr = Trace(sys.argv[1], sys.argv[2])
rows = tr.rows
eps = [e for e in tr.eps if e[1] < len(rows)]
n_play = len(tr.valid)
per = 1000 / n_play
outs = collections.Counter()
for (s, e, _, r) in eps:
    if r != 'o':
        continue
    key = 'no kick'
    if (kick := tr.last_kick(s, e)) is not None:
        t, ks, ts = kick
        who = 'keeper+taker' if ks and ts else 'keeper' if ks else 'taker'
        key = who + (' fast' if d(tr.ball(t), tr.ball(t - 1)) > 1 else ' slow')
    outs[key] += 1
n_out = sum(outs.values())
print(f"{len(eps)} episodes, {n_play} play cycles, {n_out} out "
      f"({n_out * per:.2f} per 1000 play cycles)")
print("outs per 1000 play cycles by the last kick:",
      {k: round(v * per, 2) for k, v in sorted(outs.items())})
# The ball's acceleration in the cycles in which somebody kicked, by who kicked and whether a
# keeper and a taker were both within kickable distance: the change of its velocity with the
# decay undone (vel_t = (vel_{t-1} + accel) * ball_decay, noise included).
acc = collections.defaultdict(list)
both = collections.defaultdict(list)
for t in tr.valid:
    u = t - 1
    b = tr.ball(u)
    ks = [k for k in tr.K if tr.kicked(t, k)]
    ts = [x for x in tr.T if tr.kicked(t, x)]
    if not ks and not ts:
        continue
    contested = any(d(tr.pos(u, k), b) < KA for k in tr.K) and any(d(tr.pos(u, x), b) < KA for x in tr.T)
    who = 'keeper+taker' if ks and ts else 'keeper' if ks else 'taker'
    v0, v1 = tr.bvel(u), tr.bvel(t)
    acc[(who, 'contested' if contested else 'alone')].append(d((v1[0] / 0.94, v1[1] / 0.94), v0))
    if ks and ts:
        k, x = ks[0], ts[0]
        both['keeper-taker distance (m)'].append(d(tr.pos(u, k), tr.pos(u, x)))
        both['taker speed (m/cycle)'].append(math.hypot(tr.cnt(u, x, 'vx'), tr.cnt(u, x, 'vy')))
n_both = sum(len(v) for (w, _), v in acc.items() if w == 'keeper+taker')
print(f"cycles with a keeper and a taker kicking: {n_both} ({n_both * per:.2f} per 1000 play cycles)")
print("ball acceleration by who kicked, n and q10 q25 q50 q75 q90:")
for k in sorted(acc):
    print(f"   {k[0]}, {k[1]}: {len(acc[k])} {q(acc[k])}")
print("when both kicked, before the kick, q10 q25 q50 q75 q90:", {k: q(v) for k, v in both.items()})
