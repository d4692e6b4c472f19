//! Predictions computed once per cycle from the start-of-cycle state and shared by every
//! player's decision (spec §7.8): the noise-free ball trajectory, each player's interception
//! cycles, the fastest keeper and distance orders. (The get-open grid is scored by the keepers
//! that get open, `keepers::get_open`, not in every player's predictions.)

use crate::sim::commands::turn_effect;
use crate::sim::geom::{V2, dir, norm_angle, polar};
use crate::sim::params::Params;
use crate::sim::physics::{Ball, Player};
use aarl_protocol::{MAX_KEEPERS, MAX_TAKERS};
use serde::{Deserialize, Serialize};

/// Cycles the interception predictor looks ahead (`player_when_to_intercept`).
pub const HORIZON: usize = 30;
/// Interception cycles of a player who cannot reach the ball within [`HORIZON`].
pub const UNREACHABLE: u32 = u32::MAX;
/// Angle above which a moving player turns first (`player_when_to_turn`, 7°).
pub const WHEN_TO_TURN_DEG: f64 = 7.0;
/// Half width per metre of a pass cone (keepaway `getNrInSetInCone(…, 0.3, …)`).
pub const CONE_WIDTH: f64 = 0.3;
/// Everything a decision may ask about the shared future; rebuilt every cycle, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Predictions {
    /// Ball position and velocity after `i` cycles without noise, `i = 0..=HORIZON`.
    pub ball_pos: [V2; HORIZON + 1],
    pub ball_vel: [V2; HORIZON + 1],
    /// Interception cycles of each keeper; exact for the fastest keeper, while a keeper that
    /// cannot beat the keepers nearer the ball is only known to be slower ([`UNREACHABLE`]).
    pub keeper_cycles: [u32; MAX_KEEPERS],
    pub taker_cycles: [u32; MAX_TAKERS],
    /// Keeper with the fewest interception cycles (ties: highest id, as the framework).
    pub fastest_keeper: usize,
    /// Fewest interception cycles of any taker.
    pub fastest_taker_cycles: u32,
    /// Keeper ids by distance to the ball (ties: lowest id).
    pub keepers_by_ball: [usize; MAX_KEEPERS],
    /// Taker ids by distance to the ball (ties: lowest id).
    pub takers_by_ball: [usize; MAX_TAKERS],
}

impl Default for Predictions {
    fn default() -> Self {
        Predictions {
            ball_pos: [V2::zeros(); HORIZON + 1],
            ball_vel: [V2::zeros(); HORIZON + 1],
            keeper_cycles: [UNREACHABLE; MAX_KEEPERS],
            taker_cycles: [UNREACHABLE; MAX_TAKERS],
            fastest_keeper: 0,
            fastest_taker_cycles: UNREACHABLE,
            keepers_by_ball: [0; MAX_KEEPERS],
            takers_by_ball: [0; MAX_TAKERS],
        }
    }
}

/// Position after `cycles` cycles without any acceleration.
#[inline]
pub fn drift(p: &Params, pos: V2, vel: V2, cycles: u32) -> V2 {
    let d = p.player_decay;
    let sum = if cycles == 0 {
        0.0
    } else {
        (1.0 - d.powi(cycles as i32)) / (1.0 - d)
    };
    pos + vel * sum
}

/// Where a player stops if it issues no more commands.
#[inline]
pub fn final_position(p: &Params, me: &Player) -> V2 {
    me.pos + me.vel / (1.0 - p.player_decay)
}

/// Sorts `ids` (length `n`) by `key`, ties kept in id order (stable insertion sort).
pub fn sort_by_key(ids: &mut [usize], key: impl Fn(usize) -> f64) {
    for (i, id) in ids.iter_mut().enumerate() {
        *id = i;
    }
    for i in 1..ids.len() {
        let mut j = i;
        while j > 0 && key(ids[j]) < key(ids[j - 1]) {
            ids.swap(j, j - 1);
            j -= 1;
        }
    }
}

/// Full-power dash kinematics from rest along a fixed direction, tabulated once per
/// [`Params`]: after `k` dashes a player whose stored velocity was `w` has moved
/// `w·geo[k] + push[k]·u` (valid while the speed limit does not bind).
#[derive(Debug, Clone, Copy)]
pub struct DashTable {
    /// `Σ_{j<k} decay^j`.
    geo: [f64; HORIZON + 1],
    /// Distance covered by `k` dashes from rest.
    push: [f64; HORIZON + 1],
}

impl DashTable {
    /// Tabulates the dashes for `p`: a search over several players builds this once.
    pub fn new(p: &Params) -> DashTable {
        let a = p.max_power * p.dash_power_rate * p.effort;
        let d = p.player_decay;
        let mut t = DashTable {
            geo: [0.0; HORIZON + 1],
            push: [0.0; HORIZON + 1],
        };
        let (mut v, mut x, mut g, mut dk) = (0.0, 0.0, 0.0, 1.0);
        for k in 1..=HORIZON {
            v += a;
            x += v;
            v *= d;
            g += dk;
            dk *= d;
            t.geo[k] = g;
            t.push[k] = x;
        }
        t
    }
}

