//! What a taker runs at each decision (paper section 4): its applicable arguments, the SCAF
//! from everyone's arguments, the simplified AF⁻, its grounded extension and Φ. Everything
//! that does not depend on the state (candidates, attack and defeat relations) is built once
//! in [`Engine::new`]; a decision allocates nothing.

use crate::argumentation::af::{BitAf, BitScratch};
use crate::argumentation::argset::ArgumentSet;
use crate::argumentation::arguments::Candidates;
use crate::argumentation::features::Features;
use crate::argumentation::{bitset, potential, scaf};
use aarl_protocol::{ArgumentBits, MAX_TAKERS, TakerAction};

/// Engine construction or message validation failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EngineError {
    #[error("{got} takers; 1 to {MAX_TAKERS} are supported")]
    Takers { got: usize },
    #[error(
        "{count} candidate arguments; at most {} fit the argument bitset",
        bitset::CAPACITY
    )]
    TooManyCandidates { count: usize },
    #[error("argument bits from taker {sender} name candidate {index}, outside its block")]
    OutsideBlock { sender: usize, index: usize },
    #[error("argument bits from taker {sender}, but there are {takers} takers")]
    UnknownSender { sender: usize, takers: usize },
}

/// The outcome of one decision: the grounded extension of AF⁻ and what it recommends.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    takers: usize,
    c: f64,
    grounded: ArgumentBits,
    recommended: [Option<TakerAction>; MAX_TAKERS],
}

impl Decision {
    /// The grounded extension, as global candidate indexes.
    pub fn grounded(&self) -> &ArgumentBits {
        &self.grounded
    }

    /// The action the grounded extension supports for `taker` (0-based), if any.
    pub fn recommended(&self, taker: usize) -> Option<TakerAction> {
        self.recommended.get(taker).copied().flatten()
    }

    /// Stable digest of the grounded extension (FNV-1a over the words), for comparing the
    /// takers' frameworks without exchanging them.
    pub fn digest(&self) -> u64 {
        bitset::digest(&self.grounded)
    }

    /// Φ(s, action) of Eq. 1 for `taker`.
    pub fn potential(&self, taker: usize, action: TakerAction) -> f64 {
        potential::phi(self.recommended(taker), action, self.c)
    }

    /// Φ(s, a) of every action for `taker`, indexed by [`TakerAction::index`]; `out` has
    /// N+1 slots.
    pub fn potentials(&self, taker: usize, out: &mut [f64]) {
        potential::fill(self.recommended(taker), self.c, out);
    }

    pub fn takers(&self) -> usize {
        self.takers
    }
}

/// The argumentation engine for N-Takeaway and one argument set.
#[derive(Debug, Clone)]
pub struct Engine {
    candidates: Candidates,
    attacks: BitAf,
    defeats: BitAf,
    blocks: [ArgumentBits; MAX_TAKERS],
    all: ArgumentBits,
    scratch: BitScratch,
    decision: Decision,
}

impl Engine {
    pub fn new(set: &ArgumentSet, takers: usize) -> Result<Engine, EngineError> {
        if takers == 0 || takers > MAX_TAKERS {
            return Err(EngineError::Takers { got: takers });
        }
        let candidates = Candidates::new(set, takers);
        if candidates.len() > bitset::CAPACITY {
            return Err(EngineError::TooManyCandidates {
                count: candidates.len(),
            });
        }
        let attacks = scaf::attacks(&candidates);
        let defeats = scaf::defeats(&candidates, &attacks, &set.audience);
        let blocks = std::array::from_fn(|t| candidates.block(t));
        let all = bitset::range(0, candidates.len());
        Ok(Engine {
            candidates,
            attacks,
            defeats,
            blocks,
            all,
            scratch: BitScratch::default(),
            decision: Decision {
                takers,
                c: set.c,
                grounded: bitset::EMPTY,
                recommended: [None; MAX_TAKERS],
            },
        })
    }

    pub fn takers(&self) -> usize {
        self.candidates.takers()
    }

    pub fn candidates(&self) -> &Candidates {
        &self.candidates
    }

    /// The SCAF attack relation over `Arg*` (Definition 1).
    pub fn attack_relation(&self) -> &BitAf {
        &self.attacks
    }

    /// The defeat relation over `Arg*`: the attacks that survive the simplification.
    pub fn defeat_relation(&self) -> &BitAf {
        &self.defeats
    }

