//! Filling a taker's [`Observation`]: the exact state, or the `quantized` view of spec §7.7
//! (rcssserver's `calcQuantDist` log-quantisation of distances with step 0.1, directions in
//! whole degrees), relative to each observer and without any random draw.

use crate::sim::geom::{V2, dir, norm_angle, polar};
use crate::sim::physics::Player;
use aarl_protocol::Body;

/// rcssserver `EPS` in `calcQuantDist`.
const EPS: f64 = 1e-10;
/// Distance quantisation step of the log distance for players and the ball.
pub const QSTEP: f64 = 0.1;

#[inline]
fn quantize(v: f64, q: f64) -> f64 {
    (v / q).round_ties_even() * q
}

/// `Quantize(exp(Quantize(ln(d + EPS), 0.1)), 0.1)`.
pub fn quantize_distance(d: f64) -> f64 {
    quantize(quantize((d + EPS).ln(), QSTEP).exp(), 0.1)
}

#[inline]
fn round_degrees(a: f64) -> f64 {
    a.to_degrees().round_ties_even().to_radians()
}

/// Where `observer` sees `point`: distance log-quantised, direction rounded to 1°.
pub fn quantize_point(observer: V2, point: V2) -> V2 {
    let rel = point - observer;
    let d = rel.norm();
    if d == 0.0 {
        return point;
    }
    observer + polar(quantize_distance(d), round_degrees(dir(rel)))
}

/// A velocity as seen: speed to 0.01 m/cycle, direction to 1°.
pub fn quantize_velocity(vel: V2) -> V2 {
    let s = quantize(vel.norm(), 0.01);
    if s == 0.0 {
        V2::zeros()
    } else {
        polar(s, round_degrees(dir(vel)))
    }
}

/// The velocity the keepaway framework makes of rcssserver's change info for an object at
/// `pos` moving at `vel`, seen from `observer` at `seen` (its [`quantize_point`]) and believing
/// its own velocity is `observer_vel`. rcssserver (`VisualSenderPlayerV1::calcVel`) sends the
/// relative velocity as `dist_chg`, the radial part, quantised to steps of 2 % of the distance
/// (`quant_dist · Quantize(dist_chg / dist, 0.02)`), and `dir_chg`, the angular rate, to
/// 0.1°/cycle; the framework (`WorldModel::calculateVelocityDynamicObject`) turns them back
/// into a velocity along the quantised distance and whole-degree direction and adds its own
/// velocity. So a far object's speed towards or away from the observer is known only to ±1 %
/// of its distance per cycle (±0.2 m/cycle at 20 m), its motion across the line of sight well.
pub fn change_info_velocity(observer: V2, observer_vel: V2, pos: V2, vel: V2, seen: V2) -> V2 {
    let rel = pos - observer;
    let d = rel.norm();
    let along = seen - observer;
    let qd = along.norm();
    if d == 0.0 || qd == 0.0 {
        return vel;
    }
    let e = rel / d;
    let v = vel - observer_vel;
    let dir_chg = ((v.y * e.x - v.x * e.y) / d).to_degrees();
    let dir_chg = if dir_chg == 0.0 {
        0.0
    } else {
        quantize(dir_chg, 0.1)
    };
    let dist_chg = qd * quantize(v.dot(&e) / d, 0.02);
    // The quantised direction's unit vector and its normal, without trigonometry.
    let u = along / qd;
    let n = V2::new(-u.y, u.x);
    observer_vel + u * dist_chg + n * (dir_chg.to_radians() * qd)
}

/// The exact wire form of a body (body angle in degrees).
pub fn exact(pos: V2, vel: V2, body: f64) -> Body {
    Body {
        pos: [pos.x, pos.y],
        vel: [vel.x, vel.y],
        body_deg: norm_angle(body).to_degrees(),
    }
}

/// The wire form of `pl` as `observer` sees it (exact for the observer itself).
pub fn seen(observer: V2, pos: V2, vel: V2, body: f64) -> Body {
    if pos == observer {
        return exact(pos, vel, body);
    }
    let q = quantize_point(observer, pos);
    let v = quantize_velocity(vel);
    Body {
        pos: [q.x, q.y],
        vel: [v.x, v.y],
        body_deg: norm_angle(body).to_degrees().round_ties_even(),
    }
}

/// A player in the requested mode.
pub fn player(observer: Option<V2>, pl: &Player) -> Body {
    match observer {
        None => exact(pl.pos, pl.vel, pl.body),
        Some(o) => seen(o, pl.pos, pl.vel, pl.body),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::v2;

    /// Change info: the radial speed comes in steps of 2 % of the (quantised) distance, so a
    /// far object's speed towards me is off by up to 1 % of the distance per cycle, its motion
    /// across the line of sight much less; my own velocity is added back, and a still object
    /// seen by a still observer stays still.
    #[test]
    fn change_info_knows_a_far_objects_radial_speed_to_a_step_of_its_distance() {
        let still = V2::zeros();
        assert_eq!(
            change_info_velocity(
                still,
                still,
                v2(12.0, 5.0),
                still,
                quantize_point(still, v2(12.0, 5.0))
            ),
            still
        );
        let me = v2(0.0, 0.0);
        let far = v2(20.0, 0.0);
        let qd = quantize_distance(20.0);
        for speed in [0.33, 1.0, 1.87, 2.6] {
            let seen =
                change_info_velocity(me, still, far, v2(speed, 0.0), quantize_point(me, far));
            let steps = seen.x / (0.02 * qd);
            assert!((steps - steps.round()).abs() < 1e-9, "{speed}: {seen:?}");
            assert!((seen.x - speed).abs() <= 0.01 * qd * speed.max(1.0) + 1e-9);
            assert!(seen.y.abs() < 1e-9);
        }
        // Across the line of sight: 0.1°/cycle at 20 m is 0.035 m/cycle.
        let seen = change_info_velocity(me, still, far, v2(0.0, 0.8), quantize_point(me, far));
        assert!((seen.y - 0.8).abs() < 0.02 + 0.06 * 0.8, "{seen:?}");
        assert!(seen.x.abs() < 1e-9);
        // Moving with me: I see it still relative to me, and add my own velocity back.
        let mine = v2(0.4, -0.2);
        let seen = change_info_velocity(me, mine, far, mine, quantize_point(me, far));
        assert!((seen - mine).norm() < 1e-12);
    }

    #[test]
    fn quantised_distances_keep_about_five_percent() {
        for d in [0.5, 1.0, 3.3, 10.0, 27.0, 50.0] {
            let q = quantize_distance(d);
            assert!((q - d).abs() <= 0.06 * d + 0.05, "{d} → {q}");
        }
        assert_eq!(quantize_distance(10.0), quantize_distance(10.0));
    }

    #[test]
    fn directions_round_to_whole_degrees_and_the_observer_is_exact() {
        let o = v2(1.0, 2.0);
        let q = quantize_point(o, v2(11.0, 2.3));
        let deg = dir(q - o).to_degrees();
        assert!((deg - deg.round()).abs() < 1e-9);
        assert_eq!(seen(o, o, v2(0.1, 0.0), 0.3).pos, [1.0, 2.0]);
    }
}
