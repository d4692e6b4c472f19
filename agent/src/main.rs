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
    /// Run id (hex) naming the run's iceoryx2 domain (or Zenoh keys); with --connect it
    /// defaults to the one the server derives from the same config.toml.
    #[arg(long, value_parser = aarl_protocol::parse_run_id, required_unless_present = "connect")]
    run_id: Option<u64>,
    /// This taker's number, 1-based (taker-1 is T1).
    #[arg(long)]
    taker: usize,
    /// The run folder (the taker writes logs/taker-<i>-stats.json there at the end, and its
    /// checkpoints to checkpoint/); with --connect it defaults to the config's folder.
    #[arg(long, required_unless_present = "connect")]
    out: Option<PathBuf>,
    /// Go on from the run's checkpoint taken at this cycle (given by `aarl run --resume`).
    #[arg(long)]
    resume_cycle: Option<u64>,
    /// Join the run over the network: the server's Zenoh endpoint, e.g. tcp/HOST:7447 (the
    /// server runs with `--listen`). Without it, the run's shared memory on this host.
    #[arg(long, value_name = "ENDPOINT")]
    connect: Option<String>,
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
    let run_id = match cli.run_id {
        Some(id) => id,
        None => match aarl_protocol::net::run_id_of_config(&cli.config) {
            Ok(id) => id,
            Err(e) => {
                eprintln!("aarl-taker: {}: {e}", cli.config.display());
                return ExitCode::from(2);
            }
        },
    };
    let out = cli.out.clone().unwrap_or_else(|| {
        let folder = cli.config.parent().unwrap_or(std::path::Path::new("."));
        folder.to_path_buf()
    });
    if let Err(e) = std::fs::create_dir_all(out.join("logs")) {
        eprintln!("aarl-taker: {}: {e}", out.join("logs").display());
        return ExitCode::from(1);
    }
    let place = process::TakerRun {
        config: &cli.config,
        run_id,
        me,
        out: &out,
        resume: cli.resume_cycle,
        connect: cli.connect.as_deref(),
    };
    match process::run(&place, &stop) {
        Ok(stats) => {
            let path = process::stats_path(&out, me);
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
