//! Bodies and their motion: accelerate, clip, noise, move, decay (spec §1.2, §7.2), and the
//! overlap resolution of rcssserver's `Stadium::collisions` (spec §7.4).

use crate::sim::geom::{V2, polar};
use crate::sim::params::{NoiseShape, Params};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Ball {
    pub pos: V2,
    pub vel: V2,
    pub accel: V2,
}

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Player {
    pub pos: V2,
    pub vel: V2,
    pub accel: V2,
    /// Body direction in radians, in (−π, π].
    pub body: f64,
    /// Cycles during which commands are ignored after a tackle.
    pub freeze: u32,
}

impl Player {
    /// A player standing at `(x, y)`, at rest, facing global 0.
    pub fn at(x: f64, y: f64) -> Player {
        Player {
            pos: V2::new(x, y),
            ..Player::default()
        }
    }
}

/// Largest number of bodies in a game: the ball, 9 keepers and 8 takers.
pub const MAX_BODIES: usize = 1 + aarl_protocol::MAX_KEEPERS + aarl_protocol::MAX_TAKERS;

/// Separation added to the touching distance so resolved bodies no longer overlap.
pub const COLLISION_EPS: f64 = 1e-6;

/// rcssserver `MPObject::_inc` for one body: returns nothing, updates `pos`, `vel`, `accel`.
#[allow(
    clippy::too_many_arguments,
    reason = "mirrors rcssserver's MPObject::_inc, one argument per term; called in the inner loop"
)]
pub fn integrate(
    pos: &mut V2,
    vel: &mut V2,
    accel: &mut V2,
    accel_max: f64,
    speed_max: f64,
    rand: f64,
    decay: f64,
    shape: NoiseShape,
    rng: &mut Pcg64Mcg,
) {
    if accel.x != 0.0 || accel.y != 0.0 {
        let a = accel.norm();
        if a > accel_max {
            *accel *= accel_max / a;
        }
        *vel += *accel;
        let s = vel.norm();
        if s > speed_max {
            *vel *= speed_max / s;
        }
    }
    if rand > 0.0 {
        let r = rand * vel.norm();
        if r > 0.0 {
            *vel += match shape {
                NoiseShape::Polar => polar(rng.random_range(0.0..r), rng.random_range(-PI..PI)),
                NoiseShape::Square => V2::new(rng.random_range(-r..r), rng.random_range(-r..r)),
            };
        }
    }
    *pos += *vel;
    *vel *= decay;
    *accel = V2::zeros();
}

/// Moves the ball one cycle.
pub fn move_ball(ball: &mut Ball, p: &Params, rng: &mut Pcg64Mcg) {
    integrate(
        &mut ball.pos,
        &mut ball.vel,
        &mut ball.accel,
        p.ball_accel_max,
        p.ball_speed_max,
        p.ball_rand,
        p.ball_decay,
        p.noise_shape,
        rng,
    );
}

/// Moves a player one cycle.
pub fn move_player(pl: &mut Player, p: &Params, rng: &mut Pcg64Mcg) {
    integrate(
        &mut pl.pos,
        &mut pl.vel,
        &mut pl.accel,
        p.player_accel_max,
        p.player_speed_max,
        p.player_rand,
        p.player_decay,
        p.noise_shape,
        rng,
    );
}

/// Scratch space of the collision pass, kept in the world so a step allocates nothing.
#[derive(Debug, Clone, Copy)]
pub struct CollisionScratch {
    target: [V2; MAX_BODIES],
    count: [u32; MAX_BODIES],
    collided: [bool; MAX_BODIES],
}

impl Default for CollisionScratch {
    fn default() -> Self {
        CollisionScratch {
            target: [V2::zeros(); MAX_BODIES],
            count: [0; MAX_BODIES],
            collided: [false; MAX_BODIES],
        }
    }
}

