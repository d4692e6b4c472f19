//! Potential functions Φ(s, a) for look-back advice ([`crate::learning::sarsa`]). One trait, so
//! a new heuristic is a new type: [`ArgumentationShaping`] (AARL: Eq. 1, computed by
//! [`crate::argumentation::potential`]) and reconstructions of Devlin et al.'s separation-,
//! role- and combined shaping. Plain SARSA(λ) is a learner without a potential.
//!
//! **The Devlin et al. (2011) potentials are reconstructions, not the originals**: only the
//! abstract and the AARL paper's one-line descriptions were accessible (spec §3.1, §8). We
//! follow the spec's suggested placeholders, made action-dependent because look-back advice
//! credits Φ(s_t, a_t) to the action a_t (a potential equal for every action would not
//! "encourage actions"). Assumed, and unverified:
//! * an action's destination: TackleBall goes to the ball, MarkKeeper(p) to the mark point
//!   4 m from K_p toward the ball (the ball itself if K_p is closer than 4 m; spec §2.4);
//! * separation: Φ(s, a) = w · min(d, cap) / cap with d the distance from a's destination to
//!   the nearest teammate (w = 2, cap = 10 m); 0 for every action without teammates;
//! * role: the takers are ranked (by distance to K_1, or by id for roles fixed a priori);
//!   rank 0 is the tackler, Φ(s, TackleBall) = w · (1 − dist(me, K_1)/D)⁺; rank q ≥ 1 marks
//!   K_{q+1}, Φ(s, MarkKeeper(q+1)) = w · (1 − dist(me, mark point of K_{q+1})/D)⁺; every other
//!   action 0 (w = 2, D = 40 m, the field side);
//! * combined: the sum of the two.
//!
//! w = 2 matches AARL's c, so all shaped strategies advise on the same scale.

use crate::argumentation::features::Features;
use crate::argumentation::scene::{Point, Scene, dist};
use aarl_protocol::{MAX_TAKERS, Strategy, TakerAction};
use serde::{Deserialize, Serialize};

/// What a potential function may look at for taker `me`.
#[derive(Debug, Clone, Copy)]
pub struct ShapingContext<'a> {
    pub scene: &'a Scene,
    pub features: &'a Features,
    /// The taker being advised (0-based id).
    pub me: usize,
    /// The action the grounded extension recommends to `me`, computed by the runtime from
    /// the exchanged arguments; `None` when it recommends nothing.
    pub recommended: Option<TakerAction>,
}

/// A potential function Φ(s, ·): writes Φ(s, a) for every action `a` (in
/// [`TakerAction::index`] order) into `out`, which holds N + 1 values. Called once per
/// decision on the hot path, so implementations must not allocate.
pub trait Shaping: std::fmt::Debug + Send {
    fn potentials(&mut self, ctx: &ShapingContext<'_>, out: &mut [f64]);
}

/// Eq. 1: Φ(s, a) = c for the action the grounded extension recommends to this taker, 0 for
/// the others, and 0 everywhere without a recommendation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArgumentationShaping {
    pub c: f64,
}

impl Shaping for ArgumentationShaping {
    fn potentials(&mut self, ctx: &ShapingContext<'_>, out: &mut [f64]) {
        crate::argumentation::potential::fill(ctx.recommended, self.c, out);
    }
}

/// The potential function of a shaped learner (`c` is Eq. 1's constant from the argument set).
/// `None` for plain SARSA(λ), which is exactly a learner without a potential, and for the
/// strategies that do not learn. Allocates once, at setup.
pub fn for_strategy(
    strategy: Strategy,
    c: f64,
    config: &ShapingConfig,
) -> Option<Box<dyn Shaping>> {
    Some(match strategy {
        Strategy::Aarl => Box::new(ArgumentationShaping { c }),
        Strategy::Separation => Box::new(config.separation),
        Strategy::Role => Box::new(config.role),
        Strategy::Combined => Box::new(CombinedShaping::new(config.separation, config.role)),
        Strategy::Sarsa | Strategy::HandCoded | Strategy::Keepaway => return None,
    })
}

/// The paper's hand-coded taker (§5): perform the recommended action, else tackle.
pub fn hand_coded_action(recommended: Option<TakerAction>) -> TakerAction {
    recommended.unwrap_or(TakerAction::TackleBall)
}

