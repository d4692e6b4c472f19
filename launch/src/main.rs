//! `aarl`: what users run. Starts and supervises the field server and the takers, runs
//! experiments, explains decisions and runs the argumentation engine on standard files.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod compare;
mod experiment;
mod explain;
mod grounded;
mod progress;
mod replay;
mod run;

#[derive(Debug, Parser)]
#[command(
    name = "aarl",
    version,
    about = "Argumentation Accelerated Reinforcement Learning for RoboCup Takeaway"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// One learning run: the field server plus N takers.
    Run(run::RunArgs),
    /// Why each taker was told what it was told, for one scenario.
    Explain(explain::ExplainArgs),
    /// The grounded extension of an AF or VAF file (ICCMA, ASPARTIX apx or .vaf).
    Grounded(grounded::GroundedArgs),
    /// Many seeded runs of several strategies: learning curves, plots and statistics (Fig. 4).
    Experiment(experiment::ExperimentArgs),
    /// Episode durations of runs against a reference log (keepaway .kwy or episodes.csv):
    /// statistics, Kolmogorov–Smirnov tests and a CDF plot.
    Compare(compare::CompareArgs),
    /// A self-contained HTML replay of a recorded episode, with the argumentation behind each
    /// decision.
    Replay(replay::ReplayArgs),
}

fn main() -> ExitCode {
    aarl_protocol::process::init_logging();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::main(args),
        Command::Explain(args) => explain::main(args),
        Command::Grounded(args) => grounded::main(args),
        Command::Experiment(args) => experiment::main(args),
        Command::Compare(args) => compare::main(args),
        Command::Replay(args) => replay::main(args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("aarl: {err:#}");
            ExitCode::from(1)
        }
    }
}