    /// `Arg_i` for `taker` (0-based) observing `f`: only that taker's block of indexes.
    pub fn applicable(&self, f: &Features, taker: usize) -> ArgumentBits {
        debug_assert_eq!(f.n, self.takers(), "features of another N");
        self.candidates.applicable(f, taker)
    }

    /// Every taker's applicable arguments as one observer computes them (`--exchange local`).
    pub fn applicable_all(&self, f: &Features) -> ArgumentBits {
        (0..self.takers()).fold(bitset::EMPTY, |acc, t| {
            bitset::or(&acc, &self.applicable(f, t))
        })
    }

    /// Checks a teammate's message: every bit must lie in the sender's block.
    pub fn check_bits(&self, sender: usize, bits: &ArgumentBits) -> Result<(), EngineError> {
        if sender >= self.takers() {
            return Err(EngineError::UnknownSender {
                sender,
                takers: self.takers(),
            });
        }
        let stray = bitset::and_not(bits, &self.blocks[sender]);
        match bitset::iter(&stray).next() {
            Some(index) => Err(EngineError::OutsideBlock { sender, index }),
            None => Ok(()),
        }
    }

    /// The decision for the union of all takers' applicable arguments: the grounded extension
    /// of AF⁻ (bits outside `Arg*` are ignored) and each taker's recommended action.
    pub fn decide(&mut self, union: &ArgumentBits) -> &Decision {
        let present = bitset::and(union, &self.all);
        let grounded = self.defeats.grounded(&present, &mut self.scratch);
        let d = &mut self.decision;
        d.grounded = grounded;
        d.recommended = [None; MAX_TAKERS];
        // By Theorem 1 all of a taker's grounded arguments share one conclusion; the lowest
        // index is taken so a (theoretically impossible) tie stays deterministic.
        for i in bitset::iter(&grounded) {
            let c = self.candidates.get(i);
            d.recommended[c.taker].get_or_insert(c.action);
        }
        &self.decision
    }

    /// The last decision.
    pub fn decision(&self) -> &Decision {
        &self.decision
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_checked_against_the_senders_block() {
        let engine = Engine::new(&ArgumentSet::builtin(), 2).unwrap();
        // 9 candidates per taker: T1 owns 0..9, T2 9..18.
        let mut bits = bitset::EMPTY;
        bitset::insert(&mut bits, 3);
        assert_eq!(engine.check_bits(0, &bits), Ok(()));
        assert_eq!(
            engine.check_bits(1, &bits),
            Err(EngineError::OutsideBlock {
                sender: 1,
                index: 3
            })
        );
        bitset::insert(&mut bits, 18);
        assert_eq!(
            engine.check_bits(0, &bits),
            Err(EngineError::OutsideBlock {
                sender: 0,
                index: 18
            })
        );
        assert_eq!(
            engine.check_bits(2, &bits),
            Err(EngineError::UnknownSender {
                sender: 2,
                takers: 2
            })
        );
        assert!(matches!(
            Engine::new(&ArgumentSet::builtin(), 0),
            Err(EngineError::Takers { got: 0 })
        ));
        assert!(matches!(
            Engine::new(&ArgumentSet::builtin(), 9),
            Err(EngineError::Takers { got: 9 })
        ));
        // A set built in code, bypassing the loader's bound: refused, not a panic.
        let mut big = ArgumentSet::builtin();
        big.schemes.extend(big.schemes.clone());
        assert!(matches!(
            Engine::new(&big, 8),
            Err(EngineError::TooManyCandidates { count: 528 })
        ));
        assert!(Engine::new(&big, 4).is_ok());
    }

    #[test]
    fn bits_outside_the_candidate_set_are_ignored() {
        let mut engine = Engine::new(&ArgumentSet::builtin(), 2).unwrap();
        let mut tk = bitset::EMPTY;
        bitset::insert(&mut tk, 0);
        let digest = engine.decide(&tk).digest();
        assert_eq!(
            engine.decision().recommended(0),
            Some(TakerAction::TackleBall)
        );
        assert_eq!(engine.decision().recommended(1), None);
        assert_eq!(engine.decision().potential(0, TakerAction::TackleBall), 2.0);
        let mut noisy = tk;
        bitset::insert(&mut noisy, 300);
        assert_eq!(engine.decide(&noisy).digest(), digest);
        assert_eq!(engine.decide(&bitset::EMPTY).recommended(0), None);
    }
}
