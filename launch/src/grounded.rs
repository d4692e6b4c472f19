use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct GroundedArgs {
    /// The framework file.
    pub file: Option<PathBuf>,
}

pub fn main(_args: GroundedArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("grounded is not built yet")
}
