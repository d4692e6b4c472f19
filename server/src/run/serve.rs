//! Serving one run: the one place that builds the world, records `episodes.csv` and runs the
//! session loop, whatever carries the takers' messages. [`serve_session`] is called by the
//! `aarl-server` process over iceoryx2 ([`serve`]), by the launcher's in-process transport and
//! by standalone runs; a new transport is a new [`TakerLink`], nothing else.

use crate::run::checkpoint::{Checkpointer, ServerCheckpoint};
use crate::run::episodes::{
    EpisodeStats, EpisodeWriter, KwyWriter, TraceWriter, write_json_atomic,
};
use crate::run::ports_link::PortsLink;
use crate::run::replay::{RecordSelection, Recorder};
use crate::run::run_file::ServerRunFile;
use crate::run::session::{self, SessionError, SessionOptions, SessionReport, TakerLink};
use crate::{ConfigError, TakerControl, World, WorldConfig};
use aarl_protocol::RunFileError;
use aarl_protocol::checkpoint::{CheckpointEvery, CheckpointFileError};
use aarl_protocol::net::NetServerPorts;
use aarl_protocol::shm::{
    Domain, ExchangeStats, HandshakeError, OpenError, ServerPorts, StatsRecord, WaitStrategy, ipc,
};
use aarl_protocol::transport::ServerTransport;
use serde::{Deserialize, Serialize};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// What the server reports to the launcher at the end of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ServerStats {
    pub session: SessionReport,
    /// Transport counters and the decision-latency histogram (absent without takers).
    pub exchange: Option<StatsRecord>,
}

/// Where the server writes its counters inside the run folder.
pub fn stats_path(run_dir: &Path) -> PathBuf {
    run_dir.join("logs").join("server-stats.json")
}

