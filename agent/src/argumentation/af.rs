//! Dung abstract argumentation frameworks (paper section 2.1) and their grounded extension.
//!
//! Two adjacency forms share one propagation: [`Af`] (CSR, any size, for files) and [`BitAf`]
//! (one bitset row per argument, at most [`bitset::CAPACITY`] arguments, for the per-decision
//! SCAF where the framework is an induced subgraph of a fixed candidate set). The grounded
//! extension is computed by the linear-time labelling propagation: an argument all of whose
//! attackers are OUT is IN, an argument attacked by an IN one is OUT, the rest stay UNDEC.

use crate::argumentation::bitset;
use aarl_protocol::ArgumentBits;

/// An attack names an argument outside the framework.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("attack ({from}, {to}) names an argument outside 0..{len}")]
pub struct OutOfRange {
    pub from: u32,
    pub to: u32,
    pub len: usize,
}

/// An AF over arguments `0..len` with its attacks in compressed sparse rows (who each
/// argument attacks) plus in-degrees, the two things the propagation needs.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Af {
    offsets: Vec<u32>,
    targets: Vec<u32>,
    in_degree: Vec<u32>,
}

impl Af {
    /// Builds the CSR by a counting sort of the attacks `(from[k], to[k])`: two passes,
    /// no comparison sort. Duplicate attacks are kept (they do not change any extension).
    pub fn from_edges(len: usize, from: &[u32], to: &[u32]) -> Result<Af, OutOfRange> {
        assert_eq!(
            from.len(),
            to.len(),
            "attack endpoint lists differ in length"
        );
        assert!(
            from.len() < u32::MAX as usize && len < u32::MAX as usize,
            "AF too large for u32"
        );
        let mut offsets = vec![0u32; len + 1];
        let mut in_degree = vec![0u32; len];
        for (&a, &b) in from.iter().zip(to) {
            if a as usize >= len || b as usize >= len {
                return Err(OutOfRange {
                    from: a,
                    to: b,
                    len,
                });
            }
            offsets[a as usize + 1] += 1;
            in_degree[b as usize] += 1;
        }
        for i in 0..len {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets[..len].to_vec();
        let mut targets = vec![0u32; from.len()];
        for (&a, &b) in from.iter().zip(to) {
            let slot = &mut fill[a as usize];
            targets[*slot as usize] = b;
            *slot += 1;
        }
        Ok(Af {
            offsets,
            targets,
            in_degree,
        })
    }

    pub fn len(&self) -> usize {
        self.in_degree.len()
    }

    pub fn is_empty(&self) -> bool {
        self.in_degree.is_empty()
    }

    pub fn attack_count(&self) -> usize {
        self.targets.len()
    }

    /// The arguments `a` attacks.
    pub fn attacked_by(&self, a: usize) -> &[u32] {
        &self.targets[self.offsets[a] as usize..self.offsets[a + 1] as usize]
    }
}

/// Status of an argument in the grounded labelling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Label {
    In,
    Out,
    Undec,
}

/// Reusable buffers for the grounded extension of [`Af`]s: after the first call on a
/// framework of a given size, further calls allocate nothing.
#[derive(Debug, Clone, Default)]
pub struct Grounded {
    labels: Vec<Label>,
    undefeated_attackers: Vec<u32>,
    queue: Vec<u32>,
}

impl Grounded {
    pub fn new() -> Grounded {
        Grounded::default()
    }

    /// The grounded labelling of `af`; the extension is the arguments labelled [`Label::In`].
    pub fn solve(&mut self, af: &Af) -> &[Label] {
        let n = af.len();
        self.labels.clear();
        self.labels.resize(n, Label::Undec);
        self.undefeated_attackers.clear();
        self.undefeated_attackers.extend_from_slice(&af.in_degree);
        self.queue.clear();
        for (a, &d) in af.in_degree.iter().enumerate() {
            if d == 0 {
                self.labels[a] = Label::In;
                self.queue.push(a as u32);
            }
        }
        let mut head = 0;
        while head < self.queue.len() {
            let a = self.queue[head] as usize;
            head += 1;
            for &b in af.attacked_by(a) {
                let b = b as usize;
                if self.labels[b] != Label::Undec {
                    continue;
                }
                self.labels[b] = Label::Out;
                for &c in af.attacked_by(b) {
                    let c = c as usize;
                    if self.labels[c] == Label::Undec {
                        self.undefeated_attackers[c] -= 1;
                        if self.undefeated_attackers[c] == 0 {
                            self.labels[c] = Label::In;
                            self.queue.push(c as u32);
                        }
                    }
                }
            }
        }
        &self.labels
    }
}

