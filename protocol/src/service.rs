//! Service names of one run. Every run lives in its own iceoryx2 domain (config prefix), so the
//! names themselves can stay short and fixed.

/// Server → taker i observations (one service per taker, because observations may be
/// quantised per observer).
pub fn observation(taker: usize) -> String {
    format!("aarl/obs/{taker}")
}
/// Taker → teammates argument messages (N publishers, N subscribers).
pub const ARGUMENTS: &str = "aarl/arguments";
/// Taker → server actions (N publishers, 1 subscriber).
pub const ACTIONS: &str = "aarl/actions";
/// Control: hello (taker → server) and stop (server → takers).
pub const CONTROL_UP: &str = "aarl/control/up";
pub const CONTROL_DOWN: &str = "aarl/control/down";

/// The iceoryx2 domain prefix of a run: unique per run id, so concurrent runs and parallel
/// tests never share a resource.
pub fn domain_prefix(run_id: u64) -> String {
    format!("aarl{run_id:016x}_")
}
