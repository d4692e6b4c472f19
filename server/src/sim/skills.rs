//! The keepaway framework's low-level skills (`BasicPlayer.cc`, UvA Trilearn base), each
//! turning a goal into one body command for this cycle: turnBodyToPoint, dashToPoint,
//! moveToPos, intercept, holdBall, kickTo (with freezeBall, kickBallCloseToBody and
//! accelerateBallToVelocity) and mark.

use crate::sim::commands::{Command, kick_rate_for};
use crate::sim::config::InterceptModel;
use crate::sim::geom::{V2, ang_in_interval, dir, norm_angle, polar, rotate};
use crate::sim::params::Params;
use crate::sim::physics::{Ball, Player};
use crate::sim::prediction::{
    HORIZON, Predictions, UNREACHABLE, WHEN_TO_TURN_DEG, drift, final_position,
};
use serde::{Deserialize, Serialize};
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

/// `searchBall`: turn 60° towards the side where the ball was last believed to be (the
/// framework keeps that side for 3 cycles; here it is re-read each cycle).
pub fn search_ball(p: &Params, me: &Player, believed_ball: V2) -> Command {
    let rel = norm_angle(dir(believed_ball - me.pos) - me.body);
    let sign = if rel >= 0.0 { 1.0 } else { -1.0 };
    turn_body_to_point(p, me, me.pos + polar(1.0, me.body + sign * PI / 3.0), 1)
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

/// `WorldModel::predictStateAfterCommand` for a dash or a turn, without noise: how the
/// framework's players imagine a command will move them.
pub fn predict_after(p: &Params, cmd: Command, me: &mut Player) {
    predict_after_facing(p, cmd, me, unit(me.body));
}

/// [`predict_after`] with the body's unit vector `u` already known.
fn predict_after_facing(p: &Params, cmd: Command, me: &mut Player, u: V2) {
    match cmd {
        Command::Dash { power } => {
            // polar(|acc|, body or body + 180°) is acc times the body's unit vector.
            let acc = power * p.dash_power_rate * p.effort;
            me.vel += V2::new(acc * u.x, acc * u.y);
            let speed = me.vel.norm();
            if speed > p.player_speed_max {
                me.vel *= p.player_speed_max / speed;
            }
        }
        Command::Turn { moment } => {
            let speed = me.vel.norm();
            me.body = norm_angle(me.body + crate::sim::commands::turn_effect(p, moment, speed));
        }
        _ => {}
    }
    me.pos += me.vel;
    me.vel *= p.player_decay;
}

/// How far off the body line, in kickable distances, a target `dist` away may lie before
/// `predictCommandTurnTowards` turns (its `> 30 → 4.0` case is overwritten by the next `if`).
fn turn_ratio(dist: f64) -> f64 {
    if dist > 20.0 {
        3.0
    } else if dist > 10.0 {
        2.0
    } else {
        0.9
    }
}

/// `WorldModel::predictCommandToMoveToPos` (tjpalmer/keepaway `player/WorldModelPredict.cc`):
/// the turn `predictCommandTurnTowards` asks for, else a dash with the power that arrives in
/// `cycles`.
///
/// `predictCommandTurnTowards` turns while the target lies off the body line through where
/// the drift puts me in `min(cycles, 4)` (by more than 0.9, 2 or 3 kickable distances as the
/// target is within 10 m, 20 m or farther) or more than `dist_back` behind me. Its 7° test
/// never stops it: `angTo + (bMoveBack) ? 180 : 0` parses as `(angTo + bMoveBack) ? 180 : 0`,
/// so the angle it tests is 180°. When two or more turns are needed for a target less than
/// `dist_back` away with fewer than 4 cycles left, it turns its back to the target instead if
/// that puts the target within 0.9 kickable distances of the body line.
pub fn move_command(p: &Params, me: &Player, target: V2, cycles: u32, dist_back: f64) -> Command {
    move_command_facing(p, me, unit(me.body), target, cycles, dist_back).0
}

/// The unit vector of a body direction.
fn unit(body: f64) -> V2 {
    let (s, c) = body.sin_cos();
    V2::new(c, s)
}

/// [`move_command`] for a caller that knows `u0`, the unit vector of `me`'s body, and wants
/// the unit vector of the body after the command (the interception search simulates the
/// controller cycle by cycle, and a dash leaves the body as it was: no sine or cosine then).
fn move_command_facing(
    p: &Params,
    me: &Player,
    u0: V2,
    target: V2,
    cycles: u32,
    dist_back: f64,
) -> (Command, V2) {
    let ka = p.kickable_area();
    // drift(p, pos, vel, min(cycles, 4)) without powi: this runs in the interception search.
    let (mut geo, mut dk) = (0.0, 1.0);
    for _ in 0..cycles.min(4) {
        geo += dk;
        dk *= p.player_decay;
    }
    let from = me.pos + me.vel * geo;
    let rel = target - from;
    // Off the body line, and behind (|angle| > 90°), from the body's unit vector.
    let off_line = |u: V2| (u.x * rel.y - u.y * rel.x).abs();
    let ratio = turn_ratio((me.pos - target).norm());
    let far = rel.norm() > dist_back;
    let (mut sim, mut turns, mut first) = (*me, 0, None);
    let mut u = u0;
    // The direction of `rel`, computed only if a turn is needed.
    let mut rel_dir = None;
    while (off_line(u) > ratio * ka || (far && rel.dot(&u) < 0.0)) && turns < 5 {
        let to = *rel_dir.get_or_insert_with(|| dir(rel));
        let turn = Command::Turn {
            moment: angle_for_turn(p, norm_angle(to - sim.body).to_degrees(), sim.vel.norm()),
        };
        // A turn does not use the body's unit vector.
        predict_after_facing(p, turn, &mut sim, u);
        u = unit(sim.body);
        // After the first turn `u` is the body's unit vector after the command returned.
        first.get_or_insert((turn, u));
        turns += 1;
    }
    if turns > 1 && cycles < 4 && !far {
        let to = *rel_dir.get_or_insert_with(|| dir(rel));
        let back = Command::Turn {
            moment: angle_for_turn(
                p,
                norm_angle(norm_angle(to - me.body) + PI).to_degrees(),
                me.vel.norm(),
            ),
        };
        let mut turned = *me;
        predict_after_facing(p, back, &mut turned, u0);
        let u_back = unit(turned.body);
        if off_line(u_back) < 0.9 * ka {
            return (back, u_back);
        }
    }
    first.unwrap_or_else(|| {
        // getPowerForDash with the body axis u0.
        let along = (target - me.pos).dot(&u0);
        let acc = first_of_series(along, p.player_decay, cycles.max(1)).min(p.player_speed_max)
            - me.vel.dot(&u0);
        let dash = Command::Dash {
            power: (acc / (p.dash_power_rate * p.effort)).clamp(p.min_power, p.max_power),
        };
        (dash, u0)
    })
}

/// The interception skill a player runs, as the world's [`InterceptModel`] says.
#[allow(
    clippy::too_many_arguments,
    reason = "the inputs of both models: the player, the shared prediction, its memory"
)]
pub fn intercept_with(
    model: InterceptModel,
    p: &Params,
    me: &Player,
    pred: &Predictions,
    (my_cycles, opponent_cycles): (u32, u32),
    (face, opponents): (f64, &[Player]),
    cycle: u64,
    memory: &mut InterceptMemory,
) -> Command {
    match model {
        InterceptModel::Bounded => intercept_bounded(p, me, pred, my_cycles, opponent_cycles),
        InterceptModel::Framework => intercept(p, me, pred, (face, opponents), cycle, memory),
    }
}

