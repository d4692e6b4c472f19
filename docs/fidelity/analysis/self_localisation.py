#!/usr/bin/env python3
"""How well the framework knows where it stands: its particle filter over the flags of a `see`.

    python3 docs/fidelity/analysis/self_localisation.py [SAMPLES]

tjpalmer/keepaway `player/WorldModelUpdate.cc`, `calculateStateAgent`: the global neck angle
from the furthest line (the line's direction rounded to 1 degree, so off by up to 0.5),
`initParticlesAgent` (100 particles from the closest flag's distance range and +-1 degree),
`checkParticlesAgent` (keep the particles that fit every flag seen: distance within the
quantisation range, direction within 1 degree), their average, else `calculateStateAgent2`
(not needed here: no sample ran out of particles), then `calculateAngleAgentWithPos` (the neck
angle again, averaged over the flags from that position). rcssserver 16 sends every flag with
`visible_angle = 720`, the distance quantised with `quantize_step_l = 0.01` and then to 0.1 m
(`VisualSenderPlayerV1`, `calcQuantDist`), the direction rounded to a degree. The agent stands
uniformly in the 40 x 40 m region at a uniform neck angle. Prints the position and neck-angle
errors. The 55 flags are rcssserver's (`src/landmarkreader.cpp` defaults, pitch 105 x 68)."""
import math
import random
import sys


def flags():
    pl, pw, pen_l, pen_w, goal_w = 52.5, 34.0, 16.5, 20.16, 7.01
    f = [(0, 0), (0, -pw), (0, pw), (-pl, -pw), (-pl, pw), (pl, -pw), (pl, pw),
         (-pl + pen_l, -pen_w), (-pl + pen_l, 0), (-pl + pen_l, pen_w),
         (pl - pen_l, -pen_w), (pl - pen_l, 0), (pl - pen_l, pen_w),
         (-pl, -goal_w), (-pl, goal_w), (pl, -goal_w), (pl, goal_w)]
    for x in (0, 10, 20, 30, 40, 50):
        for s in ((1, -1), (-1, -1), (1, 1), (-1, 1)) if x else ((1, -1), (1, 1)):
            f.append((s[0] * x, s[1] * (pw + 5)))
    for y in (0, 10, 20, 30):
        for s in ((1, 1), (1, -1), (-1, 1), (-1, -1)) if y else ((1, 1), (-1, 1)):
            f.append((s[0] * (pl + 5), s[1] * y))
    return f + [(-pl, 0), (pl, 0)]  # the goals' centres


def quant_dist(d):
    return round(math.exp(round(math.log(d + 1e-10) / 0.01) * 0.01) / 0.1) * 0.1


def dist_range(q):
    # getMinMaxDistQuantizeValue(q, qstep_l = 0.01, 0.1)
    lo, hi = max(q - 0.05, 1e-6), q + 0.05
    return lo * math.exp(-0.005), hi * math.exp(0.005)


def norm(a):
    return (a + 180.0) % 360.0 - 180.0


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    rng = random.Random(1)
    fl = flags()
    assert len(fl) == 55, len(fl)
    pos_err, neck_err, fallback = [], [], 0
    for _ in range(n):
        x, y = rng.uniform(-20, 20), rng.uniform(-20, 20)
        neck = rng.uniform(-180, 180)
        seen = []
        for fx, fy in fl:
            d = math.hypot(fx - x, fy - y)
            a = math.degrees(math.atan2(fy - y, fx - x)) - neck
            seen.append((fx, fy, quant_dist(d), float(round(norm(a)))))
        neck_est = neck + rng.uniform(-0.5, 0.5)  # the furthest line, rounded to a degree
        closest = min(seen, key=lambda s: s[2])
        lo, hi = dist_range(closest[2])
        parts = []
        for _ in range(100):
            r = rng.uniform(lo, hi)
            ang = math.radians(closest[3] + 180 + neck_est - 1 + 2 * rng.random())
            parts.append((closest[0] + r * math.cos(ang), closest[1] + r * math.sin(ang)))
        for fx, fy, q, a in seen:
            lo, hi = dist_range(q)
            parts = [(px, py) for px, py in parts
                     if lo < math.hypot(fx - px, fy - py) < hi
                     and abs(norm(math.degrees(math.atan2(fy - py, fx - px)) - (a + neck_est))) <= 1.0]
        if not parts:
            fallback += 1
            continue
        ex = sum(p[0] for p in parts) / len(parts)
        ey = sum(p[1] for p in parts) / len(parts)
        pos_err.append(math.hypot(ex - x, ey - y))
        c = sum(math.cos(math.radians(norm(math.degrees(math.atan2(fy - ey, fx - ex)) - a)))
                for fx, fy, _, a in seen)
        s = sum(math.sin(math.radians(norm(math.degrees(math.atan2(fy - ey, fx - ex)) - a)))
                for fx, fy, _, a in seen)
        neck_err.append(abs(norm(math.degrees(math.atan2(s, c)) - neck)))

    def q(v):
        v = sorted(v)
        return " / ".join(f"{v[int(p * (len(v) - 1))]:.3f}" for p in (0.5, 0.9, 0.99))

    print(f"{n} sights, {fallback} without a particle left")
    print(f"position error, m (median / q90 / q99): {q(pos_err)}")
    print(f"neck angle error, degrees (median / q90 / q99): {q(neck_err)}")


if __name__ == "__main__":
    main()
