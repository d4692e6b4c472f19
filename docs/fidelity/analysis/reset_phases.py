#!/usr/bin/env python3
"""Each player's `see` phase, read off how it starts an episode: per player and per place of the
reset cycle in rcssserver's 300 ms period (row mod 3), the share of episodes whose first and
second commands after the reset are dashes. A player that sees the field in the reset cycle
turns to its target at once and dashes next; one that sees only in the cycle after first turns
to search the ball, so its second command is rarely a dash. A player with two sights in three
cycles shows two high residues and one low; players who connected together show the same
pattern. Usage: reset_phases.py TRACE.csv[.gz] EPISODES.kwy (trace_io.py's conventions)."""
import sys, os, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from trace_io import Trace
tr = Trace(sys.argv[1], sys.argv[2])


def cmd(t, p):
    c = tr.command(t, p)
    return '-' if c == 'none' else c[0]


tab = collections.defaultdict(collections.Counter)
for e in tr.eps:
    s = e[0]
    if s < 2 or s + 3 >= len(tr.rows):
        continue
    for p in tr.P:
        # the first decision is made on the reset state (row s), executed in step s -> s+1
        tab[p, s % 3][cmd(s+1, p) + cmd(s+2, p)] += 1
for p in tr.P:
    cells = []
    for r in range(3):
        c = tab[p, r]; n = max(1, sum(c.values()))
        d1 = sum(v for k, v in c.items() if k[0] == 'd') / n
        d2 = sum(v for k, v in c.items() if k[1] == 'd') / n
        cells.append(f'r{r}: n {sum(c.values()):3d} dash 1st {d1:.2f} 2nd {d2:.2f}')
    print(p, ' | '.join(cells))
