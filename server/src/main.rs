//! `aarl-server`: the field server. `--standalone` runs the simulation alone with the
//! keepaway hand-coded takers; the lock-step shared-memory mode (server for `aarl run`) is the
//! non-standalone path.

use aarl_server::Profile;
use aarl_server::run::standalone::{self, StandaloneOptions};
use aarl_server::sim::config::{
    FollowThrough, HearAt, InterceptModel, OwnBody, OwnKick, Perception, PlayerQueries,
    SayEncoding, SeePhases, SeenVelocity, UnseenPlayers,
};
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "aarl-server",
    version,
    about = "The aarl field server (N-Takeaway simulation)"
)]
struct Cli {
    /// Run the simulation alone with the keepaway framework's hand-coded takers.
    #[arg(long)]
    standalone: bool,
    /// N of N-Takeaway (N takers against N+1 keepers), 1 to 8.
    #[arg(long, default_value_t = 2)]
    takers: usize,
    /// Simulated hours to run (36,000 cycles each).
    #[arg(long, default_value_t = 1.0)]
    hours: f64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run folder for episodes.csv and summary.json.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Side of the square region in metres.
    #[arg(long, default_value_t = 40.0)]
    field: f64,
    /// Zero every random term of the physics.
    #[arg(long)]
    noiseless: bool,
    /// rcssserver constants: v15-takeaway or classic.
    #[arg(long, default_value = "v15-takeaway", value_parser = parse_kebab::<Profile>)]
    profile: Profile,
    /// A keeper holds while no taker is nearer than this (metres): 10 as in keepaway_orla,
    /// whose logs are the reference; 5 as in keepaway 0.6.
    #[arg(long, default_value_t = aarl_server::sim::config::HOLD_DISTANCE_ORLA)]
    hold_distance: f64,
    /// Interception skill: framework (keepaway's own, the default) or bounded (earlier runs).
    #[arg(long, default_value = "framework", value_parser = parse_kebab::<InterceptModel>)]
    intercept: InterceptModel,
    /// What the hand-coded players decide on: framework (their own world models from see and
    /// hear messages, the default) or exact (the state, as in earlier runs).
    #[arg(long, default_value = "framework", value_parser = parse_kebab::<Perception>)]
    perception: Perception,
    /// How a keeper carries a multi-kick pass on: rank (keepaway's keeperWithBall: unsure
    /// holders hold, the pass re-resolved by rank every cycle; the default) or keeper (to the
    /// keeper of its first kick, as runs before 2026-12-16).
    #[arg(long, default_value = "rank", value_parser = parse_kebab::<FollowThrough>)]
    follow_through: FollowThrough,
    /// The framework's collision check on sense_body in the hand-coded players' world models
    /// (updateAgentAndBallAfterSense): true (the default; a bare --sense-collision too) or
    /// false (runs before 2026-12-16).
    #[arg(long, value_name = "BOOL", default_value_t = true, num_args = 0..=1,
          default_missing_value = "true", action = clap::ArgAction::Set)]
    sense_collision: bool,
    /// When the hand-coded players see: reference (one of three phases per team, the takers one
    /// think behind the keepers, as in the reference runs; the default since 2026-12-25),
    /// teams (one of three phases per team, each drawn; 2026-12-24 to -25) or players (each
    /// its own of four phases, the late one included; before).
    #[arg(long, default_value = "reference", value_parser = parse_kebab::<SeePhases>)]
    see_phases: SeePhases,
    /// What a hand-coded player believes of its own body direction: dead-reckoned (from its
    /// commands between sights, as the framework's world model; the default since 2026-12-24)
    /// or exact (before).
    #[arg(long, default_value = "dead-reckoned", value_parser = parse_kebab::<OwnBody>)]
    own_body: OwnBody,
    /// Which beliefs a hand-coded player's questions about the others read: confident
    /// (confidence 0.88 or more, as the framework's player queries; the default since
    /// 2026-12-25) or every-belief (before).
    #[arg(long, default_value = "confident", value_parser = parse_kebab::<PlayerQueries>)]
    player_queries: PlayerQueries,
    /// What a hand-coded player makes of a seen velocity: change-info (rcssserver's quantised
    /// change info, as the framework reads it; the default since 2026-12-22) or rounded (the
    /// true one to 0.01 m and 1°, the simulator the committed results were made with).
    #[arg(long, default_value = "change-info", value_parser = parse_kebab::<SeenVelocity>)]
    seen_velocity: SeenVelocity,
    /// When a hand-coded player's own kick goes into its believed ball: performed (at the next
    /// sense_body, only when the server executed it, as the framework's world model; the
    /// default since 2026-12-24) or sent (every kick at once, the simulator the committed
    /// results were made with).
    #[arg(long, default_value = "performed", value_parser = parse_kebab::<OwnKick>)]
    own_kick: OwnKick,
    /// The framework's guess for an unseen ball in the hand-coded players' world models
    /// (updateDynamicObjectForNextCycle): it stops when it rolls into the reach of the opponent
    /// nearest to it. true (the default since 2026-12-24; a bare --unseen-ball-stop too) or
    /// false (the simulator the committed results were made with).
    #[arg(long, value_name = "BOOL", default_value_t = true, num_args = 0..=1,
          default_missing_value = "true", action = clap::ArgAction::Set)]
    unseen_ball_stop: bool,
    /// How the hand-coded players' world models move the others between sights: guessed (as the
    /// framework's updateDynamicObjectForNextCycle does; the default since 2026-12-24) or
    /// rolled (by their believed velocities, the simulator the committed results were made
    /// with).
    #[arg(long, default_value = "guessed", value_parser = parse_kebab::<UnseenPlayers>)]
    unseen_players: UnseenPlayers,
    /// How exactly a heard say message tells the ball: characters (one of 73 characters per
    /// number, as the framework's say-message library writes it: steps of 1.45 m, 0.93 m and
    /// 0.074 m/cycle; the default since 2026-12-25) or exact (the sender's belief; before).
    #[arg(long, default_value = "characters", value_parser = parse_kebab::<SayEncoding>)]
    say_encoding: SayEncoding,
    /// The framework's OppPos in the hand-coded players' say messages: the nearest opponent
    /// seen within 3 m, taken by a listener less sure of it. true (the default since
    /// 2026-12-25; a bare --say-opponent too) or false (before).
    #[arg(long, value_name = "BOOL", default_value_t = true, num_args = 0..=1,
          default_missing_value = "true", action = clap::ArgAction::Set)]
    say_opponent: bool,
    /// When a hand-coded player takes in the say message it heard: next-sense (at the next
    /// cycle's sense_body update, as the framework's updateAll does; the default since
    /// 2026-12-25) or decision (right after the decision of the cycle it was said in; before).
    #[arg(long, default_value = "next-sense", value_parser = parse_kebab::<HearAt>)]
    hear_at: HearAt,
    /// Also write a cycle-by-cycle trace (the format of the reference rcssserver trace) here.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Record episodes for `aarl replay`: all, last:K, every:K or A-B (episode numbers as in
    /// episodes.csv).
    #[arg(long, value_name = "SELECTION")]
    record: Option<aarl_server::run::replay::RecordSelection>,
    /// Episode time limit in cycles (none by default).
    #[arg(long)]
    timeout: Option<u64>,
    /// The run's config.toml (written by `aarl run`): serve a run of shared-memory takers.
    #[arg(long, conflicts_with = "standalone")]
    config: Option<PathBuf>,
    /// Run id (hex) naming the run's iceoryx2 domain; given by `aarl run`.
    #[arg(long, value_parser = aarl_protocol::parse_run_id)]
    run_id: Option<u64>,
    /// Go on from the run's checkpoint taken at this cycle (given by `aarl run --resume`).
    #[arg(long, requires = "config")]
    resume_cycle: Option<u64>,
    /// Serve the run's takers over the network: listen on this Zenoh endpoint, e.g.
    /// tcp/0.0.0.0:7447, for `aarl-taker --connect`. --run-id then defaults to one derived
    /// from config.toml and --out to the config's folder.
    #[arg(long, value_name = "ENDPOINT", requires = "config")]
    listen: Option<String>,
}

