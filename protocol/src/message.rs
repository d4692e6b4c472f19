use crate::{MAX_TAKERS, Observation};
use iceoryx2::prelude::ZeroCopySend;

/// Bumped whenever a message layout or meaning changes; checked on every message.
pub const PROTOCOL_VERSION: u32 = 4;

/// Words of the argument bitset: 4N²+N candidate arguments for N = 8 is 264 bits.
pub const ARGUMENT_WORDS: usize = 5;

/// Stamped on every message, so a receiver can reject what belongs to another run, another
/// protocol version or an earlier cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct Header {
    pub version: u32,
    /// 0-based taker index of the sender (the server uses `u32::MAX`).
    pub sender: u32,
    pub run_id: u64,
    pub episode: u64,
    /// Server cycle since the start of the run.
    pub cycle: u64,
}

/// Sender id the server stamps on its own messages.
pub const SERVER_SENDER: u32 = u32::MAX;

impl Header {
    pub fn new(sender: u32, run_id: u64, episode: u64, cycle: u64) -> Header {
        Header {
            version: PROTOCOL_VERSION,
            sender,
            run_id,
            episode,
            cycle,
        }
    }

    /// Validates version and run: what every receiver checks before looking at the cycle.
    pub fn check_origin(&self, run_id: u64) -> Result<(), MessageError> {
        if self.version != PROTOCOL_VERSION {
            return Err(MessageError::Version { got: self.version });
        }
        if self.run_id != run_id {
            return Err(MessageError::Run {
                got: self.run_id,
                expected: run_id,
            });
        }
        Ok(())
    }

    /// Validates version, run and cycle against what the receiver expects.
    pub fn check(&self, run_id: u64, cycle: u64) -> Result<(), MessageError> {
        self.check_origin(run_id)?;
        if self.cycle < cycle {
            return Err(MessageError::Stale {
                got: self.cycle,
                expected: cycle,
            });
        }
        if self.cycle > cycle {
            return Err(MessageError::Future {
                got: self.cycle,
                expected: cycle,
            });
        }
        Ok(())
    }
}

/// A set of candidate-argument indexes.
pub type ArgumentBits = [u64; ARGUMENT_WORDS];

/// A taker's applicable arguments at a decision cycle, as indexes into the candidate set
/// `Arg*` that every taker knows a priori (paper section 4: "agents can just communicate the
/// indexes of arguments").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[type_name("aarl/ArgumentMsg/v1")]
#[repr(C)]
pub struct ArgumentMsg {
    pub header: Header,
    pub bits: ArgumentBits,
}

/// A taker's macro action for the current decision, plus a digest of the grounded extension it
/// computed, so the server can count decisions where the takers disagreed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[type_name("aarl/ActionMsg/v3")]
#[repr(C)]
pub struct ActionMsg {
    pub header: Header,
    /// [`crate::TakerAction::code`].
    pub action: u32,
    /// For `MarkKeeper(p)`: the id (0-based, the observation's order) of the keeper that was
    /// `K_p` in the taker's own view, so the server marks the keeper the taker saw, not the
    /// one that is `K_p` in the true state; [`NO_KEEPER`] for `TackleBall`.
    pub keeper: u32,
    pub grounded_digest: u64,
    /// [`ActionMsg::FELL_BACK`] and [`ActionMsg::LATE`]: how the taker's view of its teammates'
    /// arguments was made, so the server can tell disagreements the channel caused.
    pub flags: u32,
    pub _pad: u32,
}

/// [`ActionMsg::keeper`] of an action that names no keeper.
pub const NO_KEEPER: u32 = u32::MAX;

impl ArgumentMsg {
    pub fn new(header: Header, bits: ArgumentBits) -> ArgumentMsg {
        ArgumentMsg { header, bits }
    }
}

impl ActionMsg {
    /// `keeper` is the id of the keeper a `MarkKeeper` names (ignored for `TackleBall`).
    pub fn new(
        header: Header,
        action: crate::TakerAction,
        keeper: Option<usize>,
        grounded_digest: u64,
    ) -> ActionMsg {
        let keeper = match (action, keeper) {
            (crate::TakerAction::MarkKeeper(_), Some(k)) => k as u32,
            _ => NO_KEEPER,
        };
        ActionMsg {
            header,
            action: action.code(),
            keeper,
            grounded_digest,
            flags: 0,
            _pad: 0,
        }
    }

    /// Some teammate's arguments were missing (lost, or not yet arrived) and a fallback
    /// stood in for them.
    pub const FELL_BACK: u32 = 1;
    /// Some teammate's arguments arrived late (sent decisions ago).
    pub const LATE: u32 = 2;

    /// Whether the channel changed what this taker decided from.
    pub fn channel_affected(&self) -> bool {
        self.flags & (ActionMsg::FELL_BACK | ActionMsg::LATE) != 0
    }
}

/// Connection handshake and shutdown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ControlKind {
    /// A taker announces it has opened all its ports.
    Hello = 1,
    /// The server tells the takers the run is over.
    Stop = 2,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[type_name("aarl/ControlMsg/v1")]
#[repr(C)]
pub struct ControlMsg {
    pub header: Header,
    /// [`ControlKind`] as `u32`.
    pub kind: u32,
    pub takers: u32,
}

impl ControlMsg {
    pub fn new(header: Header, kind: ControlKind, takers: u32) -> ControlMsg {
        ControlMsg {
            header,
            kind: kind as u32,
            takers,
        }
    }

    pub fn kind(&self) -> Option<ControlKind> {
        match self.kind {
            1 => Some(ControlKind::Hello),
            2 => Some(ControlKind::Stop),
            _ => None,
        }
    }
}

/// Why a received message was rejected (counted, never trusted).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum MessageError {
    #[error("protocol version {got}, expected {PROTOCOL_VERSION}")]
    Version { got: u32 },
    #[error("message of run {got:#x}, expected run {expected:#x}")]
    Run { got: u64, expected: u64 },
    #[error("stale message for cycle {got}, expected cycle {expected}")]
    Stale { got: u64, expected: u64 },
    #[error("message for future cycle {got}, expected cycle {expected}")]
    Future { got: u64, expected: u64 },
    #[error("second message from sender {sender} for cycle {cycle}")]
    Duplicate { sender: u32, cycle: u64 },
    #[error("observation for taker {got} delivered to taker {expected}")]
    Observer { got: u32, expected: u32 },
    #[error("sender {got} is not a taker of this run")]
    Sender { got: u32 },
    #[error("argument index {index} is outside the sender's candidate arguments")]
    ArgumentIndex { index: usize },
    #[error("unknown control kind {got}")]
    ControlKind { got: u32 },
    #[error(transparent)]
    Action(#[from] crate::ActionCodeError),
    #[error("observation declares {got} takers; 1..={MAX_TAKERS} are supported")]
    Takers { got: u32 },
    #[error("flag {name} = {got}, expected 0 or 1")]
    Flag { name: &'static str, got: u8 },
}

impl Observation {
    /// Validates what a taker must trust before using an observation (version, run, that the
    /// server sent it, and N).
    pub fn check(&self, run_id: u64, takers: usize) -> Result<(), MessageError> {
        self.header.check_origin(run_id)?;
        if self.header.sender != SERVER_SENDER {
            return Err(MessageError::Sender {
                got: self.header.sender,
            });
        }
        if self.takers as usize != takers || takers == 0 || takers > MAX_TAKERS {
            return Err(MessageError::Takers { got: self.takers });
        }
        if self.checkpoint > 1 {
            return Err(MessageError::Flag {
                name: "checkpoint",
                got: self.checkpoint,
            });
        }
        Ok(())
    }
}