/// An AF over at most [`bitset::CAPACITY`] arguments as bitset rows, for frameworks that
/// are induced subgraphs of a fixed argument set (the SCAF over the candidate set `Arg*`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BitAf {
    /// `attacks[a]`: the arguments `a` attacks.
    attacks: Vec<ArgumentBits>,
    /// `attackers[b]`: the arguments attacking `b`.
    attackers: Vec<ArgumentBits>,
    /// `0..len`, to mask what callers pass in.
    members: ArgumentBits,
}

/// Scratch for [`BitAf::grounded`]: fixed-size, so solving allocates nothing.
#[derive(Debug, Clone)]
pub struct BitScratch {
    undefeated_attackers: [u16; bitset::CAPACITY],
    queue: [u16; bitset::CAPACITY],
}

impl Default for BitScratch {
    fn default() -> Self {
        BitScratch {
            undefeated_attackers: [0; bitset::CAPACITY],
            queue: [0; bitset::CAPACITY],
        }
    }
}

impl BitAf {
    /// An AF over `0..len` without attacks; `len` is clamped to [`bitset::CAPACITY`].
    pub fn new(len: usize) -> BitAf {
        let len = len.min(bitset::CAPACITY);
        BitAf {
            attacks: vec![bitset::EMPTY; len],
            attackers: vec![bitset::EMPTY; len],
            members: bitset::range(0, len),
        }
    }

    pub fn len(&self) -> usize {
        self.attacks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.attacks.is_empty()
    }

    /// Adds the attack `(a, b)`; ignored when either is outside the framework.
    pub fn add(&mut self, a: usize, b: usize) {
        if a < self.len() && b < self.len() {
            bitset::insert(&mut self.attacks[a], b);
            bitset::insert(&mut self.attackers[b], a);
        }
    }

    pub fn attacks(&self, a: usize, b: usize) -> bool {
        a < self.len() && bitset::contains(&self.attacks[a], b)
    }

    /// The arguments `a` attacks.
    pub fn attacked_by(&self, a: usize) -> &ArgumentBits {
        &self.attacks[a]
    }

    /// The grounded extension of the sub-framework induced by `present` (arguments outside
    /// the framework are ignored).
    pub fn grounded(&self, present: &ArgumentBits, scratch: &mut BitScratch) -> ArgumentBits {
        let present = bitset::and(present, &self.members);
        let mut inside = bitset::EMPTY;
        let mut out = bitset::EMPTY;
        let mut tail = 0;
        for b in bitset::iter(&present) {
            let n = bitset::count(&bitset::and(&self.attackers[b], &present));
            scratch.undefeated_attackers[b] = n as u16;
            if n == 0 {
                bitset::insert(&mut inside, b);
                scratch.queue[tail] = b as u16;
                tail += 1;
            }
        }
        let mut head = 0;
        while head < tail {
            let a = scratch.queue[head] as usize;
            head += 1;
            let newly_out = bitset::and_not(&bitset::and(&self.attacks[a], &present), &out);
            out = bitset::or(&out, &newly_out);
            for b in bitset::iter(&newly_out) {
                let hit = bitset::and_not(&bitset::and(&self.attacks[b], &present), &out);
                for c in bitset::iter(&hit) {
                    let left = &mut scratch.undefeated_attackers[c];
                    *left -= 1;
                    if *left == 0 {
                        bitset::insert(&mut inside, c);
                        scratch.queue[tail] = c as u16;
                        tail += 1;
                    }
                }
            }
        }
        inside
    }
}

