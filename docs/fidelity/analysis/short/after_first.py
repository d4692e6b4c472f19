"""Episode time remaining after the first reception by a keeper other than the initial holder
(i.e. once the first pass worked), and the share of episodes where that never happens."""
import sys, os, math
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import KA, Trace
def run(trace, kw):
    tr=Trace(trace, kw); rows, H, K = tr.rows, tr.H, tr.K
    rem=[]; never=0; n=0
    for s, en, _, _ in tr.eps[1:]:
        if en>=len(rows): continue
        n+=1
        b=lambda t:(rows[t][1],rows[t][2]); p=lambda t,k:(rows[t][H[k+'_x']],rows[t][H[k+'_y']])
        d=lambda a,c: math.hypot(a[0]-c[0],a[1]-c[1])
        h0=min(K,key=lambda k:d(p(s,k),b(s)))
        t1=next((t for t in range(s,en) if any(k!=h0 and d(p(t,k),b(t))<KA for k in K)),None)
        if t1 is None: never+=1
        else: rem.append((en-t1)/10)
    rem.sort(); q=lambda f: rem[int(f*len(rem))]
    print(f"{kw[-34:]:34s} n {n}: no reception {never/n:.3f}; remaining after 1st reception mean {sum(rem)/len(rem):.2f} s, median {q(.5):.1f}, q75 {q(.75):.1f}, q90 {q(.9):.1f}")
R='/work/shared/reference/rcssserver/'
run(R+'ta3_4v3_40x40.trace.csv.gz', R+'ta3_4v3_40x40_trace.kwy')
for a in sys.argv[1:]: run(a+'.csv', a+'/episodes.kwy')
