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

pub fn main(_args: ExplainArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("explain is not built yet")
}
