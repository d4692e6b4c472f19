//! The keepaway framework's low-level skills (`BasicPlayer.cc`, UvA Trilearn base), each
//! turning a goal into one body command for this cycle: turnBodyToPoint, dashToPoint,
//! moveToPos, intercept, holdBall, kickTo (with freezeBall, kickBallCloseToBody and
//! accelerateBallToVelocity) and mark.

use crate::sim::commands::{Command, kick_rate_for};
use crate::sim::geom::{V2, ang_in_interval, dir, norm_angle, polar, rotate};
use crate::sim::params::Params;
use crate::sim::physics::{Ball, Player};
use crate::sim::prediction::{
    HORIZON, Predictions, UNREACHABLE, WHEN_TO_TURN_DEG, drift, final_position,
};
use std::f64::consts::PI;

/// `getAngleForTurn`: the moment that turns `ang` (degrees) at speed `speed`, clipped.
pub fn angle_for_turn(p: &Params, ang_deg: f64, speed: f64) -> f64 {
    (ang_deg * (1.0 + p.inertia_moment * speed)).clamp(p.min_moment, p.max_moment)
}

/// `getFirstGeomSeries`: first term of a geometric series of `n` terms, ratio `r`, sum `s`.
pub fn first_of_series(s: f64, r: f64, n: u32) -> f64 {
    s * (1.0 - r) / (1.0 - r.powi(n as i32))
}

/// `getKickSpeedToTravel`: the initial speed for a ball to cover `dist` and arrive with
/// `end_speed`, and the number of cycles `n` of the series it is computed from
/// (`v0 = v_end / decay^n`).
pub fn kick_speed_to_travel(p: &Params, dist: f64, end_speed: f64) -> (u32, f64) {
    if end_speed < 1e-4 {
        return (0, dist * (1.0 - p.ball_decay));
    }
    let r = 1.0 / p.ball_decay;
    let temp = dist * (r - 1.0) / end_speed + 1.0;
    let n = if temp <= 0.0 {
        0.0
    } else {
        (temp.ln() / r.ln()).round_ties_even().max(0.0)
    };
    let n = n as u32;
    (n, end_speed * r.powi(n as i32))
}

/// `getPowerForDash`: the dash power that reaches the projection of `rel` on the body axis in
/// `cycles` cycles (capped at the speed limit and the power range).
pub fn power_for_dash(p: &Params, rel: V2, body: f64, vel: V2, cycles: u32) -> f64 {
    let along = rotate(rel, -body).x;
    let mut acc = first_of_series(along, p.player_decay, cycles.max(1));
    if acc > p.player_speed_max {
        acc = p.player_speed_max;
    }
    acc -= rotate(vel, -body).x;
    (acc / (p.dash_power_rate * p.effort)).clamp(p.min_power, p.max_power)
}

/// `turnBodyToPoint`: face `target` as seen from where the drift puts me in `cycles`.
pub fn turn_body_to_point(p: &Params, me: &Player, target: V2, cycles: u32) -> Command {
    let from = drift(p, me.pos, me.vel, cycles);
    let ang = norm_angle(dir(target - from) - me.body);
    Command::Turn {
        moment: angle_for_turn(p, ang.to_degrees(), me.vel.norm()),
    }
}

/// `dashToPoint`.
pub fn dash_to_point(p: &Params, me: &Player, target: V2, cycles: u32) -> Command {
    Command::Dash {
        power: power_for_dash(p, target - me.pos, me.body, me.vel, cycles),
    }
}

/// `directTowards`: turn (if two turns suffice) or brake first.
fn direct_towards(p: &Params, me: &Player, target: V2, when_to_turn: f64) -> Command {
    let to = dir(target - final_position(p, me));
    let (mut vel, mut body) = (me.vel, me.body);
    let mut ang = norm_angle(to - body);
    let mut turns = 0;
    while ang.abs() > when_to_turn && turns < 5 {
        turns += 1;
        let speed = vel.norm();
        body = norm_angle(
            body + crate::sim::commands::turn_effect(
                p,
                angle_for_turn(p, ang.to_degrees(), speed),
                speed,
            ),
        );
        vel *= p.player_decay;
        ang = norm_angle(to - body);
    }
    if turns <= 2 {
        turn_body_to_point(p, me, target, 2)
    } else {
        dash_to_point(p, me, me.pos, 1)
    }
}