/// Earliest cycle `i ≤ HORIZON` at which `me` can have the predicted ball within kickable
/// range, modelling up to five turns (one cycle each, at the turn capacity of the current
/// speed) followed by full-power dashes, as keepaway's `getInterceptionPointBall` does.
pub fn interception_cycles(p: &Params, me: &Player, ball_pos: &[V2; HORIZON + 1]) -> u32 {
    interception_cycles_with(p, &DashTable::new(p), me, ball_pos, HORIZON)
}

/// [`interception_cycles`] looking no further than `max_cycles` (≤ [`HORIZON`]): a search
/// that only needs to know whether a player beats a known number of cycles can stop there.
/// `table` is [`DashTable::new`] of `p`, built once by a caller that asks about several players.
pub fn interception_cycles_within(
    p: &Params,
    table: &DashTable,
    me: &Player,
    ball_pos: &[V2; HORIZON + 1],
    max_cycles: usize,
) -> u32 {
    interception_cycles_with(p, table, me, ball_pos, max_cycles.min(HORIZON))
}

/// [`interception_cycles`] looking no further than `max_cycles`.
fn interception_cycles_with(
    p: &Params,
    table: &DashTable,
    me: &Player,
    ball_pos: &[V2; HORIZON + 1],
    max_cycles: usize,
) -> u32 {
    let ka = p.kickable_area();
    if (ball_pos[0] - me.pos).norm() < ka {
        return 0;
    }
    let when_to_turn = WHEN_TO_TURN_DEG.to_radians();
    let roll = final_position(p, me);
    let dash = p.max_power * p.dash_power_rate * p.effort;
    let speed0 = me.vel.norm();
    let facing = polar(1.0, me.body);
    let cos_turn = when_to_turn.cos();
    let straight_ok = speed0 + dash <= p.player_speed_max;
    for (i, &b) in ball_pos.iter().enumerate().take(max_cycles + 1).skip(1) {
        let rel = b - roll;
        let headed = rel.dot(&facing) > cos_turn * rel.norm();
        // The farthest a player can get in i cycles is dashing straight from its velocity,
        // after a turn cycle if it is not headed for the point.
        let reach = speed0 * table.geo[i] + table.push[if headed { i } else { i - 1 }] + ka;
        if (b - me.pos).norm_squared() > reach * reach {
            continue;
        }
        let (mut pos, mut vel, mut body) = (me.pos, me.vel, me.body);
        let mut turns = 0;
        if straight_ok && headed {
            // Already headed for the point: no turn, and the dashes in closed form.
            pos += vel * table.geo[i] + facing * table.push[i];
            if (pos - b).norm_squared() < ka * ka || (pos - roll).norm() > rel.norm() - ka {
                return i as u32;
            }
            continue;
        }
        let to = dir(rel);
        let mut ang = norm_angle(to - body);
        while ang.abs() > when_to_turn && turns < 5.min(i) {
            turns += 1;
            let speed = vel.norm();
            let moment = ang.to_degrees() * (1.0 + p.inertia_moment * speed);
            body = norm_angle(body + turn_effect(p, moment, speed));
            pos += vel;
            vel *= p.player_decay;
            ang = norm_angle(to - body);
        }
        let dashes = i - turns;
        let u = polar(1.0, body);
        if vel.norm() + dash <= p.player_speed_max {
            pos += vel * table.geo[dashes] + u * table.push[dashes];
        } else {
            let push = u * dash;
            for _ in 0..dashes {
                vel += push;
                let s = vel.norm();
                if s > p.player_speed_max {
                    vel *= p.player_speed_max / s;
                }
                pos += vel;
                vel *= p.player_decay;
            }
        }
        if (pos - b).norm() < ka || (pos - roll).norm() > (b - roll).norm() - ka {
            return i as u32;
        }
    }
    UNREACHABLE
}

impl Predictions {
    /// Interception cycles of the fastest keeper.
    #[inline]
    pub fn fastest_keeper_cycles(&self) -> u32 {
        self.keeper_cycles[self.fastest_keeper]
    }

    /// Ball position after `cycles` (the final predicted position beyond the horizon).
    #[inline]
    pub fn ball_at(&self, cycles: u32) -> V2 {
        self.ball_pos[(cycles as usize).min(HORIZON)]
    }

    /// Rebuilds all predictions for this cycle.
    pub fn update(&mut self, p: &Params, ball: &Ball, keepers: &[Player], takers: &[Player]) {
        self.update_with(p, ball, keepers, takers, true);
    }

    /// [`Predictions::update`], leaving out the takers' interception cycles when nobody reads
    /// them (only [`crate::sim::config::InterceptModel::Bounded`] does).
    pub fn update_with(
        &mut self,
        p: &Params,
        ball: &Ball,
        keepers: &[Player],
        takers: &[Player],
        taker_cycles: bool,
    ) {
        self.update_known(p, ball, keepers, takers, taker_cycles, &[true; MAX_KEEPERS]);
    }

