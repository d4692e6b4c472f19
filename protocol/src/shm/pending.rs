use crate::ArgumentBits;

/// Future-cycle argument messages kept per sender. In lock-step a teammate can be at most one
/// decision ahead; in real-time mode a taker that fell behind can find a few. Fixed size, so
/// keeping one costs no allocation.
pub const PENDING_PER_SENDER: usize = 4;

/// One sender's early messages, in arrival order.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Pending {
    len: usize,
    items: [(u64, ArgumentBits); PENDING_PER_SENDER],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Push {
    Stored,
    /// A message for that cycle is already kept; the new one is dropped.
    Duplicate,
    /// The buffer was full: the oldest entry was dropped to keep the newest.
    DroppedOldest,
}

impl Pending {
    pub(crate) fn push(&mut self, cycle: u64, bits: ArgumentBits) -> Push {
        if self.items[..self.len].iter().any(|&(c, _)| c == cycle) {
            return Push::Duplicate;
        }
        let mut outcome = Push::Stored;
        if self.len == PENDING_PER_SENDER {
            self.items.copy_within(1.., 0);
            self.len -= 1;
            outcome = Push::DroppedOldest;
        }
        self.items[self.len] = (cycle, bits);
        self.len += 1;
        outcome
    }

    /// Removes every entry older than `cycle` (returning how many) and takes the one for
    /// `cycle`, if kept.
    pub(crate) fn take(&mut self, cycle: u64) -> (Option<ArgumentBits>, usize) {
        let mut found = None;
        let mut stale = 0;
        let mut kept = 0;
        for i in 0..self.len {
            let (c, bits) = self.items[i];
            if c < cycle {
                stale += 1;
            } else if c == cycle && found.is_none() {
                found = Some(bits);
            } else {
                self.items[kept] = (c, bits);
                kept += 1;
            }
        }
        self.len = kept;
        (found, stale)
    }

    pub(crate) fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bits(x: u64) -> ArgumentBits {
        [x, 0, 0, 0, 0]
    }

    #[test]
    fn keeps_future_drops_stale_and_overflows_oldest() {
        let mut p = Pending::default();
        assert_eq!(p.push(10, bits(10)), Push::Stored);
        assert_eq!(p.push(15, bits(15)), Push::Stored);
        assert_eq!(p.push(15, bits(99)), Push::Duplicate);
        assert_eq!(p.take(5), (None, 0));
        assert_eq!(p.take(15), (Some(bits(15)), 1));
        assert_eq!(p.len(), 0);
        for c in 0..PENDING_PER_SENDER as u64 {
            assert_eq!(p.push(c, bits(c)), Push::Stored);
        }
        assert_eq!(p.push(100, bits(100)), Push::DroppedOldest);
        assert_eq!(p.take(1), (Some(bits(1)), 0));
        assert_eq!(p.take(100), (Some(bits(100)), 2));
    }
}
