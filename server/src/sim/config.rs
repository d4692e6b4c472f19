//! What a simulation run is set up with, and why a setup can be refused.

use crate::sim::params::Profile;
use aarl_protocol::MAX_TAKERS;
use serde::{Deserialize, Serialize};

/// Who decides what the takers do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TakerControl {
    /// Macro actions come from outside through [`crate::World::set_taker_action`].
    #[default]
    Learning,
    /// The keepaway framework's hand-coded takers run inside the simulation.
    Keepaway,
}

/// What an observation shows (spec §7.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObservationMode {
    /// The full, noise-free state (the paper's assumption).
    #[default]
    Exact,
    /// rcssserver-style distance and direction quantisation relative to each observer.
    Quantized,
}

impl ObservationMode {
    pub const fn as_str(self) -> &'static str {
        match self {
            ObservationMode::Exact => "exact",
            ObservationMode::Quantized => "quantized",
        }
    }
}

/// The setup of one simulation. Every field has the default of spec §7 / §8.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// N of N-Takeaway (N takers against N+1 keepers), 1 to 8.
    pub takers: usize,
    /// Side of the square region in metres.
    pub field: f64,
    pub profile: Profile,
    /// Zero every random term of the physics.
    pub noiseless: bool,
    /// A keeper with the ball holds while no taker is nearer than this: 10 m in keepaway_orla
    /// (`player/HandCodedAgent.cc`, `WB_dist_to_T[0] > 10`), the Takeaway framework the
    /// reference logs come from, and the default; 5 m in keepaway 0.6 (`tjpalmer/keepaway`).
    pub hold_distance: f64,
    /// Which interception skill the keepers and takers use (see [`InterceptModel`]).
    pub intercept: InterceptModel,
    /// What the hand-coded players decide on (see [`Perception`]).
    pub perception: Perception,
    /// How a keeper with the ball carries a pass on (see [`FollowThrough`]).
    pub follow_through: FollowThrough,
    /// The framework's collision check on each `sense_body` in the hand-coded players' world
    /// models (tjpalmer/keepaway `WorldModelUpdate.cc` `updateAgentAndBallAfterSense`,
    /// `updateBallForCollision`): a player whose sensed velocity turned round and fell below a
    /// quarter of the expected one, with the believed ball near, puts that ball 0.2 m from
    /// itself at −0.1 times its velocity. On by default (since 2026-12-16, with
    /// [`FollowThrough::Rank`]: each alone moves the episodes away from rcssserver's, together
    /// towards them, docs/fidelity.md); false reproduces earlier runs.
    pub sense_collision: bool,
    /// Which cycles each hand-coded player's `see` messages arrive in (see [`SeePhases`]).
    pub see_phases: SeePhases,
    /// What a hand-coded player believes of its own body direction (see [`OwnBody`]).
    pub own_body: OwnBody,
    /// Which beliefs a hand-coded player's questions about the others read (see
    /// [`PlayerQueries`]).
    pub player_queries: PlayerQueries,
    /// What a hand-coded player makes of the velocities it sees (see [`SeenVelocity`]).
    pub seen_velocity: SeenVelocity,
    /// When a hand-coded player's own kick goes into its believed ball (see [`OwnKick`]).
    pub own_kick: OwnKick,
    /// The framework's guess for a ball it does not see (tjpalmer/keepaway
    /// `WorldModelUpdate.cc`, `updateDynamicObjectForNextCycle`): in a hand-coded player's world
    /// model, a believed ball that rolls into the kickable distance of the confident opponent
    /// nearest to it stops there, as if that opponent had it. On by default since 2026-12-24
    /// (false is the simulator the committed results were made with; a sighted ball's stop
    /// rule of `calculateStateBall` is always on).
    pub unseen_ball_stop: bool,
    /// How a hand-coded player's world model moves the other players between sights (see
    /// [`UnseenPlayers`]).
    pub unseen_players: UnseenPlayers,
    /// How exactly a heard say message tells the ball (see [`SayEncoding`]).
    pub say_encoding: SayEncoding,
    /// The framework's `OppPos` in the hand-coded players' say messages
    /// (tjpalmer/keepaway `KeepawayPlayer::makeSayMessage`, `WMOppPos::process`,
    /// `WorldModel::processPerfectHearInfo`): the sender names the opponent nearest it among
    /// those it saw this cycle within 3 m, and a listener less sure of that player, or holding
    /// it from an unnamed sighting, puts it there at rest, two cycles old. On by default since
    /// 2026-12-25 (stop 41; off before, docs/fidelity.md).
    pub say_opponent: bool,
    /// When a hand-coded player takes in the say message it heard (see [`HearAt`]).
    pub hear_at: HearAt,
    /// Optional episode time limit in cycles (off in the server).
    pub episode_timeout: Option<u64>,
    pub taker_control: TakerControl,
    pub observation: ObservationMode,
    /// TackleBall tackles when the tackle can succeed, instead of only intercepting.
    pub tackle_ball_uses_tackle: bool,
    /// Stamped on every observation header.
    pub run_id: u64,
}

