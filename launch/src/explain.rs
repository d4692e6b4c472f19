//! `aarl explain`: reads the scenario and argument set, prints what the agent library's
//! [`Explanation`] says. Bad input exits 2 with `FILE:LINE: what is wrong`.

use aarl_agent::ArgumentSet;
use aarl_agent::argumentation::explain::{Explanation, Scenario};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// Scenario JSON: {"keepers": [[x,y],...], "takers": [[x,y],...], "ball": [x,y]}.
    #[arg(required_unless_present = "from")]
    pub scenario: Option<PathBuf>,
    /// Argument set (TOML) replacing the built-in one.
    #[arg(long, conflicts_with = "from")]
    pub args: Option<PathBuf>,
    /// Explain a decision recorded in this run folder (`aarl run --record`), with the run's
    /// argument set.
    #[arg(long, value_name = "RUN", conflicts_with = "scenario", requires_all = ["episode", "cycle"])]
    pub from: Option<PathBuf>,
    /// With --from: the episode (its number in episodes.csv).
    #[arg(long, requires = "from")]
    pub episode: Option<u64>,
    /// With --from: the decision's cycle (run cycles, as in episodes.csv).
    #[arg(long, requires = "from")]
    pub cycle: Option<u64>,
    /// With --from and `--exchange local`: whose SCAF (1-based) [default: 1].
    #[arg(long, requires = "from")]
    pub taker: Option<usize>,
    /// Print the simplified AF as Graphviz DOT instead of JSON.
    #[arg(long)]
    pub dot: bool,
}

fn bad_input(message: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("{message}");
    Ok(ExitCode::from(2))
}

pub fn main(args: ExplainArgs) -> anyhow::Result<ExitCode> {
    if let Some(run) = &args.from {
        let explanation = match recorded(run, &args) {
            Ok(e) => e,
            Err(e) => return bad_input(format_args!("aarl explain: {e:#}")),
        };
        return print(&explanation, args.dot);
    }
    let Some(scenario) = &args.scenario else {
        return bad_input("aarl explain: give a scenario file or --from RUN");
    };
    let file = scenario.display();
    let text = match std::fs::read_to_string(scenario) {
        Ok(t) => t,
        Err(e) => return bad_input(format_args!("{file}: {e}")),
    };
    let scene = match Scenario::from_json(&text).map(|s| s.scene()) {
        Ok(Ok(scene)) => scene,
        Ok(Err(e)) => return bad_input(format_args!("{file}:1: {e}")),
        Err(e) => return bad_input(format_args!("{file}:{e}")),
    };
    let set = match &args.args {
        Some(path) => match ArgumentSet::from_file(path) {
            Ok(set) => set,
            Err(e) => return bad_input(e),
        },
        None => ArgumentSet::builtin(),
    };
    let explanation = match Explanation::new(&scene, &set) {
        Ok(e) => e,
        Err(e) => return bad_input(format_args!("{file}: {e}")),
    };
    print(&explanation, args.dot)
}

fn print(explanation: &Explanation, dot: bool) -> anyhow::Result<ExitCode> {
    let out = if dot {
        explanation.to_dot()
    } else {
        explanation.to_json() + "\n"
    };
    std::io::stdout().lock().write_all(out.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// The recorded decision `--episode K --cycle C` of the run in `run`.
fn recorded(run: &std::path::Path, args: &ExplainArgs) -> anyhow::Result<Explanation> {
    let (Some(k), Some(cycle)) = (args.episode, args.cycle) else {
        anyhow::bail!("--from needs --episode and --cycle");
    };
    let recorded = crate::replay::RecordedRun::open(run)?;
    let episode = recorded.load(run, Some(k))?;
    let Some(d) = episode.decision_cycles.iter().position(|&c| c == cycle) else {
        let near: Vec<String> = episode
            .decision_cycles
            .iter()
            .filter(|c| c.abs_diff(cycle) <= 10)
            .map(u64::to_string)
            .collect();
        anyhow::bail!(
            "episode {k} (cycles {}-{}) has no decision at cycle {cycle}{}",
            episode.start_cycle,
            episode.end_cycle,
            if near.is_empty() {
                String::new()
            } else {
                format!("; decisions near it: {}", near.join(", "))
            }
        );
    };
    let taker = args.taker.unwrap_or(1);
    if taker == 0 || taker > episode.n() {
        anyhow::bail!("--taker {taker}: the run has takers 1 to {}", episode.n());
    }
    recorded.explain(&episode, d, taker - 1)
}
