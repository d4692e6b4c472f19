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
