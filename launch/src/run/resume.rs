//! `aarl run --resume RUN`: go on with a crashed or interrupted run from its newest complete
//! checkpoint. A checkpoint is complete when the server's file and every taker's file of one
//! cycle load, belong to this `config.toml`, and `episodes.csv` still starts with the bytes
//! the checkpoint saw; an incomplete or damaged one is reported and the one before it tried.
//! Without any, the run starts afresh in its folder.

use super::config::RunConfig;
use super::folder::{self, RunFolder};
use super::{Resume, execute, go_on, report};
use crate::experiment::results::{self, Found};
use aarl_agent::Taker;
use aarl_agent::run_file::TakerRunFile;
use aarl_protocol::Strategy;
use aarl_protocol::checkpoint::{self, Writer};
use aarl_server::run::checkpoint::ServerCheckpoint;
use anyhow::Context;
use std::path::Path;
use std::process::ExitCode;

pub fn main(run: &Path, quiet: bool) -> anyhow::Result<ExitCode> {
    let config_path = run.join("config.toml");
    let config = match load_config(&config_path) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("aarl run --resume: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let _folder = match RunFolder::resume(run) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("aarl run --resume: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    if let Found::Finished(summary) = results::finished_summary(run) {
        println!(
            "{}: the run is finished ({} episodes); nothing to resume",
            run.display(),
            summary.episodes
        );
        return Ok(ExitCode::SUCCESS);
    }
    let interrupted =
        aarl_protocol::process::stop_flag().context("installing the signal handler")?;
    aarl_protocol::process::follow_launcher()?;
    let chosen = newest_complete(run, &config)?;
    let _progress = crate::progress::RunProgress::start(run, config.cycles(), quiet);
    let outcome = match chosen {
        Some(from) => {
            let cycle = from.cycle;
            eprintln!(
                "aarl run: resuming {} from its checkpoint at cycle {cycle} ({:.2} of {:.2} \
                 simulated hours)",
                run.display(),
                aarl_protocol::hours_of(cycle),
                config.hours
            );
            forget_after(run, &config, cycle)?;
            go_on(&config, run, &interrupted, Some(from))?
        }
        None => {
            eprintln!(
                "aarl run: {} has no complete checkpoint; starting the run afresh there",
                run.display()
            );
            folder::remove_run_files(run, &["config.toml"])?;
            execute(&config, run, &interrupted)?
        }
    };
    Ok(report(&config, run, outcome))
}

fn load_config(path: &Path) -> anyhow::Result<RunConfig> {
    if !path.is_file() {
        anyhow::bail!(
            "{} holds no run (no config.toml)",
            path.parent().unwrap_or(path).display()
        );
    }
    let mut config = RunConfig::from_file(path)?;
    config.resolve()?;
    Ok(config)
}

/// The newest complete checkpoint in `run`, telling the user about each newer one that is
/// not.
fn newest_complete(run: &Path, config: &RunConfig) -> anyhow::Result<Option<Resume>> {
    let config_path = run.join("config.toml");
    let crc = checkpoint::config_crc32(&config_path)
        .with_context(|| config_path.display().to_string())?;
    for cycle in checkpoint::cycles(run, Writer::Server) {
        match check(run, config, crc, cycle) {
            Ok(wall_seconds) => {
                return Ok(Some(Resume {
                    cycle,
                    wall_seconds,
                }));
            }
            Err(e) => eprintln!(
                "aarl run: the checkpoint at cycle {cycle} cannot be used ({e:#}); trying an \
                 earlier one"
            ),
        }
    }
    Ok(None)
}

/// Whether every part of the checkpoint at `cycle` is there, sound and this run's; returns the
/// wall time it recorded.
fn check(run: &Path, config: &RunConfig, crc: u32, cycle: u64) -> anyhow::Result<f64> {
    let server = ServerCheckpoint::load(run, cycle)?;
    if server.config_crc != crc {
        anyhow::bail!("config.toml changed since it was taken");
    }
    if server.cycle() != cycle || cycle >= config.cycles() {
        anyhow::bail!("the server's file is of cycle {}", server.cycle());
    }
    let csv = run.join("episodes.csv");
    let crc_now = checkpoint::prefix_crc32(&csv, server.csv_len)
        .with_context(|| csv.display().to_string())?;
    if crc_now != server.csv_crc {
        anyhow::bail!(
            "{} changed before the checkpoint's end ({} bytes)",
            csv.display(),
            server.csv_len
        );
    }
    let kwy = run.join("episodes.kwy");
    let kwy_len = std::fs::metadata(&kwy)
        .with_context(|| kwy.display().to_string())?
        .len();
    if kwy_len < server.kwy_len {
        anyhow::bail!("{} is shorter than at the checkpoint", kwy.display());
    }
    let wall_seconds = server.report.wall_seconds;
    if config.strategy == Strategy::Keepaway {
        return Ok(wall_seconds);
    }
    let file = TakerRunFile::load(&run.join("config.toml"))?;
    let arguments = file.argument_set()?;
    for me in 0..config.takers {
        let mut taker = Taker::new(&file.setup(me, &arguments))?;
        aarl_agent::resume::restore(&mut taker, run, cycle, crc)?;
    }
    Ok(wall_seconds)
}

/// Removes what the crashed part wrote after the checkpoint at `cycle` that the resumed run
/// writes again: newer (incomplete) checkpoint files and the summary of a run that finished
/// but whose files disagree.
fn forget_after(run: &Path, config: &RunConfig, cycle: u64) -> anyhow::Result<()> {
    let takers = if config.strategy == Strategy::Keepaway {
        0
    } else {
        config.takers
    };
    let writers = std::iter::once(Writer::Server).chain((0..takers).map(Writer::Taker));
    for writer in writers {
        for newer in checkpoint::cycles(run, writer)
            .into_iter()
            .filter(|&c| c > cycle)
        {
            let path = checkpoint::file(run, writer, newer);
            std::fs::remove_file(&path).with_context(|| path.display().to_string())?;
        }
    }
    let summary = run.join("summary.json");
    if summary.exists() {
        std::fs::remove_file(&summary).with_context(|| summary.display().to_string())?;
    }
    Ok(())
}
