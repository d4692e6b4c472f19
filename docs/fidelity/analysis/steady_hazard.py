#!/usr/bin/env python3
"""Split a setup's episode durations into the early mode and steady play.

    python3 docs/fidelity/analysis/steady_hazard.py NAME=A.kwy[+B.kwy...] ... [--split 6.5]

Per log (several .kwy joined by '+' are pooled): episodes, mean, the share ending by SPLIT
seconds (the initial holder's duel in its corner, before the first pass lands) and how many of
them end out, then steady play: the mean excess beyond SPLIT (for a memoryless tail it is
1 / the per-second chance of losing the ball, so it reads as the keepers' loss rate in
steady play), with a bootstrap 95 % interval (1000 resamples, seeded), and the share of
those episodes ending out. mean = split-share mix of the two parts, so a gap in the mean can
be located in one of them."""
import random
import sys


def load(paths):
    eps = []
    for path in paths.split("+"):
        with open(path) as f:
            for line in f:
                if line.startswith("#") or not line.strip():
                    continue
                cols = line.split()
                eps.append((int(cols[3]) / 10.0, cols[4]))
    return eps


def parts(eps, split):
    early = [k for d, k in eps if d <= split]
    late = [(d - split, k) for d, k in eps if d > split]
    excess = sum(x for x, _ in late) / len(late)
    return (len(early) / len(eps), sum(k == "o" for k in early) / max(1, len(early)),
            excess, sum(k == "o" for _, k in late) / len(late))


def main():
    args = sys.argv[1:]
    split = 6.5
    if "--split" in args:
        i = args.index("--split")
        split = float(args[i + 1])
        del args[i:i + 2]
    if not args:
        sys.exit(__doc__)
    print(f"{'log':12s} {'n':>6s} {'mean':>6s} | {'early':>6s} {'out':>6s} | "
          f"{'steady: mean excess (95 %)':>28s} {'out':>6s}   (split {split} s)")
    for arg in args:
        name, paths = arg.split("=", 1)
        eps = load(paths)
        share, early_out, excess, late_out = parts(eps, split)
        rng = random.Random(1)
        boot = sorted(parts([eps[rng.randrange(len(eps))] for _ in eps], split)[2]
                      for _ in range(1000))
        mean = sum(d for d, _ in eps) / len(eps)
        print(f"{name:12s} {len(eps):6d} {mean:6.2f} | {share:6.3f} {early_out:6.3f} | "
              f"{excess:8.2f} s ({boot[25]:6.2f}-{boot[974]:6.2f}) {late_out:11.3f}")


if __name__ == "__main__":
    main()