/// `moveToPos(target, angWhenToTurn, distBack)`: dash when roughly headed for the target
/// (or backwards when it is close behind), otherwise turn towards it.
pub fn move_to_pos(
    p: &Params,
    me: &Player,
    target: V2,
    when_to_turn_deg: f64,
    dist_back: f64,
) -> Command {
    let when = when_to_turn_deg.to_radians();
    let ang_to = norm_angle(dir(target - final_position(p, me)) - me.body);
    let ang_back = norm_angle(ang_to + PI);
    let dist = (me.pos - target).norm();
    if ang_to.abs() < when || (ang_back.abs() < when && dist < dist_back) {
        dash_to_point(p, me, target, 1)
    } else {
        direct_towards(p, me, target, when)
    }
}

/// `predictCommandToMoveToPos`: turn only when the target lies clearly off the body line
/// (or behind beyond `dist_back`), else dash with the power that arrives in `cycles`.
pub fn move_command(p: &Params, me: &Player, target: V2, cycles: u32, dist_back: f64) -> Command {
    let from = drift(p, me.pos, me.vel, cycles.min(4));
    let rel = target - from;
    let lateral = rotate(rel, -me.body).y.abs();
    let ang_to = norm_angle(dir(rel) - me.body);
    let dist = (me.pos - target).norm();
    let ratio = if dist > 20.0 {
        3.0
    } else if dist > 10.0 {
        2.0
    } else {
        0.9
    };
    let off_line = lateral > ratio * p.kickable_area();
    let behind = rel.norm() > dist_back && ang_to.abs() > 0.5 * PI;
    if (off_line || behind) && ang_to.abs() > WHEN_TO_TURN_DEG.to_radians() {
        Command::Turn {
            moment: angle_for_turn(p, ang_to.to_degrees(), me.vel.norm()),
        }
    } else {
        Command::Dash {
            power: power_for_dash(p, target - me.pos, me.body, me.vel, cycles),
        }
    }
}

/// `intercept`: move towards the interception point. As in the framework's
/// `getInterceptionPointBall`, the search for my own point does not look further than two
/// cycles past the fastest opponent's interception (`opponent_cycles`); if I cannot get there
/// first I go to where the ball will be when that opponent reaches it (with nobody reaching
/// it, the final predicted position).
pub fn intercept(
    p: &Params,
    me: &Player,
    pred: &Predictions,
    my_cycles: u32,
    opponent_cycles: u32,
) -> Command {
    let limit = opponent_cycles.saturating_add(2);
    let cycles = if my_cycles != UNREACHABLE && my_cycles <= limit {
        my_cycles
    } else if opponent_cycles != UNREACHABLE {
        opponent_cycles
    } else {
        HORIZON as u32
    };
    let target = pred.ball_at(cycles);
    if (drift(p, me.pos, me.vel, cycles.min(4)) - target).norm() < 0.5 {
        return turn_body_to_point(p, me, pred.ball_at(1), 1);
    }
    move_command(p, me, target, cycles.max(1), 2.5)
}

/// `accelerateBallToVelocity`.
pub fn accelerate_ball_to_velocity(p: &Params, me: &Player, ball: &Ball, vel_des: V2) -> Command {
    let rate = kick_rate_for(p, me, ball);
    let acc = vel_des - ball.vel;
    if acc.norm() < p.ball_accel_max {
        let power = acc.norm() / rate;
        if power <= p.max_power {
            return Command::Kick {
                power,
                dir: norm_angle(dir(acc) - me.body).to_degrees(),
            };
        }
    }
    let speed = rate * p.max_power;
    let across = rotate(ball.vel, -dir(vel_des)).y;
    let ang = dir(vel_des) - (across / speed).clamp(-1.0, 1.0).asin();
    Command::Kick {
        power: p.max_power,
        dir: norm_angle(ang - me.body).to_degrees(),
    }
}

/// `freezeBall`: stop the ball dead, or pull it back inside the kickable area.
pub fn freeze_ball(p: &Params, me: &Player, ball: &Ball) -> Command {
    let me_next = me.pos + me.vel;
    let rate = kick_rate_for(p, me, ball);
    let power = (ball.vel.norm() / rate).min(p.max_power);
    let ang = norm_angle(dir(ball.vel) + PI - me.body);
    let mut vel = ball.vel + polar(rate * power, me.body + ang);
    if vel.norm() > p.ball_speed_max {
        vel *= p.ball_speed_max / vel.norm();
    }
    if (ball.pos + vel - me_next).norm() < 0.8 * p.kickable_area() {
        return Command::Kick {
            power,
            dir: ang.to_degrees(),
        };
    }
    let rel = ball.pos - me_next;
    let to = me_next + polar((0.7 * p.kickable_area()).min(rel.norm() - 0.1), dir(rel));
    accelerate_ball_to_velocity(p, me, ball, to - ball.pos)
}