/// How players intercept the ball.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InterceptModel {
    /// The earlier approximation: the search is bounded by the fastest opponent
    /// (`getInterceptionPointBall`, which keepaway never calls); kept to reproduce earlier runs.
    Bounded,
    /// The framework's `BasicPlayer::intercept` over `predictCommandToInterceptBall`
    /// ([`crate::sim::skills::intercept`]), with `interceptClose` within 3 cycles (the default).
    #[default]
    Framework,
}

/// What the hand-coded keepers and takers know when they decide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Perception {
    /// The exact state, every cycle (earlier runs).
    Exact,
    /// The keepaway framework's world model from `see` and `hear` messages
    /// ([`crate::sim::perception`]; the default).
    #[default]
    Framework,
}

/// How a keeper with the ball decides in the cycles of a multi-kick pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FollowThrough {
    /// The pass goes on to the keeper chosen at its first kick, and a holder unsure of the
    /// players holds only when no pass is under way (runs before 2026-12-16).
    Keeper,
    /// keepaway's `KeepawayPlayer::keeperWithBall` and `interpretKeeperAction`
    /// (tjpalmer/keepaway `player/KeepawayPlayer.cc`): the state variables first, so an unsure
    /// holder holds even mid-pass ("clueless"), then the pass carried on by its action number,
    /// the rank among my teammates by distance, re-resolved every cycle (`sortClosestTo`).
    /// The default.
    #[default]
    Rank,
}

/// When the hand-coded players' sights come: each player sees on every 4th of rcssserver's
/// 37.5 ms visual ticks, counted from when it connected ([`crate::sim::perception::WorldModel::sees`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SeePhases {
    /// Each player its own of the four tick phases, drawn once per run, the late one
    /// (sights at 40 and 190 ms: one fresh sight in three cycles) included, which rcssserver
    /// cannot give a client in synch mode. The default before 2026-12-24 (stop 36).
    Players,
    /// As the reference runs connected: rcssserver reads a client's `(init)` only while it
    /// waits for `(done)` after a `think` (`Stadium::doSendThink`), after that pass's visuals
    /// (`SyncTimer::run`), so a counter can start only at 80, 180 or 280 ms and the late phase
    /// never occurs; and keepaway_orla's `handcrafted.sh` starts each team's players in one
    /// loop without pauses, so a team connects in one `think` and shares its phase (the
    /// reference trace: the four keepers react to a reset alike by the cycle's place in the
    /// 300 ms period, the three takers alike one cycle apart from them). One of the three
    /// phases per team, drawn once per run. The default from 2026-12-24 (stop 36) to
    /// 2026-12-25 (stop 41).
    Teams,
    /// As `Teams`, with the takers one `think` behind the keepers modulo the three-cycle
    /// period, as in the reference runs. Before the game starts rcssserver sleeps 50 ms before
    /// every `think` (`Stadium::doSendThink`, "still waiting for players to connect"), so the
    /// `sleep 2` between `handcrafted.sh`'s keeper and taker loops is a fixed number of thinks
    /// on one machine, and the relation of the two teams' phases comes out the same in every
    /// run. The reference trace shows that number as 1 modulo 3: the takers react to a reset
    /// one cycle after the keepers. The keepers' phase is drawn once per run. The streams
    /// are those of `Teams`: the takers' draw is made and replaced. The default since
    /// 2026-12-25 (stop 41).
    #[default]
    Reference,
}

