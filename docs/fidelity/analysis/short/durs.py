import sys
def load(p):
    out=[]
    for f in p.split('+'):
        for l in open(f):
            if l.startswith('#') or not l.strip(): continue
            a=l.split(); out.append((int(a[3])/10, a[4]))
    return out
for p in sys.argv[1:]:
    d=load(p); x=sorted(v for v,_ in d); n=len(x)
    early=[v for v in x if v<6.5]; late=[v for v in x if v>=6.5]
    q=lambda xs,f: xs[int(f*len(xs))]
    print(f"{p[-40:]:40s} n {n} <6.5s {len(early)/n:.3f} | >=6.5 s: mean {sum(late)/len(late):.2f} median {q(late,.5):.1f} q75 {q(late,.75):.1f} q90 {q(late,.9):.1f} | out {sum(r=='o' for _,r in d)/n:.2f}")
