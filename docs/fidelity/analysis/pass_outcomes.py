#!/usr/bin/env python3
"""Keepers' passes in a cycle-by-cycle trace and what became of them, by pass length.

    python3 docs/fidelity/analysis/pass_outcomes.py TRACE.csv[.gz] EPISODES.kwy

A pass: one keeper alone kicks, the ball leaves faster than 1.2 m/cycle (the logged speed is
after the decay) and is more than 5 m from the kicker six cycles later. Its target is the
keeper nearest in direction to the ball's flight, its length the distance to that keeper.
Its outcome is the first player other than the passer within the kickable distance of the
ball: another keeper, a taker, the passer again ('self'), or the episode's end before anyone
('end-o' / 'end-t'). The prep kicks are the passer's kicks in the ten cycles before; per length also the
median speed, how far the flight is off the target's direction and how far the nearest taker
stands from the line to the target, at the kick. Reads the
rcssserver trace of ../shared/reference/rcssserver and ours (`aarl-server --standalone --trace`)
alike; the standard error of a share p of n passes is sqrt(p(1-p)/n)."""
import collections
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from trace_io import KA, Trace, d  # noqa: E402

BINS = ((0, 15), (15, 25), (25, 35), (35, 1e9))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    tr = Trace(sys.argv[1], sys.argv[2])
    keepers, takers, pos, ball, kicked = tr.K, tr.T, tr.pos, tr.ball, tr.kicked
    last = len(tr.rows) - 1
    outcome = collections.defaultdict(collections.Counter)
    prep = collections.defaultdict(list)
    shape = collections.defaultdict(list)
    play = 0
    for start, end, _, how in tr.eps:
        end = min(end, last)
        play += end - start
        c = start + 1
        while c < end:
            by_k = [k for k in keepers if kicked(c, k)]
            speed = math.hypot(*tr.bvel(c)) / 0.94
            if len(by_k) != 1 or any(kicked(c, t) for t in takers) or speed <= 1.2:
                c += 1
                continue
            k = by_k[0]
            if d(ball(min(c + 6, end - 1)), pos(c, k)) <= 5:
                c += 1
                continue
            origin = pos(c - 1, k)
            flight = math.atan2(tr.bvel(c)[1], tr.bvel(c)[0])

            def off(q):
                qx, qy = pos(c, q)
                a = math.atan2(qy - origin[1], qx - origin[0]) - flight
                return abs(math.atan2(math.sin(a), math.cos(a)))

            target = min((q for q in keepers if q != k), key=off)
            length = d(pos(c, target), origin)
            tx, ty = pos(c, target)

            def to_line(p):
                # distance of p from the segment origin -> target
                vx, vy = tx - origin[0], ty - origin[1]
                u = ((p[0] - origin[0]) * vx + (p[1] - origin[1]) * vy) / (vx * vx + vy * vy)
                u = min(1.0, max(0.0, u))
                return d(p, (origin[0] + u * vx, origin[1] + u * vy))

            lane = min(to_line(pos(c, t)) for t in takers)
            what = "end-" + how
            for c3 in range(c + 1, end):
                if any(d(pos(c3, t), ball(c3)) < KA for t in takers):
                    what = "taker"
                    break
                if any(d(pos(c3, q), ball(c3)) < KA for q in keepers if q != k):
                    what = "keeper"
                    break
                if c3 > c + 3 and d(pos(c3, k), ball(c3)) < KA:
                    what = "self"
                    break
            b = next(b for b in BINS if b[0] <= length < b[1])
            outcome[b][what] += 1
            prep[b].append(sum(kicked(c2, k) for c2 in range(max(start + 1, c - 10), c)))
            shape[b].append((speed, math.degrees(off(target)), lane))
            c += 6
    print(f"{len(tr.eps)} episodes, {play} cycles of play")
    for b in BINS:
        n = sum(outcome[b].values())
        if n == 0:
            continue
        label = f"{b[0]}-{b[1]:.0f} m" if b[1] < 1e9 else f"{b[0]}+ m"
        shares = "  ".join(f"{w} {100 * v / n:4.1f} %" for w, v in sorted(outcome[b].items()))
        print(f"  {label:9s} {n:5d} passes ({1000 * n / play:5.2f} per 1000 cycles)  {shares}"
              f"  prep kicks mean {sum(prep[b]) / n:.2f}")
        med = [sorted(x[i] for x in shape[b])[n // 2] for i in range(3)]
        print(f"            median speed {med[0]:.2f} m/cycle, {med[1]:.2f} deg off the target,"
              f" nearest taker {med[2]:.2f} m from the pass line")


if __name__ == "__main__":
    main()
