//! The part of a run's `config.toml` (written by `aarl run`) that a taker reads. The file is
//! the one source of truth for every process of a run; keys that belong to the server or the
//! launcher are ignored here.

use crate::channel::ExchangeConfig;
use crate::learning::shaping::ShapingConfig;
use crate::taker::TakerSetup;
use crate::{ArgSetError, ArgumentSet, LearnerConfig, Strategy};
use aarl_protocol::{RuntimeConfig, load_run_file};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize)]
#[serde(default)]
pub struct TakerRunFile {
    pub takers: usize,
    pub strategy: Strategy,
    pub seed: u64,
    /// The mode and the channel (`exchange = "arguments"`, or an `[exchange]` table).
    pub exchange: ExchangeConfig,
    /// Argument-set file; the built-in set (the paper's) when absent.
    pub args: Option<PathBuf>,
    /// Overrides the argument set's c (Eq. 1).
    pub c: Option<f64>,
    pub learner: LearnerConfig,
    pub shaping: ShapingConfig,
    pub runtime: RuntimeConfig,
    /// 100 ms cycles instead of lock-step: a teammate late past the exchange deadline is
    /// given up for that decision instead of failing the run.
    pub realtime: bool,
    /// CRC-32 of the file as read (checkpoints record it).
    #[serde(skip)]
    pub config_crc: u32,
}

impl Default for TakerRunFile {
    fn default() -> Self {
        TakerRunFile {
            takers: 2,
            strategy: Strategy::default(),
            seed: 0,
            exchange: ExchangeConfig::default(),
            args: None,
            c: None,
            learner: LearnerConfig::default(),
            shaping: ShapingConfig::default(),
            runtime: RuntimeConfig::default(),
            realtime: false,
            config_crc: 0,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    #[error(transparent)]
    File(#[from] aarl_protocol::RunFileError),
    #[error(transparent)]
    Arguments(#[from] ArgSetError),
    #[error("c = {0}: Eq. 1 needs a finite c > 0")]
    C(f64),
}

impl TakerRunFile {
    pub fn load(path: &Path) -> Result<TakerRunFile, RunFileError> {
        let mut file: TakerRunFile = load_run_file(path)?;
        file.config_crc = aarl_protocol::checkpoint::config_crc32(path).map_err(|source| {
            aarl_protocol::RunFileError::Read {
                path: path.display().to_string(),
                source,
            }
        })?;
        Ok(file)
    }

    /// The argument set of the run, with the `c` override applied.
    pub fn argument_set(&self) -> Result<ArgumentSet, RunFileError> {
        let mut set = match &self.args {
            Some(path) => ArgumentSet::from_file(path)?,
            None => ArgumentSet::builtin(),
        };
        if let Some(c) = self.c {
            if !(c.is_finite() && c > 0.0) {
                return Err(RunFileError::C(c));
            }
            set.c = c;
        }
        Ok(set)
    }

    /// The setup of taker `me` (0-based) of this run.
    pub fn setup<'a>(&'a self, me: usize, arguments: &'a ArgumentSet) -> TakerSetup<'a> {
        TakerSetup {
            me,
            takers: self.takers,
            strategy: self.strategy,
            exchange: self.exchange.mode,
            arguments,
            learner: &self.learner,
            shaping: &self.shaping,
            seed: crate::taker::taker_seed(self.seed, me),
            channel: &self.exchange.channel,
            channel_seed: crate::channel::channel_seed(self.seed, me),
        }
    }
}