#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error(transparent)]
    RunFile(#[from] RunFileError),
    #[error("config: {0}")]
    Config(#[from] ConfigError),
    #[error("opening the transport's ports: {0}")]
    Open(#[from] OpenError),
    #[error(transparent)]
    Handshake(#[from] HandshakeError),
    #[error(transparent)]
    Session(#[from] SessionError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Checkpoint(#[from] CheckpointFileError),
    #[error("cannot resume: {0}")]
    Resume(String),
}

impl ServeError {
    pub fn is_bad_input(&self) -> bool {
        matches!(self, ServeError::RunFile(_) | ServeError::Config(_))
    }
}

/// One run as the server sees it, whatever the transport.
#[derive(Debug, Clone, Copy)]
pub struct ServeSetup<'a> {
    pub world: &'a WorldConfig,
    pub seed: u64,
    /// Cycles to simulate.
    pub cycles: u64,
    pub realtime: bool,
    /// The run folder; `episodes.csv` is written there as episodes end.
    pub out: &'a Path,
    /// Raised by a signal handler: the run stops at the next cycle boundary.
    pub stop: &'a AtomicBool,
    /// Where to write a cycle-by-cycle trace, if anywhere.
    pub trace: Option<&'a Path>,
    /// When to checkpoint ([`CheckpointEvery::Never`] for standalone runs).
    pub checkpoint_every: CheckpointEvery,
    /// CRC-32 of the run's `config.toml`, recorded in every checkpoint.
    pub config_crc: u32,
    /// Go on from this checkpoint instead of starting afresh: the world, the counters and the
    /// episode logs (cut back to where the checkpoint had them) continue from there.
    pub resume: Option<&'a ServerCheckpoint>,
    /// Record these episodes for replay into `out/replay/`.
    pub record: Option<RecordSelection>,
}

/// What a served run produced besides `episodes.csv`.
#[derive(Debug, Clone, Copy)]
pub struct Served {
    pub session: SessionReport,
    pub episodes: EpisodeStats,
}

/// Builds the world, runs the session over `link` (`None` when the server's own keepaway
/// takers play) and writes every finished episode to `out/episodes.csv` and `out/episodes.kwy`
/// as it ends.
pub fn serve_session(
    setup: &ServeSetup<'_>,
    link: Option<&mut dyn TakerLink>,
) -> Result<Served, ServeError> {
    setup.world.validate()?;
    let (csv_path, kwy_path) = (
        setup.out.join("episodes.csv"),
        setup.out.join("episodes.kwy"),
    );
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ServeError::Io { path, source }
    };
    let (keepers, takers) = (setup.world.takers + 1, setup.world.takers);
    let (mut world, csv, kwy, mut episodes, prior) = match setup.resume {
        None => {
            // Each output file: created, then its header written; an error names the file.
            let create = |path: &Path| {
                std::fs::File::create(path)
                    .map(BufWriter::new)
                    .map_err(io(path))
            };
            let csv = EpisodeWriter::new(create(&csv_path)?).map_err(io(&csv_path))?;
            let kwy = KwyWriter::new(create(&kwy_path)?, keepers, takers, setup.world.field)
                .map_err(io(&kwy_path))?;
            let world = World::new(setup.world, setup.seed)?;
            (
                world,
                csv,
                kwy,
                EpisodeStats::new(setup.cycles),
                SessionReport::default(),
            )
        }
        Some(c) => {
            if c.config_crc != setup.config_crc {
                return Err(ServeError::Resume(
                    "config.toml changed since the checkpoint was taken".into(),
                ));
            }
            let mut world = c.world.clone();
            world.set_run_id(setup.world.run_id);
            if world.config() != setup.world {
                return Err(ServeError::Resume(
                    "the checkpoint's world is not this run's".into(),
                ));
            }
            let csv = EpisodeWriter::resume(cut_back(&csv_path, c.csv_len, Some(c.csv_crc))?);
            let kwy = KwyWriter::resume(cut_back(&kwy_path, c.kwy_len, None)?);
            (world, csv, kwy, c.episodes, c.report)
        }
    };
    let trace = match setup.trace {
        Some(path) => {
            let file = std::fs::File::create(path).map_err(io(path))?;
            Some(TraceWriter::new(BufWriter::new(file), keepers, takers).map_err(io(path))?)
        }
        None => None,
    };
    let recorder = match setup.record {
        Some(selection) => {
            let dir = setup.out.join(crate::run::replay::DIR);
            Some(Recorder::new(setup.out, selection, &world).map_err(io(&dir))?)
        }
        None => None,
    };
    let mut writer = (((csv, kwy), trace), recorder);
    let opts = SessionOptions {
        cycles: setup.cycles,
        realtime: setup.realtime,
        stop: setup.stop,
        prior,
    };
    let mut checkpoints = Checkpointer::new(
        setup.out,
        setup.checkpoint_every,
        setup.config_crc,
        episodes.episodes(),
    );
    if let Some(c) = setup.resume {
        checkpoints.resumed_from(c.cycle());
    }
    let session = session::run(
        &mut world,
        link,
        &mut writer,
        &mut episodes,
        opts,
        Some(&mut checkpoints),
    )?;
    Ok(Served { session, episodes })
}

/// Opens an episode log to append to after cutting it back to the `len` bytes a checkpoint
/// had (whatever a crashed run wrote after it goes), checking that those bytes are the ones
/// the checkpoint saw when it recorded their CRC.
fn cut_back(
    path: &Path,
    len: u64,
    crc: Option<u32>,
) -> Result<BufWriter<std::fs::File>, ServeError> {
    use std::io::{Seek, SeekFrom};
    let io = |source| ServeError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(crc) = crc
        && aarl_protocol::checkpoint::prefix_crc32(path, len).map_err(io)? != crc
    {
        return Err(ServeError::Resume(format!(
            "{} changed before the checkpoint's end ({len} bytes)",
            path.display()
        )));
    }
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io)?;
    if file.metadata().map_err(io)?.len() < len {
        return Err(ServeError::Resume(format!(
            "{} is shorter than at the checkpoint ({len} bytes)",
            path.display()
        )));
    }
    file.set_len(len).map_err(io)?;
    file.seek(SeekFrom::Start(len)).map_err(io)?;
    Ok(BufWriter::new(file))
}

/// The `aarl-server` process of `aarl run` (`--transport shm` or `zenoh`): the run's
/// `config.toml` in, the takers over iceoryx2 (or, with `listen`, over Zenoh on that
/// endpoint), `episodes.csv` and the server's counters (`logs/server-stats.json`) out; with
/// `resume`, it goes on from the checkpoint taken at that cycle. Returns when the run is over
/// (or `stop` was raised).
pub fn serve(
    config: &Path,
    run_id: u64,
    out: &Path,
    stop: &Arc<AtomicBool>,
    resume: Option<u64>,
    listen: Option<&str>,
) -> Result<ServerStats, ServeError> {
    let file = ServerRunFile::load(config)?;
    let world = file.world_config(run_id);
    world.validate()?;
    let resumed = resume
        .map(|cycle| ServerCheckpoint::load(out, cycle))
        .transpose()?;
    let mut setup = file.setup(&world, out, stop);
    setup.resume = resumed.as_ref();
    let (session, exchange) = if world.taker_control == TakerControl::Keepaway {
        (serve_session(&setup, None)?.session, None)
    } else {
        let handshake = file.runtime.handshake_timeout();
        let timeout = file.runtime.message_timeout();
        let (session, mut exchange) = match listen {
            Some(endpoint) => {
                let mut ports = NetServerPorts::open(endpoint, run_id, world.takers)?;
                ports.abort_on(Arc::clone(stop));
                tracing::info!(
                    takers = world.takers,
                    "listening on {endpoint} (run id {run_id:016x}); waiting for the takers"
                );
                ports.wait_for_takers(handshake)?;
                serve_over(&setup, ports, timeout)?
            }
            None => {
                let domain = Domain::new(run_id)?;
                let wait = WaitStrategy::spin_then_block(file.runtime.spin());
                let mut ports = ServerPorts::<ipc::Service>::create(&domain, world.takers, wait)?;
                ports.abort_on(Arc::clone(stop));
                tracing::info!(takers = world.takers, "waiting for the takers");
                ports.wait_for_takers(handshake)?;
                serve_over(&setup, ports, timeout)?
            }
        };
        if let Some(prior) = resumed.as_ref().and_then(|c| c.exchange.as_ref()) {
            exchange.merge(&ExchangeStats::from_record(prior));
        }
        (session, Some(exchange.to_record()))
    };
    let server_stats = ServerStats { session, exchange };
    let path = stats_path(out);
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ServeError::Io { path, source }
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    write_json_atomic(&path, &server_stats).map_err(io(&path))?;
    Ok(server_stats)
}

/// The session over a transport's ports once every taker said hello; returns what the
/// server counted and the transport's counters.
fn serve_over<P: ServerTransport>(
    setup: &ServeSetup<'_>,
    ports: P,
    timeout: std::time::Duration,
) -> Result<(SessionReport, ExchangeStats), ServeError> {
    tracing::info!("all takers connected; running to cycle {}", setup.cycles);
    let mut link = PortsLink::new(ports, timeout);
    let served = serve_session(setup, Some(&mut link))?;
    Ok((served.session, link.ports().stats().clone()))
}
