//! Takers: the keepaway framework's hand-coded takers (`KeepawayPlayer::taker`, spec §2.4)
//! and the execution of a learning taker's macro action (spec §3.2, §7.9).

use crate::sim::commands::{Command, tackle_fail_probability};
use crate::sim::config::InterceptModel;
use crate::sim::geom::{V2, in_cone};
use crate::sim::params::Params;
use crate::sim::perception::Look;
use crate::sim::physics::{Ball, Player};
use crate::sim::prediction::{CONE_WIDTH, Predictions};
use crate::sim::skills;
use aarl_protocol::MAX_TAKERS;
use serde::{Deserialize, Serialize};

/// The point a holding taker turns its body to: the goal it attacks, seen in its own
/// (mirrored) frame by the framework, i.e. the left end of the pitch.
pub const TAKER_FACE: V2 = V2::new(-52.5, 0.0);

/// The state a taker decision reads.
#[derive(Debug, Clone, Copy)]
pub struct TakerView<'a> {
    pub p: &'a Params,
    pub ball: &'a Ball,
    pub keepers: &'a [Player],
    pub takers: &'a [Player],
    pub pred: &'a Predictions,
    pub intercept: InterceptModel,
    pub cycle: u64,
    /// Which teammates the taker's questions count (`[world] player_queries`; all but with
    /// `"confident"`, where `keepers` holds only the confident keepers too).
    pub known: [bool; MAX_TAKERS],
}

/// Takers play on the right, so the framework's 0° in their (mirrored) frame is global 180°.
const TAKER_ZERO_DEG: f64 = std::f64::consts::PI;

/// A learning taker's macro action with its target resolved at the decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Macro {
    #[default]
    TackleBall,
    /// Mark the keeper with this id (resolved from the rank `p` at the decision).
    MarkKeeper(usize),
}

/// Whether taker `t` has the ball kickable and is the closest taker to it: then it keeps
/// the ball with `holdBall(0.3)` instead of following its policy.
fn holds(v: &TakerView<'_>, t: usize) -> bool {
    (v.ball.pos - v.takers[t].pos).norm() < v.p.kickable_area() && closest_taker(v) == t
}

fn all_known(v: &TakerView<'_>) -> bool {
    v.known[..v.takers.len()].iter().all(|&k| k)
}

/// The taker closest to the ball among those I know (`getClosestInSetTo(TEAMMATES, BALL)`
/// over the confident ones; I am always among them).
fn closest_taker(v: &TakerView<'_>) -> usize {
    if all_known(v) {
        return v.pred.takers_by_ball[0];
    }
    let mut best = (0, f64::INFINITY);
    for (t, pl) in v.takers.iter().enumerate().filter(|&(t, _)| v.known[t]) {
        let d = (pl.pos - v.ball.pos).norm_squared();
        if d < best.1 {
            best = (t, d);
        }
    }
    best.0
}

/// The takers' ranks by distance to the ball for the marking rule: `sortClosestTo` sorts
/// them only when it knows every one of them, and otherwise leaves them in number order.
fn ranked(v: &TakerView<'_>) -> [usize; MAX_TAKERS] {
    if all_known(v) {
        v.pred.takers_by_ball
    } else {
        std::array::from_fn(|t| t)
    }
}

fn hold(v: &TakerView<'_>, t: usize) -> Command {
    skills::hold_ball(v.p, &v.takers[t], v.ball, v.keepers, 0.3, TAKER_FACE)
}

