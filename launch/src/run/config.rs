//! The resolved configuration of one run: defaults, then `--config FILE`, then flags. It is
//! written to the run folder as `config.toml`, which every process of the run reads and which
//! reproduces the run when given back to `aarl run --config`.

use aarl_agent::channel::ExchangeConfig;
use aarl_agent::learning::shaping::ShapingConfig;
use aarl_agent::{LearnerConfig, Strategy};
use aarl_protocol::RuntimeConfig;
use aarl_server::run::replay::RecordSelection;
use aarl_server::{ObservationMode, TakerControl, WorldConfig};
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// How the server and the takers talk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Transport {
    /// Separate processes over iceoryx2 shared memory.
    #[default]
    Shm,
    /// The same server and taker code stepped in one process.
    InProcess,
    /// Separate processes over Zenoh (here on loopback TCP; across hosts with
    /// `aarl-server --listen` and `aarl-taker --connect`).
    Zenoh,
}

impl Transport {
    pub fn name(self) -> &'static str {
        match self {
            Transport::Shm => "shm",
            Transport::InProcess => "in-process",
            Transport::Zenoh => "zenoh",
        }
    }
}

/// What a learning run is made of (the contract's `aarl run` options plus the learner,
/// simulator, shaping and transport tables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    pub takers: usize,
    pub strategy: Strategy,
    /// Simulated hours (36,000 cycles each).
    pub hours: f64,
    pub seed: u64,
    pub transport: Transport,
    /// `exchange = "arguments"|"local"`, or an `[exchange]` table adding the channel.
    pub exchange: ExchangeConfig,
    pub observation: ObservationMode,
    pub realtime: bool,
    /// Side of the square field in metres.
    pub field: f64,
    /// Argument-set file (TOML); the built-in set when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub args: Option<PathBuf>,
    /// Overrides the argument set's c of Eq. 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c: Option<f64>,
    /// Episodes recorded for `aarl replay` (`all`, `last:K`, `every:K`, `A-B`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub record: Option<RecordSelection>,
    pub world: WorldConfig,
    pub learner: LearnerConfig,
    pub shaping: ShapingConfig,
    pub runtime: RuntimeConfig,
}

impl Default for RunConfig {
    fn default() -> Self {
        let world = WorldConfig::default();
        RunConfig {
            takers: world.takers,
            strategy: Strategy::Aarl,
            hours: 1.0,
            seed: 1,
            transport: Transport::Shm,
            exchange: ExchangeConfig::default(),
            observation: world.observation,
            realtime: false,
            field: world.field,
            args: None,
            c: None,
            record: None,
            world,
            learner: LearnerConfig::default(),
            shaping: ShapingConfig::default(),
            runtime: RuntimeConfig::default(),
        }
    }
}

/// Longest run: a million simulated hours (3.6e10 cycles) is far beyond any experiment and
/// well inside the cycle counters.
pub const MAX_HOURS: f64 = 1e6;

