//! The learning taker's state vector: Table 1 of the paper, 6N − 1 variables for taker `me`
//! in N-Takeaway, read from [`Features`] so the learner and the arguments agree on who `K_p` is.
//!
//! Layout (blocks in Table 1 order; `K_p` = p-th closest keeper to the ball, `K_1` the holder):
//!
//! | block | variables | count |
//! | --- | --- | --- |
//! | 0 | dist(K_p, me), p = 1..N+1 | N + 1 |
//! | 1 | dist(T_j, me), the other takers, nearest to me first | N − 1 |
//! | 2 | ang(K_p, me) at vertex K_1, p = 2..N+1 | N |
//! | 3 | dist(K_p, K_1), p = 2..N+1 | N |
//! | 4 | dist(T_j, K_1), the other takers in the order of block 1 | N − 1 |
//! | 5 | min over all takers t of ang(K_p, T_t) at vertex K_1, p = 2..N+1 | N |
//!
//! Ordering choice: Table 1 indexes the other takers `T_2..T_N` without saying how; we order
//! them by distance to me (ties: lower id first), so the variable "my nearest teammate" has a
//! fixed slot whatever the takers' ids — the self-oriented view the paper adds for
//! coordination. keepaway_orla sorts by distance to the ball instead (spec §3.2); blocks 1
//! and 4 share one order so a slot always describes the same teammate.

use crate::argumentation::features::Features;
use aarl_protocol::MAX_TAKERS;

/// What a state variable measures, which picks its tile width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum VarKind {
    /// Metres.
    Distance,
    /// Degrees.
    Angle,
}

/// Number of state variables in N-Takeaway: 6N − 1.
pub const fn len(n: usize) -> usize {
    6 * n - 1
}

/// The kind of variable `index` (0-based, layout above) in N-Takeaway. Indexes past the
/// end read as distances; callers iterate `0..len(n)`.
pub fn var_kind(n: usize, index: usize) -> VarKind {
    let angles = (2 * n..3 * n).contains(&index) || (5 * n - 1..6 * n - 1).contains(&index);
    if angles {
        VarKind::Angle
    } else {
        VarKind::Distance
    }
}

/// A state vector request that does not fit the scene.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StateVectorError {
    #[error("taker {me} does not exist in {n}-Takeaway (takers are 0..{n})")]
    NoSuchTaker { me: usize, n: usize },
    #[error("state buffer holds {got} values; {n}-Takeaway needs 6N-1 = {need}")]
    Length { got: usize, need: usize, n: usize },
}

/// The other takers' ids, nearest to `me` first (ties: lower id), in a fixed-size array.
pub fn teammates_by_distance(f: &Features, me: usize) -> ([usize; MAX_TAKERS], usize) {
    let mut ids = [0usize; MAX_TAKERS];
    let mut count = 0;
    for t in (0..f.n).filter(|&t| t != me) {
        ids[count] = t;
        count += 1;
    }
    let d = &f.dist_tt[me];
    // Insertion sort, stable: at most 7 entries, no allocation.
    for i in 1..count {
        let mut j = i;
        while j > 0 && d[ids[j - 1]] > d[ids[j]] {
            ids.swap(j - 1, j);
            j -= 1;
        }
    }
    (ids, count)
}

