//! What a hand-coded player knows: the keepaway framework's world model built from rcssserver's
//! `see` and `hear` messages, instead of the exact state (testbed spec §1.8; what the
//! framework does is in docs/fidelity/upstream-notes.md §5). Each player keeps its own
//! [`WorldModel`]; the decision code then runs on the model's picture of the field.
//!
//! Modelled, with the upstream source of each rule:
//! - **Cadence.** rcssserver's synch timer (`SyncTimer::run`) sends visuals on 37.5 ms ticks and
//!   a player with the normal view every 4th tick, with `think` 80 ms into each 100 ms cycle
//!   (`synch_offset = 80`): in 3 of the 4 tick phases a fresh `see` is there in 2 of 3 cycles, in
//!   the fourth in 1 of 3, its other sight coming just after a decision
//!   ([`WorldModel::sees`]). Each player's phase is its own (drawn once). With
//!   `visible_angle = 720` every object is in view.
//! - **Quantisation** (`VisualSenderPlayerV1`): distances log-quantised (`calcQuantDist`, step
//!   0.1), directions to 1° ([`crate::sim::observe`]); velocities from change info, as
//!   rcssserver quantises it (`calcVel`: the radial part to 2 % of the distance, the angular
//!   rate to 0.1°/cycle) and the framework reads it back (`calculateVelocityDynamicObject`,
//!   `calculateStateBall`'s averaging; [`crate::sim::observe::change_info_velocity`]), or with
//!   `[world] seen_velocity = "rounded"` the true velocity to 0.01 m/cycle and 1°.
//! - **Missing information** (the same sender, by quantised distance): the ball's change info
//!   (velocity) is missing with probability `(d − 20)/(40 − 20)` (`unum_far_length`,
//!   `unum_too_far_length`), and then the model's old velocity keeps decaying
//!   (`WorldModel::calculateStateBall`, "vel ball not updated"); a player's team name is
//!   missing with probability `(d − 40)/(60 − 40)` (`team_far_length`, `team_too_far_length`)
//!   and, when the team came, its number with probability `(d − 20)/20`.
//! - **Unnamed players** (tjpalmer/keepaway `WorldModelUpdate.cc`): the message lists the
//!   players in rcssserver's fixed order (left team by number, then right), so
//!   `processLastSeeMessage` bounds an unnamed player's number by its neighbours
//!   (`getMaxRangeUnknownPlayer`) and takes it as named when the bounds meet; a named sighting
//!   deletes the nearest entry that came from an unnamed one if it was this player
//!   (`processNewObjectInfo`); the rest go to `mapUnknownPlayers`: the nearest confident
//!   entry within 7.5 m that the player could have reached, else the first free entry of its
//!   team, and one without a team is an opponent when near or far beyond every candidate.
//! - **Between sights** (`WorldModel::updateAfterSenseMessage`): the player's own kick goes
//!   into the ball only once the server executed it (`processLastCommand`; `[world] own_kick =
//!   "performed"`, the default; `"sent"` adds it at once); the ball rolls on by its believed
//!   velocity and stops if it rolls to the nearest opponent, and the other players move as the
//!   framework guesses (`updateDynamicObjectForNextCycle`; `[world] unseen_ball_stop` and
//!   `unseen_players = "guessed"`, the defaults; without them every belief rolls on).
//! - **Hearing** (`KeepawayPlayer::makeSayMessage`, `WMBallInfo::process`, `hear_max = 1`):
//!   each cycle a player hears one teammate within 50 m (`audio_cut_dist`), after its own
//!   decision (rcssserver passes a `say` on when it arrives): the ball the sender saw this cycle
//!   from within 20 m, or its pass; the listener takes it only for a ball it never saw or more
//!   than 3 m away with old change info ([`WorldModel::hear`]). The sender's own position never
//!   lands: the framework decodes the message with the listener's number
//!   (`decodeStr(..., getPlayerNumber())` in `processPlayerMessage`), so `OurPos` names the
//!   listener and `processPerfectHearInfo` drops it (docs/fidelity/say-messages-2t.md).
//!   Optionally (off by default, measured neutral): the numbers as the framework's say-message
//!   library writes them, one of 73 characters each (`[world] say_encoding = "characters"`,
//!   [`BallReport::encoded`]), and the nearest opponent seen within 3 m (`OppPos`, `[world]
//!   say_opponent`, [`WorldModel::opponent_report`], [`WorldModel::hear_opponent`]), and the
//!   message taken in at the next `sense_body` update, as the framework's `updateAll` does
//!   (`[world] hear_at = "next-sense"`, [`WorldModel::pending`]).
//! - **Collisions, optionally** (`[world] sense_collision`; `updateAgentAndBallAfterSense`,
//!   `updateBallForCollision`): each `sense_body` compares my sensed velocity with the one my
//!   command should have given me ([`WorldModel::commanded`]); a stop or a reversal with the
//!   believed ball near is a collision, and with the ball nearer than any player the model puts
//!   it 0.2 m from me at −0.1 times its velocity, as rcssserver's collision did to the real one.
//! - **Confidence** `1 − age/100` (`Object::getConfidence`); the decisions use the thresholds
//!   0.88 for players and 0.90 for the ball (`PlayerSettings`). At each reset the referee's
//!   `training` message wipes the model (`WorldModel::resetEpisode`): nothing is known until
//!   the next `see`.
//!
//! Not modelled: the observer's own position error (the framework's particle filter over the
//! flags puts it a median 2.4 cm off, the same for everything seen in one `see`, so relative
//! vectors keep rcssserver's; docs/fidelity/analysis/self_localisation.py),
//! body directions of others beyond what the `see` gives, the framework's own intercept
//! features for the fastest opponent of its guesses (ours: [`interception_cycles_within`]) and
//! the opponents' say messages.

use crate::sim::commands::Command;
use crate::sim::commands::kick_rate_for;
use crate::sim::geom::{V2, dir, norm_angle, polar, rotate};
use crate::sim::observe::{change_info_velocity, quantize_point, quantize_velocity};
use crate::sim::params::Params;
use crate::sim::physics::{Ball, Player};
use crate::sim::prediction::{DashTable, HORIZON, UNREACHABLE, interception_cycles_within};
use crate::sim::skills;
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
/// `team_far_length` and `team_too_far_length`: beyond the first, team names go missing more
/// and more often; beyond the second, always.
const TEAM_FAR: f64 = 40.0;
const TEAM_TOO_FAR: f64 = 60.0;
/// `visible_distance`: an anonymous player this close is kept, as an opponent.
const VISIBLE_DISTANCE: f64 = 3.0;
/// `SoccerTypes::getHalfViewAngleValue(VA_NORMAL)`, degrees: the cone the agent believes it
/// sees (its `AgentObject` starts with normal width and the framework never changes it).
const FULL_HALF_VIEW: f64 = 45.0;
/// `maxneckang`, degrees.
const MAX_NECK: f64 = 90.0;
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
    /// `PlayerObject::isKnownPlayer`: the entry came from a sighting that named (or pinned)
    /// this player, not from a mapped or placed unnamed one.
    #[serde(default)]
    pub known: bool,
}

impl Default for Belief {
    fn default() -> Self {
        Belief {
            pos: V2::zeros(),
            vel: V2::zeros(),
            body: 0.0,
            seen: NEVER,
            vel_seen: NEVER,
            known: false,
        }
    }
}

impl Belief {
    /// `Object::getConfidence`: 1 when seen this cycle, 0 after 100 cycles.
    pub fn confidence(&self, cycle: u64) -> f64 {
        (1.0 - (cycle as i64 - self.seen) as f64 / 100.0).clamp(0.0, 1.0)
    }
}

/// Which players a model knows well enough to count them in a question about the others
/// (`[world] player_queries = "confident"`): confidence at least [`PLAYER_CONF`], as
/// `iterateObjectNext` asks (tjpalmer/keepaway `WorldModel.cc`). My own entry is always
/// confident (updated on every `sense_body`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Confident {
    pub keepers: [bool; MAX_KEEPERS],
    pub takers: [bool; MAX_TAKERS],
}

impl Confident {
    /// Every player: exact perception, or `player_queries = "every-belief"`.
    pub const ALL: Confident = Confident {
        keepers: [true; MAX_KEEPERS],
        takers: [true; MAX_TAKERS],
    };
}

/// The players of `all` whose flag in `known` is set, in id order (the order the framework
/// iterates keeps its tie rules), with their count.
pub fn confident_only<const N: usize>(all: &[Player], known: &[bool; N]) -> ([Player; N], usize) {
    let mut out = [Player::default(); N];
    let mut n = 0;
    for (pl, _) in all.iter().zip(known).filter(|(_, k)| **k) {
        out[n] = *pl;
        n += 1;
    }
    (out, n)
}

/// Where a framework player turns its neck with its command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Look {
    /// `alignNeckWithBody`.
    Body,
    /// No neck command: the neck turns with the body.
    Keep,
    /// `turnNeckToObject` / `turnNeckToPoint`.
    At(V2),
}

/// The ball as a say message tells it (`BallInfo`): where it is and how fast, and how many
/// cycles the listener moves it on (1 for what the sender believes now, 0 for the ball after
/// the sender's pass kick, which is already a cycle ahead).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BallReport {
    pub pos: V2,
    pub vel: V2,
    pub ahead: u32,
}

impl BallReport {
    /// The report as a listener decodes it from the framework's say message
    /// ([`crate::sim::config::SayEncoding::Characters`]); `mirrored` for a taker, whose
    /// frame is the field turned half round.
    pub fn encoded(self, mirrored: bool) -> BallReport {
        BallReport {
            pos: say_point(self.pos, mirrored),
            vel: say_vector(self.vel, mirrored),
            ..self
        }
    }
}

/// What a listener takes from one say message: its ball part and its opponent part.
pub type SayMessage = (Option<BallReport>, Option<OpponentReport>);

/// The opponent a say message names (`OppPos`): its index on its side and where the sender
/// believes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OpponentReport {
    pub index: usize,
    pub pos: V2,
}

impl OpponentReport {
    /// As a listener decodes it from the framework's characters (see [`BallReport::encoded`]).
    pub fn encoded(self, mirrored: bool) -> OpponentReport {
        OpponentReport {
            pos: say_point(self.pos, mirrored),
            ..self
        }
    }
}

/// A position through the say message's characters, written in the sender's frame (a taker's
/// is the field turned half round) and read back in the same.
fn say_point(p: V2, mirrored: bool) -> V2 {
    let s = if mirrored { -1.0 } else { 1.0 };
    V2::new(
        s * say_coordinate(s * p.x, 53.0),
        s * say_coordinate(s * p.y, 34.0),
    )
}

/// A ball velocity through the say message's characters, as [`say_point`].
fn say_vector(v: V2, mirrored: bool) -> V2 {
    let s = if mirrored { -1.0 } else { 1.0 };
    V2::new(s * say_velocity(s * v.x), s * say_velocity(s * v.y))
}

/// Characters of the framework's say messages (`NUMCHARS`).
const SAY_CHARS: f32 = 73.0;

