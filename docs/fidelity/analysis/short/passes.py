#!/usr/bin/env python3
"""The keepers' passes: per episode, how often the ball goes from one keeper's kickable area to
another keeper's with no taker touching it between (a completed pass), and from a keeper to a
taker (lost). Compare with `summary.json` `diagnostics.passes_per_episode`, which counts the
passes the keepers started.
Usage: passes.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace, mean
tr = Trace(sys.argv[1], sys.argv[2])
done, lost, first = [], [], []
for e in tr.eps:
    last, n_done, n_lost, first_pass = None, 0, 0, None
    for t in range(e[0], min(e[1], len(tr.rows))):
        h = tr.holder(t)
        if tr.taker_near(t):
            if last is not None and h is None:
                n_lost += 1
            last = None if h is None else h
            continue
        if h is None:
            continue
        if last is not None and h != last:
            n_done += 1
            if first_pass is None:
                first_pass = t - e[0]
        last = h
    done.append(n_done); lost.append(n_lost)
    if first_pass is not None:
        first.append(first_pass)
n = len(tr.eps)
print(f"episodes {n}: completed passes per episode {mean(done)}, per 10 s of play "
      f"{round(sum(done) / max(1, sum(e[2] for e in tr.eps)) * 100, 2)}; "
      f"episodes without a completed pass {mean([1 if x == 0 else 0 for x in done])}; "
      f"keeper-to-taker touches per episode {mean(lost)}; cycles to the first pass {mean(first)}")