/// Serves a run of `aarl run`: SIGTERM or SIGINT stop it cooperatively (the takers are told,
/// finished episodes stay on disk).
fn serve(
    config: &std::path::Path,
    run_id: u64,
    out: &std::path::Path,
    resume: Option<u64>,
    listen: Option<&str>,
) -> ExitCode {
    let stop = match aarl_protocol::process::stop_flag() {
        Ok(stop) => stop,
        Err(e) => {
            eprintln!("aarl-server: cannot install the signal handler: {e}");
            return ExitCode::from(1);
        }
    };
    if let Err(e) = aarl_protocol::process::follow_launcher() {
        eprintln!("aarl-server: {e}");
        return ExitCode::from(1);
    }
    match aarl_server::run::serve::serve(config, run_id, out, &stop, resume, listen) {
        Ok(stats) => {
            let s = stats.session;
            tracing::info!(
                cycles = s.cycles,
                decisions = s.decisions,
                agreement_violations = s.agreement_violations,
                "run finished in {:.2} s",
                s.wall_seconds
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("aarl-server: {e}");
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}

/// A `[world]` choice from its name as the config file spells it (kebab-case), with serde's
/// message naming the choices when it is none of them.
fn parse_kebab<T: serde::de::DeserializeOwned>(s: &str) -> Result<T, String> {
    use serde::de::IntoDeserializer;
    T::deserialize(s.into_deserializer()).map_err(|e: serde::de::value::Error| e.to_string())
}

fn main() -> ExitCode {
    aarl_protocol::process::init_logging();
    let cli = Cli::parse();
    if let Some(config) = &cli.config {
        let listen = cli.listen.as_deref();
        let (run_id, out) = match (cli.run_id, &cli.out, listen) {
            (Some(id), Some(out), _) => (id, out.clone()),
            (id, out, Some(_)) => {
                let id = match id.map_or_else(|| aarl_protocol::net::run_id_of_config(config), Ok) {
                    Ok(id) => id,
                    Err(e) => {
                        eprintln!("aarl-server: {}: {e}", config.display());
                        return ExitCode::from(2);
                    }
                };
                let folder = config.parent().unwrap_or(std::path::Path::new("."));
                (id, out.clone().unwrap_or_else(|| folder.to_path_buf()))
            }
            _ => {
                eprintln!(
                    "aarl-server: --config needs --run-id and --out (they come from `aarl run`), \
                     or --listen ENDPOINT"
                );
                return ExitCode::from(2);
            }
        };
        return serve(config, run_id, &out, cli.resume_cycle, listen);
    }
    if !cli.standalone {
        eprintln!(
            "aarl-server: give --standalone (the simulation alone) or --config/--run-id/--out \
             (a run started by `aarl run`)"
        );
        return ExitCode::from(2);
    }
    let Some(out) = cli.out else {
        eprintln!("aarl-server: --standalone needs --out DIR");
        return ExitCode::from(2);
    };
    let opts = StandaloneOptions {
        takers: cli.takers,
        hours: cli.hours,
        seed: cli.seed,
        out,
        field: cli.field,
        noiseless: cli.noiseless,
        profile: cli.profile,
        hold_distance: cli.hold_distance,
        intercept: cli.intercept,
        perception: cli.perception,
        follow_through: cli.follow_through,
        sense_collision: cli.sense_collision,
        see_phases: cli.see_phases,
        own_body: cli.own_body,
        player_queries: cli.player_queries,
        seen_velocity: cli.seen_velocity,
        own_kick: cli.own_kick,
        unseen_ball_stop: cli.unseen_ball_stop,
        unseen_players: cli.unseen_players,
        say_encoding: cli.say_encoding,
        say_opponent: cli.say_opponent,
        hear_at: cli.hear_at,
        trace: cli.trace,
        record: cli.record,
        episode_timeout: cli.timeout,
    };
    match standalone::run(&opts) {
        Ok(s) => {
            println!(
                "{} episodes in {:.2} simulated hours: mean {:.2} s (final {:.2} s), {:.0} cycles/s",
                s.episodes,
                s.simulated_hours,
                s.mean_episode_seconds,
                s.final_mean_episode_seconds,
                s.cycles_per_second
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("aarl-server: {e}");
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}
