//! Plane geometry in the rcssserver frame (x right, y down); angles in radians.

use nalgebra::Vector2;
use std::f64::consts::PI;

pub type V2 = Vector2<f64>;

#[inline]
pub fn v2(x: f64, y: f64) -> V2 {
    V2::new(x, y)
}

#[inline]
pub fn polar(r: f64, ang: f64) -> V2 {
    let (s, c) = ang.sin_cos();
    V2::new(r * c, r * s)
}

/// Direction of a vector (0 for the zero vector).
#[inline]
pub fn dir(v: V2) -> f64 {
    v.y.atan2(v.x)
}

/// The angle in (−π, π].
#[inline]
pub fn norm_angle(mut a: f64) -> f64 {
    if !a.is_finite() {
        return 0.0;
    }
    if a.abs() > 64.0 * PI {
        a = a.rem_euclid(2.0 * PI);
    }
    while a > PI {
        a -= 2.0 * PI;
    }
    while a <= -PI {
        a += 2.0 * PI;
    }
    a
}

/// `v` rotated by `ang`.
#[inline]
pub fn rotate(v: V2, ang: f64) -> V2 {
    let (s, c) = ang.sin_cos();
    V2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Angle at vertex `at` between the directions to `a` and `b`, in [0, π].
#[inline]
pub fn angle_at(at: V2, a: V2, b: V2) -> f64 {
    norm_angle(dir(a - at) - dir(b - at)).abs()
}

/// Whether `obj` lies in the cone from `start` towards `end` whose half width is `width`
/// per metre along the line, between the two end points (Trilearn `getNrInSetInCone`).
#[inline]
pub fn in_cone(width: f64, start: V2, end: V2, obj: V2) -> bool {
    // Along-line distance dot/|seg| and lateral distance |cross|/|seg|: compare without
    // dividing by |seg|.
    let seg = end - start;
    let rel = obj - start;
    let len2 = seg.norm_squared();
    let dot = rel.dot(&seg);
    if len2 <= 0.0 || dot < 0.0 || dot > len2 {
        return false;
    }
    let cross = seg.x * rel.y - seg.y * rel.x;
    cross.abs() < width * dot && rel.norm_squared() < len2
}

/// Trilearn `isAngInInterval`: whether `ang` lies on the counter-clockwise arc from `min`
/// to `max` (all in radians).
pub fn ang_in_interval(ang: f64, min: f64, max: f64) -> bool {
    let wrap = |a: f64| if a < 0.0 { a + 2.0 * PI } else { a };
    let (ang, min, max) = (wrap(ang), wrap(min), wrap(max));
    if min < max {
        min < ang && ang < max
    } else {
        !(max < ang && ang < min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_normalise_into_the_half_open_circle() {
        assert!((norm_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((norm_angle(-PI) - PI).abs() < 1e-12);
        assert!((norm_angle(0.5) - 0.5).abs() < 1e-12);
        assert!((norm_angle(-2.5 * PI) + 0.5 * PI).abs() < 1e-12);
    }

    #[test]
    fn cone_contains_points_near_the_segment_only() {
        let (s, e) = (v2(0.0, 0.0), v2(10.0, 0.0));
        assert!(in_cone(0.3, s, e, v2(5.0, 1.0)));
        assert!(!in_cone(0.3, s, e, v2(5.0, 2.0)));
        assert!(!in_cone(0.3, s, e, v2(11.0, 0.1)));
        assert!(!in_cone(0.3, s, e, v2(-1.0, 0.0)));
        assert!(!in_cone(0.3, s, s, v2(0.1, 0.0)));
    }
}