/// `markMostOpenOpponent(withBall)`: the keeper with the fewest takers in the pass cone
/// from `with_ball`; on ties the highest id, as the framework visits opponents from the
/// highest number down (`iterateObjectStart`'s default) and keeps the first strictly better
/// one. The ball holder itself counts (0 takers in its cone), a quirk kept here.
pub fn most_open_keeper(v: &TakerView<'_>, with_ball: usize) -> usize {
    let from = v.keepers[with_ball].pos;
    let mut best = (with_ball, usize::MAX);
    for (k, keeper) in v.keepers.iter().enumerate().rev() {
        let n = v
            .takers
            .iter()
            .zip(&v.known)
            .filter(|&(t, &known)| known && in_cone(CONE_WIDTH, from, keeper.pos, t.pos))
            .count();
        if n < best.1 {
            best = (k, n);
        }
    }
    best.0
}

/// The framework's hand-coded taker: keep the ball if I have it; the two closest chase (with
/// more than two takers the rest mark the most open keeper); don't disturb a teammate who
/// has the ball. With the command, where it turns its neck (`KeepawayPlayer::taker`).
pub fn keepaway(
    v: &TakerView<'_>,
    t: usize,
    memory: &mut skills::InterceptMemory,
) -> (Command, Look) {
    let p = v.p;
    let me = &v.takers[t];
    if holds(v, t) {
        return (hold(v, t), Look::Keep);
    }
    let n = v.takers.len();
    let ranks = ranked(v);
    if n > 2 && ranks[0] != t && ranks[1] != t {
        let k = most_open_keeper(v, v.pred.fastest_keeper);
        return (
            skills::mark(p, me, v.keepers[k].pos, v.ball.pos),
            Look::At(v.ball.pos),
        );
    }
    // The closest player to the ball, if a teammate within kickable distance: just face it.
    let ka = p.kickable_area();
    let closest_keeper = v
        .keepers
        .iter()
        .map(|k| (k.pos - v.ball.pos).norm())
        .fold(f64::INFINITY, f64::min);
    let other = closest_taker(v);
    let other_dist = (v.takers[other].pos - v.ball.pos).norm();
    if other != t && other_dist < ka && other_dist <= closest_keeper {
        let turn = skills::turn_body_to_point(p, me, v.pred.ball_at(1), 1);
        return (turn, Look::Body);
    }
    (intercept(v, t, memory), Look::At(v.ball.pos))
}

/// Taker `t` going for the ball with the configured interception skill.
fn intercept(v: &TakerView<'_>, t: usize, memory: &mut skills::InterceptMemory) -> Command {
    let cycles = (v.pred.taker_cycles[t], v.pred.fastest_keeper_cycles());
    let me = &v.takers[t];
    skills::intercept_with(
        v.intercept,
        v.p,
        me,
        v.pred,
        cycles,
        (TAKER_ZERO_DEG, v.keepers),
        v.cycle,
        memory,
    )
}

