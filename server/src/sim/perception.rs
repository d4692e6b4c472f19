//! What a hand-coded player knows: the keepaway framework's world model built from rcssserver's
//! `see` and `hear` messages, instead of the exact state (testbed spec §1.8; what the
//! framework does is in docs/fidelity/upstream-notes.md §5). Each player keeps its own
//! [`WorldModel`]; the decision code then runs on the model's picture of the field.
//!
//! Modelled, with the upstream source of each rule:
//! - **Cadence.** rcssserver sends a `see` every 150 ms (normal view, `SyncTimer`) and the
//!   player thinks 80 ms into each 100 ms cycle (`synch_offset = 80`), so a fresh `see` is there
//!   in 2 of 3 cycles; each player's phase is its own (drawn once). With `visible_angle = 720`
//!   every object is in view.
//! - **Quantisation** (`VisualSenderPlayerV1`): distances log-quantised (`calcQuantDist`, step
//!   0.1), directions to 1° ([`crate::sim::observe`]); velocities from change info.
//! - **Missing information** (the same sender): the ball's change info (velocity) is missing
//!   with probability `(d − 20)/(40 − 20)` (`unum_far_length`, `unum_too_far_length`), and then
//!   the model's old velocity keeps decaying (`WorldModel::calculateStateBall`, "vel ball not
//!   updated"); a player's uniform number is missing with probability `(d − 20)/20`, and an
//!   unnamed player only refreshes the model's entry for it when that entry is confident and
//!   within 7.5 m (`mapUnknownPlayers`, `dPlayerDistTolerance`).
//! - **Between sights** (`WorldModel::updateAfterSenseMessage`): objects move on by their
//!   believed velocity; the player's own kick is added to the ball (`processLastCommand`).
//! - **Hearing** (`KeepawayPlayer::makeSayMessage`, `hear_max = 1`): each cycle a player hears
//!   one teammate within 50 m (`audio_cut_dist`), who tells its own position and the ball
//!   when it saw it this cycle from within 20 m.
//! - **Confidence** `1 − age/100` (`Object::getConfidence`); the decisions use the thresholds
//!   0.88 for players and 0.90 for the ball (`PlayerSettings`). At each reset the referee's
//!   `training` message wipes the model (`WorldModel::resetEpisode`): nothing is known until
//!   the next `see`.
//!
//! Not modelled: the observer's own position error (it triangulates from flags at 0.01 steps),
//! body directions of others beyond what the `see` gives, and the opponents' say messages.

use crate::sim::commands::kick_rate_for;
use crate::sim::geom::{V2, polar};
use crate::sim::observe::{quantize_point, quantize_velocity};
use crate::sim::params::Params;
use crate::sim::physics::{Ball, Player};
use aarl_protocol::{MAX_KEEPERS, MAX_TAKERS};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Confidence below which the framework treats a player as unknown (`dPlayerConfThr`).
pub const PLAYER_CONF: f64 = 0.88;
/// Confidence below which it searches for the ball (`dBallConfThr`).
pub const BALL_CONF: f64 = 0.90;
/// `unum_far_length` and `unum_too_far_length`: beyond the first, numbers and ball velocities
/// go missing more and more often; beyond the second, always.
const FAR: f64 = 20.0;
const TOO_FAR: f64 = 40.0;
/// `dPlayerDistTolerance` of `mapUnknownPlayers`.
const MAP_TOLERANCE: f64 = 7.5;
/// `audio_cut_dist`.
const AUDIO_CUT: f64 = 50.0;
/// A cycle long before any episode: confidence 0.
const NEVER: i64 = i64::MIN / 2;

/// What the model believes of one object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Belief {
    pub pos: V2,
    pub vel: V2,
    pub body: f64,
    /// Cycle of the last sight (or message) of this object.
    pub seen: i64,
    /// Cycle its velocity was last seen or told.
    pub vel_seen: i64,
}

