//! The server's half of a run checkpoint (`aarl run --resume`): at a decision cycle, before
//! the takers see it, the whole world (every random stream included), the session's counters
//! and how far `episodes.csv` and `episodes.kwy` had got. The takers save their halves when
//! they read that cycle's observation, whose `checkpoint` flag the session sets. File layout
//! and writing: [`aarl_protocol::checkpoint`].

use crate::run::episodes::EpisodeStats;
use crate::run::session::SessionReport;
use crate::sim::world::World;
use aarl_protocol::checkpoint::{self, CheckpointEvery, CheckpointFileError, Writer};
use aarl_protocol::shm::StatsRecord;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Version 3 keeps the last step's commands, which version 2 dropped (a run resumed from it
/// lost the kicks of the cycle before its checkpoint).
const MAGIC: &[u8; 8] = b"AARLSRV4";

/// What the server saved; fields in the order they are encoded (bincode is positional, so
/// [`SavedRef`] must list the same fields in the same order).
#[derive(Debug, Clone, Deserialize)]
pub struct ServerCheckpoint {
    /// CRC-32 of the run's `config.toml` when the checkpoint was taken.
    pub config_crc: u32,
    pub world: World,
    pub report: SessionReport,
    pub episodes: EpisodeStats,
    /// Bytes of `episodes.csv` at the checkpoint, and their CRC-32.
    pub csv_len: u64,
    pub csv_crc: u32,
    /// Bytes of `episodes.kwy` at the checkpoint.
    pub kwy_len: u64,
    /// The server's transport counters so far (absent in-process and without takers).
    pub exchange: Option<StatsRecord>,
}

#[derive(Serialize)]
struct SavedRef<'a> {
    config_crc: u32,
    world: &'a World,
    report: &'a SessionReport,
    episodes: &'a EpisodeStats,
    csv_len: u64,
    csv_crc: u32,
    kwy_len: u64,
    exchange: Option<StatsRecord>,
}

impl ServerCheckpoint {
    /// The cycle the checkpoint was taken at (the next decision to be made).
    pub fn cycle(&self) -> u64 {
        self.world.cycle()
    }

    /// Reads the server's file of the checkpoint at `cycle` in `run`.
    pub fn load(run: &Path, cycle: u64) -> Result<ServerCheckpoint, CheckpointFileError> {
        checkpoint::read(
            &checkpoint::file(run, Writer::Server, cycle),
            MAGIC,
            "server",
        )
    }
}

/// Why the server could not checkpoint.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    File(#[from] CheckpointFileError),
}

/// Decides when the session checkpoints and writes the server's files.
#[derive(Debug)]
pub struct Checkpointer {
    run: PathBuf,
    every: CheckpointEvery,
    config_crc: u32,
    /// Episodes finished at the last checkpoint (or at the start).
    last_episodes: u64,
    last_time: Instant,
    /// Cycles of the two newest checkpoints written (newest first).
    kept: [Option<u64>; 2],
}

impl Checkpointer {
    /// Checkpoints of the run in `run` with `config.toml`'s CRC `config_crc`, starting from
    /// `episodes_so_far` finished episodes (0, or what a resumed checkpoint had).
    pub fn new(
        run: &Path,
        every: CheckpointEvery,
        config_crc: u32,
        episodes_so_far: u64,
    ) -> Checkpointer {
        Checkpointer {
            run: run.to_path_buf(),
            every,
            config_crc,
            last_episodes: episodes_so_far,
            last_time: Instant::now(),
            kept: [None, None],
        }
    }

    /// Whether to checkpoint at this decision cycle.
    pub fn due(&self, stats: &EpisodeStats) -> bool {
        match self.every {
            CheckpointEvery::Episodes(k) => stats.episodes() >= self.last_episodes + k,
            CheckpointEvery::Seconds(s) => self.last_time.elapsed().as_secs() >= s,
            CheckpointEvery::Never => false,
        }
    }