impl RunConfig {
    /// Reads a user's config file; unknown keys are errors (a typo must not silently run the
    /// defaults). Relative `args` paths are taken relative to the file.
    pub fn from_file(path: &Path) -> anyhow::Result<RunConfig> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        RunConfig::from_toml_in(&text, &path.display().to_string(), dir)
    }

    /// The config in `text` as if read from a file in `dir` (relative `args` paths are taken
    /// relative to `dir`); `origin` names it in errors.
    pub fn from_toml_in(text: &str, origin: &str, dir: &Path) -> anyhow::Result<RunConfig> {
        let mut config = RunConfig::from_toml_str(text, origin)?;
        if let Some(args) = &config.args
            && args.is_relative()
        {
            config.args = Some(dir.join(args));
        }
        Ok(config)
    }

    /// The config in `text`; `origin` names it in errors, with the line.
    pub fn from_toml_str(text: &str, origin: &str) -> anyhow::Result<RunConfig> {
        toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start].matches('\n').count() + 1);
            match line {
                Some(line) => anyhow::anyhow!("{origin}:{line}: {}", e.message()),
                None => anyhow::anyhow!("{origin}: {}", e.message()),
            }
        })
    }

    /// Copies the top-level keys into the tables that repeat them, so `config.toml` reads
    /// the same whichever way a process looks at it, and checks every part.
    pub fn resolve(&mut self) -> anyhow::Result<()> {
        self.world.takers = self.takers;
        self.world.field = self.field;
        self.world.observation = self.observation;
        self.world.taker_control = if self.strategy == Strategy::Keepaway {
            TakerControl::Keepaway
        } else {
            TakerControl::Learning
        };
        self.world.run_id = 0;
        self.world.validate().context("config")?;
        self.learner.validate().context("config")?;
        self.runtime.validate().context("config")?;
        self.exchange.channel.validate().context("config")?;
        if !(self.hours > 0.0 && self.hours <= MAX_HOURS) {
            anyhow::bail!(
                "config: hours = {:?}: must be more than 0 and at most {MAX_HOURS}",
                self.hours
            );
        }
        if let Some(c) = self.c
            && !(c > 0.0 && c <= 1e6)
        {
            anyhow::bail!("config: c = {c:?}: Eq. 1 needs 0 < c <= 1e6");
        }
        if let Some(args) = &self.args {
            let absolute = std::path::absolute(args)
                .with_context(|| format!("argument set {}", args.display()))?;
            aarl_agent::ArgumentSet::from_file(&absolute)?;
            self.args = Some(absolute);
        }
        Ok(())
    }

    pub fn cycles(&self) -> u64 {
        aarl_protocol::cycles_for_hours(self.hours)
    }

    pub fn to_toml(&self) -> anyhow::Result<String> {
        Ok(toml::to_string(self)?)
    }

    /// The default run folder: `runs/<strategy>-<N>t-s<seed>-<timestamp>/`.
    pub fn default_out(&self) -> PathBuf {
        PathBuf::from("runs").join(format!(
            "{}-{}t-s{}-{}",
            self.strategy.name(),
            self.takers,
            self.seed,
            timestamp()
        ))
    }
}

/// UTC `YYYYMMDD-HHMMSS` of now (civil-from-days, H. Hinnant's algorithm).
fn timestamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutated_configs_give_a_config_or_an_error_never_a_panic() {
        // 100,000 seeded mutations of a complete config (issue 10's fuzzing).
        let valid = RunConfig::default().to_toml().unwrap();
        let mut m = aarl_protocol::fuzz::Mutator::new(8);
        let mut accepted = 0;
        for _ in 0..100_000 {
            let bytes = m.mutate(valid.as_bytes());
            let Ok(text) = std::str::from_utf8(&bytes) else {
                continue;
            };
            if let Ok(mut config) = RunConfig::from_toml_str(text, "fuzz")
                && config.resolve().is_ok()
            {
                accepted += 1;
            }
        }
        assert!(accepted > 0);
        eprintln!("run configs: {accepted} of 100000 mutations accepted");
    }

    #[test]
    fn the_written_config_reads_back_identically() {
        let mut c = RunConfig {
            takers: 3,
            strategy: Strategy::Sarsa,
            ..RunConfig::default()
        };
        c.resolve().unwrap();
        let text = c.to_toml().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("config.toml");
        std::fs::write(&path, &text).unwrap();
        assert_eq!(RunConfig::from_file(&path).unwrap(), c);
        // The server and the takers read the same file with their own views.
        let server = aarl_server::run::run_file::ServerRunFile::load(&path).unwrap();
        assert_eq!(server.world_config(0), c.world);
        let taker = aarl_agent::run_file::TakerRunFile::load(&path).unwrap();
        assert_eq!(taker.strategy, Strategy::Sarsa);
        assert_eq!(taker.learner, c.learner);
    }

    #[test]
    fn a_typo_is_an_error_naming_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, "takers = 3\nhourz = 2\n").unwrap();
        let err = RunConfig::from_file(&path).unwrap_err().to_string();
        assert!(err.contains("bad.toml:2:"), "{err}");
    }

    #[test]
    fn timestamps_look_like_dates() {
        let t = timestamp();
        assert_eq!(t.len(), 15);
        assert!(t.starts_with("20"), "{t}");
    }
}
