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
    /// Longest a lock-step process waits for a peer's message before it gives the peer up
    /// as stalled and the run fails (a decision takes microseconds; 1 s finds a stopped or hung
    /// peer quickly yet leaves a loaded machine room).
    pub message_timeout_ms: u64,
    /// Longest the server waits for all takers to connect.
    pub handshake_timeout_ms: u64,
    /// Checkpoint every this many finished episodes (`aarl run --checkpoint-every`); 0 means
    /// by wall time instead.
    pub checkpoint_episodes: u64,
    /// Without `checkpoint_episodes`: checkpoint every this many seconds of wall time (a
    /// minute loses at most a minute of a crashed run); 0 with both means never.
    pub checkpoint_seconds: u64,
    /// Real time only: how long a taker waits for its teammates' arguments after its
    /// observation arrived before it decides without the missing ones (their `[exchange]`
    /// fallback stands in, counted as given up). Half a 100 ms cycle leaves the other half to
    /// decide and for the action to reach the server before the cycle ends.
    pub exchange_deadline_ms: u64,
}

impl Default for RuntimeConfig {
    fn default() -> Self {
        RuntimeConfig {
            spin_us: 50,
            message_timeout_ms: 1_000,
            handshake_timeout_ms: 30_000,
            checkpoint_episodes: 0,
            checkpoint_seconds: 60,
            exchange_deadline_ms: 50,
        }
    }
}

/// A `[runtime]` value out of range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("[runtime] {key} = {value}: expected {expected}")]
pub struct RuntimeRangeError {
    pub key: &'static str,
    pub value: u64,
    pub expected: &'static str,
}

impl RuntimeConfig {
    /// Every key within its range: a wait of 0 ms would fail every exchange, one of hours would
    /// hide a hang.
    pub fn validate(&self) -> Result<(), RuntimeRangeError> {
        let check = |key, value: u64, range: std::ops::RangeInclusive<u64>, expected| {
            if range.contains(&value) {
                Ok(())
            } else {
                Err(RuntimeRangeError {
                    key,
                    value,
                    expected,
                })
            }
        };
        check(
            "spin_us",
            self.spin_us,
            0..=1_000_000,
            "0 to 1000000 microseconds",
        )?;
        check(
            "message_timeout_ms",
            self.message_timeout_ms,
            1..=3_600_000,
            "1 to 3600000 milliseconds",
        )?;
        check(
            "handshake_timeout_ms",
            self.handshake_timeout_ms,
            1..=3_600_000,
            "1 to 3600000 milliseconds",
        )?;
        check(
            "checkpoint_episodes",
            self.checkpoint_episodes,
            0..=1_000_000_000,
            "0 (by time) to 1000000000 episodes",
        )?;
        check(
            "checkpoint_seconds",
            self.checkpoint_seconds,
            0..=31_536_000,
            "0 (never) to 31536000 seconds",
        )?;
        check(
            "exchange_deadline_ms",
            self.exchange_deadline_ms,
            1..=99,
            "1 to 99 milliseconds (within a 100 ms cycle)",
        )
    }

    /// When the server checkpoints the run.
    pub fn checkpoint_every(&self) -> crate::checkpoint::CheckpointEvery {
        use crate::checkpoint::CheckpointEvery;
        match (self.checkpoint_episodes, self.checkpoint_seconds) {
            (0, 0) => CheckpointEvery::Never,
            (0, s) => CheckpointEvery::Seconds(s),
            (k, _) => CheckpointEvery::Episodes(k),
        }
    }

    pub fn spin(&self) -> Duration {
        Duration::from_micros(self.spin_us)
    }

    pub fn message_timeout(&self) -> Duration {
        Duration::from_millis(self.message_timeout_ms)
    }

    pub fn exchange_deadline(&self) -> Duration {
        Duration::from_millis(self.exchange_deadline_ms)
    }

    pub fn handshake_timeout(&self) -> Duration {
        Duration::from_millis(self.handshake_timeout_ms)
    }
}

/// The run's `config.toml` could not be read as a process's view of it.
#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    #[error("{path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
}

/// Reads the run's `config.toml` as the view `T` one process needs (each process ignores the
/// keys that belong to the others).
pub fn load_run_file<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
) -> Result<T, RunFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| RunFileError::Read {
        path: path.display().to_string(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| RunFileError::Parse {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Parses a run id as the launcher writes it on the command line (hex, `0x` optional).
pub fn parse_run_id(s: &str) -> Result<u64, String> {
    u64::from_str_radix(s.trim_start_matches("0x"), 16).map_err(|e| format!("run id `{s}`: {e}"))
}

/// 1-based line of a byte offset in a text (how TOML errors and spans are reported to users).
pub fn line_of(text: impl AsRef<[u8]>, offset: usize) -> usize {
    let text = text.as_ref();
    let end = offset.min(text.len());
    text[..end].iter().filter(|&&b| b == b'\n').count() + 1
}
