//! The candidate set `Arg*` of N-Takeaway generated from an argument set (Example 1), with a
//! stable global index per candidate, and premise evaluation on [`Features`].
//!
//! Index layout: `taker * per_taker + local`, where `local` runs over the schemes in file
//! order, a tackle scheme taking one slot and a mark scheme N slots (`p = 2..=N+1`). For the
//! paper's set that is `TK, O(2..), F(2..), A(2..), C(2..)`: 4N+1 per taker, 4N²+N in all.

use crate::argumentation::argset::{ActionKind, ArgumentSet, Premise};
use crate::argumentation::bitset;
use crate::argumentation::features::Features;
use aarl_protocol::{ArgumentBits, TakerAction};

/// One candidate argument `T_i X(p)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// 0-based taker `i - 1`.
    pub taker: usize,
    /// Index of the scheme in the argument set.
    pub scheme: usize,
    /// The conclusion: TackleBall or MarkKeeper(p).
    pub action: TakerAction,
    pub premise: Premise,
    pub value: Option<usize>,
}

impl Candidate {
    /// Whether `T_{taker+1}` observing `f` satisfies the premise. Ties in "argmin" premises
    /// hold for every taker attaining the minimum.
    pub fn applicable(&self, f: &Features) -> bool {
        let n = f.n;
        let i = self.taker;
        let r = match self.action {
            TakerAction::TackleBall => 0,
            TakerAction::MarkKeeper(p) => p as usize - 1,
        };
        let attains_min = |row: &[f64]| row[..n].iter().all(|&x| row[i] <= x);
        match self.premise {
            Premise::ClosestToHolder => attains_min(&f.dist_kt[0]),
            Premise::KeeperOpen { min_angle_deg } => f.min_angle_to_takers(r) >= min_angle_deg,
            Premise::KeeperFar { min_distance_m } => f.min_dist_to_takers(r) >= min_distance_m,
            Premise::SmallestAngle => attains_min(&f.ang_kt[r]),
            Premise::ClosestToKeeper => attains_min(&f.dist_kt[r]),
        }
    }
}

/// `Arg*` for N-Takeaway.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidates {
    takers: usize,
    per_taker: usize,
    list: Vec<Candidate>,
    /// `TK`, `A(2)`, ... per global index (display only).
    labels: Vec<String>,
}

impl Candidates {
    /// Expands every scheme of `set` for `takers` takers. The argument-set loader bounds the
    /// schemes so that the candidates fit [`bitset::CAPACITY`] for up to 8 takers; the
    /// engine checks it again.
    pub fn new(set: &ArgumentSet, takers: usize) -> Candidates {
        let mut list = Vec::new();
        let mut labels = Vec::new();
        for taker in 0..takers {
            for (scheme, s) in set.schemes.iter().enumerate() {
                let mut push = |action: TakerAction, label: String| {
                    list.push(Candidate {
                        taker,
                        scheme,
                        action,
                        premise: s.premise,
                        value: s.value,
                    });
                    labels.push(label);
                };
                match s.action {
                    ActionKind::Tackle => push(TakerAction::TackleBall, s.name.clone()),
                    ActionKind::Mark => {
                        for p in 2..=takers + 1 {
                            push(TakerAction::MarkKeeper(p as u8), format!("{}({p})", s.name));
                        }
                    }
                }
            }
        }
        let per_taker = list.len() / takers.max(1);
        Candidates {
            takers,
            per_taker,
            list,
            labels,
        }
    }

    pub fn takers(&self) -> usize {
        self.takers
    }

    pub fn per_taker(&self) -> usize {
        self.per_taker
    }

    pub fn len(&self) -> usize {
        self.list.len()
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    pub fn get(&self, index: usize) -> &Candidate {
        &self.list[index]
    }

    pub fn iter(&self) -> impl Iterator<Item = &Candidate> {
        self.list.iter()
    }

    /// `TK` or `A(2)`.
    pub fn label(&self, index: usize) -> &str {
        &self.labels[index]
    }

    /// `T1:TK`, the contract's qualified name.
    pub fn qualified_name(&self, index: usize) -> String {
        format!("T{}:{}", self.list[index].taker + 1, self.labels[index])
    }

    /// Global index of `label` (e.g. `A(2)`) for `taker` (0-based).
    pub fn find(&self, taker: usize, label: &str) -> Option<usize> {
        let block = taker * self.per_taker..((taker + 1) * self.per_taker).min(self.len());
        block.into_iter().find(|&i| self.labels[i] == label)
    }

    /// The block of indexes belonging to `taker`.
    pub fn block(&self, taker: usize) -> ArgumentBits {
        if taker >= self.takers {
            return bitset::EMPTY;
        }
        bitset::range(
            taker * self.per_taker,
            ((taker + 1) * self.per_taker).min(self.len()),
        )
    }

    /// `Arg_i`: the candidates of `taker` whose premises hold in `f`.
    pub fn applicable(&self, f: &Features, taker: usize) -> ArgumentBits {
        let mut bits = bitset::EMPTY;
        if taker >= self.takers {
            return bits;
        }
        let lo = taker * self.per_taker;
        for (i, c) in self.list.iter().enumerate().skip(lo).take(self.per_taker) {
            if c.applicable(f) {
                bitset::insert(&mut bits, i);
            }
        }
        bits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_counts_and_layout() {
        let set = ArgumentSet::builtin();
        for n in 1..=aarl_protocol::MAX_TAKERS {
            let c = Candidates::new(&set, n);
            assert_eq!(c.per_taker(), 4 * n + 1);
            assert_eq!(c.len(), 4 * n * n + n);
            assert!(c.len() <= bitset::CAPACITY);
            for i in 0..c.len() {
                assert_eq!(c.get(i).taker, i / c.per_taker());
            }
        }
        let c = Candidates::new(&set, 2);
        let labels: Vec<&str> = (0..9).map(|i| c.label(i)).collect();
        assert_eq!(
            labels,
            [
                "TK", "O(2)", "O(3)", "F(2)", "F(3)", "A(2)", "A(3)", "C(2)", "C(3)"
            ]
        );
        assert_eq!(c.qualified_name(9 + 8), "T2:C(3)");
        assert_eq!(c.find(1, "C(3)"), Some(17));
        assert_eq!(c.find(1, "X(3)"), None);
        assert_eq!(c.get(5).action, TakerAction::MarkKeeper(2));
    }
}
