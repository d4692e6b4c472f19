//! The keepaway referee of rcssserver (`KeepawayRef`, spec §2.1, §7.6): episode resets and
//! the `out` / `taken` (and optional `timeout`) endings, checked once per cycle after
//! movement and collisions.

use crate::sim::geom::v2;
use crate::sim::params::Params;
use crate::sim::physics::{Ball, Player};
use aarl_protocol::EndReason;
use rand::RngExt;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Cycles of taker possession after which the ball is taken (`TURNOVER_TIME`).
pub const TURNOVER_TIME: u32 = 4;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Referee {
    /// Consecutive-ish cycles with a taker within kickable distance (see [`Referee::check`]).
    pub take_time: u32,
}

impl Referee {
    /// Checks the post-move state. `elapsed` is the number of cycles since the episode
    /// began, including this one.
    #[allow(
        clippy::too_many_arguments,
        reason = "the referee reads every part of the post-move state KeepawayRef reads"
    )]
    pub fn check(
        &mut self,
        p: &Params,
        field: f64,
        ball: &Ball,
        keepers: &[Player],
        takers: &[Player],
        elapsed: u64,
        timeout: Option<u64>,
    ) -> Option<EndReason> {
        let half = 0.5 * field;
        if !(ball.pos.x.abs() < half && ball.pos.y.abs() < half) {
            return Some(EndReason::Out);
        }
        if self.take_time >= TURNOVER_TIME {
            return Some(EndReason::Taken);
        }
        let ka = p.kickable_area();
        let near = |pl: &Player| (pl.pos - ball.pos).norm() < ka;
        if takers.iter().any(near) {
            self.take_time += 1;
        } else if keepers.iter().any(near) {
            self.take_time = 0;
        }
        if timeout.is_some_and(|t| elapsed >= t) {
            return Some(EndReason::Timeout);
        }
        None
    }
}

/// `KeepawayRef::resetField`: keepers at consecutive corner indices from a random start
/// (indices ≥ 3 near the centre), all takers in the (−L/2, +W/2) corner, the ball at rest at
/// (−L/2 + 4, −W/2 + 4); velocities zeroed, body angles kept.
pub fn reset_positions(
    field: f64,
    ball: &mut Ball,
    keepers: &mut [Player],
    takers: &mut [Player],
    rng: &mut Pcg64Mcg,
) {
    let h = 0.5 * field;
    let nk = keepers.len();
    let k0 = rng.random_range(0..nk);
    for (j, k) in keepers.iter_mut().enumerate() {
        let pos = match (k0 + j) % nk {
            0 => v2(
                -h + rng.random_range(0.0..3.0),
                -h + rng.random_range(0.0..3.0),
            ),
            1 => v2(
                h - rng.random_range(0.0..3.0),
                -h + rng.random_range(0.0..3.0),
            ),
            2 => v2(
                h - rng.random_range(0.0..3.0),
                h - rng.random_range(0.0..3.0),
            ),
            _ => v2(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
        };
        *k = Player {
            pos,
            body: k.body,
            ..Player::default()
        };
    }
    for t in takers.iter_mut() {
        let pos = v2(
            -h + rng.random_range(0.0..3.0),
            h - rng.random_range(0.0..3.0),
        );
        *t = Player {
            pos,
            body: t.body,
            ..Player::default()
        };
    }
    *ball = Ball {
        pos: v2(-h + 4.0, -h + 4.0),
        ..Ball::default()
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn keeper_possession_resets_the_count_and_nobody_keeps_it() {
        let p = Params::v15();
        let mut r = Referee { take_time: 3 };
        let ball = Ball {
            pos: v2(0.0, 0.0),
            ..Ball::default()
        };
        assert_eq!(
            r.check(
                &p,
                40.0,
                &ball,
                &[Player::at(10.0, 0.0)],
                &[Player::at(10.0, 5.0)],
                1,
                None
            ),
            None
        );
        assert_eq!(r.take_time, 3, "nobody near: unchanged");
        assert_eq!(
            r.check(
                &p,
                40.0,
                &ball,
                &[Player::at(0.5, 0.0)],
                &[Player::at(10.0, 5.0)],
                2,
                None
            ),
            None
        );
        assert_eq!(r.take_time, 0);
        r.take_time = 2;
        assert_eq!(
            r.check(
                &p,
                40.0,
                &ball,
                &[Player::at(0.5, 0.0)],
                &[Player::at(-0.5, 0.0)],
                3,
                None
            ),
            None
        );
        assert_eq!(r.take_time, 3, "a taker counts even with a keeper as close");
    }

    #[test]
    fn out_is_not_strictly_inside_and_timeout_is_optional() {
        let p = Params::v15();
        let mut r = Referee::default();
        let edge = Ball {
            pos: v2(20.0, 0.0),
            ..Ball::default()
        };
        assert_eq!(
            r.check(&p, 40.0, &edge, &[], &[], 1, None),
            Some(EndReason::Out)
        );
        let inside = Ball {
            pos: v2(19.9, -19.9),
            ..Ball::default()
        };
        assert_eq!(r.check(&p, 40.0, &inside, &[], &[], 99, None), None);
        assert_eq!(
            r.check(&p, 40.0, &inside, &[], &[], 100, Some(100)),
            Some(EndReason::Timeout)
        );
    }

    #[test]
    fn reset_places_everyone_as_the_server_does() {
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        let mut ball = Ball::default();
        let mut keepers = [Player {
            body: 1.0,
            ..Player::default()
        }; 5];
        let mut takers = [Player::default(); 4];
        reset_positions(40.0, &mut ball, &mut keepers, &mut takers, &mut rng);
        assert_eq!(ball.pos, v2(-16.0, -16.0));
        let corners = keepers
            .iter()
            .filter(|k| k.pos.x.abs() >= 17.0 && k.pos.y.abs() >= 17.0)
            .count();
        let centre = keepers
            .iter()
            .filter(|k| k.pos.x.abs() <= 1.0 && k.pos.y.abs() <= 1.0)
            .count();
        assert_eq!((corners, centre), (3, 2));
        assert!(
            keepers.iter().all(|k| k.body == 1.0),
            "body angles are kept"
        );
        assert!(takers.iter().all(|t| t.pos.x <= -17.0 && t.pos.y >= 17.0));
    }
}
