//! `aarl run`: one learning run, over shared memory (the field server and N taker processes)
//! or in-process.

mod config;
mod folder;
mod inprocess;
mod resume;
pub(crate) mod summary;
mod supervise;

pub use config::{RunConfig, Transport};
pub use summary::RunSummary;
pub use supervise::describe;

use aarl_agent::process::{self as taker_process, TakerStats};
use aarl_agent::resume::TakerCheckpointer;
use aarl_agent::run_file::TakerRunFile;
use aarl_agent::{Exchange, Strategy, Taker};
use aarl_protocol::shm::{
    ExchangeStats, claim_domain, remove_domain_resources, sweep_dead_domains,
};
use aarl_server::ObservationMode;
use aarl_server::run::checkpoint::ServerCheckpoint;
use aarl_server::run::episodes::write_json_atomic;
use aarl_server::run::replay::RecordSelection;
use aarl_server::run::run_file::ServerRunFile;
use aarl_server::run::serve::{self, ServerStats, serve_session};
use aarl_server::run::session;
use anyhow::{Context, bail};
use inprocess::InProcessLink;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use summary::{SummaryInputs, summarize};
use supervise::{Outcome, Supervisor};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// N-Takeaway: N+1 keepers against N takers (1 to 8) [default: 2].
    #[arg(long)]
    pub takers: Option<usize>,
    /// Taker strategy [default: aarl].
    #[arg(long, value_parser = parse_strategy())]
    pub strategy: Option<Strategy>,
    /// Simulated hours (36,000 cycles each) [default: 1].
    #[arg(long)]
    pub hours: Option<f64>,
    /// Master seed of the run [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// shm: separate processes over iceoryx2; in-process: one process; zenoh: separate
    /// processes over Zenoh on loopback TCP [default: shm].
    #[arg(long, value_enum)]
    pub transport: Option<Transport>,
    /// arguments: takers publish their applicable arguments; local: each derives its
    /// teammates' from its own observation [default: arguments].
    #[arg(long, value_enum)]
    pub exchange: Option<Exchange>,
    /// exact (the paper's full state) or quantized (rcssserver-style, per observer).
    #[arg(long, value_parser = parse_observation)]
    pub observation: Option<ObservationMode>,
    /// 100 ms wall-clock cycles instead of lock-step.
    #[arg(long)]
    pub realtime: bool,
    /// Side of the square field in metres [default: 40].
    #[arg(long)]
    pub field: Option<f64>,
    /// Argument set (TOML) replacing the built-in one.
    #[arg(long)]
    pub args: Option<PathBuf>,
    /// TOML file with any of these options plus [learner], [world], [shaping], [runtime],
    /// [exchange].
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run folder [default: runs/<strategy>-<N>t-s<seed>-<timestamp>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Start afresh in a folder that holds an earlier run: its files are removed first.
    #[arg(long)]
    pub force: bool,
    /// Record episodes for `aarl replay` into RUN/replay/: all (the default when the flag has
    /// no value), last:K, every:K or A-B (episode numbers as in episodes.csv).
    #[arg(long, value_name = "SELECTION", num_args = 0..=1, default_missing_value = "all")]
    pub record: Option<RecordSelection>,
    /// Print only the final line (no progress bar).
    #[arg(long)]
    pub quiet: bool,
    /// Probability that one teammate-to-teammate delivery of an argument message is lost.
    #[arg(long, value_name = "P")]
    pub exchange_loss: Option<f64>,
    /// Decisions by which every delivery arrives late.
    #[arg(long, value_name = "D")]
    pub exchange_delay: Option<u32>,
    /// Mean loss-burst length in deliveries (Gilbert–Elliott) [default: independent losses].
    #[arg(long, value_name = "B")]
    pub exchange_burst: Option<f64>,
    /// What stands in for missing arguments: local (from my own view), last (what the teammate
    /// sent last this episode) or none.
    #[arg(long, value_enum, value_name = "F")]
    pub exchange_fallback: Option<aarl_agent::channel::Fallback>,
    /// Checkpoint every K finished episodes [default: every 60 s of wall time].
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
    pub checkpoint_every: Option<u64>,
    /// Go on with the crashed or interrupted run in RUN from its newest complete checkpoint
    /// (its settings are RUN/config.toml's); the episodes end as they would have without the
    /// interruption.
    #[arg(
        long,
        value_name = "RUN",
        conflicts_with_all = [
            "takers", "strategy", "hours", "seed", "transport", "exchange", "observation",
            "realtime", "field", "args", "config", "out", "force", "checkpoint_every", "record",
            "exchange_loss", "exchange_delay", "exchange_burst", "exchange_fallback",
        ]
    )]
    pub resume: Option<PathBuf>,
}

