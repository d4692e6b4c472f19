#!/usr/bin/env python3
"""Share of episodes ending out per run, and whether runs of one setup differ more than
sampling says: the chi-square test of homogeneity of the out share over the runs (a small p
means run-level variance, such as each player's `see` phase being fixed for a run).
Usage: run_variance.py LABEL=A.kwy+B.kwy[+...] [LABEL=...]   (each a '+'-joined list of runs)"""
import math
import sys


def load(path):
    n = out = 0
    for line in open(path):
        if line.startswith('#') or not line.strip():
            continue
        n += 1
        out += line.split()[4] == 'o'
    return n, out


def chi2_sf(x, k):
    """P(X > x) for X chi-square with k degrees of freedom (the regularised upper gamma)."""
    a, z = k / 2.0, x / 2.0
    if z <= 0:
        return 1.0
    front = math.exp(-z + a * math.log(z) - math.lgamma(a))
    if z < a + 1:  # series for the lower gamma
        s = term = 1.0 / a
        i = 1
        while abs(term) > 1e-15 * abs(s):
            term *= z / (a + i)
            s += term
            i += 1
        return 1.0 - s * front
    # Lentz's continued fraction for the upper gamma
    b, c, d = z + 1 - a, 1e300, 1 / (z + 1 - a)
    h, i = d, 1
    while True:
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1 / d if d else 1e300
        c = b + an / c if c else 1e-300
        h *= d * c
        i += 1
        if abs(d * c - 1) < 1e-15:
            return front * h


for arg in sys.argv[1:]:
    label, files = arg.split('=', 1)
    runs = [load(f) for f in files.split('+')]
    big_n, big_o = sum(n for n, _ in runs), sum(o for _, o in runs)
    p = big_o / big_n
    x = sum((o - n * p) ** 2 / (n * p) + (o - n * p) ** 2 / (n * (1 - p)) for n, o in runs)
    shares = [100 * o / n for n, o in runs]
    sd = sum(100 * math.sqrt(s / 100 * (1 - s / 100) / n) for s, (n, _) in zip(shares, runs)) / len(runs)
    print(f"{label}: out per run {', '.join(f'{s:.1f}' for s in shares)} % "
          f"(episodes {', '.join(str(n) for n, _ in runs)}); range {max(shares) - min(shares):.1f} "
          f"points, sampling sd per run about {sd:.1f}; homogeneity chi2 {x:.1f} on {len(runs) - 1} "
          f"df, p {chi2_sf(x, len(runs) - 1):.2g}")
