#!/usr/bin/env python3
"""How the episodes past the opening duel end, from a cycle-by-cycle trace.

    python3 docs/fidelity/analysis/steady_endings.py TRACE.csv[.gz] EPISODES.kwy [--split CYCLES]

For every episode longer than SPLIT cycles (65 by default, the 6.5 s of steady_hazard.py),
the last keeper pass (one keeper alone kicks, the ball leaves faster than 1.2 m/cycle and is
more than 5 m from the kicker six cycles later) and what came of it: a taker was the first
player within the kickable distance of the ball ('pass intercepted'), nobody reached it before
the end ('pass to nobody': rolled out), or another keeper received it and lost it later
('after reception'; with the cycles from the reception to the first taker at the ball).
Rates are per 1000 cycles of play past SPLIT, so they add up to the steady-play loss rate.
Reads the rcssserver trace of ../shared/reference/rcssserver and ours (`aarl-server
--standalone --trace`) alike."""
import argparse
import collections
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from trace_io import KA, Trace, d  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trace")
    ap.add_argument("episodes")
    ap.add_argument("--split", type=int, default=65, help="cycles (default 65)")
    a = ap.parse_args()
    tr = Trace(a.trace, a.episodes)
    keepers, takers, pos, ball, kicked = tr.K, tr.T, tr.pos, tr.ball, tr.kicked
    last = len(tr.rows) - 1

    def near(c, players):
        return any(d(pos(c, p), ball(c)) < KA for p in players)

    count = collections.Counter()
    spells = []
    play = 0
    for start, end, _, how in tr.eps:
        end = min(end, last)
        if end - start <= a.split:
            continue
        play += end - start - a.split
        final = None
        for c in range(start + 1, end):
            by_k = [k for k in keepers if kicked(c, k)]
            if len(by_k) != 1 or any(kicked(c, t) for t in takers):
                continue
            if math.hypot(*tr.bvel(c)) / 0.94 > 1.2 and d(ball(min(c + 6, end - 1)), pos(c, by_k[0])) > 5:
                final = (c, by_k[0])
        kind = "no pass"
        if final:
            c0, passer = final
            kind = "pass to nobody"
            for c3 in range(c0 + 1, end):
                if near(c3, takers):
                    kind = "pass intercepted"
                    break
                if near(c3, [k for k in keepers if k != passer]):
                    kind = "after reception"
                    first_taker = next((c4 for c4 in range(c3, end) if near(c4, takers)), None)
                    if first_taker is not None:
                        spells.append(first_taker - c3)
                    break
        count[(kind, how)] += 1
    n = sum(count.values())
    print(f"{n} episodes longer than {a.split} cycles, {play} cycles of play past it")
    for kind in ("pass intercepted", "pass to nobody", "after reception", "no pass"):
        o, t = count[(kind, "o")], count[(kind, "t")]
        if o + t:
            print(f"  {kind:17s} {100 * (o + t) / n:5.1f} %  {1000 * (o + t) / play:5.2f} per 1000 cycles"
                  f"  (out {o}, taken {t})")
    print(f"  all               {1000 * n / play:5.2f} per 1000 cycles")
    if spells:
        spells.sort()
        qs = [spells[int(q * (len(spells) - 1))] for q in (0.1, 0.25, 0.5, 0.75, 0.9)]
        print(f"  reception to the first taker at the ball, cycles (q10/25/50/75/90): {qs}")


if __name__ == "__main__":
    main()
