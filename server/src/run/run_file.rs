//! The part of a run's `config.toml` (written by `aarl run`) that the server reads. The file
//! is the one source of truth for every process of a run; unknown keys belong to the takers or
//! the launcher and are ignored here.

use crate::run::serve::ServeSetup;
use crate::sim::config::{ObservationMode, TakerControl, WorldConfig};
use aarl_protocol::{RunFileError, RuntimeConfig, Strategy, load_run_file};
use serde::Deserialize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

#[derive(Debug, Clone, Deserialize)]
#[serde(default)]
pub struct ServerRunFile {
    pub takers: usize,
    pub strategy: Strategy,
    pub hours: f64,
    pub seed: u64,
    pub realtime: bool,
    pub field: f64,
    pub observation: ObservationMode,
    pub world: WorldConfig,
    pub runtime: RuntimeConfig,
    /// Episodes to record for replay.
    pub record: Option<crate::run::replay::RecordSelection>,
    /// CRC-32 of the file as read (checkpoints record it).
    #[serde(skip)]
    pub config_crc: u32,
}

impl Default for ServerRunFile {
    fn default() -> Self {
        let world = WorldConfig::default();
        ServerRunFile {
            takers: world.takers,
            strategy: Strategy::default(),
            hours: 1.0,
            seed: 0,
            realtime: false,
            field: world.field,
            observation: world.observation,
            world,
            runtime: RuntimeConfig::default(),
            record: None,
            config_crc: 0,
        }
    }
}

impl ServerRunFile {
    pub fn load(path: &Path) -> Result<ServerRunFile, RunFileError> {
        let mut file: ServerRunFile = load_run_file(path)?;
        file.config_crc =
            aarl_protocol::checkpoint::config_crc32(path).map_err(|source| RunFileError::Read {
                path: path.display().to_string(),
                source,
            })?;
        Ok(file)
    }

    /// The world of this run: the `[world]` table with the top-level keys applied (they are
    /// what users set; the table holds the rest).
    pub fn world_config(&self, run_id: u64) -> WorldConfig {
        WorldConfig {
            takers: self.takers,
            field: self.field,
            observation: self.observation,
            taker_control: if self.strategy == Strategy::Keepaway {
                TakerControl::Keepaway
            } else {
                TakerControl::Learning
            },
            run_id,
            ..self.world.clone()
        }
    }

    /// Cycles to simulate (at least one).
    pub fn cycles(&self) -> u64 {
        aarl_protocol::cycles_for_hours(self.hours)
    }

    /// The run as [`serve_session`](crate::run::serve::serve_session) takes it, with `world`
    /// from [`ServerRunFile::world_config`].
    pub fn setup<'a>(
        &self,
        world: &'a WorldConfig,
        out: &'a Path,
        stop: &'a AtomicBool,
    ) -> ServeSetup<'a> {
        ServeSetup {
            world,
            seed: self.seed,
            cycles: self.cycles(),
            realtime: self.realtime,
            out,
            stop,
            trace: None,
            checkpoint_every: self.runtime.checkpoint_every(),
            config_crc: self.config_crc,
            resume: None,
            record: self.record,
        }
    }
}
