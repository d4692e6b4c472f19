//! The keepaway framework's hand-coded keepers (`KeepawayPlayer::keeper`, the hand-coded
//! policy of Stone, Sutton & Kuhlmann 2005; spec §2.3, §7.8), run every cycle for each keeper.

use crate::sim::commands::Command;
use crate::sim::config::{FollowThrough, InterceptModel};
use crate::sim::geom::{V2, angle_at, in_cone, v2};
use crate::sim::params::Params;
use crate::sim::perception::Look;
use crate::sim::physics::{Ball, Player};
use crate::sim::prediction::{CONE_WIDTH, Predictions, WHEN_TO_TURN_DEG, sort_by_key};
use crate::sim::skills;
use aarl_protocol::MAX_KEEPERS;
use serde::{Deserialize, Serialize};

/// End speed of a normal pass (`PlayerSettings::dPassEndSpeed`).
pub const PASS_END_SPEED: f64 = 1.2;
/// Score of holding in the hand-coded policy (α of the AB'05 article).
pub const HOLD_SCORE: f64 = 90.0;
/// Weight of the nearest-taker distance against the angle (β).
pub const DIST_WEIGHT: f64 = 4.0;
/// Within this distance of its get-open point a keeper only turns to the ball.
pub const GET_OPEN_BUFFER: f64 = 1.5;
/// The point a holding keeper turns its body to: the opponent goal of the full pitch
/// (`getPosOpponentGoal`), i.e. a fixed direction.
pub const KEEPER_FACE: V2 = V2::new(52.5, 0.0);

/// What a keeper remembers between cycles: the pass it started, so a multi-kick pass is
/// carried through (`WM->getLastAction()` of the framework).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct KeeperMemory {
    /// Keeper id the last pass went to (its rank among the holder's teammates by distance
    /// with [`FollowThrough::Rank`]) and the cycle of that kick.
    pub pass: Option<(usize, u64)>,
    /// The interception point it chose last (see [`skills::intercept`]).
    pub intercept: skills::InterceptMemory,
}

/// The state a keeper decision reads.
#[derive(Debug, Clone, Copy)]
pub struct KeeperView<'a> {
    pub p: &'a Params,
    pub ball: &'a Ball,
    pub keepers: &'a [Player],
    pub takers: &'a [Player],
    pub pred: &'a Predictions,
    /// Side of the square region, m (the get-open grid covers it).
    pub field: f64,
    pub hold_distance: f64,
    pub intercept: InterceptModel,
    pub follow_through: FollowThrough,
    pub cycle: u64,
    /// Whether the deciding keeper's world model knows every player well enough for the
    /// keeper state variables; if not, a keeper with the ball holds (`keeperWithBall`'s
    /// "clueless" case). Always true with exact perception.
    pub sure: bool,
    /// Which teammates the get-open congestion counts (`[world] player_queries`; all but
    /// with `"confident"`, where `takers` holds only the confident takers too).
    pub known: [bool; MAX_KEEPERS],
}

/// The hand-coded hold-or-pass choice: `None` to hold, `Some(i)` to pass to the i-th closest
/// teammate of the holder (`HandCodedAgent::handCoded` on the keeper state variables).
pub fn hand_coded_choice(v: &KeeperView<'_>) -> Option<usize> {
    let nk = v.keepers.len();
    let holder = v.pred.keepers_by_ball[0];
    let hp = v.keepers[holder].pos;
    let mut by_holder = [0usize; MAX_KEEPERS];
    sort_by_key(&mut by_holder[..nk], |k| {
        (v.keepers[k].pos - hp).norm_squared()
    });
    let nearest_taker = v
        .takers
        .iter()
        .map(|t| (t.pos - hp).norm())
        .fold(f64::INFINITY, f64::min);
    if nearest_taker > v.hold_distance {
        return None;
    }
    let mut best = (0, HOLD_SCORE);
    for (i, &k) in by_holder[..nk].iter().enumerate().skip(1) {
        let kp = v.keepers[k].pos;
        let dist = v
            .takers
            .iter()
            .map(|t| (t.pos - kp).norm())
            .fold(f64::INFINITY, f64::min);
        let ang = v
            .takers
            .iter()
            .map(|t| angle_at(hp, kp, t.pos).to_degrees())
            .fold(f64::INFINITY, f64::min);
        let score = DIST_WEIGHT * dist + ang;
        if score > best.1 {
            best = (i, score);
        }
    }
    (best.0 > 0).then_some(best.0)
}