/// `--strategy`, listing the contract's names in `--help` and in errors.
fn parse_strategy() -> impl clap::builder::TypedValueParser<Value = Strategy> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Strategy::NAMES)
        .try_map(|name| name.parse::<Strategy>())
}

fn parse_observation(s: &str) -> Result<ObservationMode, String> {
    match s {
        "exact" => Ok(ObservationMode::Exact),
        "quantized" => Ok(ObservationMode::Quantized),
        _ => Err(format!(
            "unknown observation mode `{s}` (exact or quantized)"
        )),
    }
}

impl RunArgs {
    pub(crate) fn resolve(&self) -> anyhow::Result<RunConfig> {
        let mut c = match &self.config {
            Some(path) => RunConfig::from_file(path)?,
            None => RunConfig::default(),
        };
        macro_rules! flag {
            ($($f:ident),*) => { $( if let Some(v) = self.$f.clone() { c.$f = v; } )* };
        }
        flag!(takers, strategy, hours, seed, transport, observation, field);
        if let Some(mode) = self.exchange {
            c.exchange.mode = mode;
        }
        let channel = &mut c.exchange.channel;
        if let Some(p) = self.exchange_loss {
            channel.loss = p;
        }
        if let Some(d) = self.exchange_delay {
            channel.delay = d;
        }
        if self.exchange_burst.is_some() {
            channel.burst = self.exchange_burst;
        }
        if let Some(f) = self.exchange_fallback {
            channel.fallback = f;
        }
        if self.realtime {
            c.realtime = true;
        }
        if self.args.is_some() {
            c.args = self.args.clone();
        }
        if let Some(k) = self.checkpoint_every {
            c.runtime.checkpoint_episodes = k;
        }
        if self.record.is_some() {
            c.record = self.record;
        }
        c.resolve()?;
        Ok(c)
    }
}