/// A position coordinate through one say-message character (`DataTypes::X` and `Y`, in
/// `float` as there): `(v + half) / (2·half) · 73` truncated to a character, below the range
/// the first and above it the last, then decoded as that character's lower edge.
fn say_coordinate(v: f64, half: f64) -> f64 {
    let (v, h) = (v as f32, half as f32);
    let i = ((v + h) / (2.0 * h) * SAY_CHARS)
        .clamp(0.0, SAY_CHARS - 1.0)
        .trunc();
    (f64::from(i / SAY_CHARS) * 2.0 * half - half) as f32 as f64
}

/// A velocity component through one say-message character (`DataTypes::dX` and `dY`: the
/// `float` component plus the `double` 2.7, handed to the encoder as a `float`).
fn say_velocity(v: f64) -> f64 {
    let v = f64::from(v as f32);
    let i = (((v + 2.7) / 5.4 * f64::from(SAY_CHARS)) as f32)
        .clamp(0.0, SAY_CHARS - 1.0)
        .trunc();
    (f64::from(i / SAY_CHARS) * 5.4 - 2.7) as f32 as f64
}

/// Which side a player is on and its index there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Me {
    Keeper(usize),
    Taker(usize),
}

impl Me {
    /// My own body in the true state.
    pub fn body_in(self, keepers: &[Player], takers: &[Player]) -> Player {
        match self {
            Me::Keeper(k) => keepers[k],
            Me::Taker(t) => takers[t],
        }
    }

    /// My index on my own side.
    fn index(self) -> usize {
        match self {
            Me::Keeper(i) | Me::Taker(i) => i,
        }
    }
}

/// One player's world model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldModel {
    pub ball: Belief,
    pub keepers: [Belief; MAX_KEEPERS],
    pub takers: [Belief; MAX_TAKERS],
    /// Which of the four visual ticks of rcssserver's synch timer my sights fall on
    /// ([`WorldModel::sees`]).
    pub phase: u8,
    /// My neck relative to my body (radians), as my last neck command left it.
    #[serde(default)]
    pub neck: f64,
    /// Where my last command should have taken me (position, velocity), for the collision
    /// check on the next `sense_body` (`updateAgentAndBallAfterSense`).
    #[serde(default)]
    pub expected: Option<(V2, V2)>,
    /// My body direction as my last command should have left it (noiseless), believed until
    /// my next sight.
    #[serde(default)]
    pub body_after: Option<f64>,
    /// `[world] player_queries = "confident"`: the ball-stop rule of `calculateStateBall`
    /// asks my beliefs (see [`WorldModel::see`]).
    #[serde(default)]
    pub confident_queries: bool,
    /// `[world] seen_velocity = "change-info"`: seen velocities as the framework reads
    /// rcssserver's change info (see [`WorldModel::see`]).
    #[serde(default)]
    pub change_info: bool,
    /// `[world] own_kick = "performed"`: my kicks wait for the next `sense_body`
    /// ([`WorldModel::kicked`]).
    #[serde(default)]
    pub performed_kicks: bool,
    /// With `performed_kicks`, the kick I sent this cycle, for the next `sense_body` to add to
    /// the ball if the server executed it ([`WorldModel::update`]).
    #[serde(default)]
    pub sent_kick: Option<SentKick>,
    /// `[world] unseen_ball_stop`: between sights, a believed ball that rolls into the reach
    /// of the opponent nearest to it stops (see [`WorldModel::update`]).
    #[serde(default)]
    pub unseen_ball_stop: bool,
    /// `[world] unseen_players = "guessed"`: between sights, the other players move as the
    /// framework guesses (see [`WorldModel::guess_moves`]).
    #[serde(default)]
    pub guess_players: bool,
    /// `[world] hear_at = "next-sense"`: the say message I heard after my last decision (its
    /// ball and opponent parts), kept for my next `sense_body` update to take in
    /// ([`WorldModel::update`]).
    #[serde(default)]
    pub pending: Option<SayMessage>,
}

/// A kick command as my world model keeps it until the next `sense_body` (`queuedCommands`):
/// where I was (as I believed), and its power and direction (degrees from the body).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SentKick {
    pub me: Player,
    pub power: f64,
    pub dir: f64,
}

