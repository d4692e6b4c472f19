//! The quantities of Table 1 and Example 1, computed once per scene: keepers ranked by
//! distance to the ball, keeper–taker distances and angles with vertex at the ball holder
//! `K_1`. Both the argument premises and the learners' state vectors read from here, so they
//! can never disagree about who `K_p` is.

use crate::argumentation::scene::{Scene, angle_at, dist};
use aarl_protocol::{MAX_KEEPERS, MAX_TAKERS};

/// Derived geometry of one [`Scene`]. Keeper quantities are indexed by rank `r = p - 1`
/// (`r = 0` is `K_1`, the ball holder); taker quantities by taker id (0-based).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Features {
    pub n: usize,
    /// `keeper_order[r]` is the id (0-based) of `K_{r+1}`; ties go to the lower id.
    pub keeper_order: [usize; MAX_KEEPERS],
    /// `dist_kt[r][t]` = dist(K_{r+1}, T_t).
    pub dist_kt: [[f64; MAX_TAKERS]; MAX_KEEPERS],
    /// `ang_kt[r][t]` = ang(K_{r+1}, T_t) with vertex at K_1, degrees; row 0 is 0.
    pub ang_kt: [[f64; MAX_TAKERS]; MAX_KEEPERS],
    /// `dist_k1k[r]` = dist(K_1, K_{r+1}); entry 0 is 0.
    pub dist_k1k: [f64; MAX_KEEPERS],
    /// `dist_tt[t][u]` = dist(T_t, T_u).
    pub dist_tt: [[f64; MAX_TAKERS]; MAX_TAKERS],
}

impl Features {
    pub fn new(scene: &Scene) -> Features {
        let n = scene.n();
        let mut f = Features {
            n,
            keeper_order: [0; MAX_KEEPERS],
            dist_kt: [[0.0; MAX_TAKERS]; MAX_KEEPERS],
            ang_kt: [[0.0; MAX_TAKERS]; MAX_KEEPERS],
            dist_k1k: [0.0; MAX_KEEPERS],
            dist_tt: [[0.0; MAX_TAKERS]; MAX_TAKERS],
        };
        let keepers = scene.keepers();
        let takers = scene.takers();
        let mut to_ball = [0.0; MAX_KEEPERS];
        for (k, p) in keepers.iter().enumerate() {
            to_ball[k] = dist(*p, scene.ball);
            f.keeper_order[k] = k;
        }
        // Insertion sort: at most 9 keepers, stable (ties keep the lower id first), no allocation.
        for i in 1..=n {
            let mut j = i;
            while j > 0 && to_ball[f.keeper_order[j - 1]] > to_ball[f.keeper_order[j]] {
                f.keeper_order.swap(j - 1, j);
                j -= 1;
            }
        }
        let k1 = keepers[f.keeper_order[0]];
        for r in 0..=n {
            let kp = keepers[f.keeper_order[r]];
            f.dist_k1k[r] = if r == 0 { 0.0 } else { dist(k1, kp) };
            for (t, tp) in takers.iter().enumerate() {
                f.dist_kt[r][t] = dist(kp, *tp);
                f.ang_kt[r][t] = if r == 0 { 0.0 } else { angle_at(k1, kp, *tp) };
            }
        }
        for t in 0..n {
            for u in 0..n {
                f.dist_tt[t][u] = dist(takers[t], takers[u]);
            }
        }
        f
    }

    /// Position of the ball holder `K_1` in keeper ids.
    pub fn holder(&self) -> usize {
        self.keeper_order[0]
    }

    /// min over takers of dist(K_{r+1}, T_t).
    pub fn min_dist_to_takers(&self, r: usize) -> f64 {
        self.dist_kt[r][..self.n]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// min over takers of ang(K_{r+1}, T_t) at vertex K_1.
    pub fn min_angle_to_takers(&self, r: usize) -> f64 {
        self.ang_kt[r][..self.n]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keepers_are_ranked_by_distance_to_the_ball() {
        let scene = Scene::new(
            [0.0, 0.0],
            &[[10.0, 0.0], [1.0, 0.0], [0.0, -5.0]],
            &[[3.0, 3.0], [-2.0, 0.0]],
        )
        .unwrap();
        let f = Features::new(&scene);
        assert_eq!(&f.keeper_order[..3], &[1, 2, 0]);
        assert_eq!(f.dist_k1k[2], 9.0);
        // K_2 is (0,-5): vector from K_1 (1,0) is (-1,-5); taker 2 at (-2,0): vector (-3,0).
        let expected = angle_at([1.0, 0.0], [0.0, -5.0], [-2.0, 0.0]);
        assert!((f.ang_kt[1][1] - expected).abs() < 1e-12);
        assert!((angle_at([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]) - 90.0).abs() < 1e-12);
        assert_eq!(angle_at([0.0, 0.0], [0.0, 0.0], [0.0, 1.0]), 0.0);
    }
}
