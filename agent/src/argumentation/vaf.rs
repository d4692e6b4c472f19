//! Value-based argumentation (paper section 2.1): an audience is a strict partial order over
//! values, and the simplification keeps an attack `(A, B)` unless `val(B)` is preferred to
//! `val(A)`. Values are dense ids `0..n`; an argument without a value is incomparable with all.

/// A preference pair lies on a cycle, so the relation is not a strict partial order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("preference pair {pair} lies on a cycle")]
pub struct CycleError {
    /// Index of the first input pair `(a, b)` for which `b` is also preferred to `a`.
    pub pair: usize,
}

/// A strict partial order over values `0..n`, stored transitively closed as bit rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Audience {
    values: usize,
    words: usize,
    /// Row `a` (words `a*words..`) holds every `b` with `a > b`.
    rows: Vec<u64>,
}

impl Audience {
    /// The empty order: every pair of values incomparable.
    pub fn unordered(values: usize) -> Audience {
        let words = values.div_ceil(64);
        Audience {
            values,
            words,
            rows: vec![0; values * words],
        }
    }

    /// The transitive closure of `pairs` (`(a, b)`: `a` preferred to `b`); a cycle (including
    /// a pair `(a, a)`) is rejected. Pairs naming a value `>= values` are ignored.
    pub fn from_pairs(values: usize, pairs: &[(usize, usize)]) -> Result<Audience, CycleError> {
        let mut aud = Audience::unordered(values);
        for &(a, b) in pairs {
            if a < values && b < values {
                aud.rows[a * aud.words + b / 64] |= 1 << (b % 64);
            }
        }
        // Warshall on bit rows: after step k every path through 0..=k is a direct edge.
        let w = aud.words;
        for k in 0..values {
            for a in 0..values {
                if aud.prefers(a, k) {
                    for i in 0..w {
                        let kw = aud.rows[k * w + i];
                        aud.rows[a * w + i] |= kw;
                    }
                }
            }
        }
        if let Some(pair) = pairs
            .iter()
            .position(|&(a, b)| a < values && b < values && aud.prefers(b, a))
        {
            return Err(CycleError { pair });
        }
        Ok(aud)
    }

    /// Ranked tiers, highest first: every value of a tier is preferred to every value of each
    /// later tier, values within a tier are equal (neither preferred). A value listed twice
    /// ends up in its first tier.
    pub fn from_tiers(values: usize, tiers: &[Vec<usize>]) -> Audience {
        let mut seen = vec![false; values];
        let mut pairs = Vec::new();
        let mut above: Vec<usize> = Vec::new();
        for tier in tiers {
            let fresh: Vec<usize> = tier
                .iter()
                .copied()
                .filter(|&v| v < values && !std::mem::replace(&mut seen[v], true))
                .collect();
            for &hi in &above {
                for &lo in &fresh {
                    pairs.push((hi, lo));
                }
            }
            above.extend(fresh);
        }
        Audience::from_pairs(values, &pairs).unwrap_or_else(|_| Audience::unordered(values))
    }

    pub fn values(&self) -> usize {
        self.values
    }

    /// `a >_v b`.
    pub fn prefers(&self, a: usize, b: usize) -> bool {
        a < self.values
            && b < self.values
            && self.rows[a * self.words + b / 64] & (1 << (b % 64)) != 0
    }

    /// Whether the attack of an argument promoting `attacker` on one promoting `target`
    /// survives the simplification.
    pub fn keeps_attack(&self, attacker: Option<usize>, target: Option<usize>) -> bool {
        match (attacker, target) {
            (Some(a), Some(b)) => !self.prefers(b, a),
            _ => true,
        }
    }

    /// Whether `v` is maximal among `candidates` (nothing there preferred to it).
    pub fn is_maximal_among(&self, v: usize, candidates: impl IntoIterator<Item = usize>) -> bool {
        candidates.into_iter().all(|u| !self.prefers(u, v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closure_and_cycles() {
        let aud = Audience::from_pairs(4, &[(0, 1), (1, 2), (2, 3)]).unwrap();
        assert!(aud.prefers(0, 3) && aud.prefers(1, 3) && !aud.prefers(3, 0));
        assert!(!aud.prefers(0, 0));
        assert_eq!(
            Audience::from_pairs(3, &[(0, 1), (1, 2), (2, 0)]),
            Err(CycleError { pair: 0 })
        );
        assert_eq!(
            Audience::from_pairs(3, &[(0, 1), (2, 2)]),
            Err(CycleError { pair: 1 })
        );
        // Over 64 values the rows span several words.
        let chain: Vec<(usize, usize)> = (0..99).map(|i| (i, i + 1)).collect();
        let aud = Audience::from_pairs(100, &chain).unwrap();
        assert!(aud.prefers(0, 99) && aud.prefers(70, 80) && !aud.prefers(80, 70));
    }

    #[test]
    fn paper_ranking_as_tiers() {
        // VT > VA = VC > VO > VF with ids VT 0, VA 1, VC 2, VO 3, VF 4.
        let aud = Audience::from_tiers(5, &[vec![0], vec![1, 2], vec![3], vec![4]]);
        assert!(aud.prefers(0, 4) && aud.prefers(1, 3) && aud.prefers(2, 4));
        assert!(!aud.prefers(1, 2) && !aud.prefers(2, 1));
        // TK (VT) attacked by A (VA): removed; TK attacking A: kept; equal values: kept.
        assert!(!aud.keeps_attack(Some(1), Some(0)));
        assert!(aud.keeps_attack(Some(0), Some(1)));
        assert!(aud.keeps_attack(Some(1), Some(2)));
        assert!(aud.keeps_attack(None, Some(0)) && aud.keeps_attack(Some(4), None));
    }
}
