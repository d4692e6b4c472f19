//! Body commands and their effect at command time (spec §1.3–§1.5, §1.7, §7.3): each adds an
//! acceleration (dash, kick, tackle) or changes the body angle at once (turn), computed from
//! the start-of-cycle state.

use crate::sim::geom::{V2, dir, norm_angle, polar, rotate};
use crate::sim::params::{Params, TackleModel};
use crate::sim::physics::{Ball, Player};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One body command of one player for one cycle. Powers in [−100, 100], angles in degrees
/// relative to the body (the rcssserver command arguments).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum Command {
    #[default]
    None,
    Dash {
        power: f64,
    },
    Turn {
        moment: f64,
    },
    Kick {
        power: f64,
        dir: f64,
    },
    Tackle {
        arg: f64,
    },
}

/// Kick power rate for a ball at centre distance `dist` and bearing `bearing` (radians,
/// relative to the body): `kick_power_rate·(1 − 0.25·|bearing|/π − 0.25·gap/margin)`.
pub fn kick_rate(p: &Params, dist: f64, bearing: f64) -> f64 {
    let gap = (dist - p.player_size - p.ball_size).max(0.0);
    p.kick_power_rate * (1.0 - 0.25 * bearing.abs() / PI - 0.25 * gap / p.kickable_margin)
}

/// The kick rate the player has on the ball now.
pub fn kick_rate_for(p: &Params, me: &Player, ball: &Ball) -> f64 {
    let rel = ball.pos - me.pos;
    kick_rate(p, rel.norm(), norm_angle(dir(rel) - me.body))
}

/// Effective turn of a `moment` (degrees) at stored speed `speed`, without noise (radians).
pub fn turn_effect(p: &Params, moment: f64, speed: f64) -> f64 {
    moment.clamp(p.min_moment, p.max_moment).to_radians() / (1.0 + p.inertia_moment * speed)
}

/// Tackle failure probability for the ball relative to the player (spec §1.7).
pub fn tackle_fail_probability(p: &Params, me: &Player, ball_pos: V2) -> f64 {
    let rel = rotate(ball_pos - me.pos, -me.body);
    let reach = if rel.x > 0.0 {
        p.tackle_dist
    } else {
        p.tackle_back_dist
    };
    if reach <= 0.0 {
        return 1.0;
    }
    (rel.x.abs() / reach).powf(p.tackle_exponent)
        + (rel.y.abs() / p.tackle_width).powf(p.tackle_exponent)
}

fn random_polar(rng: &mut Pcg64Mcg, max: f64) -> V2 {
    if max > 0.0 {
        polar(rng.random_range(0.0..max), rng.random_range(-PI..PI))
    } else {
        V2::zeros()
    }
}