/// What `predictCommandToInterceptBall` remembers between cycles (a function-level `static`
/// upstream, so one per player process): when it was last asked, and the point it chose.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct InterceptMemory {
    pub last: Option<(u64, V2)>,
}

/// The ball's noise-free position after `cycles` (beyond the shared prediction's horizon by
/// the geometric series, as `predictPosAfterNrCycles` does).
fn ball_after(p: &Params, pred: &Predictions, cycles: u32) -> V2 {
    if cycles as usize <= HORIZON {
        return pred.ball_pos[cycles as usize];
    }
    let d = p.ball_decay;
    pred.ball_pos[0] + pred.ball_vel[0] * ((1.0 - d.powi(cycles as i32)) / (1.0 - d))
}

/// `BasicPlayer::intercept` over `WorldModel::predictCommandToInterceptBall` (tjpalmer/keepaway
/// `player/BasicPlayer.cc`, `player/WorldModelPredict.cc`). For each of the next 30 cycles it
/// simulates my own move controller ([`move_command`] with the cycles left, arriving just in
/// time) towards where the free ball will be, and takes the first cycle at which that puts
/// the ball within kickable distance; no opponent bounds the search. It keeps last cycle's
/// point while that stays reachable within two cycles of the first (hysteresis), goes to the
/// ball's rest point (after 100 cycles) when nothing is reachable, and when the drift already
/// takes me within 0.5 m of the point turns to face `face` (the framework's global 0°, in the
/// player's own half-field frame: 0 for keepers, π for takers).
///
/// A point less than 3 cycles away goes to [`intercept_close`] first.
pub fn intercept(
    p: &Params,
    me: &Player,
    pred: &Predictions,
    (face, opponents): (f64, &[Player]),
    cycle: u64,
    memory: &mut InterceptMemory,
) -> Command {
    const NONE: u32 = 100;
    let ka = p.kickable_area();
    // Not asked in the last two cycles: the old point is forgotten.
    let old = memory
        .last
        .filter(|&(c, _)| cycle.saturating_sub(c) <= 2)
        .map(|(_, point)| point);
    let (mut first, mut min_cycles, mut old_cycles) = (NONE, NONE, None::<u32>);
    let (mut dist_of_intercept, mut min_old) = (10.0f64, 100.0f64);
    // The farthest I can be after i cycles: full-power dashes straight on from my velocity.
    // Points beyond it cannot pass the controller test, so it is not simulated for them
    // (this only saves time; the chosen point is the same).
    let (dash, speed0) = (p.max_power * p.dash_power_rate * p.effort, me.vel.norm());
    let u_me = unit(me.body);
    let (mut run_v, mut run_x, mut geo, mut decay_i) = (0.0f64, 0.0f64, 0.0f64, 1.0f64);
    for i in 0..=HORIZON as u32 {
        if i > 0 {
            run_v = (run_v + dash).min(p.player_speed_max);
            run_x += run_v;
            run_v *= p.player_decay;
            geo += decay_i;
            decay_i *= p.player_decay;
        }
        let ball = pred.ball_pos[i as usize];
        if (ball - me.pos).norm() > speed0 * geo + run_x + ka {
            continue;
        }
        // Once the first point is found, a later cycle can only change the choice through
        // the two tests below; skip simulating one that can pass neither.
        let to_old = old.map_or(f64::INFINITY, |o| (ball - o).norm());
        if min_cycles != NONE
            && i > min_cycles + 3
            && old_cycles.is_none_or(|o| i > o + 3)
            && to_old >= min_old.min(1.0)
        {
            continue;
        }
        let ball_speed = if i == 0 {
            pred.ball_vel[0].norm()
        } else {
            (ball - pred.ball_pos[i as usize - 1]).norm()
        };
        let pos_pred = drift(p, me.pos, me.vel, i.min(4));
        if (pos_pred - ball).norm() / p.player_speed_max > f64::from(i) + ka {
            continue;
        }
        let (mut sim, mut u) = (*me, u_me);
        for j in 0..i {
            let (cmd, next) = move_command_facing(p, &sim, u, ball, i - j, 2.5);
            predict_after_facing(p, cmd, &mut sim, u);
            u = next;
        }
        let d = (sim.pos - ball).norm();
        if d >= ka {
            continue;
        }
        if min_cycles == NONE {
            (first, min_cycles) = (i, i);
        }
        if to_old < min_old.min(1.0) && d < 0.7 * ka && ball_speed > 0.6 {
            old_cycles = Some(i);
            dist_of_intercept = d;
            min_old = to_old;
        } else if d < dist_of_intercept
            && dist_of_intercept > 0.5 * ka
            && (i <= min_cycles + 3 || old_cycles.is_some_and(|o| i <= o + 3))
        {
            min_cycles = i;
            dist_of_intercept = d;
            if old_cycles == Some(i - 1) {
                old_cycles = Some(i);
            }
        }
    }
    let chosen = match old_cycles {
        Some(o) if min_cycles <= o + 2 => o,
        _ => first,
    };
    let target = ball_after(p, pred, chosen);
    memory.last = Some((cycle, target));
    if chosen < 3
        && let Some(cmd) = intercept_close(p, me, pred, face, opponents)
    {
        return cmd;
    }
    if (drift(p, me.pos, me.vel, chosen.min(4)) - target).norm() < 0.5 {
        return turn_body_to_point(p, me, me.pos + polar(1.0, face), 1);
    }
    move_command(p, me, target, chosen, 2.5)
}