/// One keeper's command for this cycle, and where it turns its neck (`KeepawayPlayer::keeper`:
/// the holder sends no neck command, the fastest looks at the ball, the others at the centre
/// of the field, `keeperSupport`).
pub fn decide(v: &KeeperView<'_>, k: usize, memory: &mut KeeperMemory) -> (Command, Look) {
    let p = v.p;
    let me = &v.keepers[k];
    if (v.ball.pos - me.pos).norm() < p.kickable_area() {
        return (with_ball(v, k, memory), Look::Keep);
    }
    if v.pred.fastest_keeper == k {
        // Keepers play on the left: the framework's 0° is global 0°.
        let cycles = (v.pred.keeper_cycles[k], v.pred.fastest_taker_cycles);
        let memory = &mut memory.intercept;
        let frame = (0.0, v.takers);
        let cmd =
            skills::intercept_with(v.intercept, p, me, v.pred, cycles, frame, v.cycle, memory);
        return (cmd, Look::At(v.ball.pos));
    }
    (get_open(v, k), Look::At(V2::zeros()))
}

fn with_ball(v: &KeeperView<'_>, k: usize, memory: &mut KeeperMemory) -> Command {
    let p = v.p;
    let me = &v.keepers[k];
    let rank = v.follow_through == FollowThrough::Rank;
    let by_me = || {
        let mut by_me = [0usize; MAX_KEEPERS];
        let nk = v.keepers.len();
        sort_by_key(&mut by_me[..nk], |j| {
            (v.keepers[j].pos - me.pos).norm_squared()
        });
        by_me
    };
    // `memory.pass` holds the keeper (Keeper) or the rank (Rank) the pass goes to.
    let target = match memory.pass {
        _ if rank && !v.sure => None,
        Some((to, at)) if at + 1 == v.cycle => Some(to),
        _ if !v.sure => None,
        _ => hand_coded_choice(v).map(|i| if rank { i } else { by_me()[i] }),
    };
    match target {
        Some(to) => {
            memory.pass = Some((to, v.cycle));
            let to = if rank { by_me()[to] } else { to };
            skills::kick_to(p, me, v.ball, v.takers, v.keepers[to].pos, PASS_END_SPEED)
        }
        None => {
            memory.pass = None;
            skills::hold_ball(p, me, v.ball, v.takers, 0.7, KEEPER_FACE)
        }
    }
}

