//! `aarl-taker`: one learning taker process of a run started by `aarl run`.

use aarl_agent::process;
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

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
    /// The run folder (the taker writes logs/taker-<i>-stats.json there at the end).
    #[arg(long)]
    out: PathBuf,
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let cli = Cli::parse();
    if cli.taker == 0 {
        eprintln!("aarl-taker: --taker is 1-based");
        return ExitCode::from(2);
    }
    let me = cli.taker - 1;
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGINT] {
        if let Err(e) = signal_hook::flag::register(sig, Arc::clone(&stop)) {
            eprintln!("aarl-taker: cannot install the signal handler: {e}");
            return ExitCode::from(1);
        }
    }
    match process::run(&cli.config, cli.run_id, me, &stop) {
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
