//! The geometric picture a taker reasons about: ball, keepers and takers positions. Built from
//! an [`Observation`] on the hot path, or from a scenario file for `aarl explain`.

use aarl_protocol::{MAX_TAKERS, Observation};

/// A position in metres (rcssserver frame: x right, y down).
pub type Point = [f64; 2];

/// Ball, keeper and taker positions, ids in order. Fixed capacity: no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scene {
    takers: usize,
    pub ball: Point,
    pub keepers: [Point; MAX_TAKERS + 1],
    pub taker_pos: [Point; MAX_TAKERS],
}

/// A scene that cannot be a Takeaway state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    #[error("{got} takers given; 1 to {MAX_TAKERS} are supported")]
    Takers { got: usize },
    #[error("{keepers} keepers for {takers} takers; N-Takeaway has N+1 keepers")]
    Keepers { keepers: usize, takers: usize },
    #[error(
        "{what} is at {x:?}, {y:?}: coordinates are metres from the region's centre, within \
         {MAX_COORDINATE} m of it"
    )]
    OutOfRange { what: String, x: f64, y: f64 },
}

/// How far from the region's centre a scene may place anything: half the largest region
/// (105 m) and a little more for a ball that has just left it.
pub const MAX_COORDINATE: f64 = 60.0;

impl Scene {
    /// Builds a scene, checking the N+1 against N shape and that every coordinate is finite and
    /// within [`MAX_COORDINATE`] of the centre.
    pub fn new(ball: Point, keepers: &[Point], takers: &[Point]) -> Result<Scene, SceneError> {
        let n = takers.len();
        if n == 0 || n > MAX_TAKERS {
            return Err(SceneError::Takers { got: n });
        }
        if keepers.len() != n + 1 {
            return Err(SceneError::Keepers {
                keepers: keepers.len(),
                takers: n,
            });
        }
        let inside = |p: &Point| p.iter().all(|c| c.abs() <= MAX_COORDINATE);
        let out = |what: String, p: &Point| SceneError::OutOfRange {
            what,
            x: p[0],
            y: p[1],
        };
        if !inside(&ball) {
            return Err(out("ball".into(), &ball));
        }
        if let Some(k) = keepers.iter().position(|p| !inside(p)) {
            return Err(out(format!("keeper {}", k + 1), &keepers[k]));
        }
        if let Some(t) = takers.iter().position(|p| !inside(p)) {
            return Err(out(format!("taker {}", t + 1), &takers[t]));
        }
        let mut scene = Scene {
            takers: n,
            ball,
            keepers: [[0.0; 2]; MAX_TAKERS + 1],
            taker_pos: [[0.0; 2]; MAX_TAKERS],
        };
        scene.keepers[..n + 1].copy_from_slice(keepers);
        scene.taker_pos[..n].copy_from_slice(takers);
        Ok(scene)
    }

    /// The positions of an observation (velocities are not needed by the arguments or the
    /// state vector).
    pub fn from_observation(obs: &Observation) -> Scene {
        let n = obs.n().max(1);
        let mut scene = Scene {
            takers: n,
            ball: obs.ball.pos,
            keepers: [[0.0; 2]; MAX_TAKERS + 1],
            taker_pos: [[0.0; 2]; MAX_TAKERS],
        };
        for (dst, src) in scene.keepers.iter_mut().zip(&obs.keepers[..n + 1]) {
            *dst = src.pos;
        }
        for (dst, src) in scene.taker_pos.iter_mut().zip(&obs.takers_state[..n]) {
            *dst = src.pos;
        }
        scene
    }

    /// N of N-Takeaway.
    pub fn n(&self) -> usize {
        self.takers
    }

    pub fn keepers(&self) -> &[Point] {
        &self.keepers[..self.takers + 1]
    }

    pub fn takers(&self) -> &[Point] {
        &self.taker_pos[..self.takers]
    }
}

pub fn dist(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The angle ∠(a, vertex, b) in degrees, in [0, 180]. Zero when a or b sits on the vertex
/// (the angle is undefined there; zero reads as "not open", the cautious choice).
pub fn angle_at(vertex: Point, a: Point, b: Point) -> f64 {
    let (ax, ay) = (a[0] - vertex[0], a[1] - vertex[1]);
    let (bx, by) = (b[0] - vertex[0], b[1] - vertex[1]);
    if (ax == 0.0 && ay == 0.0) || (bx == 0.0 && by == 0.0) {
        return 0.0;
    }
    let cross = ax * by - ay * bx;
    let dot = ax * bx + ay * by;
    cross.abs().atan2(dot).to_degrees()
}
