use super::TakerSet;
use crate::MAX_TAKERS;
use std::time::Duration;

/// What went wrong in the transport. Bad *messages* are not errors (they are rejected and
/// counted in [`super::Rejections`]); these are failures the caller must act on.
#[derive(Debug, thiserror::Error)]
pub enum ShmError {
    /// An iceoryx2 call failed; `detail` is iceoryx2's own error.
    #[error("iceoryx2 could not {action} `{what}`: {detail}")]
    Ipc {
        action: &'static str,
        what: String,
        detail: String,
    },
    #[error("{got} takers requested; 1..={MAX_TAKERS} are supported")]
    Takers { got: usize },
    #[error("taker index {me} is outside 0..{takers}")]
    TakerIndex { me: usize, takers: usize },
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
    /// Every expected message came, but some were invalid and were rejected.
    #[error("{what} of cycle {cycle} from taker(s) {rejected} were rejected as invalid")]
    Rejected {
        what: &'static str,
        cycle: u64,
        rejected: TakerSet,
    },
    #[error("timed out after {waited:?} waiting for the takers' hello: missing taker(s) {missing}")]
    Handshake { missing: TakerSet, waited: Duration },
    #[error("timed out after {waited:?} waiting for an observation from the server")]
    NoObservation { waited: Duration },
    #[error("no shared-memory domain path for run {run_id:#x}: {detail}")]
    Domain { run_id: u64, detail: String },
}

impl ShmError {
    /// Wraps an iceoryx2 error (only called on the error path, so the strings cost nothing
    /// on success).
    pub(crate) fn ipc(action: &'static str, what: &str, error: impl std::fmt::Debug) -> ShmError {
        ShmError::Ipc {
            action,
            what: what.to_owned(),
            detail: format!("{error:?}"),
        }
    }
}
