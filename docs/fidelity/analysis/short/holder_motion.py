"""Initial phase (cycles 5-28 after a reset): how much the initial holder moves, how its distance to
the diagonal keeper changes, and how often that distance crosses a see-quantisation bin
(calcQuantDist: exp(round(ln d,1)) rounded to 0.1) - each crossing is a jump of ~4.3 m at 43 m."""
import sys, os, math, collections
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
from trace_io import Trace
def qd(d): return round(math.exp(round(math.log(d+1e-10),1)),1)
def run(trace, kw):
    tr=Trace(trace, kw); rows, H, K = tr.rows, tr.H, tr.K
    mv=[]; path=[]; jumps=[]; dd=[]; kicks=[]; bodies=[]
    for s, en, _, _ in tr.eps[1:]:
        if en>=len(rows) or en-s<30: continue
        p=lambda t,k:(rows[t][H[k+'_x']],rows[t][H[k+'_y']])
        b=(rows[s][1],rows[s][2]); d=lambda a,c: math.hypot(a[0]-c[0],a[1]-c[1])
        h0=min(K,key=lambda k:d(p(s,k),b)); dg=max(K,key=lambda k:d(p(s+25,k),p(s+25,h0)))
        mv.append(d(p(s+5,h0),p(s+28,h0)))
        path.append(sum(d(p(t,h0),p(t-1,h0)) for t in range(s+6,s+29)))
        qs=[qd(d(p(t,h0),p(t,dg))) for t in range(s+12,s+29)]
        jumps.append(sum(qs[i]!=qs[i-1] for i in range(1,len(qs))))
        dd.append(d(p(s+28,h0),p(s+28,dg)))
        kicks.append(rows[s+28][H[h0+'_kicks']]-rows[s+5][H[h0+'_kicks']])
        bodies.append(rows[s+28][H[h0+'_body']])
    q=lambda xs:[round(sorted(xs)[int(f*len(xs))],2) for f in (.1,.25,.5,.75,.9)]
    print(f"{kw[-30:]:30s} n {len(mv)}: holder net move c5-28 q {q(mv)}; path q {q(path)}; holder kicks c5-28 q {q(kicks)}")
    print(f"{'':30s} diag dist at c28 q {q(dd)}; quant-bin changes of holder-diag distance c12-28 q {q(jumps)}, share>0 {sum(j>0 for j in jumps)/len(jumps):.2f}; body at c28 q {q(bodies)}")
R='/work/shared/reference/rcssserver/'
run(R+'ta3_4v3_40x40.trace.csv.gz', R+'ta3_4v3_40x40_trace.kwy')
for a in sys.argv[1:]: run(a+'.csv', a+'/episodes.kwy')