impl SeePhases {
    /// The phase of a player connected one `think` after one on `phase`: its sights come a
    /// cycle later ([`crate::sim::perception::WorldModel::sees`]), 1 -> 3 -> 2 -> 1.
    pub fn one_think_later(phase: u8) -> u8 {
        match phase {
            1 => 3,
            3 => 2,
            _ => 1,
        }
    }
}

/// What a hand-coded player believes its body direction is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OwnBody {
    /// The true direction every cycle. The default before 2026-12-24 (stop 36).
    Exact,
    /// The framework's world model (tjpalmer/keepaway `WorldModelUpdate.cc`,
    /// `updateAfterSenseMessage` with `predictStateAfterCommand`): the direction comes from a
    /// sight and in between follows my commands without their noise, so after a turn in a
    /// cycle without a sight I believe I turned exactly as commanded (rcssserver turns by
    /// `1 + drand(-0.1, 0.1)` of it), and my kicks and dashes go off by the difference. The
    /// reference trace shows it: after a reset, a player that saw the field in the reset
    /// cycle but not the next dashes at its second decision in 98-100 % of episodes (it
    /// believes its turn was exact), with `exact` in about 80 %. The default since
    /// 2026-12-24 (stop 36).
    #[default]
    DeadReckoned,
}

/// Which of its beliefs a hand-coded player's questions about the other players read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlayerQueries {
    /// Every belief, however old (the framework's confidence threshold only in the holder's
    /// state variables). The default until 2026-12-25 (stop 40).
    EveryBelief,
    /// As the framework asks them: every iteration over players (tjpalmer/keepaway
    /// `WorldModel.cc` `iterateObjectNext`, called by `getClosestInSetTo`,
    /// `getNrInSetInCone`, `getNrInSetInCircle` and `createInterceptFeatures` in
    /// `WorldModelHighLevel.cc`, and by `congestion` in `WorldModelKeepaway.cc`) skips a
    /// player whose confidence is under `player_conf_thr` 0.88, i.e. not seen or heard for
    /// 12 cycles or wiped at a reset; and `sortClosestTo` fails, leaving the takers in
    /// number order for `KeepawayPlayer::taker`'s ranks, when any of them is. So the fastest
    /// keeper, the get-open cones and congestion, `holdBall`'s, `kickTo`'s and
    /// `interceptClose`'s nearest opponent, the marker's cones and the takers' closest to the
    /// ball are over the confident beliefs only; and `calculateStateBall`'s stop rule (an
    /// opponent at the ball) asks the beliefs, not the true positions. The default since
    /// 2026-12-25 (stop 41).
    #[default]
    Confident,
}

/// What a hand-coded player's world model makes of a seen object's velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SeenVelocity {
    /// The true velocity, speed to 0.01 m/cycle and direction to 1°: the simulator before
    /// 2026-12-22, which the committed results under `docs/results` were made with (their
    /// presets pin it).
    Rounded,
    /// As rcssserver sends it and the framework reads it (the default since 2026-12-22: it
    /// brings every reference setup towards rcssserver's logs, docs/fidelity.md): the change info, the radial part of
    /// the relative velocity quantised to 2 % of the distance per cycle and the angular rate to
    /// 0.1°/cycle (`VisualSenderPlayerV1::calcVel`), turned back into a velocity along the
    /// quantised direction plus the observer's own (`calculateVelocityDynamicObject`); for the
    /// ball then averaged with the predicted velocity when each axis is within `2 · ball_rand`
    /// of the ball's speed of it, and any seen speed above `(1 + rand) · speed_max` cut to the
    /// maximum (tjpalmer/keepaway `WorldModelUpdate.cc`, `calculateStateBall`,
    /// `calculateStatePlayer`). See [`crate::sim::observe::change_info_velocity`].
    #[default]
    ChangeInfo,
}

/// When a hand-coded player's world model adds its own kick to the ball it believes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OwnKick {
    /// Every kick it sends, at once, whether or not the server executes it: the simulator
    /// before 2026-12-24, which the committed results were made with (their presets pin it).
    Sent,
    /// As the framework's world model (tjpalmer/keepaway `WorldModelUpdate.cc`,
    /// `updateAgentAndBallAfterSense` and `updateBallAfterKick`): at the next `sense_body`, and
    /// only when the server executed the kick (the kick count it reports went up, which
    /// rcssserver's `Player::kick` raises only for a kickable ball) and the believed ball was
    /// within kickable distance; otherwise the believed ball rolls on by its own velocity. A
    /// kick at a ball that a teammate or an opponent has just moved out of reach then leaves
    /// no phantom kick in the belief. The default since 2026-12-24.
    #[default]
    Performed,
}