/// Writes taker `me`'s state vector into `out` (exactly [`len`]`(f.n)` values).
pub fn write(f: &Features, me: usize, out: &mut [f64]) -> Result<(), StateVectorError> {
    let n = f.n;
    if me >= n {
        return Err(StateVectorError::NoSuchTaker { me, n });
    }
    if out.len() != len(n) {
        return Err(StateVectorError::Length {
            got: out.len(),
            need: len(n),
            n,
        });
    }
    let (mates, m) = teammates_by_distance(f, me);
    let mut i = 0;
    let mut push = |v: f64| {
        out[i] = v;
        i += 1;
    };
    for r in 0..=n {
        push(f.dist_kt[r][me]);
    }
    for &t in &mates[..m] {
        push(f.dist_tt[me][t]);
    }
    for r in 1..=n {
        push(f.ang_kt[r][me]);
    }
    for r in 1..=n {
        push(f.dist_k1k[r]);
    }
    for &t in &mates[..m] {
        push(f.dist_kt[0][t]);
    }
    for r in 1..=n {
        push(f.min_angle_to_takers(r));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::argumentation::scene::Scene;

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
    }

    #[test]
    fn hand_made_two_takeaway_scene() {
        // Ball at the origin with keeper 0 on it (K_1); keeper 1 at (10, 0) is K_2 (distance
        // 10), keeper 2 at (0, 20) is K_3. Taker 0 at (0, 10), taker 1 at (10, 10).
        let scene = Scene::new(
            [0.0, 0.0],
            &[[0.0, 0.0], [10.0, 0.0], [0.0, 20.0]],
            &[[0.0, 10.0], [10.0, 10.0]],
        )
        .unwrap();
        let f = Features::new(&scene);
        let mut s = [0.0; 11];
        write(&f, 0, &mut s).unwrap();
        let r2 = 2f64.sqrt();
        let expected = [
            10.0,
            10.0 * r2,
            10.0, // dist(K_p, me)
            10.0, // dist(T_1, me)
            90.0,
            0.0, // ang(K_2, me), ang(K_3, me) at K_1
            10.0,
            20.0,      // dist(K_p, K_1)
            10.0 * r2, // dist(T_1, K_1)
            45.0,
            0.0, // min over takers: K_2 (taker 1 at 45°), K_3 (taker 0 at 0°)
        ];
        assert!(close(&s, &expected), "{s:?}");
        write(&f, 1, &mut s).unwrap();
        let expected = [
            10.0 * r2,
            10.0,
            10.0 * r2, // dist(K_p, me)
            10.0,      // dist(T_0, me)
            45.0,
            45.0, // my angles to K_2, K_3 at K_1
            10.0,
            20.0, // dist(K_p, K_1)
            10.0, // dist(T_0, K_1)
            45.0,
            0.0,
        ];
        assert!(close(&s, &expected), "{s:?}");
    }

    #[test]
    fn teammates_are_ordered_nearest_first_in_both_blocks() {
        let scene = Scene::new(
            [0.0, 0.0],
            &[[0.0, 0.0], [5.0, 0.0], [0.0, 6.0], [-7.0, 0.0]],
            &[[1.0, 1.0], [30.0, 0.0], [3.0, 1.0]],
        )
        .unwrap();
        let f = Features::new(&scene);
        let (ids, m) = teammates_by_distance(&f, 0);
        assert_eq!(&ids[..m], &[2, 1]);
        let mut s = [0.0; 17];
        write(&f, 0, &mut s).unwrap();
        assert!(close(&s[4..6], &[2.0, 29.0f64.hypot(1.0)]));
        assert!(close(&s[12..14], &[10f64.sqrt(), 30.0]));
    }

    #[test]
    fn length_and_kinds_for_every_n() {
        for n in 1..=MAX_TAKERS {
            assert_eq!(len(n), 6 * n - 1);
            let angles = (0..len(n))
                .filter(|&i| var_kind(n, i) == VarKind::Angle)
                .count();
            assert_eq!(angles, 2 * n);
            let keepers: Vec<_> = (0..=n).map(|k| [k as f64 * 3.0, 1.0]).collect();
            let takers: Vec<_> = (0..n).map(|t| [t as f64, -2.0 * t as f64]).collect();
            let f = Features::new(&Scene::new([0.0, 0.0], &keepers, &takers).unwrap());
            let mut s = vec![f64::NAN; len(n)];
            write(&f, n - 1, &mut s).unwrap();
            assert!(s.iter().all(|v| v.is_finite() && *v >= 0.0));
            for (i, v) in s.iter().enumerate() {
                if var_kind(n, i) == VarKind::Angle {
                    assert!(*v <= 180.0);
                }
            }
            assert!(write(&f, n, &mut s).is_err());
            assert!(write(&f, 0, &mut s[1..]).is_err());
        }
    }
}
