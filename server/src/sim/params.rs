//! rcssserver constants in one struct, with the two profiles of the spec (§1.1, §7): the
//! 15.2.2 values used by default (`v15-takeaway`) and the ≤ v11 values (`classic`) that the
//! keepaway framework was written against. `noiseless` zeroes every random term, like HFO's
//! `--deterministic`.

use serde::{Deserialize, Serialize};

/// Which rcssserver generation the constants come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    /// rcssserver 15.2.2 constants with the Takeaway conventions (spec §7).
    #[default]
    #[serde(rename = "v15-takeaway")]
    V15Takeaway,
    /// rcssserver ≤ 11 constants (2007 `param.h`, keepaway client defaults).
    Classic,
}

impl Profile {
    pub const fn as_str(self) -> &'static str {
        match self {
            Profile::V15Takeaway => "v15-takeaway",
            Profile::Classic => "classic",
        }
    }
}

/// How movement noise is drawn (spec §1.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseShape {
    /// v12+: `polar(U(0, rand·|v|), U(−π, π))`.
    Polar,
    /// ≤ v11: uniform in the square `[−rand·|v|, rand·|v|]²`.
    Square,
}

/// How the `tackle` argument is read (spec §1.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TackleModel {
    /// v12+: the argument is a direction relative to the body.
    Angle,
    /// ≤ v11: the argument is a power pushed along the body direction.
    PowerAlongBody,
}

/// Every physical constant the simulation reads. Lengths in metres, speeds in m/cycle,
/// angles in degrees (as rcssserver names them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    pub ball_size: f64,
    pub ball_decay: f64,
    pub ball_rand: f64,
    pub ball_speed_max: f64,
    pub ball_accel_max: f64,
    pub player_size: f64,
    pub player_decay: f64,
    pub player_rand: f64,
    pub player_speed_max: f64,
    pub player_accel_max: f64,
    pub inertia_moment: f64,
    pub dash_power_rate: f64,
    pub kick_power_rate: f64,
    pub max_power: f64,
    pub min_power: f64,
    pub max_moment: f64,
    pub min_moment: f64,
    pub kickable_margin: f64,
    pub kick_rand: f64,
    /// Stamina is off in keepaway practice (spec §1.6, §7.5): effort stays at this value.
    pub effort: f64,
    pub tackle_dist: f64,
    pub tackle_back_dist: f64,
    pub tackle_width: f64,
    pub tackle_exponent: f64,
    pub tackle_cycles: u32,
    pub tackle_power_rate: f64,
    pub max_tackle_power: f64,
    pub max_back_tackle_power: f64,
    pub tackle_rand_factor: f64,
    pub noise_shape: NoiseShape,
    pub tackle_model: TackleModel,
}

impl Params {
    /// rcssserver 15.2.2 defaults (spec §1.1, column 15.2.2).
    pub const fn v15() -> Params {
        Params {
            ball_size: 0.085,
            ball_decay: 0.94,
            ball_rand: 0.05,
            ball_speed_max: 3.0,
            ball_accel_max: 2.7,
            player_size: 0.3,
            player_decay: 0.4,
            player_rand: 0.1,
            player_speed_max: 1.05,
            player_accel_max: 1.0,
            inertia_moment: 5.0,
            dash_power_rate: 0.006,
            kick_power_rate: 0.027,
            max_power: 100.0,
            min_power: -100.0,
            max_moment: 180.0,
            min_moment: -180.0,
            kickable_margin: 0.7,
            kick_rand: 0.1,
            effort: 1.0,
            tackle_dist: 2.0,
            tackle_back_dist: 0.0,
            tackle_width: 1.25,
            tackle_exponent: 6.0,
            tackle_cycles: 10,
            tackle_power_rate: 0.027,
            max_tackle_power: 100.0,
            max_back_tackle_power: 0.0,
            tackle_rand_factor: 2.0,
            noise_shape: NoiseShape::Polar,
            tackle_model: TackleModel::Angle,
        }
    }

    /// rcssserver ≤ 11 defaults (spec §1.1, first column).
    pub const fn classic() -> Params {
        Params {
            ball_speed_max: 2.7,
            player_speed_max: 1.2,
            kick_rand: 0.0,
            tackle_back_dist: 0.5,
            tackle_width: 1.0,
            max_back_tackle_power: 100.0,
            tackle_rand_factor: 0.0,
            noise_shape: NoiseShape::Square,
            tackle_model: TackleModel::PowerAlongBody,
            ..Params::v15()
        }
    }

    pub const fn for_profile(profile: Profile) -> Params {
        match profile {
            Profile::V15Takeaway => Params::v15(),
            Profile::Classic => Params::classic(),
        }
    }

    /// The same constants with every random term at zero.
    pub const fn noiseless(self) -> Params {
        Params {
            ball_rand: 0.0,
            player_rand: 0.0,
            kick_rand: 0.0,
            ..self
        }
    }

    /// Centre distance within which a player may kick: `player_size + ball_size +
    /// kickable_margin` (1.085 m with the defaults).
    pub fn kickable_area(&self) -> f64 {
        self.player_size + self.ball_size + self.kickable_margin
    }
}

impl Default for Params {
    fn default() -> Self {
        Params::v15()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_differ_where_the_versions_differ() {
        let (v15, classic) = (Params::v15(), Params::classic());
        assert_eq!(v15.ball_speed_max, 3.0);
        assert_eq!(classic.ball_speed_max, 2.7);
        assert_eq!(v15.kick_rand, 0.1);
        assert_eq!(classic.kick_rand, 0.0);
        assert!((v15.kickable_area() - 1.085).abs() < 1e-12);
        let quiet = v15.noiseless();
        assert_eq!(
            (quiet.ball_rand, quiet.player_rand, quiet.kick_rand),
            (0.0, 0.0, 0.0)
        );
    }

    #[test]
    fn profile_names_round_trip_through_serde() {
        for p in [Profile::V15Takeaway, Profile::Classic] {
            let s = serde_json::to_string(&p).unwrap();
            assert_eq!(s, format!("\"{}\"", p.as_str()));
            assert_eq!(serde_json::from_str::<Profile>(&s).unwrap(), p);
        }
    }
}