/// `kickBallCloseToBody(ang, ratio)`: put the ball at `ang` (radians, relative to the body)
/// at distance `player_size + ball_size + ratio·kickable_margin` from where I will be.
pub fn kick_ball_close_to_body(
    p: &Params,
    me: &Player,
    ball: &Ball,
    ang: f64,
    ratio: f64,
) -> Command {
    let me_next = me.pos + me.vel;
    let dist = p.player_size + p.ball_size + p.kickable_margin * ratio;
    let want = me_next + polar(dist, me.body + ang);
    let shoot = want - ball.pos - ball.vel;
    let mut power = shoot.norm() / kick_rate_for(p, me, ball);
    if power > p.max_power {
        if ball.vel.norm() > 0.1 {
            return freeze_ball(p, me, ball);
        }
        power = p.max_power;
    }
    Command::Kick {
        power,
        dir: norm_angle(dir(shoot) - me.body).to_degrees(),
    }
}

/// `holdBall(ratio)`: keep the ball close, on the side away from the nearest opponent when
/// one is within 5 m of the ball; when it already lies there and stays kickable, turn
/// towards `face` instead (the framework turns to the opponent goal, a fixed far point).
pub fn hold_ball(
    p: &Params,
    me: &Player,
    ball: &Ball,
    opponents: &[Player],
    ratio: f64,
    face: V2,
) -> Command {
    let mut nearest: Option<(&Player, f64)> = None;
    for o in opponents {
        let d = (o.pos - ball.pos).norm();
        if nearest.is_none_or(|(_, best)| d < best) {
            nearest = Some((o, d));
        }
    }
    let mut ang = 0.0;
    if let Some((opp, d)) = nearest
        && d < 5.0
    {
        let a = dir(me.pos - opp.pos);
        let side = -norm_angle(opp.body - a).signum();
        ang = norm_angle(a + side * 45f64.to_radians() - me.body);
    }
    let spot = me.pos
        + polar(
            p.player_size + p.ball_size + p.kickable_margin * ratio,
            me.body + ang,
        );
    if (ball.pos - spot).norm() < 0.3 {
        let turn = turn_body_to_point(p, me, face, 1);
        if (me.pos + me.vel - (ball.pos + ball.vel)).norm() < 0.85 * p.kickable_area() {
            return turn;
        }
    }
    kick_ball_close_to_body(p, me, ball, ang, ratio)
}

/// `kickTo(target, endSpeed)`: kick so the ball arrives at `target` with `end_speed`, or
/// prepare the ball (freeze / reposition) when one kick cannot do it.
pub fn kick_to(
    p: &Params,
    me: &Player,
    ball: &Ball,
    opponents: &[Player],
    target: V2,
    end_speed: f64,
) -> Command {
    /// `player_when_to_kick`: fraction of the best kick rate worth kicking with.
    const WHEN_TO_KICK: f64 = 0.85;
    let traj = target - ball.pos;
    let mut vel_des = polar(kick_speed_to_travel(p, traj.norm(), end_speed).1, dir(traj));
    let me_next = me.pos + me.vel;
    let contact = p.ball_size + p.player_size;
    if (me_next - (ball.pos + vel_des)).norm() < contact {
        // The kick would run the ball into me: shorten or lengthen the first step.
        let unit = vel_des / vel_des.norm().max(1e-12);
        let along = (me.pos - ball.pos).dot(&unit).max(0.0);
        let d = if vel_des.norm() < along {
            along - contact
        } else {
            along + contact
        };
        vel_des = unit * d;
    }
    let opp_dist = opponents
        .iter()
        .map(|o| (o.pos - ball.pos).norm())
        .fold(f64::INFINITY, f64::min);
    let rate = kick_rate_for(p, me, ball);
    if vel_des.norm() > p.ball_speed_max {
        let speed = rate * p.max_power;
        let across = rotate(ball.vel, -dir(vel_des)).y;
        let ang = dir(vel_des) - (across / speed).clamp(-1.0, 1.0).asin();
        let pred = (ball.vel + polar(speed, ang)).norm();
        if pred > WHEN_TO_KICK * p.ball_accel_max {
            accelerate_ball_to_velocity(p, me, ball, vel_des)
        } else if rate > WHEN_TO_KICK * p.kick_power_rate {
            freeze_ball(p, me, ball)
        } else {
            kick_ball_close_to_body(p, me, ball, 0.0, 0.16)
        }
    } else {
        let power = (vel_des - ball.vel).norm() / rate;
        if power <= 1.05 * p.max_power || (opp_dist < 2.0 && power <= 1.30 * p.max_power) {
            accelerate_ball_to_velocity(p, me, ball, vel_des)
        } else {
            kick_ball_close_to_body(p, me, ball, 0.0, 0.16)
        }
    }
}

