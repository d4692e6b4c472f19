//! Service names of one run. Every run lives in its own iceoryx2 domain (config prefix), so the
//! names themselves can stay short and fixed.

/// Server → taker i observations (one service per taker, because observations may be
/// quantised per observer).
pub fn observation(taker: usize) -> String {
    format!("aarl/obs/{taker}")
}
/// Taker `sender` → its teammates' argument messages (1 publisher, N−1 subscribers). One
/// service per sender keeps each sender's messages in their own FIFO, so a receiver never
/// has to pop a fast teammate's future message to find a slow one's current message, and a
/// taker never receives its own messages.
pub fn arguments(sender: usize) -> String {
    format!("aarl/arguments/{sender}")
}
/// Taker → server actions (N publishers, 1 subscriber).
pub const ACTIONS: &str = "aarl/actions";
/// Control: hello (taker → server) and stop (server → takers).
pub const CONTROL_UP: &str = "aarl/control/up";
pub const CONTROL_DOWN: &str = "aarl/control/down";
/// Event service that wakes taker i (observations, teammates' arguments, stop, server ready):
/// pub-sub has no blocking receive, so every delivery is followed by a notification here.
pub fn taker_wake(taker: usize) -> String {
    format!("aarl/wake/taker/{taker}")
}
/// Event service that wakes the server (hellos and actions).
pub const SERVER_WAKE: &str = "aarl/wake/server";

/// The iceoryx2 domain prefix of a run: unique per run id, so concurrent runs and parallel
/// tests never share a resource.
pub fn domain_prefix(run_id: u64) -> String {
    format!("aarl{run_id:016x}_")
}