/// Applies `cmd` of player `me` at command time. Frozen players must be filtered by the
/// caller. Random draws come from the physics stream and only when a noise term is non-zero.
///
/// Returns whether rcssserver's command counter of its kind goes up (the counters of its
/// game log and of our traces): every dash, turn and tackle, but a kick only when the ball
/// is kickable, as `Player::kick` (src/player.cpp) raises `M_kick_count` only after its
/// `ballKickable()` check. A kick at a ball out of reach is a command the player sent but
/// not one the server executed.
pub fn apply(
    cmd: Command,
    me: &mut Player,
    ball: &mut Ball,
    p: &Params,
    rng: &mut Pcg64Mcg,
) -> bool {
    match cmd {
        Command::None => return false,
        Command::Dash { power } => {
            let power = power.clamp(p.min_power, p.max_power);
            if power.is_finite() {
                let ang = if power < 0.0 { me.body + PI } else { me.body };
                me.accel += polar(p.effort * power.abs() * p.dash_power_rate, ang);
            }
        }
        Command::Turn { moment } => {
            if moment.is_finite() {
                let noise = if p.player_rand > 0.0 {
                    1.0 + rng.random_range(-p.player_rand..p.player_rand)
                } else {
                    1.0
                };
                me.body = norm_angle(me.body + noise * turn_effect(p, moment, me.vel.norm()));
            }
        }
        Command::Kick { power, dir: kdir } => {
            let rel = ball.pos - me.pos;
            let dist = rel.norm();
            if dist > p.kickable_area() || !power.is_finite() || !kdir.is_finite() {
                return false;
            }
            let power = power.clamp(p.min_power, p.max_power);
            let kdir = kdir.clamp(-180.0, 180.0).to_radians();
            let bearing = norm_angle(dir(rel) - me.body);
            let eff = power * kick_rate(p, dist, bearing);
            let mut accel = polar(eff, me.body + kdir);
            if p.kick_rand > 0.0 {
                let gap = (dist - p.player_size - p.ball_size).max(0.0);
                let pos_rate = 0.5 + 0.25 * (bearing.abs() / PI + gap / p.kickable_margin);
                let speed_rate = 0.5 + 0.5 * ball.vel.norm() / (p.ball_speed_max * p.ball_decay);
                let max_rand = p.kick_rand * (power.abs() / p.max_power) * (pos_rate + speed_rate);
                accel += random_polar(rng, max_rand);
            }
            ball.accel += accel;
        }
        Command::Tackle { arg } => {
            me.freeze = p.tackle_cycles;
            if !arg.is_finite() {
                return true;
            }
            let fail = tackle_fail_probability(p, me, ball.pos);
            if fail >= 1.0 {
                return true;
            }
            if fail > 0.0 && rng.random::<f64>() < fail {
                return true;
            }
            let bearing = norm_angle(dir(ball.pos - me.pos) - me.body);
            let accel = match p.tackle_model {
                TackleModel::Angle => {
                    let ang = arg.clamp(-180.0, 180.0).to_radians();
                    let power = p.max_back_tackle_power
                        + (p.max_tackle_power - p.max_back_tackle_power) * (1.0 - ang.abs() / PI);
                    let eff = power * p.tackle_power_rate * (1.0 - 0.5 * bearing.abs() / PI);
                    polar(eff, me.body + ang)
                }
                TackleModel::PowerAlongBody => {
                    let power = arg.clamp(-p.max_back_tackle_power, p.max_tackle_power);
                    polar(power * p.tackle_power_rate, me.body)
                }
            };
            let noise = if p.kick_rand > 0.0 && p.tackle_rand_factor > 0.0 {
                let pos_rate = 0.5 + 0.5 * (1.0 - fail);
                let speed_rate = 0.5 + 0.5 * ball.vel.norm() / (p.ball_speed_max * p.ball_decay);
                random_polar(
                    rng,
                    p.kick_rand * p.tackle_rand_factor * (pos_rate + speed_rate),
                )
            } else {
                V2::zeros()
            };
            ball.accel += accel + noise;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::v2;
    use rand::SeedableRng;

    fn quiet() -> (Params, Pcg64Mcg) {
        (Params::v15().noiseless(), Pcg64Mcg::seed_from_u64(0))
    }

    /// Spec §7.12: a 180° turn at stored speed 0.4 turns 60°.
    #[test]
    fn turn_at_running_speed_is_limited_to_60_degrees() {
        let (p, mut rng) = quiet();
        let mut me = Player {
            vel: v2(0.4, 0.0),
            ..Player::default()
        };
        let mut ball = Ball::default();
        apply(
            Command::Turn { moment: 180.0 },
            &mut me,
            &mut ball,
            &p,
            &mut rng,
        );
        assert!(
            (me.body.to_degrees() - 60.0).abs() < 1e-9,
            "{}",
            me.body.to_degrees()
        );
    }

    /// Spec §7.12: ball touching the front of the body → 100 %; at the kickable edge behind
    /// → 50 %.
    #[test]
    fn kick_efficiency_is_full_in_front_and_half_behind_at_the_edge() {
        let (p, mut rng) = quiet();
        let touch = p.player_size + p.ball_size;
        let mut me = Player::default();
        let mut ball = Ball {
            pos: v2(touch, 0.0),
            ..Ball::default()
        };
        apply(
            Command::Kick {
                power: 100.0,
                dir: 0.0,
            },
            &mut me,
            &mut ball,
            &p,
            &mut rng,
        );
        assert!((ball.accel.norm() - 2.7).abs() < 1e-12);

        let mut ball = Ball {
            pos: v2(-p.kickable_area(), 0.0),
            ..Ball::default()
        };
        let counted = apply(
            Command::Kick {
                power: 100.0,
                dir: 0.0,
            },
            &mut me,
            &mut ball,
            &p,
            &mut rng,
        );
        assert!(
            counted,
            "a kick at the edge of the kickable area is executed"
        );
        assert!(
            (ball.accel.norm() - 1.35).abs() < 1e-12,
            "{}",
            ball.accel.norm()
        );

        let mut ball = Ball {
            pos: v2(p.kickable_area() + 0.01, 0.0),
            ..Ball::default()
        };
        let counted = apply(
            Command::Kick {
                power: 100.0,
                dir: 0.0,
            },
            &mut me,
            &mut ball,
            &p,
            &mut rng,
        );
        assert!(!counted, "rcssserver counts no kick of a ball out of reach");
        assert_eq!(
            ball.accel,
            V2::zeros(),
            "a ball out of reach cannot be kicked"
        );
    }

    #[test]
    fn kicks_of_two_players_add_up() {
        let (p, mut rng) = quiet();
        let mut a = Player::default();
        let mut b = Player {
            pos: v2(0.77, 0.0),
            body: PI,
            ..Player::default()
        };
        let mut ball = Ball {
            pos: v2(0.385, 0.0),
            ..Ball::default()
        };
        apply(
            Command::Kick {
                power: 50.0,
                dir: 90.0,
            },
            &mut a,
            &mut ball,
            &p,
            &mut rng,
        );
        apply(
            Command::Kick {
                power: 50.0,
                dir: -90.0,
            },
            &mut b,
            &mut ball,
            &p,
            &mut rng,
        );
        assert!(ball.accel.x.abs() < 1e-12);
        assert!((ball.accel.y - 2.7).abs() < 1e-9, "{:?}", ball.accel);
    }

    #[test]
    fn tackle_freezes_and_pushes_a_ball_straight_ahead() {
        let (p, mut rng) = quiet();
        let mut me = Player::default();
        let mut ball = Ball {
            pos: v2(0.5, 0.0),
            ..Ball::default()
        };
        apply(
            Command::Tackle { arg: 0.0 },
            &mut me,
            &mut ball,
            &p,
            &mut rng,
        );
        assert_eq!(me.freeze, p.tackle_cycles);
        assert!(ball.accel.x > 2.6 && ball.accel.y.abs() < 1e-12);
        let mut behind = Ball {
            pos: v2(-0.5, 0.0),
            ..Ball::default()
        };
        apply(
            Command::Tackle { arg: 0.0 },
            &mut me,
            &mut behind,
            &p,
            &mut rng,
        );
        assert_eq!(behind.accel, V2::zeros(), "v12+ backward tackles fail");
    }

    #[test]
    fn dash_backwards_accelerates_behind_the_body() {
        let (p, mut rng) = quiet();
        let mut me = Player::default();
        let mut ball = Ball::default();
        apply(
            Command::Dash { power: -100.0 },
            &mut me,
            &mut ball,
            &p,
            &mut rng,
        );
        assert!((me.accel.x + 0.6).abs() < 1e-12);
    }
}