impl Default for Belief {
    fn default() -> Self {
        Belief {
            pos: V2::zeros(),
            vel: V2::zeros(),
            body: 0.0,
            seen: NEVER,
            vel_seen: NEVER,
        }
    }
}

impl Belief {
    /// `Object::getConfidence`: 1 when seen this cycle, 0 after 100 cycles.
    pub fn confidence(&self, cycle: u64) -> f64 {
        (1.0 - (cycle as i64 - self.seen) as f64 / 100.0).clamp(0.0, 1.0)
    }
}

/// Which side a player is on and its index there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Me {
    Keeper(usize),
    Taker(usize),
}

/// One player's world model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldModel {
    pub ball: Belief,
    pub keepers: [Belief; MAX_KEEPERS],
    pub takers: [Belief; MAX_TAKERS],
    /// Cycles `c` with `c % 3 == phase` bring no fresh `see`.
    pub phase: u8,
}

impl WorldModel {
    pub fn new(phase: u8) -> WorldModel {
        WorldModel {
            ball: Belief::default(),
            keepers: [Belief::default(); MAX_KEEPERS],
            takers: [Belief::default(); MAX_TAKERS],
            phase: phase % 3,
        }
    }

    /// The referee's `training` message at a reset (`WorldModel::resetEpisode`): every object
    /// is marked as not seen, so every confidence is 0 (the beliefs themselves stay).
    pub fn wipe(&mut self) {
        for b in std::iter::once(&mut self.ball)
            .chain(self.keepers.iter_mut())
            .chain(self.takers.iter_mut())
        {
            b.seen = NEVER;
            b.vel_seen = NEVER;
        }
    }

    /// Whether a `see` arrives before this cycle's decision.
    pub fn sees(&self, cycle: u64) -> bool {
        cycle % 3 != u64::from(self.phase)
    }

    /// Moves every belief on by one cycle (objects keep their believed velocities).
    fn predict(&mut self, p: &Params) {
        self.ball.pos += self.ball.vel;
        self.ball.vel *= p.ball_decay;
        for b in self.keepers.iter_mut().chain(self.takers.iter_mut()) {
            b.pos += b.vel;
            b.vel *= p.player_decay;
        }
    }

