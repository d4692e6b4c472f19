#!/usr/bin/env python3
"""Ball-keeper collisions (ball touching a keeper after arriving faster than 0.8 m/cycle and left
slower than 0.3, without a kick that step): how often, and what the keeper's next kick does.
Usage: collide.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace, q, mean, d
tr = Trace(sys.argv[1], sys.argv[2])
rows, T, K, epi = tr.rows, tr.T, tr.K, tr.epi
pos, ball, kicked, bvel = tr.pos, tr.ball, tr.kicked, tr.bvel
valid = set(tr.valid)
res = collections.Counter(); kspeed = []
n = 0
for t in tr.valid:
    if t-1 not in valid: continue
    # ball-keeper collision at row t: ball touching a keeper (<= 0.386) and ball speed before > 0.8, after < 0.3
    for k in K:
        if d(pos(t, k), ball(t)) > 0.386: continue
        sin = d(ball(t), ball(t-1)); vout = math.hypot(*bvel(t))
        if sin < 0.8 or vout > 0.3: continue
        if kicked(t, k): continue  # the keeper kicked in this step: not a plain collision
        n += 1
        # what the keeper does next: first kick within 3 cycles and the ball speed after it
        out = 'no kick in 3'
        for w in range(t+1, min(t+4, len(rows))):
            if w not in valid: out = 'episode ended'; break
            if kicked(w, k):
                s = d(ball(w), ball(w-1))
                kspeed.append(round(s, 2))
                out = 'kick fast (>1)' if s > 1 else 'kick slow'
                if s > 1:
                    # is it a pass (toward a teammate) or a fumble: angle to nearest teammate direction
                    mv = math.atan2(ball(w)[1]-ball(w-1)[1], ball(w)[0]-ball(w-1)[0])
                    best = min(abs((math.degrees(mv - math.atan2(pos(w-1, j)[1]-ball(w-1)[1], pos(w-1, j)[0]-ball(w-1)[0])) + 180) % 360 - 180) for j in K if j != k)
                    out += ' to mate' if best < 10 else ' not to mate'
                break
        res[out] += 1
        break
print('keeper ball collisions', n, 'per 1000 play cycles', round(1000*n/len(tr.valid), 2))
for k, v in res.most_common(): print(f"  {k:28s} {v/n:.3f}")
print('  first kick speed q', q(kspeed))
