//! What can go wrong in the transport, one enum per operation (in the manner of iceoryx2's
//! own `PublisherCreateError` and siblings), so a caller matches only what its call can
//! return. Bad *messages* are not errors: they are rejected and counted in
//! [`super::Rejections`]; these are failures the caller must act on.

use super::TakerSet;
use crate::MAX_TAKERS;
use std::time::Duration;

/// An iceoryx2 call failed; `detail` is iceoryx2's own error.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("iceoryx2 could not {action} `{what}`: {detail}")]
pub struct IpcError {
    pub action: &'static str,
    pub what: String,
    pub detail: String,
}

impl IpcError {
    /// Wraps an iceoryx2 error (only called on the error path, so the strings cost nothing
    /// on success).
    pub(crate) fn new(action: &'static str, what: &str, error: impl std::fmt::Debug) -> IpcError {
        IpcError {
            action,
            what: what.to_owned(),
            detail: format!("{error:?}"),
        }
    }
}

/// A Zenoh call failed (the network transport, [`crate::net`]); `detail` is Zenoh's error.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("Zenoh could not {action} `{what}`: {detail}")]
pub struct NetError {
    pub action: &'static str,
    pub what: String,
    pub detail: String,
}

impl NetError {
    pub(crate) fn new(action: &'static str, what: &str, error: impl std::fmt::Display) -> NetError {
        NetError {
            action,
            what: what.to_owned(),
            detail: error.to_string(),
        }
    }
}

/// Opening a run's domain or a participant's ports failed.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Net(#[from] NetError),
    #[error("{got} takers requested; 1..={MAX_TAKERS} are supported")]
    Takers { got: usize },
    #[error("taker index {me} is outside 0..{takers}")]
    TakerIndex { me: usize, takers: usize },
    #[error("no shared-memory domain path for run {run_id:#x}: {detail}")]
    Domain { run_id: u64, detail: String },
}

/// The server's wait for every taker's hello.
#[derive(Debug, thiserror::Error)]
pub enum HandshakeError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Net(#[from] NetError),
    #[error("timed out after {waited:?} waiting for the takers' hello: missing taker(s) {missing}")]
    Timeout { missing: TakerSet, waited: Duration },
    /// The abort flag (the process's stop flag, see `ServerPorts::abort_on`) was raised
    /// before every taker said hello.
    #[error(
        "stopped after {waited:?} while waiting for the takers' hello: missing taker(s) {missing}"
    )]
    Aborted { missing: TakerSet, waited: Duration },
}

/// Sending a message (observation, arguments, action, stop).
#[derive(Debug, thiserror::Error)]
pub enum SendError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Net(#[from] NetError),
    #[error("taker index {me} is outside 0..{takers}")]
    TakerIndex { me: usize, takers: usize },
}

/// A taker's wait for its next observation.
#[derive(Debug, thiserror::Error)]
pub enum ReceiveError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Net(#[from] NetError),
    #[error("timed out after {waited:?} waiting for an observation from the server")]
    Timeout { waited: Duration },
    /// The server's network session closed (it died or its host went away).
    #[error("the server left the run (its Zenoh session closed)")]
    ServerLeft,
}

/// Collecting one cycle's messages from several peers: the server's wait for the takers'
/// actions, a taker's wait for its teammates' arguments.
#[derive(Debug, thiserror::Error)]
pub enum CollectError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Net(#[from] NetError),
    #[error("{what} buffer holds {got} entries but needs {need}")]
    Buffer {
        what: &'static str,
        got: usize,
        need: usize,
    },
    /// A bounded wait ran out: names who is missing.
    #[error(
        "timed out after {waited:?} waiting for {what} of cycle {cycle} from taker(s) {missing}"
    )]
    Missing {
        what: &'static str,
        cycle: u64,
        missing: TakerSet,
        waited: Duration,
    },
    /// Their network sessions closed (Zenoh: the process died or its host went away).
    #[error(
        "taker(s) {left} left the run (Zenoh session closed) while {what} of cycle {cycle} were awaited"
    )]
    Left {
        what: &'static str,
        cycle: u64,
        left: TakerSet,
    },
    /// The server's session closed while a taker waited for its teammates (whose messages it
    /// relays).
    #[error(
        "the server left the run (Zenoh session closed) while {what} of cycle {cycle} were awaited"
    )]
    ServerLeft { what: &'static str, cycle: u64 },
    /// The abort flag (see `ServerPorts::abort_on`) was raised while waiting.
    #[error("stopped while waiting for {what} of cycle {cycle}")]
    Aborted { what: &'static str, cycle: u64 },
    /// Every expected message came, but some were invalid and were rejected.
    #[error("{what} of cycle {cycle} from taker(s) {rejected} were rejected as invalid")]
    Rejected {
        what: &'static str,
        cycle: u64,
        rejected: TakerSet,
    },
}
