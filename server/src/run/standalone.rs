//! Running the server on its own with the keepaway hand-coded takers, recording the run as
//! the contract says (`episodes.csv` as episodes end, `summary.json` atomically at the end).

use crate::run::episodes::{Summary, write_json_atomic};
use crate::run::serve::{ServeError, ServeSetup, serve_session};
use crate::sim::config::{
    FollowThrough, HearAt, InterceptModel, ObservationMode, OwnBody, OwnKick, Perception,
    PlayerQueries, SayEncoding, SeePhases, SeenVelocity, TakerControl, UnseenPlayers, WorldConfig,
};
use crate::sim::params::Profile;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// What a standalone run is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct StandaloneOptions {
    pub takers: usize,
    /// Simulated hours (36,000 cycles each).
    pub hours: f64,
    pub seed: u64,
    pub out: PathBuf,
    pub field: f64,
    pub noiseless: bool,
    pub profile: Profile,
    pub hold_distance: f64,
    pub intercept: InterceptModel,
    pub perception: Perception,
    pub follow_through: FollowThrough,
    pub sense_collision: bool,
    pub see_phases: SeePhases,
    pub own_body: OwnBody,
    pub player_queries: PlayerQueries,
    pub seen_velocity: SeenVelocity,
    pub own_kick: OwnKick,
    pub unseen_ball_stop: bool,
    pub unseen_players: UnseenPlayers,
    pub say_encoding: SayEncoding,
    pub say_opponent: bool,
    pub hear_at: HearAt,
    pub episode_timeout: Option<u64>,
    /// Write a cycle-by-cycle trace here (the reference trace's format).
    pub trace: Option<PathBuf>,
    /// Record these episodes for replay (`out/replay/`).
    pub record: Option<crate::run::replay::RecordSelection>,
}

impl StandaloneOptions {
    /// The world configuration of this run.
    pub fn world_config(&self) -> WorldConfig {
        WorldConfig {
            takers: self.takers,
            field: self.field,
            profile: self.profile,
            noiseless: self.noiseless,
            hold_distance: self.hold_distance,
            intercept: self.intercept,
            perception: self.perception,
            follow_through: self.follow_through,
            sense_collision: self.sense_collision,
            see_phases: self.see_phases,
            own_body: self.own_body,
            player_queries: self.player_queries,
            seen_velocity: self.seen_velocity,
            own_kick: self.own_kick,
            unseen_ball_stop: self.unseen_ball_stop,
            unseen_players: self.unseen_players,
            say_encoding: self.say_encoding,
            say_opponent: self.say_opponent,
            hear_at: self.hear_at,
            episode_timeout: self.episode_timeout,
            taker_control: TakerControl::Keepaway,
            observation: ObservationMode::Exact,
            ..WorldConfig::default()
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum StandaloneError {
    #[error(transparent)]
    Serve(#[from] ServeError),
    #[error("hours = {0}: the run length must be a positive number of simulated hours")]
    Hours(f64),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl StandaloneError {
    /// Whether the error is the user's input (exit code 2) rather than a failure of the run.
    pub fn is_bad_input(&self) -> bool {
        match self {
            StandaloneError::Serve(e) => e.is_bad_input(),
            StandaloneError::Hours(_) => true,
            StandaloneError::Io { .. } => false,
        }
    }
}

fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> StandaloneError + '_ {
    move |source| StandaloneError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Runs `opts.hours` simulated hours and writes the run folder; returns the summary.
pub fn run(opts: &StandaloneOptions) -> Result<Summary, StandaloneError> {
    if !opts.hours.is_finite() || opts.hours <= 0.0 {
        return Err(StandaloneError::Hours(opts.hours));
    }
    let total = aarl_protocol::cycles_for_hours(opts.hours);
    let config = opts.world_config();
    std::fs::create_dir_all(&opts.out).map_err(io_at(&opts.out))?;
    let never = AtomicBool::new(false);
    let setup = ServeSetup {
        world: &config,
        seed: opts.seed,
        cycles: total,
        realtime: false,
        out: &opts.out,
        stop: &never,
        trace: opts.trace.as_deref(),
        checkpoint_every: aarl_protocol::checkpoint::CheckpointEvery::Never,
        config_crc: 0,
        resume: None,
        record: opts.record,
    };
    let served = serve_session(&setup, None)?;
    let (stats, wall) = (served.episodes, served.session.wall_seconds);

    let summary = Summary {
        takers: opts.takers,
        strategy: aarl_protocol::Strategy::Keepaway.name().into(),
        transport: "standalone".into(),
        observation: config.observation.as_str().into(),
        seed: opts.seed,
        simulated_hours: aarl_protocol::hours_of(total),
        cycles: total,
        episodes: stats.episodes(),
        mean_episode_seconds: stats.mean_seconds(),
        final_mean_episode_seconds: stats.final_mean_seconds(),
        wall_seconds: wall,
        cycles_per_second: if wall > 0.0 { total as f64 / wall } else { 0.0 },
        field: opts.field,
        profile: opts.profile.as_str().into(),
        noiseless: opts.noiseless,
        hold_distance: opts.hold_distance,
        episode_timeout: opts.episode_timeout,
        end_reasons: stats.ends(),
        diagnostics: served.session.diagnostics.summary(
            opts.takers,
            stats.episodes(),
            stats.ends().taken,
        ),
    };
    let summary_path = opts.out.join("summary.json");
    write_json_atomic(&summary_path, &summary).map_err(io_at(&summary_path))?;
    Ok(summary)
}
