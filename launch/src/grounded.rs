//! `aarl grounded`: the grounded extension of an ICCMA 2023, ASPARTIX apx or `.vaf` file,
//! also under the ICCMA solver calling convention (`-p SE-GR -f FILE`, `-p DC-GR -f FILE
//! -a ARG`). Parsing and solving live in the agent library; malformed input exits 2 with
//! `FILE:LINE: what is wrong`.

use aarl_agent::argumentation::af::{Grounded, Label};
use aarl_agent::argumentation::formats::{Format, Framework};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    Iccma,
    Apx,
    Vaf,
}

#[derive(Debug, clap::Args)]
pub struct GroundedArgs {
    /// The framework file.
    pub file: Option<PathBuf>,
    /// The file format; by default from the extension (.af, .apx, .vaf), else the content.
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// ICCMA problem: SE-GR (print the extension) or DC-GR (is ARG in it?).
    #[arg(short = 'p', long = "problem")]
    pub problem: Option<String>,
    /// ICCMA convention for the framework file.
    #[arg(short = 'f', long = "file", conflicts_with = "file")]
    pub file_flag: Option<PathBuf>,
    /// The argument queried by DC-GR.
    #[arg(short = 'a', long = "argument")]
    pub argument: Option<String>,
    /// ICCMA convention: list the supported problems and exit.
    #[arg(long)]
    pub problems: bool,
}

fn bad_input(message: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("{message}");
    Ok(ExitCode::from(2))
}

pub fn main(args: GroundedArgs) -> anyhow::Result<ExitCode> {
    let mut stdout = std::io::stdout().lock();
    if args.problems {
        writeln!(stdout, "[SE-GR,DC-GR]")?;
        return Ok(ExitCode::SUCCESS);
    }
    let credulous = match args.problem.as_deref() {
        None | Some("SE-GR") => false,
        Some("DC-GR") => true,
        Some(other) => {
            return bad_input(format_args!(
                "unsupported problem {other}; supported: SE-GR, DC-GR"
            ));
        }
    };
    if credulous != args.argument.is_some() {
        return bad_input("-a ARG goes with -p DC-GR, and DC-GR needs -a ARG");
    }
    let Some(path) = args.file.or(args.file_flag) else {
        return bad_input("no framework file given (FILE or -f FILE)");
    };
    let file = path.display();
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) => return bad_input(format_args!("{file}: {e}")),
    };
    let format = match args.format {
        Some(FormatArg::Iccma) => Format::Iccma,
        Some(FormatArg::Apx) => Format::Apx,
        Some(FormatArg::Vaf) => Format::Vaf,
        None => Format::detect(&path, &bytes),
    };
    let framework = match Framework::parse(format, &bytes) {
        Ok(fw) => fw,
        Err(e) => return bad_input(format_args!("{file}:{}: {}", e.line, e.reason)),
    };
    drop(bytes);
    let mut solver = Grounded::new();
    let labels = solver.solve(&framework.af);
    match &args.argument {
        Some(arg) => {
            let Some(a) = framework.find(arg) else {
                return bad_input(format_args!("{file}: no argument {arg}"));
            };
            writeln!(
                stdout,
                "{}",
                if labels[a] == Label::In { "YES" } else { "NO" }
            )?;
        }
        None => stdout.write_all(&framework.extension_line(labels))?,
    }
    stdout.flush()?;
    Ok(ExitCode::SUCCESS)
}