/// Where I stand a cycle on after `cmd` (`predictAgentStateAfterCommand`, no noise).
pub fn after(p: &Params, me: &Player, cmd: Command) -> Player {
    let mut next = *me;
    predict_after(p, cmd, &mut next);
    next
}

/// `BasicPlayer::collideWithBall`: a turn (to `face`, the framework's 0° in my own frame) or a
/// one-cycle dash that runs me into the ball next cycle, so both lose their speed; `None` when
/// neither does.
fn collide_with_ball(p: &Params, me: &Player, pred: &Predictions, face: f64) -> Option<Command> {
    let touch = p.ball_size + p.player_size;
    let ball_next = pred.ball_pos[1];
    if (pred.ball_pos[0] - me.pos).norm() > pred.ball_vel[0].norm() + p.player_speed_max {
        return None;
    }
    let turn = turn_body_to_point(p, me, me.pos + polar(1.0, face), 1);
    if (after(p, me, turn).pos - ball_next).norm() < touch {
        return Some(turn);
    }
    let dash = dash_to_point(p, me, ball_next, 1);
    ((after(p, me, dash).pos - ball_next).norm() < touch).then_some(dash)
}

/// `BasicPlayer::interceptClose` (tjpalmer/keepaway `player/BasicPlayer.cc`), for a ball I can
/// reach within 3 cycles: a single dash onto the circle of `player_size + ball_size +
/// kickable_margin/6` around the ball's next position along my body line (the point farther
/// towards `face`, the framework's 0° in my own half-field frame), else a dash at the ball, when
/// it leaves the ball within 0.95 of the kickable distance; with no opponent within 3 m, a turn
/// towards `face` (now, or over two cycles) that keeps the ball within 0.8 of it, then
/// colliding with the ball on purpose, stopping before turning, any such turn, the dash.
/// `None` when nothing works (`predictCommandToInterceptBall` then moves as usual).
///
/// An upstream quirk kept: the dash is predicted with its power truncated to an integer
/// (`(int)dPower`). Its branch for a ball farther than `3·1.05 + 1.94·3 + 1.085` m can never pass
/// its own distance tests, so that case returns `None` at once.
fn intercept_close(
    p: &Params,
    me: &Player,
    pred: &Predictions,
    face: f64,
    opponents: &[Player],
) -> Option<Command> {
    const ANG_THRESHOLD: f64 = 25.0;
    let ka = p.kickable_area();
    let reach = 3.0 * p.player_speed_max + (1.0 + p.ball_decay) * p.ball_speed_max + ka;
    let (ball1, ball2) = (pred.ball_pos[1], pred.ball_pos[2]);
    if (pred.ball_pos[0] - me.pos).norm() > reach {
        return None;
    }
    let collide = collide_with_ball(p, me, pred, face);
    let pos1 = drift(p, me.pos, me.vel, 1);
    let ang_turn = norm_angle(face - me.body).to_degrees();
    let opp_close = opponents.iter().any(|o| (o.pos - me.pos).norm() < 3.0);
    let dash_lands = |cmd: Command| (after(p, me, cmd).pos - ball1).norm() < 0.95 * ka;
    // The body line through where I drift to, against the circle around the ball.
    let u = polar(1.0, me.body);
    let r = p.player_size + p.ball_size + p.kickable_margin / 6.0;
    let w = pos1 - ball1;
    let b = u.dot(&w);
    let disc = b * b - (w.norm_squared() - r * r);
    let mut dash1 = None;
    if disc >= 0.0 {
        let (mut s1, s2) = (pos1 + u * (-b - disc.sqrt()), pos1 + u * (-b + disc.sqrt()));
        let forward = polar(1.0, face);
        if s2.dot(&forward) > s1.dot(&forward) {
            s1 = s2;
        }
        for s in [s1, s2] {
            let power = power_for_dash(p, s - me.pos, me.body, me.vel, 1);
            let truncated = Command::Dash {
                power: power.trunc(),
            };
            if dash_lands(truncated) {
                dash1 = Some(Command::Dash { power });
                break;
            }
        }
    }
    if dash1.is_none() {
        let at_ball = dash_to_point(p, me, ball1, 1);
        if dash_lands(at_ball) {
            dash1 = Some(at_ball);
        }
    }
    if opp_close && dash1.is_some() {
        return dash1;
    }
    let turn = turn_body_to_point(p, me, pos1 + polar(1.0, face), 1);
    let turned = after(p, me, turn);
    let mut any_turn = None;
    if (turned.pos - ball1).norm() < 0.8 * ka {
        any_turn = Some(turn);
        if norm_angle(face - turned.body).to_degrees().abs() < ANG_THRESHOLD {
            return Some(turn);
        }
    }
    // A second turn from where the first leaves me (`predictStateAfterTurn`).
    let ang = norm_angle(face - turned.body).to_degrees();
    let twice = after(
        p,
        &turned,
        Command::Turn {
            moment: angle_for_turn(p, ang, turned.vel.norm()),
        },
    );
    if (twice.pos - ball2).norm() < 0.8 * ka {
        any_turn = Some(turn);
        if norm_angle(face - twice.body).to_degrees().abs() < ANG_THRESHOLD {
            return Some(turn);
        }
    }
    if ang_turn.abs() > ANG_THRESHOLD {
        if collide.is_some() {
            return collide;
        }
        let stop = dash_to_point(p, me, me.pos, 1);
        if (after(p, me, stop).pos - ball2).norm() < 0.8 * ka {
            return Some(stop);
        }
    }
    any_turn.or(dash1)
}

