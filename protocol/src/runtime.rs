//! Transport settings every process of a run reads from the `[runtime]` table of the run's
//! `config.toml`, so the server and the takers wait the same way.

use serde::{Deserialize, Serialize};
use std::time::Duration;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RuntimeConfig {
    /// Each wait first polls (yielding the core) for up to this many microseconds, then
    /// blocks on its listener; 0 always blocks. Chosen by measurement (README).
    pub spin_us: u64,
    /// Longest a lock-step process waits for a peer's message before the run fails.
    pub message_timeout_ms: u64,
    /// Longest the server waits for all takers to connect.
    pub handshake_timeout_ms: u64,
}

impl Default for RuntimeConfig {
    fn default() -> Self {
        RuntimeConfig {
            spin_us: 50,
            message_timeout_ms: 10_000,
            handshake_timeout_ms: 30_000,
        }
    }
}

impl RuntimeConfig {
    pub fn spin(&self) -> Duration {
        Duration::from_micros(self.spin_us)
    }

    pub fn message_timeout(&self) -> Duration {
        Duration::from_millis(self.message_timeout_ms)
    }

    pub fn handshake_timeout(&self) -> Duration {
        Duration::from_millis(self.handshake_timeout_ms)
    }
}