    /// This cycle's update for `me`, from the true state (after the world stepped).
    #[allow(
        clippy::too_many_arguments,
        reason = "the true state, who observes, and the observer's own stream"
    )]
    pub fn update(
        &mut self,
        p: &Params,
        me: Me,
        ball: &Ball,
        keepers: &[Player],
        takers: &[Player],
        cycle: u64,
        rng: &mut Pcg64Mcg,
    ) {
        let c = cycle as i64;
        let self_pl = match me {
            Me::Keeper(k) => keepers[k],
            Me::Taker(t) => takers[t],
        };
        self.predict(p);
        let own = Belief {
            pos: self_pl.pos,
            vel: self_pl.vel,
            body: self_pl.body,
            seen: c,
            vel_seen: c,
        };
        match me {
            Me::Keeper(k) => self.keepers[k] = own,
            Me::Taker(t) => self.takers[t] = own,
        }
        if !self.sees(cycle) {
            return;
        }
        let o = self_pl.pos;
        // The ball: position always; velocity only with its change info.
        let d = (ball.pos - o).norm();
        self.ball.pos = quantize_point(o, ball.pos);
        if !rng.random_bool(missing(d)) {
            self.ball.vel = quantize_velocity(ball.vel);
            self.ball.vel_seen = c;
        }
        self.ball.seen = c;
        for (k, pl) in keepers.iter().enumerate() {
            if me != Me::Keeper(k) {
                see_player(&mut self.keepers[k], o, pl, c, rng);
            }
        }
        for (t, pl) in takers.iter().enumerate() {
            if me != Me::Taker(t) {
                see_player(&mut self.takers[t], o, pl, c, rng);
            }
        }
        // calculateStateBall: an opponent at the ball and I am not: it is being stopped.
        let opponents: &[Player] = match me {
            Me::Keeper(_) => takers,
            Me::Taker(_) => keepers,
        };
        let ka = p.kickable_area();
        if (ball.pos - o).norm() > ka && opponents.iter().any(|x| (x.pos - ball.pos).norm() < ka) {
            self.ball.vel = V2::zeros();
        }
    }

    /// A teammate's say message: its own position, and the ball if it saw it from near. The
    /// told ball fills in what this cycle's own sight lacked (its velocity, or all of it).
    pub fn hear(&mut self, from: Me, sender: &Player, ball: Option<&Ball>, cycle: u64) {
        let c = cycle as i64;
        let teammate = match from {
            Me::Keeper(k) => &mut self.keepers[k],
            Me::Taker(t) => &mut self.takers[t],
        };
        *teammate = Belief {
            pos: sender.pos,
            vel: sender.vel,
            body: sender.body,
            seen: c,
            vel_seen: c,
        };
        if let Some(b) = ball {
            if self.ball.seen < c {
                self.ball.pos = b.pos;
                self.ball.seen = c;
            }
            if self.ball.vel_seen < c {
                self.ball.vel = b.vel;
                self.ball.vel_seen = c;
            }
        }
    }

    /// My own kick (`dir` in degrees from the body, as in the command), known from the command
    /// I sent (`processLastCommand`), without its noise.
    pub fn kicked(&mut self, p: &Params, me: &Player, ball: &Ball, power: f64, dir: f64) {
        let rate = kick_rate_for(p, me, ball);
        let mut vel = self.ball.vel
            + polar(
                rate * power.clamp(0.0, p.max_power),
                me.body + dir.to_radians(),
            );
        let speed = vel.norm();
        if speed > p.ball_speed_max {
            vel *= p.ball_speed_max / speed;
        }
        self.ball.vel = vel;
    }

    /// The field as this model pictures it, for the decision code: beliefs as bodies (a
    /// player it never saw stands where the belief says, at the origin).
    pub fn picture(&self, n: usize) -> (Ball, [Player; MAX_KEEPERS], [Player; MAX_TAKERS]) {
        let player = |b: &Belief| Player {
            pos: b.pos,
            vel: b.vel,
            body: b.body,
            ..Player::default()
        };
        let mut keepers = [Player::default(); MAX_KEEPERS];
        let mut takers = [Player::default(); MAX_TAKERS];
        for (k, b) in self.keepers[..=n].iter().enumerate() {
            keepers[k] = player(b);
        }
        for (t, b) in self.takers[..n].iter().enumerate() {
            takers[t] = player(b);
        }
        let ball = Ball {
            pos: self.ball.pos,
            vel: self.ball.vel,
            ..Ball::default()
        };
        (ball, keepers, takers)
    }

    /// Whether every player of the first `n + 1` keepers and `n` takers is known well enough
    /// for `sortClosestTo` (else `keeperStateVars` fails and the holder just holds).
    pub fn all_players_confident(&self, n: usize, cycle: u64) -> bool {
        self.keepers[..=n]
            .iter()
            .chain(&self.takers[..n])
            .all(|b| b.confidence(cycle) >= PLAYER_CONF)
    }
}

/// Probability that the change info (or the number) of an object `d` away is missing.
fn missing(d: f64) -> f64 {
    ((d - FAR) / (TOO_FAR - FAR)).clamp(0.0, 1.0)
}

/// One player in a `see`: named (position, velocity, body) when its number comes with it;
/// else it only refreshes a confident belief nearby (`mapUnknownPlayers`).
fn see_player(b: &mut Belief, observer: V2, pl: &Player, cycle: i64, rng: &mut Pcg64Mcg) {
    let d = (pl.pos - observer).norm();
    let pos = quantize_point(observer, pl.pos);
    if !rng.random_bool(missing(d)) {
        *b = Belief {
            pos,
            vel: quantize_velocity(pl.vel),
            body: pl.body.to_degrees().round_ties_even().to_radians(),
            seen: cycle,
            vel_seen: cycle,
        };
    } else if b.confidence(cycle as u64) >= PLAYER_CONF && (b.pos - pos).norm() < MAP_TOLERANCE {
        b.pos = pos;
        b.seen = cycle;
    }
}

