"""Reading a Takeaway trace (the format of rcssserver's ta3_4v3_40x40.trace.csv.gz: row t = state
after step t, with per-player command counters) and its .kwy episode log, for the analysis
scripts here and in analysis/short/. Our traces start at cycle 1; rows are indexed by cycle."""
import csv, gzip, math

KA = 1.085  # kickable area (m)


def opn(p):
    return gzip.open(p, 'rt') if p.endswith('.gz') else open(p)


def q(xs, ps=(0.1, 0.25, 0.5, 0.75, 0.9)):
    xs = sorted(xs); n = len(xs)
    return [round(xs[min(n-1, int(p*n))], 2) for p in ps] if n else []


def mean(xs):
    return round(sum(xs)/len(xs), 2) if xs else None


def d(a, b):
    return math.hypot(a[0]-b[0], a[1]-b[1])


class Trace:
    """The rows, the players (K keepers, T takers), the episodes (start, end, duration, reason)
    with `epi[t]` the episode of row t, and `valid`: rows t whose step t-1 -> t is play inside
    one episode."""

    def __init__(self, trace, kwy):
        rd = csv.reader(opn(trace)); hdr = next(rd); rows = [[float(x) for x in r] for r in rd]
        if rows[0][0] > 0: rows = [rows[0]]*int(rows[0][0]) + rows
        self.rows = rows
        self.H = {h: i for i, h in enumerate(hdr)}
        self.K = sorted({h.split('_')[0] for h in hdr if h.startswith('k') and h.endswith('_x')})
        self.T = sorted({h.split('_')[0] for h in hdr if h.startswith('t') and h.endswith('_x')})
        self.P = self.K + self.T
        self.eps = []
        for l in open(kwy):
            if l.startswith('#') or not l.strip(): continue
            a = l.split(); self.eps.append((int(a[1]), int(a[2]), int(a[3]), a[4]))
        self.ends = {e[1] for e in self.eps}; self.epi = [None]*len(rows)
        for e in self.eps:
            for t in range(e[0], min(e[1], len(rows))): self.epi[t] = e
        self.valid = [t for t in range(1, len(rows))
                      if self.epi[t-1] and t not in self.ends and self.epi[t] == self.epi[t-1]]

    def pos(self, t, p): return (self.rows[t][self.H[p+'_x']], self.rows[t][self.H[p+'_y']])
    def ball(self, t): return (self.rows[t][1], self.rows[t][2])
    def bvel(self, t): return (self.rows[t][3], self.rows[t][4])
    def cnt(self, t, p, c): return self.rows[t][self.H[p+'_'+c]]
    def kicked(self, t, p): return self.cnt(t, p, 'kicks') > self.cnt(t-1, p, 'kicks')

    def command(self, t, p):
        """The command of player p that the server executed in step t-1 -> t, by the counter that
        went up: 'kicks', 'dashes', 'turns', or 'none' (a kick at a ball out of reach counts
        nothing)."""
        for c in ('kicks', 'dashes', 'turns'):
            if self.cnt(t, p, c) > self.cnt(t-1, p, c):
                return c
        return 'none'

    def last_kick(self, s, e):
        """The last cycle in (s, e) in which somebody kicked, scanning back from the episode's
        end e, with whether a keeper and whether a taker kicked then; None when nobody did."""
        for t in range(e - 1, s, -1):
            ks = any(self.kicked(t, k) for k in self.K)
            ts = any(self.kicked(t, x) for x in self.T)
            if ks or ts:
                return t, ks, ts
        return None

    def holder(self, t):
        """The keeper nearest the ball among those that can kick it, or None."""
        c = [(d(self.pos(t, k), self.ball(t)), k) for k in self.K if d(self.pos(t, k), self.ball(t)) < KA]
        return min(c)[1] if c else None

    def taker_near(self, t): return any(d(self.pos(t, x), self.ball(t)) < KA for x in self.T)
    def nearest_taker(self, t, k): return min(d(self.pos(t, k), self.pos(t, x)) for x in self.T)

    def duel_starts(self):
        """(u, holder): rows u at which a taker first reaches a ball that the holder could
        kick in row u-1."""
        out = []
        for t in self.valid:
            u = t-1
            if not (self.taker_near(u) and not self.taker_near(u-1) and self.epi[u-1] == self.epi[u]):
                continue
            h = self.holder(u-1)
            if h: out.append((u, h))
        return out

    def duel_outcome(self, u):
        """How the duel starting at row u ends: 'taken' (the episode ends taken within 8
        cycles), 'esc' (the ball moves off faster than 1 m/cycle with no taker in reach within
        6 cycles) or 'other'."""
        e = self.epi[u]
        if e[3] == 't' and e[1]-u <= 8:
            return 'taken'
        for w in range(u, min(u+6, e[1], len(self.rows)-1)):
            if d(self.ball(w+1), self.ball(w)) > 1.0 and not self.taker_near(w+1):
                return 'esc'
        return 'other'

    def duel_first_cycle(self, u, h):
        """The holder h's kick in the duel's first cycle: 'fast' (the ball moves over 1 m),
        'slow' or 'nokick', with '+tk' when a taker kicked too; 'end' if the episode ended."""
        if u+1 >= len(self.rows) or self.epi[u+1] != self.epi[u]:
            return 'end'
        if self.kicked(u+1, h):
            cat = 'fast' if d(self.ball(u+1), self.ball(u)) > 1 else 'slow'
        else:
            cat = 'nokick'
        return cat + ('+tk' if any(self.kicked(u+1, x) for x in self.T) else '')
