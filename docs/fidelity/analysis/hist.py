import sys, collections
def load(f):
    r=[]
    for l in open(f):
        if l.startswith('#') or not l.strip(): continue
        p=l.split('\t')
        r.append((int(p[3]),p[4].strip()))
    return r
for f in sys.argv[1:]:
    r=load(f); n=len(r)
    print(f, n)
    h=collections.Counter()
    for d,o in r: h[(d//5*5,o)]+=1
    for b in range(20,90,5):
        print(f"  [{b},{b+5}) o={h[(b,'o')]:3d} t={h[(b,'t')]:3d}  {100*(h[(b,'o')]+h[(b,'t')])/n:5.1f}%")
    m=[x for x in r if 40<=x[0]<50]
    print("  40-50: %d (%.1f%%) o=%d t=%d"%(len(m),100*len(m)/n,sum(1 for x in m if x[1]=='o'),sum(1 for x in m if x[1]=='t')))
    m=[x for x in r if x[0]<55]
    print("  <55: %d (%.1f%%)"%(len(m),100*len(m)/n))
