//! The taker strategies of `--strategy` (interface.md), a key of the run's `config.toml` that
//! every process reads: which ones learn and which need the argument exchange. The potential a
//! learning strategy uses is the agent's business (`aarl_agent::learning::shaping`).

use serde::{Deserialize, Serialize};

/// A taker strategy; names are the contract's (`aarl`, `sarsa`, `hand-coded`, `keepaway`,
/// `separation`, `role`, `combined`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// SARSA(λ) with the argumentation potential of Eq. 1 through look-back advice.
    #[default]
    Aarl,
    /// Plain SARSA(λ).
    Sarsa,
    /// The paper's baseline: perform the recommended action, else tackle.
    HandCoded,
    /// The keepaway framework's hand-coded takers.
    Keepaway,
    /// SARSA(λ) with Devlin et al.'s separation-based shaping (reconstructed).
    Separation,
    /// SARSA(λ) with Devlin et al.'s role-based shaping (reconstructed).
    Role,
    /// SARSA(λ) with both.
    Combined,
}

/// A strategy name that is not one of the contract's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown strategy {0:?}; expected aarl, sarsa, hand-coded, keepaway, separation, role or combined"
)]
pub struct UnknownStrategy(pub String);

impl Strategy {
    pub const ALL: [Strategy; 7] = [
        Strategy::Aarl,
        Strategy::Sarsa,
        Strategy::HandCoded,
        Strategy::Keepaway,
        Strategy::Separation,
        Strategy::Role,
        Strategy::Combined,
    ];

    /// The contract's names, in [`Strategy::ALL`] order.
    pub const NAMES: [&'static str; 7] = [
        "aarl",
        "sarsa",
        "hand-coded",
        "keepaway",
        "separation",
        "role",
        "combined",
    ];

    pub fn name(self) -> &'static str {
        Strategy::NAMES[self as usize]
    }

    /// Whether the takers run SARSA(λ) learners.
    pub fn is_learning(self) -> bool {
        !matches!(self, Strategy::HandCoded | Strategy::Keepaway)
    }

    /// Whether the takers build the SCAF from exchanged arguments each decision.
    pub fn uses_arguments(self) -> bool {
        matches!(self, Strategy::Aarl | Strategy::HandCoded)
    }
}

impl std::fmt::Display for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Strategy {
    type Err = UnknownStrategy;

    fn from_str(s: &str) -> Result<Strategy, UnknownStrategy> {
        Strategy::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownStrategy(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct Key {
        strategy: Strategy,
    }

    #[test]
    fn names_agree_across_serde_and_from_str() {
        for (i, s) in Strategy::ALL.into_iter().enumerate() {
            assert_eq!(s as usize, i, "ALL is in declaration order");
            let key: Key = toml::from_str(&format!("strategy = \"{}\"", s.name())).unwrap();
            assert_eq!(key.strategy, s, "serde's kebab-case is the contract's name");
            assert_eq!(s.name().parse::<Strategy>().unwrap(), s);
        }
        assert!("Hand-Coded".parse::<Strategy>().is_err());
        assert_eq!(Strategy::default(), Strategy::Aarl);
    }

    #[test]
    fn kinds() {
        use Strategy::*;
        let learning: Vec<_> = Strategy::ALL
            .into_iter()
            .filter(|s| s.is_learning())
            .collect();
        assert_eq!(learning, [Aarl, Sarsa, Separation, Role, Combined]);
        let args: Vec<_> = Strategy::ALL
            .into_iter()
            .filter(|s| s.uses_arguments())
            .collect();
        assert_eq!(args, [Aarl, HandCoded]);
    }
}