    /// Writes the server's file for the checkpoint at `world.cycle()` (the episode logs must
    /// be flushed) and removes its files older than the previous checkpoint.
    pub fn save(
        &mut self,
        world: &World,
        report: &SessionReport,
        stats: &EpisodeStats,
        exchange: Option<StatsRecord>,
    ) -> Result<(), SaveError> {
        let len = |name: &str| -> Result<(PathBuf, u64), SaveError> {
            let path = self.run.join(name);
            let len = std::fs::metadata(&path)
                .map_err(|source| SaveError::Io {
                    path: path.clone(),
                    source,
                })?
                .len();
            Ok((path, len))
        };
        let (csv, csv_len) = len("episodes.csv")?;
        let (_, kwy_len) = len("episodes.kwy")?;
        let csv_crc = checkpoint::prefix_crc32(&csv, csv_len).map_err(|source| SaveError::Io {
            path: csv.clone(),
            source,
        })?;
        let cycle = world.cycle();
        let saved = SavedRef {
            config_crc: self.config_crc,
            world,
            report,
            episodes: stats,
            csv_len,
            csv_crc,
            kwy_len,
            exchange,
        };
        checkpoint::write(
            &checkpoint::file(&self.run, Writer::Server, cycle),
            MAGIC,
            &saved,
        )?;
        self.kept = [Some(cycle), self.kept[0]];
        let keep: Vec<u64> = self.kept.iter().flatten().copied().collect();
        checkpoint::prune(&self.run, Writer::Server, &keep);
        self.last_episodes = stats.episodes();
        self.last_time = Instant::now();
        tracing::debug!(cycle, "checkpoint written");
        Ok(())
    }

    /// A resumed run goes on from the checkpoint at `cycle`: it is the one to keep next to the
    /// first new one.
    pub fn resumed_from(&mut self, cycle: u64) {
        self.kept = [Some(cycle), None];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::serve::{ServeError, ServeSetup, serve_session};
    use crate::{TakerControl, WorldConfig};
    use std::sync::atomic::AtomicBool;

    fn setup<'a>(
        world: &'a WorldConfig,
        out: &'a Path,
        stop: &'a AtomicBool,
        resume: Option<&'a ServerCheckpoint>,
    ) -> ServeSetup<'a> {
        ServeSetup {
            world,
            seed: 3,
            cycles: 8_000,
            realtime: false,
            out,
            stop,
            trace: None,
            checkpoint_every: CheckpointEvery::Episodes(5),
            config_crc: 42,
            resume,
            record: None,
        }
    }

    #[test]
    fn a_session_resumed_from_a_checkpoint_writes_the_same_logs() {
        let dir = tempfile::tempdir().unwrap();
        let (full, cut) = (dir.path().join("full"), dir.path().join("cut"));
        std::fs::create_dir_all(&full).unwrap();
        std::fs::create_dir_all(&cut).unwrap();
        let world = WorldConfig {
            takers: 2,
            taker_control: TakerControl::Keepaway,
            ..WorldConfig::default()
        };
        let stop = AtomicBool::new(false);
        let served = serve_session(&setup(&world, &full, &stop, None), None).unwrap();
        let kept = checkpoint::cycles(&full, Writer::Server);
        assert_eq!(
            kept.len(),
            2,
            "the two newest checkpoints are kept: {kept:?}"
        );
        let older = ServerCheckpoint::load(&full, kept[1]).unwrap();
        assert_eq!(older.cycle(), kept[1]);
        // As a crashed run leaves its logs: written past the checkpoint.
        for name in ["episodes.csv", "episodes.kwy"] {
            std::fs::copy(full.join(name), cut.join(name)).unwrap();
        }
        let resumed = serve_session(&setup(&world, &cut, &stop, Some(&older)), None).unwrap();
        for name in ["episodes.csv", "episodes.kwy"] {
            assert_eq!(
                std::fs::read(full.join(name)).unwrap(),
                std::fs::read(cut.join(name)).unwrap(),
                "{name}"
            );
        }
        assert_eq!(resumed.episodes, served.episodes);
        assert_eq!(resumed.session.cycles, served.session.cycles);

        // Another configuration, or a log changed before the checkpoint's end, is refused.
        let mut other = setup(&world, &cut, &stop, Some(&older));
        other.config_crc = 43;
        assert!(matches!(
            serve_session(&other, None),
            Err(ServeError::Resume(_))
        ));
        let csv = cut.join("episodes.csv");
        let mut bytes = std::fs::read(&csv).unwrap();
        bytes[40] ^= 1;
        std::fs::write(&csv, bytes).unwrap();
        let e = serve_session(&setup(&world, &cut, &stop, Some(&older)), None).unwrap_err();
        assert!(
            e.to_string().contains("changed before the checkpoint"),
            "{e}"
        );
    }
}