/// `keeperSupport` → `getOpenForPassFromInRectangle`: the least congested point of the 5 × 5
/// grid inside the region shrunk by 15 % on each side (`leastCongestedPointForPassInRectangle`)
/// that no taker blocks from where the fastest keeper will receive the ball. Congestion is the
/// sum over the other players of 1/distance (all players' sum less my own term, 0 at distance 0).
fn get_open(v: &KeeperView<'_>, k: usize) -> Command {
    let p = v.p;
    let me = &v.keepers[k];
    let pass_from = v.pred.ball_at(v.pred.fastest_keeper_cycles());
    let start = -0.5 * v.field + 0.15 * v.field;
    let mesh = v.field * 0.7 / 4.0;
    let inv = |pl: &Player, point: V2| {
        let d2 = (pl.pos - point).norm_squared();
        if d2 > 0.0 { d2.sqrt().recip() } else { 0.0 }
    };
    let mut best: Option<(V2, f64)> = None;
    for i in 0..5 {
        for j in 0..5 {
            let point = v2(start + i as f64 * mesh, start + j as f64 * mesh);
            if v.takers
                .iter()
                .any(|t| in_cone(CONE_WIDTH, pass_from, point, t.pos))
            {
                continue;
            }
            let (mut congestion, mut mine) = (0.0, 0.0);
            for (other, pl) in v.keepers.iter().enumerate() {
                if !v.known[other] {
                    continue;
                }
                let term = inv(pl, point);
                if other == k {
                    mine = term;
                }
                congestion += term;
            }
            for pl in v.takers {
                congestion += inv(pl, point);
            }
            let congestion = congestion - mine;
            if best.is_none_or(|(_, c)| congestion < c) {
                best = Some((point, congestion));
            }
        }
    }
    let point = best.map_or(v2(0.0, 0.0), |(pt, _)| pt);
    if (me.pos - point).norm() < GET_OPEN_BUFFER {
        skills::turn_body_to_point(p, me, v.ball.pos, 1)
    } else {
        skills::move_to_pos(p, me, point, WHEN_TO_TURN_DEG, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view<'a>(
        p: &'a Params,
        ball: &'a Ball,
        keepers: &'a [Player],
        takers: &'a [Player],
        pred: &'a mut Predictions,
    ) -> KeeperView<'a> {
        pred.update(p, ball, keepers, takers);
        KeeperView {
            p,
            ball,
            keepers,
            takers,
            pred,
            field: 40.0,
            hold_distance: 5.0,
            intercept: InterceptModel::Bounded,
            follow_through: FollowThrough::Keeper,
            cycle: 10,
            sure: true,
            known: [true; MAX_KEEPERS],
        }
    }

    fn at(x: f64, y: f64) -> Player {
        Player {
            pos: v2(x, y),
            ..Player::default()
        }
    }

    #[test]
    fn holds_when_no_taker_is_near_and_passes_to_the_open_teammate_under_pressure() {
        let p = Params::v15().noiseless();
        let ball = Ball {
            pos: v2(0.8, 0.0),
            ..Ball::default()
        };
        let keepers = [at(0.0, 0.0), at(10.0, 0.0), at(0.0, 10.0)];
        let far = [at(-10.0, -10.0), at(-12.0, -10.0)];
        let mut pred = Predictions::default();
        assert_eq!(
            hand_coded_choice(&view(&p, &ball, &keepers, &far, &mut pred)),
            None
        );

        // A taker presses the holder and another covers keeper 1: pass to keeper 2 (the
        // second closest to the holder, rank 2).
        let near = [at(2.0, -2.0), at(8.0, 0.0)];
        let mut pred = Predictions::default();
        let v = view(&p, &ball, &keepers, &near, &mut pred);
        assert_eq!(hand_coded_choice(&v), Some(2));
        let mut memory = KeeperMemory::default();
        assert!(matches!(decide(&v, 0, &mut memory).0, Command::Kick { .. }));
        assert_eq!(memory.pass, Some((2, 10)));
    }

    /// keepaway's `keeperWithBall`: a pass in progress goes on by its rank among the holder's
    /// teammates by distance, re-resolved every cycle, and an unsure holder holds even
    /// mid-pass; the default carries the pass on to the keeper of its first kick.
    #[test]
    fn rank_follow_through_re_resolves_the_pass_and_an_unsure_holder_holds() {
        let p = Params::v15().noiseless();
        let ball = Ball {
            pos: v2(0.8, 0.0),
            ..Ball::default()
        };
        let near = [at(2.0, -2.0), at(8.0, 0.0)];
        // Cycle 11 of a pass to rank 2 (keeper 2) begun at cycle 10; keeper 1 has moved away,
        // so rank 2 is now keeper 1.
        let keepers = [at(0.0, 0.0), at(0.0, 25.0), at(0.0, 10.0)];
        let mut pred = Predictions::default();
        let base = view(&p, &ball, &keepers, &near, &mut pred);
        let pass_to = |k: usize| {
            skills::kick_to(
                &p,
                &keepers[0],
                &ball,
                &near,
                keepers[k].pos,
                PASS_END_SPEED,
            )
        };
        let hold = skills::hold_ball(&p, &keepers[0], &ball, &near, 0.7, KEEPER_FACE);
        assert_ne!(pass_to(1), pass_to(2));
        for (follow_through, sure, command, remembered) in [
            (FollowThrough::Keeper, true, pass_to(2), Some((2, 11))),
            (FollowThrough::Rank, true, pass_to(1), Some((2, 11))),
            (FollowThrough::Keeper, false, pass_to(2), Some((2, 11))),
            (FollowThrough::Rank, false, hold, None),
        ] {
            let v = KeeperView {
                follow_through,
                sure,
                cycle: 11,
                ..base
            };
            let mut memory = KeeperMemory {
                pass: Some((2, 10)),
                ..KeeperMemory::default()
            };
            assert_eq!(
                decide(&v, 0, &mut memory).0,
                command,
                "{follow_through:?} {sure}"
            );
            assert_eq!(memory.pass, remembered, "{follow_through:?} {sure}");
        }
    }
}