/// Where action `a` (dense index) takes a taker: the ball, or K_p's mark point.
pub fn destination(scene: &Scene, f: &Features, action: usize) -> Point {
    if action == 0 {
        return scene.ball;
    }
    let keeper = scene.keepers[f.keeper_order[action]];
    let d = dist(keeper, scene.ball);
    if d <= MARK_DISTANCE {
        return scene.ball;
    }
    let s = MARK_DISTANCE / d;
    [
        keeper[0] + s * (scene.ball[0] - keeper[0]),
        keeper[1] + s * (scene.ball[1] - keeper[1]),
    ]
}

/// The keepaway framework's marking distance (spec §2.4).
const MARK_DISTANCE: f64 = 4.0;

/// Devlin et al.'s separation-based shaping, reconstructed (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SeparationShaping {
    /// w: the potential of an action leading at least `cap` away from every teammate.
    pub weight: f64,
    /// Distance beyond which more separation earns nothing, metres.
    pub cap: f64,
}

impl Default for SeparationShaping {
    fn default() -> Self {
        SeparationShaping {
            weight: 2.0,
            cap: 10.0,
        }
    }
}

impl Shaping for SeparationShaping {
    fn potentials(&mut self, ctx: &ShapingContext<'_>, out: &mut [f64]) {
        let takers = ctx.scene.takers();
        for (a, o) in out.iter_mut().enumerate() {
            let to = destination(ctx.scene, ctx.features, a);
            let nearest = takers
                .iter()
                .enumerate()
                .filter(|&(t, _)| t != ctx.me)
                .map(|(_, p)| dist(to, *p))
                .fold(f64::INFINITY, f64::min);
            *o = if nearest.is_finite() {
                self.weight * nearest.min(self.cap) / self.cap
            } else {
                0.0
            };
        }
    }
}

/// How [`RoleShaping`] hands out the roles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RoleAssignment {
    /// Ranked by distance to K_1 at each decision (the spec's placeholder).
    #[default]
    Nearest,
    /// Ranked by taker id, fixed for the whole run ("a priori", the paper's wording).
    Fixed,
}

/// Devlin et al.'s role-based shaping, reconstructed (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoleShaping {
    /// w: the potential of the role action when standing on its target.
    pub weight: f64,
    /// D: distance to the role target at which the potential reaches 0, metres.
    pub scale: f64,
    pub assignment: RoleAssignment,
}

impl Default for RoleShaping {
    fn default() -> Self {
        RoleShaping {
            weight: 2.0,
            scale: 40.0,
            assignment: RoleAssignment::Nearest,
        }
    }
}

impl RoleShaping {
    /// My rank among the takers: 0 is the tackler.
    fn rank(&self, ctx: &ShapingContext<'_>) -> usize {
        match self.assignment {
            RoleAssignment::Fixed => ctx.me,
            RoleAssignment::Nearest => {
                let d = &ctx.features.dist_kt[0];
                let mine = d[ctx.me];
                (0..ctx.features.n.min(MAX_TAKERS))
                    .filter(|&t| d[t] < mine || (d[t] == mine && t < ctx.me))
                    .count()
            }
        }
    }
}

impl Shaping for RoleShaping {
    fn potentials(&mut self, ctx: &ShapingContext<'_>, out: &mut [f64]) {
        out.fill(0.0);
        let rank = self.rank(ctx);
        let me = ctx.scene.takers()[ctx.me];
        let (action, target) = if rank == 0 {
            (0, ctx.scene.keepers[ctx.features.holder()])
        } else {
            // Rank q marks K_{q+1}, whose dense action index is q.
            (rank, destination(ctx.scene, ctx.features, rank))
        };
        if let Some(o) = out.get_mut(action) {
            *o = self.weight * (1.0 - dist(me, target) / self.scale).max(0.0);
        }
    }
}

/// Devlin et al.'s combined shaping, reconstructed: separation + role.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CombinedShaping {
    pub separation: SeparationShaping,
    pub role: RoleShaping,
    /// Scratch for the role part (no allocation per call).
    #[serde(skip)]
    scratch: [f64; MAX_TAKERS + 1],
}

impl CombinedShaping {
    pub fn new(separation: SeparationShaping, role: RoleShaping) -> CombinedShaping {
        CombinedShaping {
            separation,
            role,
            scratch: [0.0; MAX_TAKERS + 1],
        }
    }
}

impl Shaping for CombinedShaping {
    fn potentials(&mut self, ctx: &ShapingContext<'_>, out: &mut [f64]) {
        self.separation.potentials(ctx, out);
        let m = out.len().min(self.scratch.len());
        self.role.potentials(ctx, &mut self.scratch[..m]);
        for (o, r) in out.iter_mut().zip(&self.scratch[..m]) {
            *o += r;
        }
    }
}