/// The move controller of [`InterceptModel::Bounded`]: [`move_command`] with a 7° gate on
/// turning and without the back-turn case.
fn move_command_gated(p: &Params, me: &Player, target: V2, cycles: u32, dist_back: f64) -> Command {
    let from = drift(p, me.pos, me.vel, cycles.min(4));
    let rel = target - from;
    let lateral = rotate(rel, -me.body).y.abs();
    let ang_to = norm_angle(dir(rel) - me.body);
    let ratio = turn_ratio((me.pos - target).norm());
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

/// [`InterceptModel::Bounded`]: move towards the interception point found as in the
/// framework's `getInterceptionPointBall` (which keepaway itself never calls): the search for
/// my own point does not look further than two cycles past the fastest opponent's interception
/// (`opponent_cycles`); if I cannot get there first I go to where the ball will be when that
/// opponent reaches it (with nobody reaching it, the final predicted position).
pub fn intercept_bounded(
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
    move_command_gated(p, me, target, cycles.max(1), 2.5)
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
///
/// "Already lies there" is tested as upstream writes it (tjpalmer/keepaway
/// `player/BasicPlayer.cc`, `holdBall`): within 0.3 m of `posAgent + VecPosition(dDistThr, ang,
/// POLAR)`, i.e. `ratio` metres (not the kick target's 0.3 + 0.085 + 0.7·ratio) in the
/// direction `ang`, which is relative to the body but used there as a global direction. So a
/// holder mostly keeps tapping the ball in front of its body instead of turning.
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
    let spot = me.pos + polar(ratio, ang);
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
///
/// As `BasicPlayer::getMarkingPosition` does (tjpalmer/keepaway `player/BasicPlayer.cc`), the
/// marked position is first moved 1 m towards the taker's own goal (`pos -= VecPosition(1.0,
/// 0.0)` in the takers' mirrored frame: +1 m in global x; its condition, x more than 4 m in
/// front of the goal line of a full pitch, always holds in the region).
pub fn mark(p: &Params, me: &Player, marked: V2, ball: V2) -> Command {
    let shifted = marked + V2::new(1.0, 0.0);
    let spot = shifted + polar(MARK_DISTANCE, dir(ball - shifted));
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

    fn prediction_for(p: &Params, ball: Ball) -> Predictions {
        let mut pred = Predictions::default();
        pred.update(p, &ball, &[Player::default()], &[]);
        pred
    }

    /// The framework's intercept goes for its own first reachable point (no opponent in the
    /// inputs at all), remembers it, and faces 0° when the drift already takes it there.
    #[test]
    fn framework_intercept_runs_to_its_first_reachable_point() {
        let p = Params::v15().noiseless();
        let me = Player::default();
        // A ball rolling across 8 m ahead: reachable within the horizon, dash towards it.
        let pred = prediction_for(
            &p,
            Ball {
                pos: v2(8.0, -3.0),
                vel: v2(0.0, 0.5),
                ..Ball::default()
            },
        );
        let mut memory = InterceptMemory::default();
        let cmd = intercept(&p, &me, &pred, (0.0, &[]), 40, &mut memory);
        let (at, point) = memory.last.unwrap();
        assert_eq!(at, 40);
        assert!(
            point.x == 8.0 && point.y > -3.0,
            "a point on the ball's path: {point}"
        );
        // Reached by simulating the controller: it is within kickable distance by then.
        let mut sim = me;
        let cycles = (0..=HORIZON).find(|&i| pred.ball_pos[i] == point).unwrap() as u32;
        for j in 0..cycles {
            let c = move_command(&p, &sim, point, cycles - j, 2.5);
            predict_after(&p, c, &mut sim);
        }
        assert!((sim.pos - point).norm() < p.kickable_area());
        assert!(
            matches!(cmd, Command::Dash { power } if power > 0.0)
                || matches!(cmd, Command::Turn { .. })
        );

        // A ball at rest 0.3 m away: already there, so it turns to face the framework's 0°.
        let still = prediction_for(
            &p,
            Ball {
                pos: v2(0.3, 0.0),
                ..Ball::default()
            },
        );
        let facing_left = Player {
            body: 1.0,
            ..Player::default()
        };
        let cmd = intercept(&p, &facing_left, &still, (0.0, &[]), 41, &mut memory);
        assert!(
            matches!(cmd, Command::Turn { moment } if moment < 0.0),
            "{cmd:?}"
        );
    }

    /// `interceptClose`: a ball rolling at me from 1.6 m ends in my kickable area, not in my body;
    /// a ball out of its reach is left to the usual controller.
    #[test]
    fn intercept_close_meets_a_near_ball_without_running_into_it() {
        let p = Params::v15().noiseless();
        let mut rng = Pcg64Mcg::seed_from_u64(0);
        let mut me = Player::default();
        let mut ball = Ball {
            pos: v2(1.6, 0.4),
            vel: v2(-0.5, 0.0),
            ..Ball::default()
        };
        let mut met = false;
        for _ in 0..3 {
            let mut pred = Predictions::default();
            pred.update(&p, &ball, &[me], &[]);
            let Some(cmd) = intercept_close(&p, &me, &pred, 0.0, &[]) else {
                panic!("a ball {:?} away is close", ball.pos - me.pos);
            };
            apply(cmd, &mut me, &mut ball, &p, &mut rng);
            move_ball(&mut ball, &p, &mut rng);
            crate::sim::physics::move_player(&mut me, &p, &mut rng);
            let d = (ball.pos - me.pos).norm();
            assert!(d > p.player_size + p.ball_size, "ran into the ball: {d}");
            met |= d < p.kickable_area();
        }
        assert!(met, "never within reach: {:?} {:?}", me.pos, ball.pos);
        let far = Ball {
            pos: v2(15.0, 0.0),
            ..Ball::default()
        };
        let mut pred = Predictions::default();
        pred.update(&p, &far, &[me], &[]);
        assert_eq!(intercept_close(&p, &me, &pred, 0.0, &[]), None);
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
