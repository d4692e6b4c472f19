//! Parameters of one independent SARSA(λ) learner. Embedded as the `[learner]` table of a
//! run's `config.toml`, so every field has the contract default (interface.md, "Learning
//! defaults") and a partial table is valid.

use crate::learning::state_vector::VarKind;
use serde::{Deserialize, Serialize};

/// SARSA(λ), tile coding and reward parameters. `Default` is the contract: α 0.125, γ 1,
/// λ 0.2, ε 0.01, 32 tilings, widths 4 m / 10°, rewards −1 per learning step and +10 at the
/// episode end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnerConfig {
    /// Learning rate; split evenly over the active tiles (α / #active tiles per weight).
    pub alpha: f64,
    /// Discount factor, in (0, 1]: look-back advice divides by it.
    pub gamma: f64,
    /// Trace decay λ in [0, 1].
    pub lambda: f64,
    /// Exploration rate of the ε-greedy policy, in [0, 1].
    pub epsilon: f64,
    /// Single-variable tilings per state variable.
    pub tilings: usize,
    /// Tile width of distance variables, metres.
    pub distance_width: f64,
    /// Tile width of angle variables, degrees.
    pub angle_width: f64,
    /// Reward of every learning step that does not end the episode.
    pub step_reward: f64,
    /// Reward of the step that ends the episode.
    pub end_reward: f64,
    /// Weight table size per action is `2^table_bits` (hashed tiles); 1..=28.
    pub table_bits: u32,
    /// How tiles map to table slots: `plain` hashing lets distinct tiles share a slot;
    /// `collision-safe` is keepaway's checked collision table (tiles2.cc with `safe = 1`).
    pub hashing: Hashing,
    /// Traces that decay below this are dropped (the keepaway code's minimum trace), which
    /// keeps the trace list, and so one update, O(active tiles).
    pub trace_threshold: f64,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig {
            alpha: 0.125,
            gamma: 1.0,
            lambda: 0.2,
            epsilon: 0.01,
            tilings: 32,
            distance_width: 4.0,
            angle_width: 10.0,
            step_reward: -1.0,
            end_reward: 10.0,
            table_bits: 16,
            hashing: Hashing::CollisionSafe,
            trace_threshold: 0.01,
        }
    }
}

/// How the tile coder maps a tile to its slot ([`crate::learning::tile_coding`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hashing {
    /// A slot from the tile's hash alone: two tiles may share a weight (cheapest; the
    /// collision share at each table size is what `examples/tile_collisions.rs` prints).
    Plain,
    /// keepaway's `collision_table` with `safe = 1` (tiles2.cc `hash`): each slot remembers
    /// a check value of the tile that claimed it, and a different tile probes on (double
    /// hashing) to a free slot, so distinct tiles never share a weight until the table is full.
    /// The default: at `2^16` it never fills in N-Takeaway (N <= 4), so it learns exactly as
    /// keepaway's `2^20` checked table does.
    #[default]
    CollisionSafe,
}

/// A learner parameter outside its domain; names the `[learner]` key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("learner.{key} = {value}: {expected}")]
pub struct ConfigError {
    pub key: &'static str,
    pub value: String,
    pub expected: &'static str,
}

impl LearnerConfig {
    /// The tile width of a variable of this kind.
    pub fn width(&self, kind: VarKind) -> f64 {
        match kind {
            VarKind::Distance => self.distance_width,
            VarKind::Angle => self.angle_width,
        }
    }

    /// Checks every parameter, so a learner never starts from values that would make its
    /// updates meaningless (γ = 0 divides by zero in look-back advice, a width of 0 makes
    /// every value its own tile at infinity).
    pub fn validate(&self) -> Result<(), ConfigError> {
        const MAX_REWARD: f64 = 1e6;
        // Debug rather than Display: 1e300 reads as 1e300, not as 301 digits.
        fn bad(
            key: &'static str,
            value: impl std::fmt::Debug,
            expected: &'static str,
        ) -> ConfigError {
            ConfigError {
                key,
                value: format!("{value:?}"),
                expected,
            }
        }
        let unit = |x: f64| x.is_finite() && (0.0..=1.0).contains(&x);
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err(bad("alpha", self.alpha, "expected 0 < alpha <= 1"));
        }
        if !(unit(self.gamma) && self.gamma > 0.0) {
            return Err(bad("gamma", self.gamma, "expected 0 < gamma <= 1"));
        }
        if !unit(self.lambda) {
            return Err(bad("lambda", self.lambda, "expected 0 <= lambda <= 1"));
        }
        if !unit(self.epsilon) {
            return Err(bad("epsilon", self.epsilon, "expected 0 <= epsilon <= 1"));
        }
        if self.tilings == 0 || self.tilings > 1024 {
            return Err(bad("tilings", self.tilings, "expected 1 to 1024"));
        }
        if !(self.distance_width > 0.0 && self.distance_width <= 1000.0) {
            return Err(bad(
                "distance_width",
                self.distance_width,
                "expected metres, more than 0 and at most 1000",
            ));
        }
        if !(self.angle_width > 0.0 && self.angle_width <= 360.0) {
            return Err(bad(
                "angle_width",
                self.angle_width,
                "expected degrees, more than 0 and at most 360",
            ));
        }
        // Returns sum over thousands of steps into f64 weights: keep them far from overflow.
        if !(-MAX_REWARD..=MAX_REWARD).contains(&self.step_reward) {
            return Err(bad("step_reward", self.step_reward, "expected -1e6 to 1e6"));
        }
        if !(-MAX_REWARD..=MAX_REWARD).contains(&self.end_reward) {
            return Err(bad("end_reward", self.end_reward, "expected -1e6 to 1e6"));
        }
        if !(1..=28).contains(&self.table_bits) {
            return Err(bad("table_bits", self.table_bits, "expected 1 to 28"));
        }
        if !unit(self.trace_threshold) {
            return Err(bad(
                "trace_threshold",
                self.trace_threshold,
                "expected 0 to 1",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_contract_and_a_partial_table_keeps_them() {
        let c: LearnerConfig = toml::from_str("alpha = 0.25").unwrap();
        assert_eq!(c.alpha, 0.25);
        assert_eq!(
            LearnerConfig {
                alpha: 0.125,
                ..c.clone()
            },
            LearnerConfig::default()
        );
        let d = LearnerConfig::default();
        assert_eq!(
            (d.gamma, d.lambda, d.epsilon, d.tilings),
            (1.0, 0.2, 0.01, 32)
        );
        assert_eq!((d.distance_width, d.angle_width), (4.0, 10.0));
        assert_eq!((d.step_reward, d.end_reward), (-1.0, 10.0));
        d.validate().unwrap();
    }

    #[test]
    fn hashing_is_collision_safe_unless_asked() {
        assert_eq!(LearnerConfig::default().hashing, Hashing::CollisionSafe);
        let c: LearnerConfig = toml::from_str("hashing = \"plain\"").unwrap();
        assert_eq!(c.hashing, Hashing::Plain);
        let e = toml::from_str::<LearnerConfig>("hashing = \"checked\"").unwrap_err();
        assert!(e.to_string().contains("collision-safe"), "{e}");
    }

    #[test]
    fn unknown_keys_and_bad_values_are_refused_by_name() {
        assert!(toml::from_str::<LearnerConfig>("alhpa = 0.1").is_err());
        let c = LearnerConfig {
            gamma: 0.0,
            ..LearnerConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "gamma");
        let c = LearnerConfig {
            table_bits: 40,
            ..LearnerConfig::default()
        };
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .starts_with("learner.table_bits = 40")
        );
    }
}
