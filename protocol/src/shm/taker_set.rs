use crate::MAX_TAKERS;
use std::fmt;

/// A set of taker indexes as a bitmask: what a wait still misses or already has, without
/// allocating (it travels inside errors that are built on the hot path).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct TakerSet(u16);

const _: () = assert!(MAX_TAKERS <= 16);

impl TakerSet {
    pub const EMPTY: TakerSet = TakerSet(0);

    /// Takers `0..n`.
    pub fn all(n: usize) -> TakerSet {
        TakerSet(((1u32 << n.min(MAX_TAKERS)) - 1) as u16)
    }

    /// Takers `0..n` except `me`.
    pub fn teammates(n: usize, me: usize) -> TakerSet {
        TakerSet::all(n).without(me)
    }

    pub fn contains(self, taker: usize) -> bool {
        taker < MAX_TAKERS && self.0 & (1 << taker) != 0
    }

    pub fn with(self, taker: usize) -> TakerSet {
        if taker < MAX_TAKERS {
            TakerSet(self.0 | (1 << taker))
        } else {
            self
        }
    }

    pub fn without(self, taker: usize) -> TakerSet {
        if taker < MAX_TAKERS {
            TakerSet(self.0 & !(1 << taker))
        } else {
            self
        }
    }

    pub fn minus(self, other: TakerSet) -> TakerSet {
        TakerSet(self.0 & !other.0)
    }

    pub fn intersect(self, other: TakerSet) -> TakerSet {
        TakerSet(self.0 & other.0)
    }

    pub fn union(self, other: TakerSet) -> TakerSet {
        TakerSet(self.0 | other.0)
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Members in increasing order.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..MAX_TAKERS).filter(move |&t| self.contains(t))
    }
}

impl fmt::Display for TakerSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        for (k, t) in self.iter().enumerate() {
            if k > 0 {
                f.write_str(", ")?;
            }
            // Taker numbers as a user reads them: 1-based.
            write!(f, "{}", t + 1)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_operations_and_display() {
        let s = TakerSet::teammates(4, 1);
        assert_eq!(s.iter().collect::<Vec<_>>(), vec![0, 2, 3]);
        assert_eq!(s.to_string(), "1, 3, 4", "taker numbers, 1-based");
        assert_eq!(s.len(), 3);
        assert!(!s.contains(1));
        assert!(s.without(0).without(2).without(3).is_empty());
        assert_eq!(TakerSet::EMPTY.to_string(), "none");
        assert_eq!(TakerSet::all(MAX_TAKERS).len(), MAX_TAKERS);
        assert_eq!(
            TakerSet::all(3).minus(TakerSet::EMPTY.with(1)),
            TakerSet::EMPTY.with(0).with(2)
        );
        assert!(!TakerSet::all(8).contains(8));
    }
}
