//! `aarl-taker`: one learning taker process of a run started by `aarl run`.

use aarl_agent::process;
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "aarl-taker",
    version,
    about = "One aarl taker: arguments, SCAF, grounded extension, SARSA(λ)"
)]
struct Cli {
    /// The run's config.toml (written by `aarl run`).
    #[arg(long)]
    config: PathBuf,
    /// Run id (hex) naming the run's iceoryx2 domain.
    #[arg(long, value_parser = aarl_protocol::parse_run_id)]
    run_id: u64,
    /// This taker's number, 1-based (taker-1 is T1).
    #[arg(long)]
    taker: usize,
    /// The run folder (the taker writes logs/taker-<i>-stats.json there at the end, and its
    /// checkpoints to checkpoint/).
    #[arg(long)]
    out: PathBuf,
    /// Go on from the run's checkpoint taken at this cycle (given by `aarl run --resume`).
    #[arg(long)]
    resume_cycle: Option<u64>,
}

fn main() -> ExitCode {
    aarl_protocol::process::init_logging();
    let cli = Cli::parse();
    if cli.taker == 0 {
        eprintln!("aarl-taker: --taker is 1-based");
        return ExitCode::from(2);
    }
    let me = cli.taker - 1;
    let stop = match aarl_protocol::process::stop_flag() {
        Ok(stop) => stop,
        Err(e) => {
            eprintln!("aarl-taker: cannot install the signal handler: {e}");
            return ExitCode::from(1);
        }
    };
    if let Err(e) = aarl_protocol::process::follow_launcher() {
        eprintln!("aarl-taker: {e}");
        return ExitCode::from(1);
    }
    let place = process::TakerRun {
        config: &cli.config,
        run_id: cli.run_id,
        me,
        out: &cli.out,
        resume: cli.resume_cycle,
    };
    match process::run(&place, &stop) {
        Ok(stats) => {
            let path = process::stats_path(&cli.out, me);
            let written = serde_json::to_vec_pretty(&stats)
                .map_err(std::io::Error::other)
                .and_then(|bytes| std::fs::write(&path, bytes));
            if let Err(e) = written {
                eprintln!("aarl-taker: {}: {e}", path.display());
                return ExitCode::from(1);
            }
            tracing::info!(
                decisions = stats.counters.decisions,
                "taker {} finished",
                cli.taker
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("aarl-taker {}: {e}", cli.taker);
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}
