use crate::{EndReason, Header, MAX_KEEPERS, MAX_TAKERS};
use iceoryx2::prelude::ZeroCopySend;

/// Position (m), velocity (m/cycle) and body angle (degrees) of a player or the ball, in the
/// rcssserver frame: origin at the field centre, x right, y down.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct Body {
    pub pos: [f64; 2],
    pub vel: [f64; 2],
    pub body_deg: f64,
}

/// What the field server hands to one taker each time it must act or learn: the full state
/// of the field as that taker sees it (exact, or quantised per observer), and where the
/// episode stands. Fixed size so it can live in shared memory.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("aarl/Observation/v2")]
#[repr(C)]
pub struct Observation {
    pub header: Header,
    /// 0-based index of the taker this observation is for.
    pub observer: u32,
    /// N of N-Takeaway.
    pub takers: u32,
    /// 1 when the taker must choose a new macro action this cycle.
    pub decision_due: u8,
    /// 0 while the episode goes on, else [`EndReason::code`] of how it just ended.
    pub end: u8,
    /// 1 when the taker must save its state (`RUN/checkpoint/`) before it reads this
    /// observation: the server saves the world at the same cycle, so the files together are
    /// the run at a decision boundary (`aarl run --resume`).
    pub checkpoint: u8,
    pub _pad: [u8; 5],
    /// Cycles since the current episode began (the reset cycle is 0).
    pub episode_cycle: u64,
    pub ball: Body,
    /// Keepers in id order (`0..N+1` are valid).
    pub keepers: [Body; MAX_KEEPERS],
    /// Takers in id order (`0..N` are valid).
    pub takers_state: [Body; MAX_TAKERS],
}

impl Default for Observation {
    fn default() -> Self {
        Observation {
            header: Header::default(),
            observer: 0,
            takers: 0,
            decision_due: 0,
            end: 0,
            checkpoint: 0,
            _pad: [0; 5],
            episode_cycle: 0,
            ball: Body::default(),
            keepers: [Body::default(); MAX_KEEPERS],
            takers_state: [Body::default(); MAX_TAKERS],
        }
    }
}

impl Observation {
    /// Number of takers N as a `usize` (clamped to [`MAX_TAKERS`] so a bad value cannot index
    /// out of bounds; [`crate::Header::check`]-style validation rejects it before use).
    pub fn n(&self) -> usize {
        (self.takers as usize).min(MAX_TAKERS)
    }

    pub fn keepers(&self) -> &[Body] {
        &self.keepers[..self.n() + 1]
    }

    pub fn takers(&self) -> &[Body] {
        &self.takers_state[..self.n()]
    }

    pub fn is_decision(&self) -> bool {
        self.decision_due != 0
    }

    /// Whether the taker must checkpoint before acting on this observation.
    pub fn wants_checkpoint(&self) -> bool {
        self.checkpoint != 0
    }

    pub fn end_reason(&self) -> Option<EndReason> {
        EndReason::from_code(self.end)
    }
}
