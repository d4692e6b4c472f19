//! What every aarl binary sets up the same way before it runs (feature `process`): logging to
//! stderr and a stop flag raised by SIGINT or SIGTERM, so a run stops cooperatively at a cycle
//! boundary and keeps what it wrote.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Logs to stderr: `RUST_LOG` when set, else `info` (warnings and progress notes included),
/// colours only on a terminal.
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
}

/// A flag that SIGINT and SIGTERM raise.
pub fn stop_flag() -> std::io::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))?;
    }
    Ok(stop)
}

/// The environment variable a launcher sets, to its own process id, for the processes it
/// starts (see [`follow_launcher`]).
pub const LAUNCHER_ENV: &str = "AARL_LAUNCHER_PID";

/// Ties this process to the launcher that started it (when [`LAUNCHER_ENV`] is set): it gets
/// SIGTERM when the launcher dies, whatever killed it (Linux's parent-death signal, which
/// [`stop_flag`] turns into a stop), and an error here if the launcher is already gone. A
/// process started by hand is left alone. Call it after [`stop_flag`].
pub fn follow_launcher() -> std::io::Result<()> {
    let Some(value) = std::env::var_os(LAUNCHER_ENV) else {
        return Ok(());
    };
    let pid: i32 = value
        .to_str()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| std::io::Error::other(format!("{LAUNCHER_ENV}={value:?} is not a pid")))?;
    nix::sys::prctl::set_pdeathsig(nix::sys::signal::Signal::SIGTERM)?;
    // The launcher may have died between starting us and the line above.
    if nix::unistd::getppid().as_raw() != pid {
        return Err(std::io::Error::other(format!(
            "the launcher (pid {pid}) that started this process is gone"
        )));
    }
    Ok(())
}