/// How a hand-coded player's world model moves the other players it does not see.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UnseenPlayers {
    /// Every belief rolls on by its believed velocity: the simulator before 2026-12-24, which
    /// the committed results were made with (their presets pin it).
    Rolled,
    /// As the framework guesses (tjpalmer/keepaway `WorldModelUpdate.cc`,
    /// `updateDynamicObjectForNextCycle` for the confident players): teammates roll on, except
    /// teammate 1; the opponent fastest to the ball steps 0.3 m towards it; the other opponents
    /// step 0.25 or 0.5 m along the x axis the way the ball goes; unconfident entries stay.
    /// The default since 2026-12-24.
    #[default]
    Guessed,
}

/// How exactly the ball in a hand-coded player's say message reaches its teammates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SayEncoding {
    /// The sender's belief as it is: the default until 2026-12-25 (stop 40).
    Exact,
    /// As the framework's say-message library writes it (tjpalmer/keepaway
    /// `player/SayMsgDataTypes.h`, `DataTypes::X`, `Y`, `dX`, `dY`; `BallInfo` in
    /// `SayMsgTypes.h`): each number is one of 73 characters, x over [−53, 53) m, y over
    /// [−34, 34) m and the velocity's components over [−2.7, 2.7) m/cycle, so the listener
    /// decodes the lower edge of a step of 1.45 m, 0.93 m or 0.074 m/cycle, in the sender's
    /// own frame (the takers, rcssserver's right team, see the field turned half round). The
    /// default since 2026-12-25 (stop 41).
    #[default]
    Characters,
}

/// When a hand-coded player's world model takes in the teammate's say message it heard.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HearAt {
    /// Right after the decision of the cycle it was said in, against the beliefs of that cycle
    /// (a cycle early): the default until 2026-12-25 (stop 40).
    Decision,
    /// As the framework does (tjpalmer/keepaway `SenseHandler::analyzePlayerMessage` stores it,
    /// `WorldModel::updateAll` processes it, and only a `sense_body` or a `see` wakes the main
    /// loop, `waitForNewInformation`): at the next cycle's `sense_body` update, after the
    /// beliefs were moved on to that cycle and before its `see`, with that cycle's time. The
    /// message's cycle count (1) then moves the ball on to the cycle it is taken in, not one
    /// further. The default since 2026-12-25 (stop 41).
    #[default]
    NextSense,
}

/// The keeper hold threshold of keepaway_orla (the default; keepaway 0.6 holds at 5 m).
pub const HOLD_DISTANCE_ORLA: f64 = 10.0;

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            takers: 2,
            field: 40.0,
            profile: Profile::V15Takeaway,
            noiseless: false,
            hold_distance: HOLD_DISTANCE_ORLA,
            intercept: InterceptModel::default(),
            perception: Perception::default(),
            follow_through: FollowThrough::default(),
            sense_collision: true,
            see_phases: SeePhases::default(),
            own_body: OwnBody::default(),
            player_queries: PlayerQueries::default(),
            seen_velocity: SeenVelocity::default(),
            own_kick: OwnKick::default(),
            unseen_ball_stop: true,
            unseen_players: UnseenPlayers::default(),
            say_encoding: SayEncoding::default(),
            say_opponent: true,
            hear_at: HearAt::default(),
            episode_timeout: None,
            taker_control: TakerControl::Learning,
            observation: ObservationMode::Exact,
            tackle_ball_uses_tackle: false,
            run_id: 0,
        }
    }
}

/// A configuration the simulation cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("takers = {0}: N-Takeaway supports 1 to {MAX_TAKERS} takers")]
    Takers(usize),
    #[error("field = {0:?} m: the region must be {MIN_FIELD} to {MAX_FIELD} m")]
    Field(f64),
    #[error("hold_distance = {0:?} m: must be 0 to {MAX_FIELD} m")]
    HoldDistance(f64),
    #[error("episode_timeout = 0: a time limit must be at least one cycle")]
    Timeout,
}

/// Smallest region: the reset puts the ball 4 m from a corner and keepers up to 3 m in.
pub const MIN_FIELD: f64 = 10.0;
/// Largest region: the length of rcssserver's pitch, which the keepaway region must fit in.
pub const MAX_FIELD: f64 = 105.0;

