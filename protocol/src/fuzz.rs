//! A small seeded mutator for the parsers' fuzz tests (feature `fuzz`, tests only): each call
//! applies one to four byte- and token-level mutations to a valid input, the way a file gets
//! corrupted, mistyped or crafted. Deterministic for its seed, so a failure replays.

use crate::seed::splitmix64;

/// Number tokens that break naive parsers: overflow, sign, not-a-number, huge counts.
const NUMBERS: &[&[u8]] = &[
    b"0",
    b"-1",
    b"4294967295",
    b"4294967296",
    b"18446744073709551616",
    b"1e308",
    b"-1e308",
    b"1e-320",
    b"nan",
    b"inf",
    b"-0",
    b"99999999999999999999999999",
];
/// Bytes that matter to the formats (line structure, TOML, JSON, separators).
const BYTES: &[u8] = b"\n\r\t #[]{}\",=.:-+0123456789eE\0\xff";

#[derive(Debug, Clone)]
pub struct Mutator {
    state: u64,
}

impl Mutator {
    pub fn new(seed: u64) -> Mutator {
        Mutator { state: seed }
    }

    fn next(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        splitmix64(self.state)
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }

    /// A mutated copy of `input`.
    pub fn mutate(&mut self, input: &[u8]) -> Vec<u8> {
        let mut b = input.to_vec();
        for _ in 0..1 + self.below(4) {
            let at = self.below(b.len() + 1);
            match self.below(7) {
                0 if !b.is_empty() => {
                    let i = at.min(b.len() - 1);
                    b[i] ^= 1 << self.below(8);
                }
                1 if !b.is_empty() => {
                    let i = at.min(b.len() - 1);
                    b[i] = BYTES[self.below(BYTES.len())];
                }
                2 => {
                    for _ in 0..1 + self.below(8) {
                        b.insert(at, BYTES[self.below(BYTES.len())]);
                    }
                }
                3 => {
                    let len = self.below(16).min(b.len() - at);
                    b.drain(at..at + len);
                }
                4 => {
                    let len = self.below(32).min(b.len() - at);
                    let piece = b[at..at + len].to_vec();
                    let to = self.below(b.len() + 1);
                    b.splice(to..to, piece);
                }
                _ => {
                    // Replace the number starting at or after `at` with an extreme one.
                    let Some(start) = (at..b.len()).find(|&i| b[i].is_ascii_digit()) else {
                        continue;
                    };
                    let end = (start..b.len())
                        .find(|&i| !(b[i].is_ascii_digit() || b[i] == b'.'))
                        .unwrap_or(b.len());
                    b.splice(
                        start..end,
                        NUMBERS[self.below(NUMBERS.len())].iter().copied(),
                    );
                }
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_replay_for_a_seed_and_change_the_input() {
        let input = b"p af 3\n1 2\n2 3\n";
        let a: Vec<Vec<u8>> = (0..50)
            .scan(Mutator::new(7), |m, _| Some(m.mutate(input)))
            .collect();
        let b: Vec<Vec<u8>> = (0..50)
            .scan(Mutator::new(7), |m, _| Some(m.mutate(input)))
            .collect();
        assert_eq!(a, b);
        assert!(a.iter().filter(|m| m.as_slice() != input).count() > 40);
    }
}
