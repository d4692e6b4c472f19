//! The taker strategies of `--strategy` (interface.md): which ones learn, which need the
//! argument exchange, and which potential function a learning one uses.

use crate::learning::shaping::{ArgumentationShaping, CombinedShaping, Shaping, ShapingConfig};
use serde::{Deserialize, Serialize};

/// A taker strategy; names are the contract's (`aarl`, `sarsa`, `hand-coded`, `keepaway`,
/// `separation`, `role`, `combined`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, clap::ValueEnum,
)]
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

    pub fn name(self) -> &'static str {
        match self {
            Strategy::Aarl => "aarl",
            Strategy::Sarsa => "sarsa",
            Strategy::HandCoded => "hand-coded",
            Strategy::Keepaway => "keepaway",
            Strategy::Separation => "separation",
            Strategy::Role => "role",
            Strategy::Combined => "combined",
        }
    }

    /// Whether the takers run SARSA(λ) learners.
    pub fn is_learning(self) -> bool {
        !matches!(self, Strategy::HandCoded | Strategy::Keepaway)
    }

    /// Whether the takers build the SCAF from exchanged arguments each decision.
    pub fn uses_arguments(self) -> bool {
        matches!(self, Strategy::Aarl | Strategy::HandCoded)
    }

    /// The potential function of a shaped learner (`c` is Eq. 1's constant from the argument
    /// set). `None` for plain SARSA(λ), which is exactly a learner without a potential, and
    /// for the strategies that do not learn. Allocates once, at setup.
    pub fn shaping(self, c: f64, config: &ShapingConfig) -> Option<Box<dyn Shaping>> {
        Some(match self {
            Strategy::Aarl => Box::new(ArgumentationShaping { c }),
            Strategy::Separation => Box::new(config.separation),
            Strategy::Role => Box::new(config.role),
            Strategy::Combined => Box::new(CombinedShaping::new(config.separation, config.role)),
            Strategy::Sarsa | Strategy::HandCoded | Strategy::Keepaway => return None,
        })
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
    use clap::ValueEnum;

    #[test]
    fn names_agree_across_clap_serde_and_from_str() {
        for s in Strategy::ALL {
            assert_eq!(s.to_possible_value().unwrap().get_name(), s.name());
            assert_eq!(
                serde_json::to_string(&s).unwrap(),
                format!("\"{}\"", s.name())
            );
            assert_eq!(s.name().parse::<Strategy>().unwrap(), s);
        }
        assert_eq!(Strategy::value_variants().len(), Strategy::ALL.len());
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
        for s in Strategy::ALL {
            assert_eq!(
                s.shaping(2.0, &ShapingConfig::default()).is_some(),
                s.is_learning() && s != Sarsa
            );
        }
    }
}