/// Distance from the marked player to the marking point (keepaway `mark(o, 4.0, MARK_BALL)`).
pub const MARK_DISTANCE: f64 = 4.0;

/// `mark(o, 4.0, MARK_BALL)`: go to the point 4 m from `marked` towards the ball; within
/// 2 m of it, turn to face 80° off the direction of the marked player instead.
pub fn mark(p: &Params, me: &Player, marked: V2, ball: V2) -> Command {
    let spot = marked + polar(MARK_DISTANCE, dir(ball - marked));
    if (me.pos - spot).norm() < 2.0 {
        let to_opp = dir(marked - me.pos);
        let to_ball = dir(ball - me.pos);
        let off = 80f64.to_radians();
        let face = if ang_in_interval(to_ball, to_opp, norm_angle(to_opp + PI)) {
            to_opp + off
        } else {
            to_opp - off
        };
        return turn_body_to_point(p, me, me.pos + polar(1.0, norm_angle(face)), 1);
    }
    move_to_pos(p, me, spot, 25.0, 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::commands::apply;
    use crate::sim::geom::v2;
    use crate::sim::physics::move_ball;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    /// Spec §7.12: kickTo 20 m with end speed 1.2 → n = 12, v0 ≈ 2.52 m/cycle; a real kick
    /// from rest gives the ball that speed towards the target, and it has covered the 20 m
    /// by cycle 12.
    #[test]
    fn kick_to_twenty_metres_needs_twelve_cycles_at_2_52() {
        let p = Params::v15().noiseless();
        let (n, v0) = kick_speed_to_travel(&p, 20.0, 1.2);
        assert_eq!(n, 12);
        assert!(
            (v0 - 1.2 / 0.94f64.powi(12)).abs() < 1e-12 && (v0 - 2.52).abs() < 0.005,
            "{v0}"
        );

        let me = Player::default();
        let mut ball = Ball {
            pos: v2(0.5, 0.0),
            ..Ball::default()
        };
        let target = ball.pos + v2(0.0, 20.0);
        let cmd = kick_to(&p, &me, &ball, &[], target, 1.2);
        let mut me = me;
        let mut rng = Pcg64Mcg::seed_from_u64(0);
        apply(cmd, &mut me, &mut ball, &p, &mut rng);
        move_ball(&mut ball, &p, &mut rng);
        let v = ball.vel / p.ball_decay;
        assert!((v.norm() - v0).abs() < 1e-9 && v.x.abs() < 1e-9, "{v:?}");
        for _ in 1..12 {
            move_ball(&mut ball, &p, &mut rng);
        }
        assert!(
            ball.pos.y - 0.0 >= 20.0,
            "after 12 cycles at {:?}",
            ball.pos
        );
    }

    #[test]
    fn dash_power_stops_on_a_near_point() {
        let p = Params::v15().noiseless();
        let me = Player::default();
        let power = power_for_dash(&p, v2(0.3, 0.0), 0.0, V2::zeros(), 1);
        assert!((power - 50.0).abs() < 1e-9);
        assert_eq!(
            power_for_dash(&p, v2(30.0, 0.0), 0.0, V2::zeros(), 1),
            100.0
        );
        assert!(
            matches!(dash_to_point(&p, &me, v2(-5.0, 0.0), 1), Command::Dash { power } if power == -100.0)
        );
    }

    #[test]
    fn hold_ball_keeps_the_ball_kickable() {
        let p = Params::v15().noiseless();
        let mut rng = Pcg64Mcg::seed_from_u64(0);
        let mut me = Player::default();
        let mut ball = Ball {
            pos: v2(0.6, 0.6),
            vel: v2(0.3, 0.1),
            ..Ball::default()
        };
        let opp = [Player {
            pos: v2(3.0, 0.0),
            body: PI,
            ..Player::default()
        }];
        for _ in 0..20 {
            let cmd = hold_ball(&p, &me, &ball, &opp, 0.7, v2(52.5, 0.0));
            apply(cmd, &mut me, &mut ball, &p, &mut rng);
            move_ball(&mut ball, &p, &mut rng);
            crate::sim::physics::move_player(&mut me, &p, &mut rng);
            assert!(
                (ball.pos - me.pos).norm() < p.kickable_area(),
                "{:?} {:?}",
                ball.pos,
                me.pos
            );
        }
    }
}