    /// [`Predictions::update_with`] with the fastest keeper chosen among the keepers whose
    /// `known` flag is set (`createInterceptFeatures` iterates only confident players; `[world]
    /// player_queries = "confident"`). The deciding keeper is always among them.
    pub fn update_known(
        &mut self,
        p: &Params,
        ball: &Ball,
        keepers: &[Player],
        takers: &[Player],
        taker_cycles: bool,
        known: &[bool; MAX_KEEPERS],
    ) {
        self.ball_pos[0] = ball.pos;
        self.ball_vel[0] = ball.vel;
        for i in 1..=HORIZON {
            self.ball_pos[i] = self.ball_pos[i - 1] + self.ball_vel[i - 1];
            self.ball_vel[i] = self.ball_vel[i - 1] * p.ball_decay;
        }
        let table = DashTable::new(p);
        let b = ball.pos;
        sort_by_key(&mut self.keepers_by_ball[..keepers.len()], |k| {
            (keepers[k].pos - b).norm_squared()
        });
        sort_by_key(&mut self.takers_by_ball[..takers.len()], |t| {
            (takers[t].pos - b).norm_squared()
        });
        // Only the fastest keeper's cycles are used: look at keepers nearest first and never
        // further than the best so far. Ties go to the highest id: the framework's
        // `getFastestInSetTo` visits players from the highest number down and keeps the first
        // strictly faster one (`iterateObjectStart` runs backwards by default).
        let first_known = known[..keepers.len()].iter().position(|&k| k).unwrap_or(0);
        let (mut fastest, mut best) = (first_known, UNREACHABLE);
        for &k in &self.keepers_by_ball[..keepers.len()] {
            if !known[k] {
                self.keeper_cycles[k] = UNREACHABLE;
                continue;
            }
            let cap = if best == UNREACHABLE {
                HORIZON
            } else {
                best as usize
            };
            let c = interception_cycles_with(p, &table, &keepers[k], &self.ball_pos, cap);
            self.keeper_cycles[k] = c;
            if c < best || (c == best && c != UNREACHABLE && k > fastest) {
                (fastest, best) = (k, c);
            }
        }
        self.fastest_keeper = fastest;
        self.fastest_taker_cycles = UNREACHABLE;
        for (t, pl) in takers.iter().enumerate().filter(|_| taker_cycles) {
            self.taker_cycles[t] = interception_cycles_with(p, &table, pl, &self.ball_pos, HORIZON);
            self.fastest_taker_cycles = self.fastest_taker_cycles.min(self.taker_cycles[t]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::v2;

    /// The fastest keeper is chosen among the known ones (`createInterceptFeatures` skips
    /// unconfident players).
    #[test]
    fn an_unknown_keeper_is_never_the_fastest() {
        let p = Params::v15().noiseless();
        let ball = Ball {
            pos: v2(1.0, 0.0),
            ..Ball::default()
        };
        let keepers = [
            Player::at(10.0, 0.0),
            Player::at(1.5, 0.0),
            Player::at(5.0, 0.0),
        ];
        let mut pred = Predictions::default();
        pred.update(&p, &ball, &keepers, &[]);
        assert_eq!(pred.fastest_keeper, 1);
        let mut known = [true; MAX_KEEPERS];
        known[1] = false;
        pred.update_known(&p, &ball, &keepers, &[], true, &known);
        assert_eq!(pred.fastest_keeper, 2);
        assert_eq!(pred.keeper_cycles[1], UNREACHABLE);
    }

    #[test]
    fn a_stationary_ball_ahead_is_reached_by_dashing() {
        let p = Params::v15().noiseless();
        let me = Player::default();
        let mut ball_pos = [v2(5.0, 0.0); HORIZON + 1];
        ball_pos[0] = v2(5.0, 0.0);
        // Dash displacements 0.6, 0.84, 0.936, 0.974, ... → 4.31 m after 5 cycles.
        assert_eq!(interception_cycles(&p, &me, &ball_pos), 5);
        let behind = Player {
            body: std::f64::consts::PI,
            ..Player::default()
        };
        assert_eq!(
            interception_cycles(&p, &behind, &ball_pos),
            6,
            "one turn first"
        );
        let far = [v2(100.0, 0.0); HORIZON + 1];
        assert_eq!(interception_cycles(&p, &me, &far), UNREACHABLE);
    }

    /// The tabulated dash kinematics agree with stepping the dashes one by one.
    #[test]
    fn closed_form_dashes_match_the_step_by_step_model() {
        let p = Params::v15().noiseless();
        let t = DashTable::new(&p);
        let (w0, body) = (v2(0.2, -0.1), 0.7);
        let u = polar(1.0, body);
        let (mut pos, mut vel) = (V2::zeros(), w0);
        for k in 1..=HORIZON {
            vel += u * 0.6;
            pos += vel;
            vel *= p.player_decay;
            let closed = w0 * t.geo[k] + u * t.push[k];
            assert!((closed - pos).norm() < 1e-12, "k = {k}");
        }
    }

    #[test]
    fn sorting_keeps_ties_in_id_order() {
        let key = [3.0, 1.0, 3.0, 0.5];
        let mut ids = [0; 4];
        sort_by_key(&mut ids, |i| key[i]);
        assert_eq!(ids, [3, 1, 0, 2]);
    }
}