/// Parameters of the Devlin reconstructions, for the run's config (`[shaping]`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShapingConfig {
    pub separation: SeparationShaping,
    pub role: RoleShaping,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        // K_1 = keeper 0 on the ball at the origin; K_2 = keeper 1 at (10, 0); K_3 = keeper 2
        // at (0, 20). Taker 0 at (2, 0) (nearest K_1), taker 1 at (8, 1).
        Scene::new(
            [0.0, 0.0],
            &[[0.0, 0.0], [10.0, 0.0], [0.0, 20.0]],
            &[[2.0, 0.0], [8.0, 1.0]],
        )
        .unwrap()
    }

    fn phi(s: &mut dyn Shaping, me: usize, recommended: Option<TakerAction>) -> [f64; 3] {
        let scene = scene();
        let features = Features::new(&scene);
        let ctx = ShapingContext {
            scene: &scene,
            features: &features,
            me,
            recommended,
        };
        let mut out = [f64::NAN; 3];
        s.potentials(&ctx, &mut out);
        out
    }

    #[test]
    fn argumentation_is_eq_1() {
        let mut s = ArgumentationShaping { c: 2.0 };
        assert_eq!(phi(&mut s, 0, None), [0.0; 3]);
        assert_eq!(
            phi(&mut s, 0, Some(TakerAction::MarkKeeper(3))),
            [0.0, 0.0, 2.0]
        );
        assert_eq!(
            phi(&mut s, 1, Some(TakerAction::TackleBall)),
            [2.0, 0.0, 0.0]
        );
        // A recommendation outside this game's actions is ignored, not a panic.
        assert_eq!(phi(&mut s, 1, Some(TakerAction::MarkKeeper(7))), [0.0; 3]);
    }

    #[test]
    fn only_shaped_learners_have_a_potential() {
        for s in Strategy::ALL {
            assert_eq!(
                for_strategy(s, 2.0, &ShapingConfig::default()).is_some(),
                s.is_learning() && s != Strategy::Sarsa
            );
        }
    }

    #[test]
    fn hand_coded_follows_the_recommendation_or_tackles() {
        assert_eq!(hand_coded_action(None), TakerAction::TackleBall);
        let mark = TakerAction::MarkKeeper(2);
        assert_eq!(hand_coded_action(Some(mark)), mark);
    }

    #[test]
    fn destinations_are_ball_and_mark_points() {
        let scene = scene();
        let f = Features::new(&scene);
        assert_eq!(destination(&scene, &f, 0), [0.0, 0.0]);
        assert_eq!(destination(&scene, &f, 1), [6.0, 0.0]);
        assert_eq!(destination(&scene, &f, 2), [0.0, 16.0]);
    }

    #[test]
    fn separation_rewards_destinations_away_from_teammates() {
        let mut s = SeparationShaping::default();
        // Taker 0's teammate is at (8, 1): ball 65^½ ≈ 8.06 m away, mark K_2 (6, 0) 5^½ away,
        // mark K_3 (0, 16) 17.0 m away (capped at 10).
        let p = phi(&mut s, 0, None);
        let expect = [2.0 * 65f64.sqrt() / 10.0, 2.0 * 5f64.sqrt() / 10.0, 2.0];
        for (a, b) in p.iter().zip(expect) {
            assert!((a - b).abs() < 1e-12, "{p:?}");
        }
    }

    #[test]
    fn role_encourages_only_the_tackler_to_tackle() {
        let mut s = RoleShaping::default();
        // Taker 0 is nearest K_1 (2 m): the tackler.
        assert_eq!(phi(&mut s, 0, None), [2.0 * (1.0 - 2.0 / 40.0), 0.0, 0.0]);
        // Taker 1 marks K_2: mark point (6, 0) is 5^½ m away.
        let p = phi(&mut s, 1, None);
        assert_eq!(p[0], 0.0);
        assert!((p[1] - 2.0 * (1.0 - 5f64.sqrt() / 40.0)).abs() < 1e-12);
        assert_eq!(p[2], 0.0);
        let mut fixed = RoleShaping {
            assignment: RoleAssignment::Fixed,
            ..s
        };
        assert_eq!(phi(&mut fixed, 1, None)[0], 0.0);
        let mut c = CombinedShaping::new(SeparationShaping::default(), s);
        let sum: Vec<f64> = phi(&mut SeparationShaping::default(), 1, None)
            .iter()
            .zip(phi(&mut s, 1, None))
            .map(|(a, b)| a + b)
            .collect();
        assert_eq!(phi(&mut c, 1, None).to_vec(), sum);
    }
}
