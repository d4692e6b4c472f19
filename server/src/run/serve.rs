//! The field server of `aarl run --transport shm`: the run's `config.toml` in, the takers
//! over iceoryx2, `episodes.csv` and the server's counters (`logs/server-stats.json`) out.

use crate::run::episodes::{EpisodeStats, EpisodeWriter, write_json_atomic};
use crate::run::run_file::ServerRunFile;
use crate::run::session::{self, SessionError, SessionOptions, SessionReport};
use crate::run::shm_link::ShmLink;
use crate::{ConfigError, TakerControl, World};
use aarl_protocol::RunFileError;
use aarl_protocol::shm::{Domain, ServerPorts, ShmError, StatsRecord, WaitStrategy, ipc};
use serde::{Deserialize, Serialize};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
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
    #[error(transparent)]
    Shm(#[from] ShmError),
    #[error(transparent)]
    Session(#[from] SessionError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl ServeError {
    pub fn is_bad_input(&self) -> bool {
        matches!(self, ServeError::RunFile(_) | ServeError::Config(_))
    }
}

/// Serves one run; returns when the run is over (or `stop` was raised).
pub fn serve(
    config: &Path,
    run_id: u64,
    out: &Path,
    stop: &AtomicBool,
) -> Result<ServerStats, ServeError> {
    let file = ServerRunFile::load(config)?;
    let world_config = file.world_config(run_id);
    world_config.validate()?;
    let mut world = World::new(&world_config, file.seed)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ServeError::Io { path, source }
    };
    let csv_path = out.join("episodes.csv");
    let csv_file = std::fs::File::create(&csv_path).map_err(io(&csv_path))?;
    let mut episodes = EpisodeWriter::new(BufWriter::new(csv_file)).map_err(io(&csv_path))?;
    let cycles = file.cycles();
    let mut stats = EpisodeStats::new(cycles);
    let opts = SessionOptions {
        cycles,
        realtime: file.realtime,
        stop,
    };

    let (session, exchange) = if world_config.taker_control == TakerControl::Keepaway {
        (
            session::run(&mut world, None, &mut episodes, &mut stats, opts)?,
            None,
        )
    } else {
        let domain = Domain::new(run_id)?;
        let wait = WaitStrategy::spin_then_block(file.runtime.spin());
        let mut ports = ServerPorts::<ipc::Service>::create(&domain, world_config.takers, wait)?;
        tracing::info!(takers = world_config.takers, "waiting for the takers");
        ports.wait_for_takers(file.runtime.handshake_timeout())?;
        tracing::info!("all takers connected; running {cycles} cycles");
        let mut link = ShmLink::new(ports, file.runtime.message_timeout());
        let report = session::run(&mut world, Some(&mut link), &mut episodes, &mut stats, opts)?;
        (report, Some(link.ports().stats().to_record()))
    };
    let server_stats = ServerStats { session, exchange };
    let path = stats_path(out);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    write_json_atomic(&path, &server_stats).map_err(io(&path))?;
    Ok(server_stats)
}