/// Resolves overlaps among `pos` (index 0 is the ball, radius `radius[i]`) with up to 10
/// passes; in each pass every overlapping pair is moved apart symmetrically about its
/// midpoint to touching distance (+[`COLLISION_EPS`]), corrections to one body averaged.
/// Afterwards every body that collided gets `vel *= −0.1`. Returns whether any collided.
pub fn resolve_collisions(
    pos: &mut [V2],
    vel: &mut [V2],
    radius: &[f64],
    scratch: &mut CollisionScratch,
    tie_rng: &mut Pcg64Mcg,
) -> bool {
    let n = pos.len();
    scratch.collided[..n].fill(false);
    let mut any = false;
    for _ in 0..10 {
        let mut hit = false;
        scratch.target[..n].fill(V2::zeros());
        scratch.count[..n].fill(0);
        for i in 0..n {
            for j in i + 1..n {
                let touch = radius[i] + radius[j];
                let d = pos[i] - pos[j];
                let d2 = d.norm_squared();
                if d2 >= touch * touch {
                    continue;
                }
                hit = true;
                let dist = d2.sqrt();
                let unit = if dist > 1e-12 {
                    d / dist
                } else {
                    polar(1.0, tie_rng.random_range(-PI..PI))
                };
                let mid = (pos[i] + pos[j]) * 0.5;
                let half = 0.5 * touch + COLLISION_EPS;
                scratch.target[i] += mid + unit * half;
                scratch.target[j] += mid - unit * half;
                scratch.count[i] += 1;
                scratch.count[j] += 1;
            }
        }
        if !hit {
            break;
        }
        any = true;
        let moved = pos
            .iter_mut()
            .zip(&scratch.target)
            .zip(&scratch.count)
            .zip(&mut scratch.collided);
        for (((p, &target), &count), collided) in moved {
            if count > 0 {
                *p = target / f64::from(count);
                *collided = true;
            }
        }
    }
    for (v, &collided) in vel.iter_mut().zip(&scratch.collided) {
        if collided {
            *v *= -0.1;
        }
    }
    any
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::v2;
    use rand::SeedableRng;

    fn quiet() -> (Params, Pcg64Mcg) {
        (Params::v15().noiseless(), Pcg64Mcg::seed_from_u64(0))
    }

    /// Spec §7.12: a ball kicked at 2.7 from rest rolls Σ 2.7·0.94^k → 45 m, and its speed
    /// after n cycles is 2.7·0.94^n.
    #[test]
    fn ball_kicked_at_full_speed_rolls_45_metres() {
        let (p, mut rng) = quiet();
        let mut ball = Ball {
            accel: v2(2.7, 0.0),
            ..Ball::default()
        };
        move_ball(&mut ball, &p, &mut rng);
        assert!((ball.pos.x - 2.7).abs() < 1e-12);
        for n in 2..=10 {
            move_ball(&mut ball, &p, &mut rng);
            assert!((ball.vel.norm() - 2.7 * 0.94f64.powi(n)).abs() < 1e-12);
        }
        for _ in 0..1000 {
            move_ball(&mut ball, &p, &mut rng);
        }
        assert!((ball.pos.x - 45.0).abs() < 1e-9, "rolled {}", ball.pos.x);
    }

    /// Spec §7.12: dashing at 100 from rest moves 0.6, 0.84, 0.936 m per cycle → 1.0.
    #[test]
    fn full_dash_from_rest_moves_06_084_0936() {
        let (p, mut rng) = quiet();
        let mut pl = Player::default();
        let mut last = 0.0;
        for expected in [0.6, 0.84, 0.936] {
            pl.accel = v2(100.0 * p.dash_power_rate * p.effort, 0.0);
            move_player(&mut pl, &p, &mut rng);
            assert!((pl.pos.x - last - expected).abs() < 1e-12);
            last = pl.pos.x;
        }
        for _ in 0..50 {
            pl.accel = v2(0.6, 0.0);
            move_player(&mut pl, &p, &mut rng);
        }
        assert!((pl.vel.x - 0.4).abs() < 1e-9, "stored speed {}", pl.vel.x);
    }

    #[test]
    fn speeds_are_clipped_before_noise() {
        let (p, mut rng) = quiet();
        let mut ball = Ball {
            accel: v2(10.0, 0.0),
            vel: v2(2.5, 0.0),
            ..Ball::default()
        };
        move_ball(&mut ball, &p, &mut rng);
        assert!((ball.pos.x - 3.0).abs() < 1e-12);
    }

    #[test]
    fn overlapping_bodies_end_up_touching_and_bounce() {
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        // A ball inside a player, and two coincident players (separated along a seeded angle).
        let mut pos = [v2(0.0, 0.0), v2(0.2, 0.0), v2(3.0, 0.0), v2(3.0, 0.0)];
        let mut vel = [v2(1.0, 0.0); 4];
        let radius = [0.085, 0.3, 0.3, 0.3];
        let mut scratch = CollisionScratch::default();
        assert!(resolve_collisions(
            &mut pos,
            &mut vel,
            &radius,
            &mut scratch,
            &mut rng
        ));
        for i in 0..4 {
            for j in i + 1..4 {
                assert!((pos[i] - pos[j]).norm() >= radius[i] + radius[j] - 1e-9);
            }
            assert!((vel[i].x + 0.1).abs() < 1e-12);
        }
    }
}
