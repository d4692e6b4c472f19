//! Independent random streams derived from one master seed (spec §7.11), so that changing a
//! policy, or the number of draws one part makes, never perturbs another part.

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// What a stream is used for; the tag enters the seed derivation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Movement, turn, kick and tackle noise.
    Physics,
    /// Episode reset positions.
    Resets,
    /// Tie-breaks inside the simulation (e.g. coincident bodies in a collision).
    TieBreaks,
    /// The hand-coded players' perception: see phases, missing details, whom they hear.
    Perception,
    /// Agent `i` (exploration of a learner); `i` is a global agent index.
    Agent(u32),
}

impl Stream {
    const fn tag(self) -> u64 {
        match self {
            Stream::Physics => 1,
            Stream::Resets => 2,
            Stream::TieBreaks => 3,
            Stream::Perception => 4,
            Stream::Agent(i) => 0x100 + i as u64,
        }
    }
}

use aarl_protocol::seed::splitmix64;

/// The seed of one stream of a run.
pub fn derive_seed(master: u64, stream: Stream) -> u64 {
    splitmix64(splitmix64(master) ^ splitmix64(stream.tag().wrapping_mul(0xD6E8_FEB8_6659_FD93)))
}

/// A generator for one stream of a run.
pub fn stream_rng(master: u64, stream: Stream) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(derive_seed(master, stream))
}

/// The streams the simulation itself owns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Streams {
    pub physics: Pcg64Mcg,
    pub resets: Pcg64Mcg,
    pub tie_breaks: Pcg64Mcg,
    pub perception: Pcg64Mcg,
}

impl Streams {
    pub fn new(master: u64) -> Streams {
        Streams {
            physics: stream_rng(master, Stream::Physics),
            resets: stream_rng(master, Stream::Resets),
            tie_breaks: stream_rng(master, Stream::TieBreaks),
            perception: stream_rng(master, Stream::Perception),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn streams_are_distinct_and_reproducible() {
        let tags = [
            Stream::Physics,
            Stream::Resets,
            Stream::TieBreaks,
            Stream::Agent(0),
            Stream::Agent(1),
        ];
        let seeds: Vec<u64> = tags.iter().map(|&s| derive_seed(7, s)).collect();
        for i in 0..seeds.len() {
            for j in i + 1..seeds.len() {
                assert_ne!(seeds[i], seeds[j]);
            }
        }
        let a: u64 = stream_rng(7, Stream::Physics).random();
        let b: u64 = stream_rng(7, Stream::Physics).random();
        let c: u64 = stream_rng(8, Stream::Physics).random();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
