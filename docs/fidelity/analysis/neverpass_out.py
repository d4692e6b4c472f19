# For the 3-T reference episodes where the initial holder never passes before a taker reaches
# the ball: where the ball leaves, who kicked last, and how long the holder held under pressure.
import sys, runpy
sys.argv = ['x', '/work/shared/reference/rcssserver/ta3_4v3_40x40.trace.csv.gz', '/work/shared/reference/rcssserver/ta3_4v3_40x40_trace.kwy']
g = runpy.run_path('initial_phase.py')
rows, idx, K, T, P, B, d = g['rows'], g['idx'], g['K'], g['T'], g['P'], g['B'], g['d']
for x in g['out']:
    if x['passed']: continue
    s, e = x['s'], x['dur'] + x['s']
    last = rows[e-1]
    kick_by = []
    for c in range(s + x['t10'], e):
        for p in K + T:
            if rows[c][idx[p+'_kicks']] > rows[c-1][idx[p+'_kicks']]: kick_by.append((c - s, p))
    print(f"ep@{s} dur {x['dur']} {x['o']} holder {x['hold']} t10 {x['t10']} tk {x['tk']} ball_end ({B(last)[0]:.1f},{B(last)[1]:.1f}) holder_end ({P(last, x['hold'])[0]:.1f},{P(last, x['hold'])[1]:.1f}) kicks {kick_by[-8:]}")