pub fn main(args: RunArgs) -> anyhow::Result<ExitCode> {
    if let Some(run) = &args.resume {
        return resume::main(run, args.quiet);
    }
    let config = match args.resolve() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("aarl run: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let out = args.out.clone().unwrap_or_else(|| config.default_out());
    // Held until the run ends: no other run writes here meanwhile.
    let _folder = match folder::RunFolder::acquire(&out, args.force) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("aarl run: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let interrupted =
        aarl_protocol::process::stop_flag().context("installing the signal handler")?;
    // Started by `aarl experiment`: end with it.
    aarl_protocol::process::follow_launcher()?;
    let outcome = {
        let _progress = crate::progress::RunProgress::start(&out, config.cycles(), args.quiet);
        execute(&config, &out, &interrupted)?
    };
    Ok(report(&config, &out, outcome))
}

/// Tells the user how the run ended; the exit code says it too.
fn report(config: &RunConfig, out: &Path, outcome: RunEnd) -> ExitCode {
    match outcome {
        RunEnd::Done(summary) => {
            println!(
                "{}: {} episodes in {:.2} simulated hours, mean {:.2} s (last 10%: {:.2} s), \
                 {:.0} cycles/s; {}",
                out.display(),
                summary.episodes,
                summary.simulated_hours,
                summary.mean_episode_seconds,
                summary.final_mean_episode_seconds,
                summary.cycles_per_second,
                if config.strategy.uses_arguments() {
                    format!("agreement violations {}", summary.agreement_violations)
                } else {
                    "no arguments".into()
                }
            );
            ExitCode::SUCCESS
        }
        RunEnd::Interrupted => {
            eprintln!(
                "aarl run: interrupted; finished episodes are in {}{}",
                out.display(),
                resume_hint(out)
            );
            ExitCode::from(130)
        }
        RunEnd::Failed(message) => {
            eprintln!(
                "aarl run: {message}; finished episodes are in {}{}",
                out.display(),
                resume_hint(out)
            );
            ExitCode::from(1)
        }
    }
}

/// How to go on with a run that stopped early, when it has a checkpoint to go on from.
fn resume_hint(out: &Path) -> String {
    let cycles = aarl_protocol::checkpoint::cycles(out, aarl_protocol::checkpoint::Writer::Server);
    match cycles.first() {
        Some(cycle) => format!(
            " (go on from its checkpoint at cycle {cycle}: aarl run --resume {})",
            out.display()
        ),
        None => String::new(),
    }
}

/// How a run ended.
#[derive(Debug)]
pub enum RunEnd {
    Done(Box<RunSummary>),
    Interrupted,
    Failed(String),
}

/// Runs `config` into the run folder `out` (created if needed; `config.toml`, `episodes.csv`,
/// `summary.json` and `logs/` end up there).
pub fn execute(
    config: &RunConfig,
    out: &Path,
    interrupted: &Arc<AtomicBool>,
) -> anyhow::Result<RunEnd> {
    std::fs::create_dir_all(out.join("logs"))
        .with_context(|| format!("creating the run folder {}", out.display()))?;
    let config_path = out.join("config.toml");
    std::fs::write(&config_path, config.to_toml()?)
        .with_context(|| config_path.display().to_string())?;
    go_on(config, out, interrupted, None)
}

/// The checkpoint a resumed run goes on from.
#[derive(Debug, Clone, Copy)]
struct Resume {
    cycle: u64,
    /// Wall time of the run's earlier parts, as the checkpoint recorded it.
    wall_seconds: f64,
}

/// Runs the run whose `config.toml` is in `out` from its start, or from the checkpoint
/// `resume` (whose counters it goes on with).
fn go_on(
    config: &RunConfig,
    out: &Path,
    interrupted: &Arc<AtomicBool>,
    from: Option<Resume>,
) -> anyhow::Result<RunEnd> {
    let resume = from.map(|r| r.cycle);
    let config_path = out.join("config.toml");
    let started = Instant::now();
    let run_id = new_run_id();
    let end = match config.transport {
        Transport::InProcess => run_in_process(&config_path, run_id, out, interrupted, resume)?,
        Transport::Shm | Transport::Zenoh => {
            run_processes(config, &config_path, run_id, out, interrupted, resume)?
        }
    };
    let Finished {
        session,
        exchange,
        takers,
    } = match end {
        Ended::Finished(f) => *f,
        Ended::Interrupted => return Ok(RunEnd::Interrupted),
        Ended::Failed(m) => return Ok(RunEnd::Failed(m)),
    };
    if session.interrupted {
        return Ok(RunEnd::Interrupted);
    }
    let (episodes, check) = summary::episode_stats(&out.join("episodes.csv"), config.cycles())?;
    // A resumed run's wall time is the time of each of its parts (the server's clock runs on
    // from the checkpoint; start-up and shutdown of this part are added here).
    let earlier = from.map_or(0.0, |r| r.wall_seconds);
    let summary = summarize(&SummaryInputs {
        config,
        session: &session,
        episodes: &episodes,
        wall_seconds: earlier + started.elapsed().as_secs_f64(),
        exchange: &exchange,
        takers: &takers,
        episodes_csv: Some(&check),
    });
    let path = out.join("summary.json");
    write_json_atomic(&path, &summary).with_context(|| path.display().to_string())?;
    // The summary stands for the finished run; its checkpoints are of no further use.
    let checkpoints = aarl_protocol::checkpoint::dir(out);
    if checkpoints.exists()
        && let Err(e) = std::fs::remove_dir_all(&checkpoints)
    {
        tracing::warn!("removing {}: {e}", checkpoints.display());
    }
    Ok(RunEnd::Done(Box::new(summary)))
}

/// What a finished run hands to the summary.
struct Finished {
    session: session::SessionReport,
    exchange: ExchangeStats,
    takers: Vec<TakerStats>,
}

enum Ended {
    Finished(Box<Finished>),
    Interrupted,
    Failed(String),
}

impl Ended {
    fn finished(
        session: session::SessionReport,
        exchange: ExchangeStats,
        takers: Vec<TakerStats>,
    ) -> Ended {
        Ended::Finished(Box::new(Finished {
            session,
            exchange,
            takers,
        }))
    }
}

/// Both halves in this process, reading exactly what their processes would read: the
/// written `config.toml`.
fn run_in_process(
    config_path: &Path,
    run_id: u64,
    out: &Path,
    interrupted: &AtomicBool,
    resume: Option<u64>,
) -> anyhow::Result<Ended> {
    let server = ServerRunFile::load(config_path)?;
    let world = server.world_config(run_id);
    let resumed = resume
        .map(|cycle| ServerCheckpoint::load(out, cycle))
        .transpose()?;
    let mut setup = server.setup(&world, out, interrupted);
    setup.resume = resumed.as_ref();
    let file = TakerRunFile::load(config_path)?;
    if file.strategy == Strategy::Keepaway {
        let served = serve_session(&setup, None)?;
        return Ok(Ended::finished(
            served.session,
            ExchangeStats::default(),
            Vec::new(),
        ));
    }
    let arguments = file.argument_set()?;
    let mut takers = Vec::with_capacity(file.takers);
    let mut checkpoints = Vec::with_capacity(file.takers);
    for i in 0..file.takers {
        let mut taker = Taker::new(&file.setup(i, &arguments))?;
        if let Some(cycle) = resume {
            aarl_agent::resume::restore(&mut taker, out, cycle, file.config_crc)?;
        }
        takers.push(taker);
        checkpoints.push(TakerCheckpointer::new(out, i, file.config_crc, resume));
    }
    let mut link = InProcessLink::new(takers, checkpoints);
    let served = serve_session(&setup, Some(&mut link))?;
    let takers = link
        .takers()
        .iter()
        .map(|t| TakerStats {
            taker: t.me(),
            counters: t.counters(),
            exchange: ExchangeStats::default().to_record(),
        })
        .collect();
    Ok(Ended::finished(
        served.session,
        link.stats().clone(),
        takers,
    ))
}

/// Finds `aarl-server` / `aarl-taker` beside this executable, then on `PATH`.
fn sibling(name: &str) -> anyhow::Result<PathBuf> {
    if let Ok(me) = std::env::current_exe()
        && let Some(dir) = me.parent()
    {
        let candidate = dir.join(name);
        if candidate.is_file() {
            return Ok(candidate);
        }
    }
    if let Some(paths) = std::env::var_os("PATH") {
        for dir in std::env::split_paths(&paths) {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Ok(candidate);
            }
        }
    }
    bail!("cannot find `{name}` beside `aarl` or on PATH (build it: cargo build --release --bins)")
}

/// A run id no other run on this machine has at the same time: time, pid and a counter.
fn new_run_id() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    aarl_protocol::seed::mix(
        nanos ^ (u64::from(std::process::id()) << 32) ^ COUNTER.fetch_add(1, Ordering::Relaxed),
    )
}