impl WorldModel {
    pub fn new(phase: u8) -> WorldModel {
        WorldModel {
            ball: Belief::default(),
            keepers: [Belief::default(); MAX_KEEPERS],
            takers: [Belief::default(); MAX_TAKERS],
            phase: phase % 4,
            neck: 0.0,
            expected: None,
            body_after: None,
            confident_queries: false,
            change_info: false,
            performed_kicks: false,
            sent_kick: None,
            unseen_ball_stop: false,
            guess_players: false,
            pending: None,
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

    /// Whether a `see` arrives before this cycle's decision. rcssserver's `SyncTimer::run`
    /// sends visuals on 37.5 ms ticks (at 40, 80, 120, 150, 190, 230, 270 and 300 ms of its
    /// 300 ms period; steps at 100, 200, 300; `think` at 80, 180, 280) and a player with the
    /// normal view every 4th tick, so its two sights per period fall on ticks `phase` and
    /// `phase + 4`: phases 1–3 see before the decision in 2 of 3 cycles, phase 0 in only the
    /// first, and its second sight (190 ms) comes after the decision of the second cycle
    /// ([`WorldModel::sees_late`]). Cycle `3k` is the period's first.
    pub fn sees(&self, cycle: u64) -> bool {
        match (self.phase, cycle % 3) {
            (0, k) => k == 0,
            (1, k) => k != 1,
            (2, k) => k != 0,
            (_, k) => k != 2,
        }
    }

    /// Whether this cycle's state reaches me in a `see` only after my decision (phase 0's
    /// second sight); it shapes the next decision, one cycle old.
    pub fn sees_late(&self, cycle: u64) -> bool {
        self.phase == 0 && cycle % 3 == 1
    }

    /// Moves every belief on by one cycle (objects keep their believed velocities, or with
    /// `[world] unseen_players = "guessed"` move as [`WorldModel::guess_moves`] says). With
    /// `ball_stop` (`[world] unseen_ball_stop`, a ball my own kick did not just move), the
    /// framework's guess for the ball (tjpalmer/keepaway `WorldModelUpdate.cc`,
    /// `updateDynamicObjectForNextCycle`): if it rolls into the kickable distance of the
    /// confident opponent that was nearest to it, that opponent has it and it stops.
    fn predict(&mut self, p: &Params, (me, cycle): (Me, u64), ball_stop: bool) {
        let before = self.ball.pos;
        self.ball.pos += self.ball.vel;
        self.ball.vel *= p.ball_decay;
        if ball_stop {
            let opponents: &[Belief] = match me {
                Me::Keeper(_) => &self.takers,
                Me::Taker(_) => &self.keepers,
            };
            let nearest = opponents
                .iter()
                .filter(|b| b.confidence(cycle) >= PLAYER_CONF)
                .map(|b| ((b.pos - before).norm_squared(), b.pos))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((_, at)) = nearest
                && (self.ball.pos - at).norm() < p.kickable_area()
            {
                self.ball.vel = V2::zeros();
            }
        }
        if self.guess_players {
            self.guess_moves(p, me, cycle);
        } else {
            for b in self.keepers.iter_mut().chain(self.takers.iter_mut()) {
                b.pos += b.vel;
                b.vel *= p.player_decay;
            }
        }
    }

    /// The framework's guesses of how the other players move between sights (tjpalmer/keepaway
    /// `WorldModelUpdate.cc`, `updateAfterSenseMessage` over the confident players, then
    /// `updateDynamicObjectForNextCycle` for one cycle): an entry under confidence 0.88 stays
    /// where it is; a teammate rolls on by its velocity, except teammate 1, who stays; the
    /// opponent fastest to the (already moved) ball steps 0.3 m towards it; every other
    /// opponent steps 0.25 m (0.5 m when the ball moves faster than 1 m/cycle that way) along
    /// my half-field frame's x axis, the way the ball moves in x, or back when it does not
    /// move forward; opponents' velocities decay. The fastest opponent is the one with the
    /// fewest cycles by [`interception_cycles_within`] on my beliefs (the framework asks
    /// `getFastestInSetTo`, which runs its own intercept features), ties to the highest number.
    fn guess_moves(&mut self, p: &Params, me: Me, cycle: u64) {
        let ok = |b: &Belief| b.confidence(cycle) >= PLAYER_CONF;
        let (mut path, mut v) = ([self.ball.pos; HORIZON + 1], self.ball.vel);
        for i in 1..=HORIZON {
            path[i] = path[i - 1] + v;
            v *= p.ball_decay;
        }
        let (mates, opponents, frame_x) = match me {
            Me::Keeper(_) => (&mut self.keepers[..], &mut self.takers[..], 1.0),
            Me::Taker(_) => (&mut self.takers[..], &mut self.keepers[..], -1.0),
        };
        let mine = me.index();
        for (j, b) in mates.iter_mut().enumerate() {
            if j != 0 && j != mine && ok(b) {
                b.pos += b.vel;
                b.vel *= p.player_decay;
            }
        }
        // Nearest first, so each later search need not look past the best so far (the result is
        // the same as asking everybody to the horizon); ties go to the highest number.
        let mut order = [(0usize, 0.0f64); MAX_KEEPERS];
        let mut n = 0;
        for (j, b) in opponents.iter().enumerate().filter(|(_, b)| ok(b)) {
            order[n] = (j, (b.pos - self.ball.pos).norm_squared());
            n += 1;
        }
        order[..n].sort_unstable_by(|a, b| a.1.total_cmp(&b.1));
        let mut fastest = (None::<usize>, UNREACHABLE);
        let table = DashTable::new(p);
        for &(j, _) in &order[..n] {
            let b = &opponents[j];
            let body = Player {
                pos: b.pos,
                vel: b.vel,
                body: b.body,
                ..Player::default()
            };
            let limit = if fastest.1 == UNREACHABLE {
                HORIZON
            } else {
                fastest.1 as usize
            };
            let cycles = interception_cycles_within(p, &table, &body, &path, limit);
            let better = cycles < fastest.1
                || (cycles == fastest.1
                    && cycles != UNREACHABLE
                    && fastest.0.is_some_and(|f| j > f));
            if better {
                fastest = (Some(j), cycles);
            }
        }
        let ball_x = frame_x * self.ball.vel.x;
        let step = if ball_x > 0.0 {
            if ball_x > 1.0 { 0.5 } else { 0.25 }
        } else if ball_x < -1.0 {
            -0.5
        } else {
            -0.25
        };
        for (j, b) in opponents.iter_mut().enumerate().filter(|(_, b)| ok(b)) {
            if fastest.0 == Some(j) {
                b.pos += polar(0.3, dir(self.ball.pos - b.pos));
            } else {
                b.pos.x += frame_x * step;
            }
            b.vel *= p.player_decay;
        }
    }

    /// This cycle's update for `me` from the true state `(ball, keepers, takers)` after the world
    /// stepped (`updateAfterSenseMessage`, then the `see`); after a [`WorldModel::commanded`]
    /// (`[world] sense_collision`), the collision check on `sense_body` of
    /// `updateAgentAndBallAfterSense`. `last_kick`: whether my last command was a kick and,
    /// if so, whether the server executed it (the kick count of `sense_body`), for a
    /// [`WorldModel::kicked`] and the `unseen_ball_stop` guess.
    pub fn update(
        &mut self,
        p: &Params,
        me: Me,
        (ball, keepers, takers): (&Ball, &[Player], &[Player]),
        (cycle, last_kick): (u64, Option<bool>),
        rng: &mut Pcg64Mcg,
    ) {
        let c = cycle as i64;
        let self_pl = me.body_in(keepers, takers);
        // `updateAgentAndBallAfterSense`: a performed kick moves the ball on with the kick
        // (`updateBallAfterKick`, for a ball believed within kickable distance); otherwise
        // the ball rolls on by its believed velocity. With `own_kick = "sent"` the kick is in
        // the believed ball already, performed or not.
        let mut kicked = last_kick.is_some() && !self.performed_kicks;
        if let Some(k) = self.sent_kick.take()
            && last_kick == Some(true)
            && (self.ball.pos - k.me.pos).norm() < p.kickable_area()
        {
            let ball = Ball {
                pos: self.ball.pos,
                vel: self.ball.vel,
                accel: V2::zeros(),
            };
            self.ball.vel = kicked_vel(p, &k.me, &ball, self.ball.vel, k.power, k.dir);
            kicked = true;
        }
        self.predict(p, (me, cycle), self.unseen_ball_stop && !kicked);
        if let Some(expected) = self.expected.take() {
            self.sense_collision(p, me, expected, &self_pl, cycle);
        }
        // With `[world] own_body = "dead-reckoned"` ([`WorldModel::steered`]), my body direction
        // between sights is the one my last command should have given me, and the velocity
        // `sense_body` reports relative to my neck turns with it.
        let (body, vel) = match self.body_after.take() {
            Some(b) if !self.sees(cycle) => (b, rotate(self_pl.vel, b - self_pl.body)),
            _ => (self_pl.body, self_pl.vel),
        };
        let own = Belief {
            pos: self_pl.pos,
            vel,
            body,
            seen: c,
            vel_seen: c,
            known: true,
        };
        match me {
            Me::Keeper(k) => self.keepers[k] = own,
            Me::Taker(t) => self.takers[t] = own,
        }
        // `[world] hear_at = "next-sense"`: `updateAll` processes the stored message after the
        // `sense_body` update and before this cycle's `see`.
        if let Some(message) = self.pending.take() {
            self.take_in(&self_pl, me, message, cycle);
        }
        if self.sees(cycle) {
            self.see(p, me, (ball, keepers, takers), cycle, rng);
        }
    }

    /// `updateAgentAndBallAfterSense`'s collision check: my sensed velocity (`sense_body`,
    /// speed to 0.01 m/cycle, direction to 1°) against the one my command should have given
    /// me; a stop, or a velocity turned round and cut below a quarter with the believed ball
    /// near, is a collision, and if the ball is nearer than any player it was with the ball
    /// (`updateBallForCollision`: the ball 0.2 m from me, at −0.1 times its velocity).
    fn sense_collision(
        &mut self,
        p: &Params,
        me: Me,
        (pos, vel): (V2, V2),
        now: &Player,
        cycle: u64,
    ) {
        const EPSILON: f64 = 0.0001;
        let speed = (now.vel.norm() / 0.01).round() * 0.01;
        let sensed = polar(speed, dir(now.vel).to_degrees().round().to_radians());
        let d_ball = (self.ball.pos - pos).norm();
        let turned = |v: f64, s: f64| v.signum() != s.signum() || v.abs() < 0.08;
        let collided = (speed < EPSILON && vel.norm() > 0.01 && d_ball < 0.8)
            || (d_ball < p.player_size + p.ball_size && speed < EPSILON)
            || (d_ball < p.kickable_area() + 0.5
                && speed > EPSILON
                && turned(vel.x, sensed.x)
                && turned(vel.y, sensed.y)
                && speed < 0.25 * vel.norm());
        if !collided {
            return;
        }
        let mine = slot_of(me);
        let d_player = self
            .keepers
            .iter()
            .enumerate()
            .map(|(k, b)| (slot(Side::Keepers, k), b))
            .chain(
                self.takers
                    .iter()
                    .enumerate()
                    .map(|(t, b)| (slot(Side::Takers, t), b)),
            )
            .filter(|&(s, b)| s != mine && b.confidence(cycle) >= PLAYER_CONF)
            .map(|(_, b)| (b.pos - pos).norm())
            .fold(f64::INFINITY, f64::min);
        if d_ball < d_player {
            self.ball.pos = pos + polar(0.2, dir(self.ball.pos - pos));
            self.ball.vel *= -0.1;
        }
    }

    /// My body direction after this cycle's command as I believe it (the turn without its
    /// noise), for the next cycle when no sight comes (`[world] own_body = "dead-reckoned"`).
    pub fn steered(&mut self, p: &Params, me: &Player, cmd: Command) {
        self.body_after = Some(skills::after(p, me, cmd).body);
    }

    /// What my command of this cycle should do to me, for the next cycle's collision check
    /// (`predictStateAfterCommand` for a dash or turn; a kick leaves my state as it was).
    /// Called only with `[world] sense_collision`, so the check costs nothing otherwise.
    pub fn commanded(&mut self, p: &Params, me: &Player, cmd: Command) {
        self.expected = Some(match cmd {
            Command::Kick { .. } => (me.pos, me.vel),
            _ => {
                let next = skills::after(p, me, cmd);
                (next.pos, next.vel)
            }
        });
    }

    /// One `see` message of the true state `(ball, keepers, takers)` at `cycle`: before this
    /// cycle's decision ([`WorldModel::update`]) or, for the late phase, after it
    /// ([`WorldModel::sees_late`]).
    pub fn see(
        &mut self,
        p: &Params,
        me: Me,
        (ball, keepers, takers): (&Ball, &[Player], &[Player]),
        cycle: u64,
        rng: &mut Pcg64Mcg,
    ) {
        let c = cycle as i64;
        let self_pl = me.body_in(keepers, takers);
        let o = self_pl.pos;
        // The ball: position always; velocity only with its change info.
        self.ball.pos = quantize_point(o, ball.pos);
        if !rng.random_bool(missing((self.ball.pos - o).norm())) {
            self.ball.vel = if self.change_info {
                self.ball_from_change_info(p, &self_pl, ball)
            } else {
                quantize_velocity(ball.vel)
            };
            self.ball.vel_seen = c;
        }
        self.ball.seen = c;
        // `processLastSeeMessage`: the players in the message's order; a named one (or one
        // whose number its place in that order pins down) updates its entry at once, the rest
        // wait for `mapUnknownPlayers`, which runs after the whole message is parsed.
        let mut sights = [Sighting::default(); MAX_KEEPERS + MAX_TAKERS];
        let mut n_sights = 0;
        let everyone = keepers
            .iter()
            .enumerate()
            .map(|(k, pl)| (Side::Keepers, k, pl))
            .chain(
                takers
                    .iter()
                    .enumerate()
                    .map(|(t, pl)| (Side::Takers, t, pl)),
            );
        for (side, index, pl) in everyone {
            if side.of(me) == Some(index) {
                continue;
            }
            let pos = quantize_point(o, pl.pos);
            let qd = (pos - o).norm();
            // `sendHighPlayer`: the team name goes first, then the number.
            let team = !rng.random_bool(team_missing(qd));
            let named = team && !rng.random_bool(missing(qd));
            sights[n_sights] = Sighting {
                side,
                index,
                pos,
                qd,
                vel: if self.change_info {
                    let own = quantize_velocity(self_pl.vel);
                    let v = change_info_velocity(o, own, pl.pos, pl.vel, pos);
                    capped(
                        v,
                        (1.0 + p.player_rand) * p.player_speed_max,
                        p.player_speed_max,
                    )
                } else {
                    quantize_velocity(pl.vel)
                },
                body: pl.body.to_degrees().round_ties_even().to_radians(),
                named,
                team,
            };
            n_sights += 1;
        }
        let sights = &sights[..n_sights];
        let me_slot = slot_of(me);
        let mut unnamed = [(V2::zeros(), 0.0, None::<Side>); MAX_KEEPERS + MAX_TAKERS];
        let mut n_unnamed = 0;
        let mut obj_min = None;
        for (at, s) in sights.iter().enumerate() {
            if s.named {
                obj_min = Some(slot(s.side, s.index));
                let b = Belief {
                    pos: s.pos,
                    vel: s.vel,
                    body: s.body,
                    seen: c,
                    vel_seen: c,
                    known: true,
                };
                self.see_known(p, me, s.side, s.index, b, c);
                continue;
            }
            let parsed = s.team.then_some(s.side);
            let lo = next_min(obj_min, parsed, me_slot);
            obj_min = Some(lo);
            let hi = max_range(&sights[at + 1..], me_slot);
            let (side, index) = side_and_index(lo);
            if lo == hi && index < self.side(side).len() {
                // Pinned: a position only (no change info or body in a far player's sight);
                // `calculateStatePlayer` keeps the entry's velocity.
                let old = self.side(side)[index];
                let b = Belief {
                    pos: s.pos,
                    seen: c,
                    known: true,
                    ..old
                };
                self.see_known(p, me, side, index, b, c);
            } else {
                let team = if team_of(lo) == team_of(hi) {
                    Some(side)
                } else {
                    parsed
                };
                unnamed[n_unnamed] = (s.pos, s.qd, team);
                n_unnamed += 1;
            }
        }
        for &(pos, qd, team) in &unnamed[..n_unnamed] {
            self.map_unknown(p, me, pos, qd, team, c);
        }
        // calculateStateBall: an opponent at the ball and I am not: it is being stopped. The
        // framework asks it after the players' updates and before removeGhosts
        // (`updateAfterSeeMessage`), of its beliefs: the ball where it sees it, the confident
        // opponents where it believes them (`getNrInSetInCircle`), and so does
        // `player_queries = "confident"`; the default asks the true positions.
        let ka = p.kickable_area();
        if self.confident_queries {
            let b = self.ball.pos;
            let opponents: &[Belief] = match me {
                Me::Keeper(_) => &self.takers,
                Me::Taker(_) => &self.keepers,
            };
            let stopped = opponents
                .iter()
                .any(|x| x.confidence(cycle) >= PLAYER_CONF && (x.pos - b).norm() < ka);
            if (b - o).norm() > ka && stopped {
                self.ball.vel = V2::zeros();
            }
        }
        self.remove_ghosts(p, me, &self_pl, c);
        if !self.confident_queries {
            let opponents: &[Player] = match me {
                Me::Keeper(_) => takers,
                Me::Taker(_) => keepers,
            };
            let stopped = opponents.iter().any(|x| (x.pos - ball.pos).norm() < ka);
            if (ball.pos - o).norm() > ka && stopped {
                self.ball.vel = V2::zeros();
            }
        }
    }

    /// `calculateStateBall` with change info: the velocity it carries
    /// ([`change_info_velocity`], my own velocity as `sense_body` gives it), averaged with my
    /// predicted one when both axes are within `2 · ball_rand` of the predicted speed of it
    /// ("this has the best result for the ball"), and cut to `ball_speed_max` above
    /// `(1 + ball_rand) · ball_speed_max`.
    fn ball_from_change_info(&self, p: &Params, me: &Player, ball: &Ball) -> V2 {
        let own = quantize_velocity(me.vel);
        let seen = change_info_velocity(me.pos, own, ball.pos, ball.vel, self.ball.pos);
        let pred = self.ball.vel;
        let tol = 2.0 * p.ball_rand * pred.norm();
        let v = if (seen.x - pred.x).abs() <= tol && (seen.y - pred.y).abs() <= tol {
            (seen + pred) / 2.0
        } else {
            seen
        };
        capped(v, (1.0 + p.ball_rand) * p.ball_speed_max, p.ball_speed_max)
    }

    fn side(&mut self, side: Side) -> &mut [Belief] {
        match side {
            Side::Keepers => &mut self.keepers,
            Side::Takers => &mut self.takers,
        }
    }

    /// `removeGhosts`: an entry the agent should have seen in this `see` but did not refresh
    /// is gone. It judges "should have seen" by the view cone it believes it has: normal
    /// width (±45°, `SoccerTypes::getHalfViewAngleValue`) less 35 %, around the neck, although
    /// the server's `visible_angle` 720 shows everything; so an entry whose player came
    /// unnamed and was mapped elsewhere, or a stale copy in a spare slot, goes at once. A
    /// teammate's entry in that cone is deleted; an opponent's is deleted near the cone's
    /// axis and moved to the edge of the full cone (if the player could have got there) near
    /// its edge, and one within `visible_distance` is pushed out to it. Only confident
    /// entries are looked at (`iterateObjectStart`'s default threshold). The ball is always
    /// in the message here, so its rules never fire.
    fn remove_ghosts(&mut self, p: &Params, me: Me, self_pl: &Player, c: i64) {
        let half = FULL_HALF_VIEW.to_radians();
        let cone = half * (1.0 - 0.35);
        let neck = self_pl.body + self.neck;
        let o = self_pl.pos;
        let (mates, opps, mine) = match me {
            Me::Keeper(k) => (&mut self.keepers[..], &mut self.takers[..], k),
            Me::Taker(t) => (&mut self.takers[..], &mut self.keepers[..], t),
        };
        for b in opps.iter_mut() {
            if b.confidence(c as u64) < PLAYER_CONF || b.seen == c {
                continue;
            }
            let rel = norm_angle(dir(b.pos - o) - neck);
            if rel.abs() < cone {
                if rel.abs() + 20f64.to_radians() > cone {
                    let mut toward = dir(b.pos - o);
                    // Near the axis with body angles seen in the last 4 cycles (ours arrive
                    // with the velocity): use where its body points.
                    if norm_angle(toward - neck).abs() < 10f64.to_radians() && c - b.vel_seen < 4 {
                        toward = dir(b.pos + polar(2.0, b.body) - o);
                    }
                    let edge = if norm_angle(toward - neck) > 0.0 {
                        neck + half
                    } else {
                        neck - half
                    };
                    let moved = o + polar((b.pos - o).norm(), edge);
                    if (moved - b.pos).norm() < (c - b.seen) as f64 * p.player_speed_max {
                        b.pos = moved;
                    }
                } else {
                    b.seen = NEVER;
                    continue;
                }
            }
            let d = (b.pos - o).norm();
            if d < VISIBLE_DISTANCE {
                b.pos = o + polar(VISIBLE_DISTANCE, dir(b.pos - o));
            }
        }
        for (j, b) in mates.iter_mut().enumerate() {
            if j == mine || b.confidence(c as u64) < PLAYER_CONF || b.seen == c {
                continue;
            }
            if norm_angle(dir(b.pos - o) - neck).abs() < cone {
                b.seen = NEVER;
            }
        }
    }

    /// My neck command with this cycle's `cmd` (`turnNeckToObject`/`turnNeckToPoint` towards
    /// where I will be, within ±90° of my body; `alignNeckWithBody`; or none).
    pub fn turn_neck(&mut self, p: &Params, me: &Player, cmd: Command, look: Look) {
        match look {
            Look::Keep => {}
            Look::Body => self.neck = 0.0,
            Look::At(target) => {
                let next = skills::after(p, me, cmd);
                let want = norm_angle(dir(target - next.pos) - next.body);
                self.neck = want.clamp(-MAX_NECK.to_radians(), MAX_NECK.to_radians());
            }
        }
    }

    /// `processNewObjectInfo` for a player it knows: the entry takes the sighting, and the
    /// nearest entry of that team that came from an unnamed sighting (`isKnownPlayer` false)
    /// is deleted if it is within 7.5 m and the player could have got there: it was this one.
    /// Only confident entries are candidates (`iterateObjectStart`'s default threshold).
    fn see_known(&mut self, p: &Params, me: Me, side: Side, index: usize, b: Belief, c: i64) {
        let mine = side.of(me);
        let entries = self.side(side);
        entries[index] = b;
        let twin = entries
            .iter()
            .enumerate()
            .filter(|&(j, e)| Some(j) != mine && !e.known && e.confidence(c as u64) >= PLAYER_CONF)
            .map(|(j, e)| (j, (e.pos - b.pos).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((j, dist)) = twin {
            let travel = (c - entries[j].seen) as f64 * p.player_speed_max;
            if dist < MAP_TOLERANCE && dist < travel {
                entries[j].seen = NEVER;
            }
        }
    }

    /// `mapUnknownPlayers`: a sighting without a number refreshes the nearest confident
    /// entry not seen this cycle (of its team, when known) if that player can have got there;
    /// else one with a team fills that team's first entry below the confidence threshold
    /// (lowest number first: perhaps another player's, and when every real player is known,
    /// a spare slot, which no decision reads); one without a team is taken for an opponent
    /// when it is within `visible_distance` or more than 10 m beyond where the nearest
    /// candidate could have got, and else dropped. Entries filled this way are not "known".
    fn map_unknown(&mut self, p: &Params, me: Me, pos: V2, qd: f64, team: Option<Side>, c: i64) {
        let sides: &[Side] = match team {
            Some(Side::Keepers) => &[Side::Keepers],
            Some(Side::Takers) => &[Side::Takers],
            None => &[Side::Keepers, Side::Takers],
        };
        // The nearest candidate, its distance and how far it could have travelled since seen
        // (`getMaxTraveledDistance`; without a candidate upstream counts from time -1, hours
        // ago in a long run).
        let mut best: Option<(Side, usize, f64, f64)> = None;
        for &side in sides {
            let mine = side.of(me);
            for (j, b) in self.side(side).iter().enumerate() {
                if Some(j) == mine || b.confidence(c as u64) <= PLAYER_CONF || b.seen == c {
                    continue;
                }
                let dist = (b.pos - pos).norm();
                if best.is_none_or(|(_, _, bd, _)| dist < bd) {
                    let travel = (c - b.seen) as f64 * p.player_speed_max;
                    best = Some((side, j, dist, travel));
                }
            }
        }
        if let Some((side, j, dist, travel)) = best
            && dist < MAP_TOLERANCE
            && dist < travel + 2.0
        {
            let b = &mut self.side(side)[j];
            b.pos = pos;
            b.vel = V2::zeros();
            b.seen = c;
            b.known = false;
            return;
        }
        let side = match (team, me) {
            (Some(side), _) => side,
            (None, _)
                if qd >= VISIBLE_DISTANCE
                    && !best.is_some_and(|(_, _, dist, travel)| dist - travel > 10.0) =>
            {
                return;
            }
            (None, Me::Keeper(_)) => Side::Takers,
            (None, Me::Taker(_)) => Side::Keepers,
        };
        let mine = side.of(me);
        if let Some(b) = self
            .side(side)
            .iter_mut()
            .enumerate()
            .find(|(j, b)| Some(*j) != mine && b.confidence(c as u64) <= PLAYER_CONF)
            .map(|(_, b)| b)
        {
            *b = Belief {
                pos,
                vel: V2::zeros(),
                body: 0.0,
                seen: c,
                vel_seen: NEVER,
                known: false,
            };
        }
    }

    /// What my say message tells about the ball after I decided `cmd` this cycle
    /// (`KeepawayPlayer::makeSayMessage`): the ball if I saw it this cycle from within 20 m (with
    /// its change info) or within `visible_distance`, or if my kick sends it out of my reach.
    /// Kicking, I tell the ball after my kick when it is a pass (it ends more than the kickable
    /// distance + 0.2 m from where I will be), else where it lies, at rest.
    pub fn ball_report(
        &self,
        p: &Params,
        me: &Player,
        cmd: Command,
        cycle: u64,
    ) -> Option<BallReport> {
        let c = cycle as i64;
        let b = self.ball;
        let dist = (b.pos - me.pos).norm();
        let ka = p.kickable_area();
        // `predictBallInfoAfterCommand`: the ball one cycle on, with my kick if I kick.
        let vel = match cmd {
            Command::Kick { power, dir } => {
                let ball = Ball {
                    pos: b.pos,
                    vel: b.vel,
                    accel: V2::zeros(),
                };
                kicked_vel(p, me, &ball, b.vel, power, dir)
            }
            _ => b.vel,
        };
        let (ball_next, vel_next) = (b.pos + vel, vel * p.ball_decay);
        let me_next = skills::after(p, me, cmd);
        let seen_now = b.seen == c;
        let good = (seen_now && b.vel_seen == c && dist < FAR)
            || (seen_now && dist < VISIBLE_DISTANCE)
            || (dist < ka && (ball_next - me_next.pos).norm() > ka);
        if !good {
            return None;
        }
        if dist < ka {
            // `predictAgentPos(1, 0)`: where I drift to without a command.
            let drift = me.pos + me.vel;
            if matches!(cmd, Command::Kick { .. }) && (ball_next - drift).norm() > ka + 0.2 {
                return Some(BallReport {
                    pos: ball_next,
                    vel: vel_next,
                    ahead: 0,
                });
            }
            return Some(BallReport {
                pos: b.pos,
                vel: V2::zeros(),
                ahead: 1,
            });
        }
        Some(BallReport {
            pos: b.pos,
            vel: b.vel,
            ahead: 1,
        })
    }

    /// A teammate's ball report, heard after my own decision of this cycle (rcssserver passes
    /// a `say` on when the sender's command arrives, after every player got its `think`), so it
    /// can only shape the next one. tjpalmer/keepaway `WMBallInfo::process`: the report is moved
    /// on by its cycle count (decay 0.94, as written there) and taken only if I never saw the
    /// ball, or the ball is more than 3 m from me and my change info is more than 3 cycles old,
    /// or older than the report's cycle count with a velocity 0.3 off; then
    /// `processPerfectHearInfoBall` with confidence `0.99 − count/100`. So a player near the ball
    /// never learns it by ear.
    pub fn hear(&mut self, me: &Player, report: BallReport, cycle: u64) {
        let c = cycle as i64;
        let (mut pos, mut vel) = (report.pos, report.vel);
        for _ in 0..report.ahead {
            pos += vel;
            vel *= 0.94;
        }
        let b = self.ball;
        let ahead = i64::from(report.ahead);
        let far = (b.pos - me.pos).norm() > VISIBLE_DISTANCE;
        let off = (vel - b.vel).norm() > 0.3;
        let take = b.seen == NEVER
            || (far && b.vel_seen < c - 3)
            || (far && off && b.vel_seen < c - ahead);
        let conf = 0.99 - f64::from(report.ahead) / 100.0;
        if take && (b.confidence(cycle) < conf || off) {
            // `getTimeFromConfidence` truncates (1 − conf)·100.
            self.ball.pos = pos;
            self.ball.vel = vel;
            self.ball.seen = c - ((1.0 - conf) * 100.0) as i64;
        }
    }

    /// The opponent my say message names (`makeSayMessage`'s `OppPos`): of the opponents I saw
    /// this cycle within `visible_distance` the one nearest me (`sortClosestTo`), where I believe
    /// it. A taker looks only at keepers 1 to N: the framework's loop runs over `getNumTakers()`
    /// opponents (`getOpponentObjectFromIndex(i)`), its own team's size.
    pub fn opponent_report(
        &self,
        side: Me,
        me: &Player,
        takers: usize,
        cycle: u64,
    ) -> Option<OpponentReport> {
        let c = cycle as i64;
        let opponents: &[Belief] = match side {
            Me::Keeper(_) => &self.takers[..takers],
            Me::Taker(_) => &self.keepers[..takers],
        };
        let mut best: Option<(usize, f64)> = None;
        for (j, b) in opponents.iter().enumerate() {
            let d = (b.pos - me.pos).norm();
            if b.seen == c && d < VISIBLE_DISTANCE && best.is_none_or(|(_, bd)| d < bd) {
                best = Some((j, d));
            }
        }
        best.map(|(index, _)| OpponentReport {
            index,
            pos: opponents[index].pos,
        })
    }

    /// A teammate's say message, its ball part by [`WorldModel::hear`] and its opponent part by
    /// [`WorldModel::hear_opponent`].
    pub fn take_in(&mut self, me: &Player, side: Me, (ball, opponent): SayMessage, cycle: u64) {
        if let Some(r) = ball {
            self.hear(me, r, cycle);
        }
        if let Some(r) = opponent {
            self.hear_opponent(side, r, cycle);
        }
    }

    /// A teammate's `OppPos`, heard after my own decision of this cycle, as [`WorldModel::hear`]
    /// hears the ball (`WMOppPos::process`, `processPerfectHearInfo` with confidence
    /// `0.99 − 0.01`): taken when my belief of that player is less confident than that or came
    /// from an unnamed sighting; the player then stands where the sender saw it, at rest, two
    /// cycles old (`getTimeFromConfidence`), and named.
    pub fn hear_opponent(&mut self, side: Me, r: OpponentReport, cycle: u64) {
        let conf = 0.99 - 0.01;
        let b = match side {
            Me::Keeper(_) => &mut self.takers[r.index],
            Me::Taker(_) => &mut self.keepers[r.index],
        };
        if b.confidence(cycle) < conf || !b.known {
            b.pos = r.pos;
            b.vel = V2::zeros();
            b.seen = cycle as i64 - ((1.0 - conf) * 100.0) as i64;
            b.vel_seen = b.seen;
            b.known = true;
        }
    }

    /// My own kick (`dir` in degrees from the body, as in the command), known from the command
    /// I sent, without its noise: added to the believed `ball` at once (`[world] own_kick =
    /// "sent"`), or kept as the framework keeps it for the next [`WorldModel::update`] to add
    /// if the server executed it (`performed_kicks`).
    pub fn kicked(&mut self, p: &Params, me: &Player, ball: &Ball, power: f64, dir: f64) {
        if self.performed_kicks {
            self.sent_kick = Some(SentKick {
                me: *me,
                power,
                dir,
            });
        } else {
            self.ball.vel = kicked_vel(p, me, ball, self.ball.vel, power, dir);
        }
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

    /// Which players this model knows well enough for the framework's player queries.
    pub fn confident(&self, cycle: u64) -> Confident {
        let ok = |b: &Belief| b.confidence(cycle) >= PLAYER_CONF;
        Confident {
            keepers: self.keepers.map(|b| ok(&b)),
            takers: self.takers.map(|b| ok(&b)),
        }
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

/// A believed ball velocity `vel` after my kick (`power`, `dir` in degrees from the body) of the
/// ball at `ball`'s place, without noise (`predictBallInfoAfterCommand`).
fn kicked_vel(p: &Params, me: &Player, ball: &Ball, vel: V2, power: f64, dir: f64) -> V2 {
    let mut vel = vel
        + polar(
            kick_rate_for(p, me, ball) * power.clamp(0.0, p.max_power),
            me.body + dir.to_radians(),
        );
    let speed = vel.norm();
    if speed > p.ball_speed_max {
        vel *= p.ball_speed_max / speed;
    }
    vel
}

/// `vel` cut to `to` when its speed is above `above` (`setMagnitude`).
fn capped(vel: V2, above: f64, to: f64) -> V2 {
    let s = vel.norm();
    if s > above { vel * (to / s) } else { vel }
}

/// Probability that the change info (or the number) of an object `d` away is missing.
fn missing(d: f64) -> f64 {
    ((d - FAR) / (TOO_FAR - FAR)).clamp(0.0, 1.0)
}

/// Probability that a player `d` away comes without its team name (`team_far_length` 40,
/// `team_too_far_length` 60).
fn team_missing(d: f64) -> f64 {
    ((d - TEAM_FAR) / (TEAM_TOO_FAR - TEAM_FAR)).clamp(0.0, 1.0)
}

/// A team of the field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum Side {
    #[default]
    Keepers,
    Takers,
}

impl Side {
    /// My index if I am on this side.
    fn of(self, me: Me) -> Option<usize> {
        match (self, me) {
            (Side::Keepers, Me::Keeper(k)) => Some(k),
            (Side::Takers, Me::Taker(t)) => Some(t),
            _ => None,
        }
    }
}

/// One player in a `see`.
#[derive(Debug, Clone, Copy, Default)]
struct Sighting {
    side: Side,
    index: usize,
    /// Where it is seen, and how far (both quantised).
    pos: V2,
    qd: f64,
    vel: V2,
    body: f64,
    /// Its number came with it.
    named: bool,
    /// Its team came with it.
    team: bool,
}

/// The framework's 11 entries per team.
const TEAM_SLOTS: usize = 11;
const SLOTS: usize = 2 * TEAM_SLOTS;

/// A player's place in a `see` message: `VisualSenderPlayerV1::sendPlayers` walks
/// `Stadium::players()`, the left team's 11 by number and then the right team's (rcssserver
/// `Stadium::createObjects`); the keepers are the left team. The framework's `ObjectT`
/// arithmetic (`TEAMMATE_11` + 1 = `OPPONENT_1`, ...) is this order, wrapping around, for
/// either side.
fn slot(side: Side, index: usize) -> usize {
    match side {
        Side::Keepers => index,
        Side::Takers => TEAM_SLOTS + index,
    }
}

fn slot_of(me: Me) -> usize {
    match me {
        Me::Keeper(k) => slot(Side::Keepers, k),
        Me::Taker(t) => slot(Side::Takers, t),
    }
}

fn side_and_index(slot: usize) -> (Side, usize) {
    if slot < TEAM_SLOTS {
        (Side::Keepers, slot)
    } else {
        (Side::Takers, slot - TEAM_SLOTS)
    }
}

fn team_of(slot: usize) -> Side {
    side_and_index(slot).0
}

fn next_slot(s: usize) -> usize {
    (s + 1) % SLOTS
}

fn prev_slot(s: usize) -> usize {
    (s + SLOTS - 1) % SLOTS
}

/// `processLastSeeMessage`'s `objMin` for an unnamed player: one past the previous player of
/// the message (the first of its team when the team changes), skipping me.
fn next_min(prev: Option<usize>, team: Option<Side>, me: usize) -> usize {
    let first = |side| slot(side, 0);
    let lo = match (prev, team) {
        (Some(m), Some(t)) if team_of(m) != t => first(t),
        (None, Some(t)) => first(t),
        (None, None) => 0,
        (Some(m), _) => next_slot(m),
    };
    if lo == me { next_slot(lo) } else { lo }
}

/// `getMaxRangeUnknownPlayer`: the highest place an unnamed player can have, counting back
/// from the last player of the message (each later player takes at least one place; a named
/// one fixes it; skipping me).
fn max_range(later: &[Sighting], me: usize) -> usize {
    let mut hi = SLOTS - 1;
    for s in later.iter().rev() {
        if s.named {
            hi = slot(s.side, s.index);
        } else if s.team && team_of(hi) != s.side {
            hi = slot(s.side, TEAM_SLOTS - 1);
        }
        // Upstream steps back twice when the bound is me (not when the step lands on me).
        let steps = if hi == me { 2 } else { 1 };
        for _ in 0..steps {
            hi = prev_slot(hi);
        }
    }
    hi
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::v2;
    use rand::SeedableRng;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn sights_follow_the_synch_timer_ticks_and_confidence_decays() {
        let cadence = |phase: u8| -> Vec<(bool, bool)> {
            let m = WorldModel::new(phase);
            (0..6).map(|c| (m.sees(c), m.sees_late(c))).collect()
        };
        let (y, n) = ((true, false), (false, false));
        // Ticks 40 and 190 ms: the second sight comes after the second cycle's think.
        assert_eq!(cadence(0), [y, (false, true), n, y, (false, true), n]);
        assert_eq!(cadence(1), [y, n, y, y, n, y]);
        assert_eq!(cadence(2), [n, y, y, n, y, y]);
        assert_eq!(cadence(3), [y, y, n, y, y, n]);
        let b = Belief {
            seen: 10,
            vel_seen: 10,
            ..Belief::default()
        };
        assert_eq!(b.confidence(10), 1.0);
        assert!((b.confidence(22) - 0.88).abs() < 1e-12);
        assert_eq!(Belief::default().confidence(5), 0.0);
    }

    /// `player_queries = "confident"`: an entry not seen for more than 12 cycles (or wiped)
    /// drops out of the questions, my own never; the confident ones keep their id order.
    #[test]
    fn confident_entries_are_those_seen_in_the_last_twelve_cycles() {
        let mut m = WorldModel::new(1);
        let at = |x: f64, seen: i64| Belief {
            pos: v2(x, 0.0),
            seen,
            vel_seen: seen,
            ..Belief::default()
        };
        m.keepers[0] = at(0.0, 100);
        m.keepers[1] = at(1.0, 89);
        m.keepers[2] = at(2.0, 87);
        m.takers[0] = at(3.0, 50);
        m.takers[1] = at(4.0, 95);
        let known = m.confident(100);
        assert_eq!(known.keepers[..3], [true, true, false]);
        assert_eq!(known.takers[..2], [false, true]);
        let ks = m.picture(2).1;
        let (only, n) = confident_only(&ks[..3], &known.keepers);
        assert_eq!(n, 2);
        assert_eq!((only[0].pos.x, only[1].pos.x), (0.0, 1.0));
        m.wipe();
        assert!(m.confident(100).keepers.iter().all(|&k| !k));
    }

    /// `calculateStateBall` stops a ball an opponent is at, unless I am at it too: by default
    /// asked of the true positions, with `player_queries = "confident"` of what I see (the
    /// quantised sight). A keeper truly within kickable distance of the ball but seen just
    /// outside it stops the ball only in the first.
    #[test]
    fn the_ball_stop_rule_asks_the_beliefs_with_confident_queries() {
        let p = Params::v15();
        let ka = p.kickable_area();
        let me = Player::at(0.0, 0.0);
        let ball = Ball {
            pos: v2(8.0, 0.0),
            vel: v2(0.5, 0.0),
            ..Ball::default()
        };
        // A keeper just inside kickable distance of the ball whose quantised sight is outside.
        let keeper = (0..200)
            .map(|i| {
                let a = f64::from(i) * 0.0314;
                Player::at(8.0 + 1.07 * a.cos(), 1.07 * a.sin())
            })
            .find(|k| {
                let seen = quantize_point(me.pos, k.pos) - quantize_point(me.pos, ball.pos);
                seen.norm() > ka + 0.02
            })
            .expect("a keeper position the quantisation moves out of reach");
        assert!((keeper.pos - ball.pos).norm() < ka);
        let keepers = [keeper, Player::at(-10.0, 0.0)];
        let takers = [me];
        for confident in [false, true] {
            let mut m = WorldModel::new(1);
            m.confident_queries = confident;
            let mut rng = Pcg64Mcg::seed_from_u64(3);
            m.see(&p, Me::Taker(0), (&ball, &keepers, &takers), 0, &mut rng);
            assert_eq!(
                m.ball.vel == V2::zeros(),
                !confident,
                "confident {confident}"
            );
        }
    }

    #[test]
    fn near_objects_are_seen_far_ones_lose_their_details() {
        let p = Params::v15();
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        // Far keeper 1 comes unnamed, but named keeper 2 after it in the message pins it;
        // taker 1, 65 m off, comes without team or number and lands in the first free entry.
        let keepers = [
            Player::at(0.0, 0.0),
            Player::at(45.0, 0.0),
            Player::at(10.0, 0.0),
        ];
        let takers = [Player::at(5.0, 5.0), Player::at(0.0, 65.0)];
        let ball = Ball {
            pos: v2(3.0, 0.0),
            vel: v2(1.0, 0.0),
            ..Ball::default()
        };
        let mut m = WorldModel::new(3);
        let truth = (&ball, &keepers[..], &takers[..]);
        m.update(&p, Me::Keeper(0), truth, (0, None), &mut rng);
        assert_eq!(m.keepers[0].pos, keepers[0].pos, "myself, exactly");
        assert!((m.ball.pos - ball.pos).norm() < 0.2 && m.ball.vel.x > 0.9);
        assert!((m.keepers[2].pos - keepers[2].pos).norm() < 0.6 && m.keepers[2].known);
        assert!(m.keepers[1].known, "pinned by its place in the message");
        assert!((m.keepers[1].pos - keepers[1].pos).norm() < 3.0);
        assert_eq!(
            m.keepers[1].vel,
            V2::zeros(),
            "a far sight has no change info"
        );
        assert!(!m.takers[1].known && m.takers[1].confidence(0) == 1.0);
        assert!(m.all_players_confident(2, 0));
        // Between sights the ball moves on by its believed velocity.
        let truth = (&ball, &keepers[..], &takers[..]);
        m.update(&p, Me::Keeper(0), truth, (2, None), &mut rng);
        assert!((m.ball.pos.x - (3.0 + 1.0)).abs() < 0.2);
        m.wipe();
        assert_eq!(m.ball.confidence(3), 0.0);
        // A teammate's say message: the ball lands (moved on a cycle), its own position does
        // not (`decodeStr(..., getPlayerNumber())` names the listener).
        let told = BallReport {
            pos: ball.pos,
            vel: ball.vel,
            ahead: 1,
        };
        m.hear(&keepers[0], told, 3);
        assert_eq!(m.keepers[2].confidence(3), 0.0);
        assert_eq!(m.ball.pos, ball.pos + ball.vel, "the ball, one cycle on");
        assert!((m.ball.confidence(3) - 0.98).abs() < 1e-12);
    }

    /// `updateAgentAndBallAfterSense`: a keeper that dashed at an incoming ball and senses its
    /// velocity turned round (rcssserver's collision) puts the believed ball 0.2 m from where
    /// it expected to be, at −0.1 times its velocity; without a collision, or with the check
    /// off, the believed ball rolls on.
    #[test]
    fn a_sensed_collision_bounces_the_believed_ball() {
        let p = Params::v15().noiseless();
        let before = Player {
            vel: v2(0.3, 0.0),
            ..Player::default()
        };
        let ball = Ball::default();
        let run = |vel_now: V2, collisions: bool| {
            let mut m = WorldModel::new(1);
            m.ball = Belief {
                pos: v2(1.5, 0.0),
                vel: v2(-1.0, 0.0),
                seen: 0,
                vel_seen: 0,
                ..Belief::default()
            };
            if collisions {
                m.commanded(&p, &before, Command::Dash { power: 100.0 });
            }
            let now = [Player {
                pos: v2(0.2, 0.0),
                vel: vel_now,
                ..Player::default()
            }];
            let mut rng = Pcg64Mcg::seed_from_u64(1);
            // Phase 1 has no sight at cycle 1: the belief is all there is.
            assert!(!m.sees(1));
            m.update(&p, Me::Keeper(0), (&ball, &now, &[]), (1, None), &mut rng);
            assert_eq!(m.expected, None);
            (m.ball.pos, m.ball.vel)
        };
        let rolled = (v2(0.5, 0.0), v2(-0.94, 0.0));
        let close =
            |(a, b): (V2, V2), (c, d): (V2, V2)| (a - c).norm() < 1e-9 && (b - d).norm() < 1e-9;
        // Expected after the dash: at 0.9 m, moving at 0.36 m/cycle; sensed: −0.03.
        assert!(close(
            run(v2(-0.03, 0.0), true),
            (v2(0.7, 0.0), v2(0.094, 0.0))
        ));
        assert!(close(run(v2(0.36, 0.0), true), rolled));
        assert!(close(run(v2(-0.03, 0.0), false), rolled));
    }

    /// `[world] own_kick = "performed"` (`updateAgentAndBallAfterSense`): my kick goes into the
    /// believed ball at the next `sense_body` only if the server executed it and the ball was
    /// believed within kickable distance; a kick at a ball that was out of reach leaves it
    /// rolling on as before, where `"sent"` adds the phantom kick at once.
    #[test]
    fn only_a_performed_kick_moves_the_believed_ball() {
        let p = Params::v15().noiseless();
        let me = Player::default();
        let near = Ball {
            pos: v2(0.6, 0.0),
            vel: v2(0.2, 0.0),
            ..Ball::default()
        };
        let kick = (100.0, 90.0);
        let run = |believed: Ball, performed: bool| {
            let mut m = WorldModel::new(1);
            m.ball = Belief {
                pos: believed.pos,
                vel: believed.vel,
                seen: 0,
                vel_seen: 0,
                ..Belief::default()
            };
            m.performed_kicks = true;
            m.kicked(&p, &me, &believed, kick.0, kick.1);
            let mut rng = Pcg64Mcg::seed_from_u64(1);
            assert!(!m.sees(1), "phase 1 has no sight at cycle 1");
            let truth = [me];
            m.update(
                &p,
                Me::Keeper(0),
                (&believed, &truth, &[]),
                (1, Some(performed)),
                &mut rng,
            );
            assert_eq!(
                m.sent_kick, None,
                "a sent kick is used up by the next sense_body"
            );
            (m.ball.pos, m.ball.vel)
        };
        let kicked = kicked_vel(&p, &me, &near, near.vel, kick.0, kick.1);
        assert!(
            kicked.y > 1.0,
            "the kick sends the ball off sideways: {kicked:?}"
        );
        let (pos, vel) = run(near, true);
        assert!((pos - (near.pos + kicked)).norm() < 1e-12);
        assert!((vel - kicked * p.ball_decay).norm() < 1e-12);
        let rolled = (near.pos + near.vel, near.vel * p.ball_decay);
        let (pos, vel) = run(near, false);
        assert!((pos - rolled.0).norm() < 1e-12 && (vel - rolled.1).norm() < 1e-12);
        // Performed, but with the believed ball out of reach (`updateBallAfterKick`'s check).
        let far = Ball {
            pos: v2(1.5, 0.0),
            ..near
        };
        let (pos, _) = run(far, true);
        assert!((pos - (far.pos + far.vel)).norm() < 1e-12);
        // "sent": the same kick is in the belief before the server has said anything.
        let mut sent = WorldModel::new(1);
        sent.ball.vel = near.vel;
        sent.kicked(&p, &me, &near, kick.0, kick.1);
        assert!((sent.ball.vel - kicked).norm() < 1e-12);
    }

    /// `[world] unseen_ball_stop` (`updateDynamicObjectForNextCycle`): between sights, a believed
    /// ball that rolls into the reach of the confident opponent nearest to it stops there; not
    /// when my own performed kick just moved it, nor for an opponent I no longer trust, nor
    /// with the option off.
    #[test]
    fn an_unseen_ball_stops_at_the_opponent_it_rolls_to() {
        let p = Params::v15().noiseless();
        let me = [Player::default()];
        let ball = Ball::default();
        let run = |stop: bool, taker_seen: i64, last_kick: Option<bool>| {
            let mut m = WorldModel::new(1);
            m.unseen_ball_stop = stop;
            m.ball = Belief {
                pos: v2(3.0, 0.0),
                vel: v2(1.0, 0.0),
                seen: 0,
                vel_seen: 0,
                ..Belief::default()
            };
            m.takers[0] = Belief {
                pos: v2(4.5, 0.0),
                seen: taker_seen,
                ..Belief::default()
            };
            let mut rng = Pcg64Mcg::seed_from_u64(1);
            assert!(!m.sees(1), "phase 1 has no sight at cycle 1");
            m.update(
                &p,
                Me::Keeper(0),
                (&ball, &me, &[]),
                (1, last_kick),
                &mut rng,
            );
            assert!((m.ball.pos - v2(4.0, 0.0)).norm() < 1e-12, "it rolls on");
            m.ball.vel
        };
        assert_eq!(run(true, 0, None), V2::zeros());
        let rolling = v2(p.ball_decay, 0.0);
        assert!((run(false, 0, None) - rolling).norm() < 1e-12);
        // A kick already in the ball (`own_kick = "sent"`): `updateBallAfterKick`'s turn.
        assert!((run(true, 0, Some(true)) - rolling).norm() < 1e-12);
        // The taker last seen 20 cycles ago is under the 0.88 confidence the query asks.
        assert!((run(true, -19, None) - rolling).norm() < 1e-12);
    }

    /// `[world] unseen_players = "guessed"` (`updateDynamicObjectForNextCycle`): between
    /// sights, keeper 1 stays, another teammate rolls on, the opponent fastest to the ball steps
    /// 0.3 m towards it, the others 0.25 m along x the way the ball goes (the takers' frame is
    /// mirrored), and an entry under confidence 0.88 stays where it is.
    #[test]
    fn unseen_players_move_as_the_framework_guesses() {
        let p = Params::v15().noiseless();
        let ball = Ball::default();
        let belief = |x: f64, y: f64, vx: f64, seen: i64| Belief {
            pos: v2(x, y),
            vel: v2(vx, 0.0),
            seen,
            vel_seen: seen,
            ..Belief::default()
        };
        let run = |me: Me| {
            let mut m = WorldModel::new(1);
            m.guess_players = true;
            m.ball = Belief {
                vel: v2(0.5, 0.0),
                ..belief(0.0, 0.0, 0.5, 0)
            };
            m.keepers[0] = belief(-5.0, 6.0, 0.4, 0);
            m.keepers[1] = belief(-5.0, -5.0, 0.4, 0);
            m.keepers[2] = belief(-8.0, 0.0, 0.4, 0);
            m.takers[0] = belief(3.0, 0.0, 0.4, 0);
            m.takers[1] = belief(10.0, 10.0, 0.4, 0);
            m.takers[2] = belief(12.0, 0.0, 0.4, -19);
            let mut rng = Pcg64Mcg::seed_from_u64(1);
            assert!(!m.sees(1), "phase 1 has no sight at cycle 1");
            let keepers = [Player::at(-8.0, 0.0); 3];
            let takers = [Player::at(12.0, 0.0); 3];
            m.update(&p, me, (&ball, &keepers, &takers), (1, None), &mut rng);
            m
        };
        let close = |a: V2, b: V2| (a - b).norm() < 1e-9;
        // A keeper (keeper 3): its teammates and the takers.
        let m = run(Me::Keeper(2));
        assert!(close(m.keepers[0].pos, v2(-5.0, 6.0)), "keeper 1 stays");
        assert!(
            close(m.keepers[1].pos, v2(-4.6, -5.0)),
            "a teammate rolls on"
        );
        assert!(close(
            m.takers[0].pos,
            v2(3.0, 0.0) + polar(0.3, dir(v2(0.5, 0.0) - v2(3.0, 0.0)))
        ));
        assert!(close(m.takers[0].vel, v2(0.4 * p.player_decay, 0.0)));
        assert!(
            close(m.takers[1].pos, v2(10.25, 10.0)),
            "along the ball's x"
        );
        assert!(
            close(m.takers[2].pos, v2(12.0, 0.0)),
            "unconfident: left alone"
        );
        // A taker: the keepers are its opponents (keeper 2 the fastest to the ball), and its x
        // axis points the other way: the ball goes back in its frame, so the others step back
        // there, which is with the ball in global x.
        let m = run(Me::Taker(1));
        assert!(close(m.takers[0].pos, v2(3.0, 0.0)), "taker 1 stays");
        let towards = dir(v2(0.5, 0.0) - v2(-5.0, -5.0));
        assert!(close(
            m.keepers[1].pos,
            v2(-5.0, -5.0) + polar(0.3, towards)
        ));
        assert!(close(m.keepers[0].pos, v2(-4.75, 6.0)));
        assert!(close(m.keepers[2].pos, v2(-7.75, 0.0)));
    }

    /// `[world] own_body = "dead-reckoned"`: after a turn, a cycle without a sight keeps the
    /// body the command should have given (no noise), and the sensed velocity turns with it; a
    /// sight puts the true body back.
    #[test]
    fn a_dead_reckoned_body_follows_my_commands_until_a_sight() {
        let p = Params::v15().noiseless();
        let before = Player::default();
        let turn = Command::Turn { moment: 60.0 };
        let believed = skills::after(&p, &before, turn).body;
        let truth = [Player {
            body: 0.9 * believed,
            vel: v2(0.1, 0.0),
            ..Player::default()
        }];
        let ball = Ball::default();
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        // Phase 1 has no sight at cycle 1 and one at cycle 2.
        let mut m = WorldModel::new(1);
        m.steered(&p, &before, turn);
        m.update(&p, Me::Keeper(0), (&ball, &truth, &[]), (1, None), &mut rng);
        assert!((m.keepers[0].body - believed).abs() < 1e-12);
        let sensed = rotate(v2(0.1, 0.0), 0.1 * believed);
        assert!((m.keepers[0].vel - sensed).norm() < 1e-12);
        m.steered(&p, &truth[0], turn);
        m.update(&p, Me::Keeper(0), (&ball, &truth, &[]), (2, None), &mut rng);
        assert_eq!(m.keepers[0].body, truth[0].body);
        // Without `steered` (own_body = "exact") the body is always the true one.
        let mut exact = WorldModel::new(1);
        exact.update(&p, Me::Keeper(0), (&ball, &truth, &[]), (1, None), &mut rng);
        assert_eq!(exact.keepers[0].body, truth[0].body);
    }

    /// `WMBallInfo::process`: a player that saw the ball lately, or has it within 3 m, does
    /// not take a teammate's word for it; one whose change info is old and far does.
    #[test]
    fn heard_ball_lands_only_for_a_far_ball_without_recent_change_info() {
        let p = Params::v15().noiseless();
        let me = Player::at(0.0, 0.0);
        let told = BallReport {
            pos: v2(2.0, 0.0),
            vel: v2(1.0, 0.0),
            ahead: 1,
        };
        let mut m = WorldModel::new(0);
        m.ball = Belief {
            pos: v2(1.0, 0.0),
            seen: 9,
            vel_seen: 9,
            ..Belief::default()
        };
        m.hear(&me, told, 10);
        assert_eq!(m.ball.pos, v2(1.0, 0.0), "near: my own sight stands");
        m.ball.pos = v2(10.0, 0.0);
        m.hear(&me, told, 10);
        assert_eq!(m.ball.pos, v2(10.0, 0.0), "change info a cycle old stands");
        m.ball.vel_seen = 5;
        m.hear(&me, told, 10);
        assert_eq!(
            m.ball.pos,
            v2(3.0, 0.0),
            "far and old: the teammate's ball, moved on"
        );
        assert_eq!(m.ball.seen, 8);
        // What a sender tells: the ball it sees; after its own pass kick, the ball a cycle on.
        let mut s = WorldModel::new(0);
        s.ball = Belief {
            pos: v2(0.6, 0.0),
            seen: 10,
            vel_seen: 10,
            ..Belief::default()
        };
        let r = s
            .ball_report(&p, &me, Command::None, 10)
            .expect("seen near");
        assert_eq!((r.pos, r.vel, r.ahead), (v2(0.6, 0.0), V2::zeros(), 1));
        let pass = Command::Kick {
            power: 100.0,
            dir: 0.0,
        };
        let r = s.ball_report(&p, &me, pass, 10).expect("a pass");
        assert_eq!(r.ahead, 0);
        assert!(r.pos.x > 2.0 && r.vel.x > 1.5, "{r:?}");
        s.ball.seen = 9;
        s.ball.pos = v2(8.0, 0.0);
        assert_eq!(
            s.ball_report(&p, &me, Command::None, 10),
            None,
            "not seen now"
        );
    }

    fn sight(side: Side, index: usize, named: bool, team: bool) -> Sighting {
        Sighting {
            side,
            index,
            named,
            team,
            ..Sighting::default()
        }
    }

    #[test]
    fn the_message_order_bounds_an_unnamed_players_number() {
        use Side::{Keepers as K, Takers as T};
        let me = slot(K, 0);
        // K1 (unnamed) K2 (named) T0 T1: K1 is pinned.
        let later = [
            sight(K, 2, true, true),
            sight(T, 0, true, true),
            sight(T, 1, false, false),
        ];
        assert_eq!(next_min(None, Some(K), me), 1, "skips me");
        assert_eq!(max_range(&later, me), 1);
        // K1 (unnamed) K2 (unnamed) T0 (named): K1 is somewhere in 1..=9.
        let later = [sight(K, 2, false, true), sight(T, 0, true, true)];
        assert_eq!(max_range(&later, me), 9);
        // A taker's view: the keepers come first; an anonymous first player starts at the
        // left team's first place, an unnamed taker after a named keeper at the takers' first.
        let me = slot(T, 1);
        assert_eq!(next_min(None, None, me), 0);
        assert_eq!(next_min(Some(slot(K, 3)), Some(T), me), slot(T, 0));
        assert_eq!(
            next_min(Some(slot(T, 0)), Some(T), me),
            slot(T, 2),
            "skips me"
        );
        // The bound steps back twice from me, as upstream does.
        assert_eq!(
            max_range(&[sight(T, 1, true, true)], slot(T, 1)),
            slot(T, 0) - 1
        );
    }

    #[test]
    fn a_named_sight_deletes_its_unnamed_twin() {
        let p = Params::v15();
        let mut m = WorldModel::new(0);
        let at = |x: f64, seen: i64, known: bool| Belief {
            pos: v2(x, 0.0),
            seen,
            vel_seen: seen,
            known,
            ..Belief::default()
        };
        m.keepers[1] = at(30.0, 0, true);
        m.keepers[3] = at(30.5, 0, false);
        m.keepers[4] = at(33.0, 0, true);
        m.see_known(&p, Me::Keeper(0), Side::Keepers, 1, at(31.0, 3, true), 3);
        assert_eq!(m.keepers[3].confidence(3), 0.0, "the twin");
        assert_eq!(m.keepers[4].seen, 0, "a known entry stays");
        // Not when the twin could not have got there from where it was seen.
        m.keepers[3] = at(36.0, 2, false);
        m.see_known(&p, Me::Keeper(0), Side::Keepers, 1, at(31.5, 3, true), 3);
        assert_eq!(m.keepers[3].seen, 2);
    }

    #[test]
    fn an_anonymous_player_far_beyond_any_known_one_is_an_opponent() {
        let p = Params::v15();
        let mut m = WorldModel::new(0);
        m.takers[0] = Belief {
            seen: 9,
            vel_seen: 9,
            known: true,
            ..Belief::default()
        };
        // 40 m from the nearest candidate, who could have moved 1.05 m: a new opponent.
        m.map_unknown(&p, Me::Keeper(0), v2(40.0, 0.0), 40.0, None, 10);
        assert!(m.takers[1].confidence(10) == 1.0 && !m.takers[1].known);
        // 5 m off: not that player (too far for one cycle), not far enough to be another.
        let before = m;
        m.map_unknown(&p, Me::Keeper(0), v2(5.0, 0.0), 5.0, None, 10);
        assert_eq!(m, before);
        // Within visible_distance it is an opponent anyway.
        m.map_unknown(&p, Me::Keeper(0), v2(6.0, 0.0), 2.0, None, 10);
        assert_eq!(m.takers[2].pos, v2(6.0, 0.0));
    }

    #[test]
    fn entries_in_the_believed_view_cone_that_were_not_seen_are_ghosts() {
        let p = Params::v15();
        let me = Player::at(0.0, 0.0); // facing global 0, neck straight
        let mut m = WorldModel::new(0);
        let at = |x: f64, y: f64, seen: i64| Belief {
            pos: v2(x, y),
            seen,
            vel_seen: NEVER,
            known: true,
            ..Belief::default()
        };
        m.keepers[1] = at(30.0, 5.0, 9); // 9.5° off the neck: deleted
        m.keepers[2] = at(0.0, 30.0, 9); // 90° off: kept
        m.keepers[3] = at(30.0, -1.0, 10); // seen in this very see: kept
        m.takers[0] = at(20.0, 1.0, 9); // near the axis: deleted
        m.takers[1] = at(20.0, 7.0, 9); // 19° off, near the cone's edge: it may have moved
        m.takers[2] = at(1.0, -1.0, 7); // within visible_distance, not felt: pushed out
        m.remove_ghosts(&p, Me::Keeper(0), &me, 10);
        assert_eq!(m.keepers[1].seen, NEVER);
        assert_eq!((m.keepers[2].seen, m.keepers[3].seen), (9, 10));
        assert_eq!(m.takers[0].seen, NEVER);
        // To 45° at the same distance would be 9.5 m off: farther than one cycle allows.
        assert_eq!((m.takers[1].pos, m.takers[1].seen), (v2(20.0, 7.0), 9));
        assert!(((m.takers[2].pos).norm() - VISIBLE_DISTANCE).abs() < 1e-9);
        // Turned away (neck 90° to the left), the same entries are out of the cone.
        let mut m2 = WorldModel::new(0);
        m2.keepers[1] = at(30.0, 5.0, 9);
        m2.turn_neck(
            &p,
            &me,
            Command::Turn { moment: 0.0 },
            Look::At(v2(0.0, 50.0)),
        );
        assert!((m2.neck - FRAC_PI_2).abs() < 1e-9);
        m2.remove_ghosts(&p, Me::Keeper(0), &me, 10);
        assert_eq!(m2.keepers[1].seen, 9);
        // The neck stays within 90° of the body; it turns with the body when not commanded.
        m2.turn_neck(
            &p,
            &me,
            Command::Turn { moment: 0.0 },
            Look::At(v2(-50.0, -1.0)),
        );
        assert!((m2.neck + FRAC_PI_2).abs() < 1e-9);
        m2.turn_neck(&p, &me, Command::Turn { moment: 30.0 }, Look::Keep);
        assert!((m2.neck + FRAC_PI_2).abs() < 1e-9);
        m2.turn_neck(&p, &me, Command::Turn { moment: 0.0 }, Look::Body);
        assert_eq!(m2.neck, 0.0);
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

    /// `SayMsgDataTypes.h`: one character per number, decoded as the lower edge of its step;
    /// a taker writes in its own frame, the field turned half round.
    #[test]
    fn a_say_message_tells_the_ball_in_the_framework_characters() {
        let r = BallReport {
            pos: V2::new(0.0, 0.0),
            vel: V2::new(1.0, 0.0),
            ahead: 1,
        };
        let k = r.encoded(false);
        // (0 + 53) / 106 · 73 = 36.5 → character 36; (1 + 2.7) / 5.4 · 73 = 50.02 → 50.
        assert!(
            (k.pos.x - (36.0 / 73.0 * 106.0 - 53.0)).abs() < 1e-5,
            "{k:?}"
        );
        assert!(
            (k.pos.y - (36.0 / 73.0 * 68.0 - 34.0)).abs() < 1e-5,
            "{k:?}"
        );
        assert!((k.vel.x - (50.0 / 73.0 * 5.4 - 2.7)).abs() < 1e-5, "{k:?}");
        assert!((k.vel.y - (36.0 / 73.0 * 5.4 - 2.7)).abs() < 1e-5, "{k:?}");
        assert_eq!(k.ahead, 1);
        let t = r.encoded(true);
        assert!(
            (t.pos.x + k.pos.x).abs() < 1e-9 && (t.pos.y + k.pos.y).abs() < 1e-9,
            "{t:?}"
        );
        // Every decoded number is at most one step below the true one (above, for a taker).
        let (sx, sy, sv) = (106.0 / 73.0, 68.0 / 73.0, 5.4 / 73.0);
        for i in 0..400 {
            let f = f64::from(i) / 400.0;
            let r = BallReport {
                pos: V2::new(-20.0 + 40.0 * f, 20.0 - 40.0 * f * f),
                vel: V2::new(-2.5 + 5.0 * f, 0.7 * f),
                ahead: 0,
            };
            let (k, t) = (r.encoded(false), r.encoded(true));
            for (got, want, step) in [
                (k.pos.x, r.pos.x, sx),
                (k.pos.y, r.pos.y, sy),
                (k.vel.x, r.vel.x, sv),
                (k.vel.y, r.vel.y, sv),
                (-t.pos.x, -r.pos.x, sx),
                (-t.vel.y, -r.vel.y, sv),
            ] {
                assert!(
                    got <= want + 1e-5 && want - got < step + 1e-5,
                    "{got} {want}"
                );
            }
        }
        // Beyond the range: the first or the last character.
        let far = BallReport {
            pos: V2::new(60.0, -40.0),
            vel: V2::new(3.0, -3.0),
            ahead: 0,
        }
        .encoded(false);
        assert!(
            (far.pos.x - (72.0 / 73.0 * 106.0 - 53.0)).abs() < 1e-5,
            "{far:?}"
        );
        assert!(
            (far.pos.y + 34.0).abs() < 1e-9 && (far.vel.y + 2.7).abs() < 1e-6,
            "{far:?}"
        );
    }

    /// `makeSayMessage`'s `OppPos` and `processPerfectHearInfo`: the nearest opponent seen this
    /// cycle within 3 m; a listener takes it when less sure of that player or holding it from an
    /// unnamed sighting.
    #[test]
    fn a_say_message_names_the_nearest_opponent_seen_within_three_metres() {
        let me = Player {
            pos: V2::new(0.0, 0.0),
            ..Player::default()
        };
        let c = 500u64;
        let seen = |x: f64, at: u64| Belief {
            pos: V2::new(x, 0.0),
            seen: at as i64,
            vel_seen: at as i64,
            known: true,
            ..Belief::default()
        };
        let mut m = WorldModel::new(0);
        m.takers[0] = seen(2.0, c);
        m.takers[1] = seen(1.0, c - 1); // nearer, but not seen this cycle
        m.takers[2] = seen(2.5, c);
        let r = m.opponent_report(Me::Keeper(0), &me, 3, c).unwrap();
        assert_eq!((r.index, r.pos), (0, V2::new(2.0, 0.0)));
        m.takers[0] = seen(3.2, c);
        assert_eq!(
            m.opponent_report(Me::Keeper(0), &me, 3, c).unwrap().index,
            2
        );
        m.takers[2] = seen(3.1, c);
        assert_eq!(m.opponent_report(Me::Keeper(0), &me, 3, c), None);
        // A taker looks at keepers 1 to N only (N = 3 here: keeper 4 is left out).
        m.keepers[3] = seen(1.0, c);
        assert_eq!(m.opponent_report(Me::Taker(0), &me, 3, c), None);
        m.keepers[2] = seen(1.5, c);
        assert_eq!(m.opponent_report(Me::Taker(0), &me, 3, c).unwrap().index, 2);

        let heard = OpponentReport {
            index: 1,
            pos: V2::new(9.0, 9.0),
        };
        let mut l = WorldModel::new(0);
        l.takers[1] = seen(5.0, c - 2); // confidence 0.98: not below the message's
        l.hear_opponent(Me::Keeper(1), heard, c);
        assert_eq!(l.takers[1].pos, V2::new(5.0, 0.0));
        l.takers[1] = seen(5.0, c - 3);
        l.takers[1].vel = V2::new(0.5, 0.0);
        l.hear_opponent(Me::Keeper(1), heard, c);
        let b = l.takers[1];
        assert_eq!(
            (b.pos, b.vel, b.seen, b.known),
            (heard.pos, V2::zeros(), c as i64 - 2, true)
        );
        // Seen this very cycle, but unnamed: the message still wins.
        l.takers[1] = Belief {
            known: false,
            ..seen(5.0, c)
        };
        l.hear_opponent(Me::Keeper(1), heard, c);
        assert_eq!((l.takers[1].pos, l.takers[1].known), (heard.pos, true));
        // A taker hears about a keeper.
        l.hear_opponent(Me::Taker(0), heard, c);
        assert_eq!(l.keepers[1].pos, heard.pos);
    }

    /// `[world] hear_at = "next-sense"`: the message heard after a decision is taken in at the
    /// next `sense_body` update, after the beliefs moved on to that cycle, so its ball is moved
    /// on by its cycle count only, not once more by the update.
    #[test]
    fn a_message_kept_for_the_next_sense_body_moves_the_ball_on_once() {
        let p = Params::v15();
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let keepers = [Player::at(0.0, 0.0), Player::at(20.0, 0.0)];
        let takers = [Player::at(5.0, 5.0)];
        let ball = Ball {
            pos: v2(10.0, 0.0),
            ..Ball::default()
        };
        let report = BallReport {
            pos: v2(10.0, 0.0),
            vel: v2(1.0, 0.0),
            ahead: 1,
        };
        let mut m = WorldModel::new(0);
        assert!(!m.sees(1), "no sight at cycle 1 to cover the message");
        m.pending = Some((Some(report), None));
        m.update(
            &p,
            Me::Keeper(0),
            (&ball, &keepers, &takers),
            (1, None),
            &mut rng,
        );
        assert_eq!(m.pending, None);
        assert!((m.ball.pos - v2(11.0, 0.0)).norm() < 1e-9, "{:?}", m.ball);
        assert!((m.ball.vel - v2(0.94, 0.0)).norm() < 1e-9, "{:?}", m.ball);
        assert_eq!(m.ball.seen, 1 - 2);
        // Taken in right after the decision instead, the next update moves it on again.
        let mut d = WorldModel::new(0);
        d.hear(&keepers[0], report, 0);
        d.update(
            &p,
            Me::Keeper(0),
            (&ball, &keepers, &takers),
            (1, None),
            &mut rng,
        );
        assert!((d.ball.pos - v2(11.94, 0.0)).norm() < 1e-9, "{:?}", d.ball);
    }
}