/// A learning taker executing its macro action this cycle, with the holdBall override.
/// With `use_tackle`, TackleBall tackles when the tackle could succeed.
pub fn learning(
    v: &TakerView<'_>,
    t: usize,
    action: Macro,
    use_tackle: bool,
    memory: &mut skills::InterceptMemory,
) -> Command {
    let p = v.p;
    let me = &v.takers[t];
    if holds(v, t) {
        return hold(v, t);
    }
    match action {
        Macro::TackleBall => {
            if use_tackle && tackle_fail_probability(p, me, v.ball.pos) < 1.0 {
                Command::Tackle { arg: 0.0 }
            } else {
                intercept(v, t, memory)
            }
        }
        Macro::MarkKeeper(k) => skills::mark(p, me, v.keepers[k].pos, v.ball.pos),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::v2;

    /// With `player_queries = "confident"`, a taker that does not know a teammate leaves the
    /// takers in number order (`sortClosestTo` fails): the third taker chases although it is
    /// among the two closest, and the unknown teammate does not count as the one who has
    /// the ball.
    #[test]
    fn a_taker_unsure_of_a_teammate_ranks_the_takers_by_number() {
        let p = Params::v15().noiseless();
        let ball = Ball {
            pos: v2(0.0, 0.0),
            ..Ball::default()
        };
        let keepers = [
            Player::at(-10.0, -10.0),
            Player::at(10.0, -10.0),
            Player::at(-10.0, 10.0),
            Player::at(10.0, 10.0),
        ];
        // Taker 0 has the ball at its feet; takers 1 far, 2 near.
        let takers = [
            Player::at(0.5, 0.0),
            Player::at(-15.0, 15.0),
            Player::at(3.0, 0.0),
        ];
        let mut pred = Predictions::default();
        pred.update(&p, &ball, &keepers, &takers);
        let all = TakerView {
            p: &p,
            ball: &ball,
            keepers: &keepers,
            takers: &takers,
            pred: &pred,
            intercept: InterceptModel::Framework,
            cycle: 0,
            known: [true; MAX_TAKERS],
        };
        let mut memory = skills::InterceptMemory::default();
        // Knowing everyone: taker 0 has it, so taker 2 (second closest) just faces the ball,
        // and taker 1 (third) marks.
        let face = skills::turn_body_to_point(&p, &takers[2], pred.ball_at(1), 1);
        assert_eq!(keepaway(&all, 2, &mut memory).0, face);
        assert!(matches!(keepaway(&all, 1, &mut memory).1, Look::At(_)));
        let k = most_open_keeper(&all, pred.fastest_keeper);
        let mark = skills::mark(&p, &takers[1], keepers[k].pos, ball.pos);
        assert_eq!(keepaway(&all, 1, &mut memory).0, mark);
        // Taker 2 does not know taker 0: ranks by number (0, 1, 2), so taker 2 is third and
        // marks; taker 1 (second by number) does not mark.
        let mut known = [true; MAX_TAKERS];
        known[0] = false;
        let unsure = TakerView { known, ..all };
        let k = most_open_keeper(&unsure, pred.fastest_keeper);
        let mark = skills::mark(&p, &takers[2], keepers[k].pos, ball.pos);
        assert_eq!(keepaway(&unsure, 2, &mut memory).0, mark);
        assert_ne!(keepaway(&unsure, 1, &mut memory).0, mark);
        // And the closest taker I know is then taker 2 itself.
        assert_eq!(closest_taker(&unsure), 2);
    }

    #[test]
    fn the_third_taker_marks_and_the_two_closest_chase() {
        let p = Params::v15().noiseless();
        let ball = Ball {
            pos: v2(0.8, 0.0),
            ..Ball::default()
        };
        let keepers = [
            Player::at(0.0, 0.0),
            Player::at(10.0, 0.0),
            Player::at(0.0, 10.0),
            Player::at(-10.0, 0.0),
        ];
        // Takers 0 and 1 near the ball, taker 2 far; taker 0 blocks the lane to keeper 1.
        let takers = [
            Player::at(5.0, 0.5),
            Player::at(3.0, -3.0),
            Player::at(-15.0, -15.0),
        ];
        let mut pred = Predictions::default();
        pred.update(&p, &ball, &keepers, &takers);
        let v = TakerView {
            p: &p,
            ball: &ball,
            keepers: &keepers,
            takers: &takers,
            pred: &pred,
            intercept: InterceptModel::Bounded,
            cycle: 0,
            known: [true; MAX_TAKERS],
        };
        let mut memory = skills::InterceptMemory::default();
        assert_eq!(pred.fastest_keeper, 0);
        // Keepers 0 (the holder: its own "cone" is empty), 2 and 3 have no taker in their
        // lane; the framework visits the highest number first and keeps it.
        assert_eq!(most_open_keeper(&v, 0), 3);
        assert_eq!(
            keepaway(&v, 2, &mut memory).0,
            skills::mark(&p, &takers[2], keepers[3].pos, ball.pos)
        );
        assert_eq!(
            keepaway(&v, 1, &mut memory).0,
            skills::intercept_bounded(
                &p,
                &takers[1],
                &pred,
                pred.taker_cycles[1],
                pred.fastest_keeper_cycles()
            )
        );
    }
}
