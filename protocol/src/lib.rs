//! The only vocabulary the aarl processes share: the taker macro actions, how an episode ends,
//! the observation a taker receives, and the `#[repr(C)]` messages that cross iceoryx2 shared
//! memory. Everything here is plain data with fixed size, so the same values travel unchanged
//! through shared memory and through the in-process transport (which is why both give
//! byte-identical results).
//!
//! [`shm`] is the transport itself: the server's and the takers' iceoryx2 ports and the
//! bounded lock-step exchange on top of them, generic over the iceoryx2 service type.

mod action;
pub mod checkpoint;
#[cfg(feature = "fuzz")]
pub mod fuzz;
mod message;
pub mod net;
mod observation;
#[cfg(feature = "process")]
pub mod process;
pub mod procfs;
mod runtime;
pub mod seed;
pub mod service;
pub mod shm;
mod strategy;
pub mod transport;
pub mod wire;

pub use action::{ActionCodeError, EndReason, TakerAction};
pub use message::{
    ARGUMENT_WORDS, ActionMsg, ArgumentBits, ArgumentMsg, ControlKind, ControlMsg, Header,
    MessageError, NO_KEEPER, PROTOCOL_VERSION, SERVER_SENDER,
};
pub use observation::{Body, Observation};
pub use runtime::{RunFileError, RuntimeConfig, line_of, load_run_file, parse_run_id};
pub use strategy::{Strategy, UnknownStrategy};

/// Largest supported N in N-Takeaway (N takers, N+1 keepers).
pub const MAX_TAKERS: usize = 8;
/// Largest number of keepers (N+1).
pub const MAX_KEEPERS: usize = MAX_TAKERS + 1;
/// Cycles between two taker decisions (paper section 5).
pub const DECISION_PERIOD: u64 = 5;
/// Simulator cycles in one simulated hour (100 ms cycles).
pub const CYCLES_PER_HOUR: u64 = 36_000;

/// Cycles of a run of `hours` simulated hours: rounded, at least one.
pub fn cycles_for_hours(hours: f64) -> u64 {
    ((hours * CYCLES_PER_HOUR as f64).round() as u64).max(1)
}

/// Simulated hours of `cycles` cycles.
pub fn hours_of(cycles: u64) -> f64 {
    cycles as f64 / CYCLES_PER_HOUR as f64
}