/// The last non-empty line of a process's log (what it said when it gave up), shortened.
fn last_line(path: &Path) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().rev().find(|l| !l.trim().is_empty())?.trim();
    let short: String = line.chars().take(300).collect();
    Some(short)
}

/// Grace for the cooperative stop before SIGTERM and SIGKILL.
const STOP_GRACE: Duration = Duration::from_millis(500);

/// The server and the takers as processes of this host, over shared memory or (Zenoh) over
/// loopback TCP on a port free at the start.
fn run_processes(
    config: &RunConfig,
    config_path: &Path,
    run_id: u64,
    out: &Path,
    interrupted: &Arc<AtomicBool>,
    resume: Option<u64>,
) -> anyhow::Result<Ended> {
    let server_bin = sibling("aarl-server")?;
    let taker_bin = if config.strategy == Strategy::Keepaway {
        None
    } else {
        Some(sibling("aarl-taker")?)
    };
    let run_hex = format!("{run_id:016x}");
    // What runs killed before they could clean up left behind goes first; then this run's
    // domain is marked as ours, so the next run can do the same for us.
    match sweep_dead_domains() {
        Ok(swept) if !swept.is_empty() => tracing::info!(
            "removed the shared-memory files of {} dead run(s): {}",
            swept.len(),
            swept
                .iter()
                .map(|id| format!("{id:016x}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Ok(_) => {}
        Err(e) => tracing::warn!("sweeping dead runs' shared-memory files: {e}"),
    }
    claim_domain(run_id).context("recording this run as its domain's owner")?;
    let endpoint = match config.transport {
        Transport::Zenoh => Some(
            aarl_protocol::net::free_loopback_endpoint()
                .context("finding a free loopback port for Zenoh")?,
        ),
        _ => None,
    };
    // A resumed run's processes add to the logs of the run's earlier part.
    let log = |name: &str| {
        let path = out.join("logs").join(format!("{name}.log"));
        std::fs::File::options()
            .create(true)
            .write(true)
            .append(resume.is_some())
            .truncate(resume.is_none())
            .open(&path)
            .with_context(|| path.display().to_string())
    };
    let resume_args: Vec<String> = match resume {
        Some(cycle) => vec!["--resume-cycle".into(), cycle.to_string()],
        None => Vec::new(),
    };
    let mut sup = Supervisor::new(Arc::clone(interrupted));
    let mut server = Command::new(&server_bin);
    server
        .arg("--config")
        .arg(config_path)
        .arg("--run-id")
        .arg(&run_hex)
        .arg("--out")
        .arg(out)
        .args(&resume_args);
    if let Some(endpoint) = &endpoint {
        server.arg("--listen").arg(endpoint);
    }
    sup.spawn("server", server, log("server")?)
        .context("starting aarl-server")?;
    if let Some(bin) = &taker_bin {
        for i in 1..=config.takers {
            let name = format!("taker-{i}");
            let mut taker = Command::new(bin);
            taker
                .arg("--config")
                .arg(config_path)
                .arg("--run-id")
                .arg(&run_hex)
                .arg("--taker")
                .arg(i.to_string())
                .arg("--out")
                .arg(out)
                .args(&resume_args);
            if let Some(endpoint) = &endpoint {
                taker.arg("--connect").arg(endpoint);
            }
            sup.spawn(&name, taker, log(&name)?)
                .with_context(|| format!("starting {name}"))?;
        }
    }
    let outcome = sup.watch("server", Duration::from_secs(5));
    sup.shutdown("server", STOP_GRACE);
    drop(sup);
    if let Err(e) = remove_domain_resources(run_id) {
        tracing::warn!("removing the run's shared-memory files: {e}");
    }
    match outcome {
        Outcome::Completed => {}
        Outcome::Interrupted => return Ok(Ended::Interrupted),
        Outcome::Died {
            name,
            status,
            stalled,
        } => {
            let log = |n: &str| out.join("logs").join(format!("{n}.log"));
            let why = last_line(&log(&name)).map_or_else(String::new, |l| format!(": {l}"));
            return Ok(Ended::Failed(match stalled {
                Some(stalled) => format!(
                    "{stalled} stalled (it is stopped, e.g. by SIGSTOP); {name} gave up waiting \
                     for it ({status}{why}); see {}",
                    log(&stalled).display()
                ),
                None => format!("{name} died ({status}{why}); see {}", log(&name).display()),
            }));
        }
    }
    let read = |path: PathBuf| -> anyhow::Result<Vec<u8>> {
        std::fs::read(&path).with_context(|| path.display().to_string())
    };
    let server_stats: ServerStats = serde_json::from_slice(&read(serve::stats_path(out))?)?;
    let mut exchange = server_stats
        .exchange
        .as_ref()
        .map(ExchangeStats::from_record)
        .unwrap_or_default();
    let mut takers = Vec::new();
    if taker_bin.is_some() {
        for i in 0..config.takers {
            let stats: TakerStats =
                serde_json::from_slice(&read(taker_process::stats_path(out, i))?)?;
            exchange.merge(&ExchangeStats::from_record(&stats.exchange));
            takers.push(stats);
        }
    }
    Ok(Ended::finished(server_stats.session, exchange, takers))
}
