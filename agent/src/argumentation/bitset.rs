//! Operations on [`ArgumentBits`], the fixed-size set of candidate-argument indexes that the
//! takers exchange. Fixed size keeps the per-decision engine free of allocation.

use aarl_protocol::{ARGUMENT_WORDS, ArgumentBits};

/// How many indexes an [`ArgumentBits`] can hold.
pub const CAPACITY: usize = ARGUMENT_WORDS * 64;

pub const EMPTY: ArgumentBits = [0; ARGUMENT_WORDS];

/// Adds `i`; an index beyond [`CAPACITY`] is ignored.
pub fn insert(bits: &mut ArgumentBits, i: usize) {
    if let Some(w) = bits.get_mut(i / 64) {
        *w |= 1 << (i % 64);
    }
}

pub fn contains(bits: &ArgumentBits, i: usize) -> bool {
    i < CAPACITY && bits[i / 64] & (1 << (i % 64)) != 0
}

pub fn is_empty(bits: &ArgumentBits) -> bool {
    bits.iter().all(|w| *w == 0)
}

pub fn count(bits: &ArgumentBits) -> usize {
    bits.iter().map(|w| w.count_ones() as usize).sum()
}

pub fn and(a: &ArgumentBits, b: &ArgumentBits) -> ArgumentBits {
    std::array::from_fn(|w| a[w] & b[w])
}

pub fn or(a: &ArgumentBits, b: &ArgumentBits) -> ArgumentBits {
    std::array::from_fn(|w| a[w] | b[w])
}

pub fn and_not(a: &ArgumentBits, b: &ArgumentBits) -> ArgumentBits {
    std::array::from_fn(|w| a[w] & !b[w])
}

/// The set `{lo, ..., hi - 1}`.
pub fn range(lo: usize, hi: usize) -> ArgumentBits {
    let mut bits = EMPTY;
    for i in lo..hi.min(CAPACITY) {
        insert(&mut bits, i);
    }
    bits
}

/// The members in increasing order.
pub fn iter(bits: &ArgumentBits) -> impl Iterator<Item = usize> + '_ {
    bits.iter().enumerate().flat_map(|(w, &word)| {
        let mut rest = word;
        std::iter::from_fn(move || {
            if rest == 0 {
                return None;
            }
            let bit = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            Some(w * 64 + bit)
        })
    })
}

/// FNV-1a over the little-endian bytes of the words: a stable digest that takers can compare
/// to detect disagreeing grounded extensions without sending the whole set.
pub fn digest(bits: &ArgumentBits) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for word in bits {
        for byte in word.to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iteration_visits_members_in_order() {
        let mut b = EMPTY;
        for i in [0, 5, 63, 64, 200, CAPACITY - 1] {
            insert(&mut b, i);
        }
        assert_eq!(
            iter(&b).collect::<Vec<_>>(),
            vec![0, 5, 63, 64, 200, CAPACITY - 1]
        );
        assert_eq!(count(&b), 6);
        assert!(contains(&b, 64) && !contains(&b, 65) && !contains(&b, CAPACITY));
        assert_eq!(count(&range(3, 70)), 67);
    }

    #[test]
    fn digest_tells_sets_apart() {
        let mut a = EMPTY;
        insert(&mut a, 1);
        let mut b = EMPTY;
        insert(&mut b, 2);
        assert_ne!(digest(&a), digest(&b));
        assert_ne!(digest(&a), digest(&EMPTY));
        assert_eq!(digest(&a), digest(&a.clone()));
    }
}
