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
