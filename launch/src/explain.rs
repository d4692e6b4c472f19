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
    pub scenario: PathBuf,
    /// Argument set (TOML) replacing the built-in one.
    #[arg(long)]
    pub args: Option<PathBuf>,
    /// Print the simplified AF as Graphviz DOT instead of JSON.
    #[arg(long)]
    pub dot: bool,
}

fn bad_input(message: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("{message}");
    Ok(ExitCode::from(2))
}

pub fn main(args: ExplainArgs) -> anyhow::Result<ExitCode> {
    let file = args.scenario.display();
    let text = match std::fs::read_to_string(&args.scenario) {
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
    let out = if args.dot {
        explanation.to_dot()
    } else {
        explanation.to_json() + "\n"
    };
    std::io::stdout().lock().write_all(out.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