impl WorldConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.takers == 0 || self.takers > MAX_TAKERS {
            return Err(ConfigError::Takers(self.takers));
        }
        if !(MIN_FIELD..=MAX_FIELD).contains(&self.field) {
            return Err(ConfigError::Field(self.field));
        }
        if !(0.0..=MAX_FIELD).contains(&self.hold_distance) {
            return Err(ConfigError::HoldDistance(self.hold_distance));
        }
        if self.episode_timeout == Some(0) {
            return Err(ConfigError::Timeout);
        }
        Ok(())
    }
}

/// A macro action the world cannot take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ActionError {
    #[error("taker {taker} does not exist in {takers}-Takeaway (0-based index)")]
    Taker { taker: usize, takers: usize },
    #[error(transparent)]
    Code(#[from] aarl_protocol::ActionCodeError),
    #[error("MarkKeeper names keeper {keeper}; {takers}-Takeaway has keepers 0..={takers}")]
    Keeper { keeper: u32, takers: usize },
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `[world]` keys of the two framework options, and their defaults (every committed
    /// result was made without them).
    #[test]
    fn follow_through_and_sense_collision_parse_and_default_to_the_framework() {
        let c: WorldConfig = toml::from_str("").unwrap();
        assert_eq!(c.follow_through, FollowThrough::Rank);
        assert!(c.sense_collision);
        let c: WorldConfig =
            toml::from_str("follow_through = \"keeper\"\nsense_collision = false").unwrap();
        assert_eq!(c.follow_through, FollowThrough::Keeper);
        assert!(!c.sense_collision);
        assert_eq!(c.see_phases, SeePhases::Reference);
        assert_eq!(c.own_body, OwnBody::DeadReckoned);
        let c: WorldConfig =
            toml::from_str("see_phases = \"players\"\nown_body = \"exact\"").unwrap();
        assert_eq!(c.see_phases, SeePhases::Players);
        assert_eq!(c.own_body, OwnBody::Exact);
        let c: WorldConfig = toml::from_str("see_phases = \"teams\"").unwrap();
        assert_eq!(c.see_phases, SeePhases::Teams);
        assert_eq!(
            WorldConfig::default().player_queries,
            PlayerQueries::Confident
        );
        let c: WorldConfig = toml::from_str("player_queries = \"every-belief\"").unwrap();
        assert_eq!(c.player_queries, PlayerQueries::EveryBelief);
        assert_eq!(
            WorldConfig::default().seen_velocity,
            SeenVelocity::ChangeInfo
        );
        let c: WorldConfig = toml::from_str("seen_velocity = \"rounded\"").unwrap();
        assert_eq!(c.seen_velocity, SeenVelocity::Rounded);
        assert_eq!(WorldConfig::default().own_kick, OwnKick::Performed);
        let c: WorldConfig = toml::from_str("own_kick = \"sent\"").unwrap();
        assert_eq!(c.own_kick, OwnKick::Sent);
        assert!(WorldConfig::default().unseen_ball_stop);
        let c: WorldConfig = toml::from_str("unseen_ball_stop = false").unwrap();
        assert!(!c.unseen_ball_stop);
        assert_eq!(
            WorldConfig::default().unseen_players,
            UnseenPlayers::Guessed
        );
        let c: WorldConfig = toml::from_str("unseen_players = \"rolled\"").unwrap();
        assert_eq!(c.unseen_players, UnseenPlayers::Rolled);
        assert_eq!(WorldConfig::default().say_encoding, SayEncoding::Characters);
        let c: WorldConfig = toml::from_str("say_encoding = \"exact\"").unwrap();
        assert_eq!(c.say_encoding, SayEncoding::Exact);
        assert!(WorldConfig::default().say_opponent);
        let c: WorldConfig = toml::from_str("say_opponent = false").unwrap();
        assert!(!c.say_opponent);
        assert_eq!(WorldConfig::default().hear_at, HearAt::NextSense);
        let c: WorldConfig = toml::from_str("hear_at = \"decision\"").unwrap();
        assert_eq!(c.hear_at, HearAt::Decision);
        let err = toml::from_str::<WorldConfig>("follow_through = \"id\"").unwrap_err();
        assert!(err.to_string().contains("follow_through"), "{err}");
    }
}
