use serde::{Deserialize, Serialize};
use std::fmt;

/// A taker's macro action (paper section 2.4). `MarkKeeper(p)` names the keeper by its rank
/// `K_p` (1-based, by distance to the ball at decision time); `p >= 2` because the ball holder
/// `K_1` cannot be marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum TakerAction {
    TackleBall,
    MarkKeeper(u8),
}

/// A wire code that names no action of the running game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("action code {code} is not valid in {takers}-Takeaway (0 = TackleBall, 2..={max} = MarkKeeper)", max = takers + 1)]
pub struct ActionCodeError {
    pub code: u32,
    pub takers: usize,
}

impl TakerAction {
    /// Number of actions in N-Takeaway: TackleBall plus MarkKeeper(2..=N+1).
    pub const fn count(takers: usize) -> usize {
        takers + 1
    }

    /// Dense index in `0..count(N)`: 0 is TackleBall, `p - 1` is MarkKeeper(p).
    pub const fn index(self) -> usize {
        match self {
            TakerAction::TackleBall => 0,
            TakerAction::MarkKeeper(p) => p as usize - 1,
        }
    }

    /// Inverse of [`TakerAction::index`].
    pub const fn from_index(index: usize) -> TakerAction {
        if index == 0 {
            TakerAction::TackleBall
        } else {
            TakerAction::MarkKeeper(index as u8 + 1)
        }
    }

    /// Wire code: 0 for TackleBall, p for MarkKeeper(p).
    pub const fn code(self) -> u32 {
        match self {
            TakerAction::TackleBall => 0,
            TakerAction::MarkKeeper(p) => p as u32,
        }
    }

    /// Parses a wire code, checking it against the number of takers.
    pub fn from_code(code: u32, takers: usize) -> Result<TakerAction, ActionCodeError> {
        match code {
            0 => Ok(TakerAction::TackleBall),
            p if p >= 2 && (p as usize) <= takers + 1 => Ok(TakerAction::MarkKeeper(p as u8)),
            _ => Err(ActionCodeError { code, takers }),
        }
    }
}

impl fmt::Display for TakerAction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TakerAction::TackleBall => write!(f, "TackleBall"),
            TakerAction::MarkKeeper(p) => write!(f, "MarkKeeper({p})"),
        }
    }
}

/// Why an episode ended (the `end_reason` column of `episodes.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EndReason {
    /// Takers held the ball within kickable range for 4 cycles.
    Taken,
    /// The ball left the region.
    Out,
    /// The optional episode time limit passed.
    Timeout,
}

impl EndReason {
    pub const fn as_str(self) -> &'static str {
        match self {
            EndReason::Taken => "taken",
            EndReason::Out => "out",
            EndReason::Timeout => "timeout",
        }
    }

    /// Parses the `end_reason` column of `episodes.csv`.
    pub fn from_name(name: &str) -> Option<EndReason> {
        [EndReason::Taken, EndReason::Out, EndReason::Timeout]
            .into_iter()
            .find(|r| r.as_str() == name)
    }

    /// Wire code (0 is reserved for "the episode goes on").
    pub const fn code(self) -> u8 {
        match self {
            EndReason::Taken => 1,
            EndReason::Out => 2,
            EndReason::Timeout => 3,
        }
    }

    pub const fn from_code(code: u8) -> Option<EndReason> {
        match code {
            1 => Some(EndReason::Taken),
            2 => Some(EndReason::Out),
            3 => Some(EndReason::Timeout),
            _ => None,
        }
    }
}

impl fmt::Display for EndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_and_indexes_round_trip() {
        for n in 1..=crate::MAX_TAKERS {
            for i in 0..TakerAction::count(n) {
                let a = TakerAction::from_index(i);
                assert_eq!(a.index(), i);
                assert_eq!(TakerAction::from_code(a.code(), n), Ok(a));
            }
            assert!(TakerAction::from_code(1, n).is_err());
            assert!(TakerAction::from_code(n as u32 + 2, n).is_err());
        }
    }
}