/// The grounded extension as the least fixed point of the characteristic function
/// `F(S) = {a | S defends a}`, iterated from the empty set. Quadratic and allocating: the
/// reference the fast solvers are tested against.
pub fn grounded_by_fixed_point(len: usize, attacks: &[(usize, usize)]) -> Vec<bool> {
    let mut attackers = vec![Vec::new(); len];
    for &(a, b) in attacks {
        attackers[b].push(a);
    }
    let mut s = vec![false; len];
    loop {
        let defeated: Vec<bool> = (0..len)
            .map(|b| attackers[b].iter().any(|&a| s[a]))
            .collect();
        let next: Vec<bool> = (0..len)
            .map(|a| attackers[a].iter().all(|&b| defeated[b]))
            .collect();
        if next == s {
            return s;
        }
        s = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn csr_extension(len: usize, attacks: &[(usize, usize)]) -> Vec<bool> {
        let from: Vec<u32> = attacks.iter().map(|e| e.0 as u32).collect();
        let to: Vec<u32> = attacks.iter().map(|e| e.1 as u32).collect();
        let af = Af::from_edges(len, &from, &to).unwrap();
        Grounded::new()
            .solve(&af)
            .iter()
            .map(|l| *l == Label::In)
            .collect()
    }

    fn bit_extension(len: usize, attacks: &[(usize, usize)], present: &[bool]) -> Vec<bool> {
        let mut af = BitAf::new(len);
        for &(a, b) in attacks {
            af.add(a, b);
        }
        let mut mask = bitset::EMPTY;
        for (i, _) in present.iter().enumerate().filter(|p| *p.1) {
            bitset::insert(&mut mask, i);
        }
        let g = af.grounded(&mask, &mut BitScratch::default());
        (0..len).map(|i| bitset::contains(&g, i)).collect()
    }

    #[test]
    fn paper_dinner_example() {
        // Fig. 1(a): mutual attack, grounded is empty; Fig. 1(b): a -> b, grounded is {a}.
        assert_eq!(csr_extension(2, &[(0, 1), (1, 0)]), vec![false, false]);
        assert_eq!(csr_extension(2, &[(0, 1)]), vec![true, false]);
    }

    #[test]
    fn shapes() {
        // Chain 0 -> 1 -> 2 -> 3: 0 and 2 in.
        assert_eq!(
            csr_extension(4, &[(0, 1), (1, 2), (2, 3)]),
            vec![true, false, true, false]
        );
        // Self-attack 0, which attacks 1: nothing decided.
        assert_eq!(csr_extension(2, &[(0, 0), (0, 1)]), vec![false, false]);
        // Odd cycle plus an unattacked argument attacking into it.
        let g = csr_extension(4, &[(0, 1), (1, 2), (2, 0), (3, 0)]);
        assert_eq!(g, vec![false, true, false, true]);
        // Even cycle: undecided.
        assert_eq!(csr_extension(2, &[(0, 1), (1, 0)]), vec![false, false]);
        assert!(Af::from_edges(2, &[0], &[2]).is_err());
    }

    fn random_af() -> impl Strategy<Value = (usize, Vec<(usize, usize)>, Vec<bool>)> {
        (1usize..60).prop_flat_map(|n| {
            let edge = (0..n, 0..n);
            // Besides random edges, splice in chains and cycles so long propagation paths
            // and odd/even cycles occur often; attacks only within blocks give disconnected
            // parts.
            let shaped = (0..n, 1usize..12, any::<bool>()).prop_map(move |(start, len, close)| {
                let mut e: Vec<(usize, usize)> = (0..len)
                    .map(|k| ((start + k) % n, (start + k + 1) % n))
                    .collect();
                if close {
                    e.push(((start + len) % n, start));
                }
                e
            });
            (
                Just(n),
                prop::collection::vec(edge, 0..3 * n),
                prop::collection::vec(shaped, 0..4),
                prop::collection::vec(any::<bool>(), n),
                0usize..4,
            )
                .prop_map(|(n, mut edges, shaped, present, blocks)| {
                    edges.extend(shaped.into_iter().flatten());
                    if blocks > 1 {
                        let size = n.div_ceil(blocks);
                        edges.retain(|(a, b)| a / size == b / size);
                    }
                    (n, edges, present)
                })
        })
    }

    proptest! {
        #[test]
        fn propagation_matches_fixed_point((n, edges, present) in random_af()) {
            let reference = grounded_by_fixed_point(n, &edges);
            prop_assert_eq!(&csr_extension(n, &edges), &reference);
            prop_assert_eq!(&bit_extension(n, &edges, &vec![true; n]), &reference);
            // Induced subgraph on `present` against the reference on the same subgraph.
            let sub: Vec<(usize, usize)> =
                edges.iter().copied().filter(|(a, b)| present[*a] && present[*b]).collect();
            let sub_ref: Vec<bool> = grounded_by_fixed_point(n, &sub)
                .into_iter()
                .zip(&present)
                .map(|(g, p)| g && *p)
                .collect();
            prop_assert_eq!(bit_extension(n, &edges, &present), sub_ref);
        }
    }
}