/// Whom each player hears this cycle: one teammate within [`AUDIO_CUT`] of it, drawn
/// uniformly (`None` when nobody is in range).
pub fn heard(team: &[Player], listener: usize, rng: &mut Pcg64Mcg) -> Option<usize> {
    let me = team[listener].pos;
    let in_range = |j: &usize| *j != listener && (team[*j].pos - me).norm() <= AUDIO_CUT;
    let count = (0..team.len()).filter(in_range).count();
    if count == 0 {
        return None;
    }
    let pick = rng.random_range(0..count);
    (0..team.len()).filter(in_range).nth(pick)
}

/// Whether a sender's say message carries the ball: seen this cycle from within 20 m.
pub fn says_ball(sender: &Player, ball: &Ball, sees: bool) -> bool {
    sees && (ball.pos - sender.pos).norm() < FAR
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::v2;
    use rand::SeedableRng;

    #[test]
    fn sights_come_in_two_of_three_cycles_and_confidence_decays() {
        let m = WorldModel::new(2);
        let seen: Vec<bool> = (0..6).map(|c| m.sees(c)).collect();
        assert_eq!(seen, [true, true, false, true, true, false]);
        let b = Belief {
            seen: 10,
            vel_seen: 10,
            ..Belief::default()
        };
        assert_eq!(b.confidence(10), 1.0);
        assert!((b.confidence(22) - 0.88).abs() < 1e-12);
        assert_eq!(Belief::default().confidence(5), 0.0);
    }

    #[test]
    fn near_objects_are_seen_far_ones_lose_their_details() {
        let p = Params::v15();
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let keepers = [
            Player::at(0.0, 0.0),
            Player::at(10.0, 0.0),
            Player::at(45.0, 0.0),
        ];
        let takers = [Player::at(5.0, 5.0), Player::at(-41.0, 0.0)];
        let ball = Ball {
            pos: v2(3.0, 0.0),
            vel: v2(1.0, 0.0),
            ..Ball::default()
        };
        let mut m = WorldModel::new(2);
        m.update(&p, Me::Keeper(0), &ball, &keepers, &takers, 0, &mut rng);
        assert_eq!(m.keepers[0].pos, keepers[0].pos, "myself, exactly");
        assert!((m.ball.pos - ball.pos).norm() < 0.2 && m.ball.vel.x > 0.9);
        assert!((m.keepers[1].pos - keepers[1].pos).norm() < 0.6);
        // Beyond 40 m a player is never named, and an unknown one is not mapped.
        assert_eq!(m.keepers[2].confidence(0), 0.0);
        assert_eq!(m.takers[1].confidence(0), 0.0);
        assert!(!m.all_players_confident(2, 0));
        // Between sights the ball moves on by its believed velocity.
        m.update(&p, Me::Keeper(0), &ball, &keepers, &takers, 2, &mut rng);
        assert!((m.ball.pos.x - (3.0 + 1.0)).abs() < 0.2);
        m.wipe();
        assert_eq!(m.ball.confidence(3), 0.0);
        m.hear(Me::Keeper(2), &keepers[2], Some(&ball), 3);
        assert_eq!(m.keepers[2].confidence(3), 1.0);
        assert_eq!(
            m.ball.pos, ball.pos,
            "the ball, told by a teammate who saw it"
        );
    }

    #[test]
    fn a_teammate_is_heard_within_fifty_metres() {
        let mut rng = Pcg64Mcg::seed_from_u64(2);
        let team = [
            Player::at(0.0, 0.0),
            Player::at(30.0, 0.0),
            Player::at(60.0, 0.0),
        ];
        for _ in 0..20 {
            assert_eq!(heard(&team, 0, &mut rng), Some(1));
        }
        assert_eq!(heard(&team[..1], 0, &mut rng), None);
    }
}
