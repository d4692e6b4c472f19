#!/usr/bin/env python3
"""Share of episodes ending out by duration, for two sets of .kwy logs (each a '+'-joined list),
e.g. the reference logs of a setup against several seeds of ours.
Usage: out_by_duration.py REF.kwy[+REF_b.kwy] OURS.kwy[+MORE.kwy ...]"""
import sys


def load(arg):
    out = []
    for f in arg.split('+'):
        for line in open(f):
            if line.startswith('#') or not line.strip():
                continue
            a = line.split()
            out.append((int(a[3]) / 10, a[4]))
    return out


ref, ours = load(sys.argv[1]), load(sys.argv[2])
bins = [0, 4, 6, 8, 10, 13, 17, 25, 40, float('inf')]
print('duration (s)   first: n  share  out    second: n  share  out')
for a, b in zip(bins, bins[1:]):
    r = [o for d, o in ref if a <= d < b]; u = [o for d, o in ours if a <= d < b]
    print(f'[{a:4g}, {b:4g})  {len(r):8d} {len(r)/len(ref):6.3f} {100*r.count("o")/max(1, len(r)):5.1f} %'
          f'  {len(u):8d} {len(u)/len(ours):6.3f} {100*u.count("o")/max(1, len(u)):5.1f} %')
print('all', f'{100*sum(o == "o" for _, o in ref)/len(ref):.1f} %', f'{100*sum(o == "o" for _, o in ours)/len(ours):.1f} %')
