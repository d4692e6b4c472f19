//! The Zenoh transport of one run (`--transport zenoh`): the same lock-step exchange as
//! [`crate::shm`] (observation → teammates' arguments → action, with the same stamps, checks
//! and counters) over a network, so takers can run on other machines.
//!
//! Topology: the server is a Zenoh peer listening on an endpoint (`tcp/0.0.0.0:7447`); each
//! taker is a client of it, so every message goes through the server's process (a star: one
//! connection per taker, teammates' arguments relayed). Hellos and dead-peer detection are
//! liveliness tokens: a taker's token says it has declared everything (its key names N, which
//! the server checks), and its disappearance (the connection closed, or silent past the 1 s
//! lease) ends any wait for it at once with an error naming it. Frames are [`crate::wire`].
//!
//! Zenoh allocates per message inside its own code; ours encodes into fixed buffers and
//! decodes into the fixed-size message structs.

mod keys;
mod server;
mod taker;

pub use keys::Keys;
pub use server::NetServerPorts;
pub use taker::NetTakerPorts;

use crate::shm::NetError;
use std::time::Duration;

/// How a process joins the run's network.
#[derive(Debug, Clone, Copy)]
pub enum Role<'a> {
    /// The field server listens on this endpoint (`tcp/HOST:PORT`, `udp/...`).
    Server { listen: &'a str },
    /// A taker connects to the server's endpoint, retrying for up to `patience`.
    Taker {
        connect: &'a str,
        patience: Duration,
    },
}

/// Lease of a link: a peer silent this long is dead (Zenoh sends keep-alives at a quarter of
/// it). 1 s matches the lock-step message timeout, so a hung host is found as fast as over
/// shared memory.
const LEASE_MS: u64 = 1_000;

/// The Zenoh configuration of a run's process: no multicast scouting (runs on one network
/// never find each other; the endpoint is given), the short lease above, and only the given
/// endpoint.
pub fn config(role: Role<'_>) -> Result<zenoh::Config, NetError> {
    let mut c = zenoh::Config::default();
    let mut set = |key: &str, value: String| {
        c.insert_json5(key, &value)
            .map_err(|e| NetError::new("configure", key, e))
    };
    set("scouting/multicast/enabled", "false".into())?;
    set("scouting/gossip/enabled", "false".into())?;
    set("transport/link/tx/lease", LEASE_MS.to_string())?;
    set("transport/link/tx/keep_alive", "4".into())?;
    match role {
        Role::Server { listen } => {
            set("mode", "\"peer\"".into())?;
            set("listen/endpoints", format!("[{}]", json_string(listen)))?;
            set("connect/endpoints", "[]".into())?;
        }
        Role::Taker { connect, patience } => {
            set("mode", "\"client\"".into())?;
            set("listen/endpoints", "[]".into())?;
            set("connect/endpoints", format!("[{}]", json_string(connect)))?;
            set("connect/timeout_ms", patience.as_millis().to_string())?;
            set("connect/exit_on_failure", "true".into())?;
            set(
                "connect/retry",
                "{period_init_ms: 50, period_max_ms: 500, period_increase_factor: 2}".into(),
            )?;
        }
    }
    Ok(c)
}

/// A JSON string literal (endpoints come from the command line).
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The run id a server started by hand (`aarl-server --listen`) and its takers (`aarl-taker
/// --connect`) use when none is given: derived from the run's `config.toml`, so processes
/// on several hosts that read the same file meet in the same run, and a taker with another
/// file never joins it (the server then names it as missing).
pub fn run_id_of_config(config: &std::path::Path) -> std::io::Result<u64> {
    let crc = crate::checkpoint::config_crc32(config)?;
    Ok(crate::seed::mix(0x6161_726c_6e65_7400 ^ u64::from(crc)))
}

/// Bytes this process's TCP connections have carried so far, both ways (`TCP_INFO`'s
/// `tcpi_bytes_acked` + `tcpi_bytes_received` over every TCP socket it holds): the frames and
/// Zenoh's framing and keep-alives, without TCP/IP headers. `None` where the kernel does not
/// tell.
pub fn tcp_bytes() -> Option<u64> {
    let mut total = 0u64;
    let mut any = false;
    for entry in std::fs::read_dir("/proc/self/fd").ok()?.flatten() {
        let is_socket = std::fs::read_link(entry.path())
            .is_ok_and(|t| t.to_string_lossy().starts_with("socket:"));
        let Some(fd) = entry
            .file_name()
            .to_str()
            .and_then(|n| n.parse::<i32>().ok())
        else {
            continue;
        };
        if !is_socket {
            continue;
        }
        // SAFETY: `info` is a plain C struct the kernel fills up to `len` bytes; a descriptor
        // that is not a TCP socket (or closed meanwhile) makes the call fail, and is skipped.
        let mut info: libc::tcp_info = unsafe { std::mem::zeroed() };
        let mut len = std::mem::size_of::<libc::tcp_info>() as libc::socklen_t;
        let rc = unsafe {
            libc::getsockopt(
                fd,
                libc::IPPROTO_TCP,
                libc::TCP_INFO,
                (&raw mut info).cast(),
                &mut len,
            )
        };
        if rc == 0 {
            any = true;
            total += info.tcpi_bytes_acked + info.tcpi_bytes_received;
        }
    }
    any.then_some(total)
}

/// A loopback TCP endpoint with a port free right now (the OS picks it), for a run whose
/// processes all live on this host. Another program could take the port before the server
/// listens; the server then fails to start and says so.
pub fn free_loopback_endpoint() -> std::io::Result<String> {
    let probe = std::net::TcpListener::bind(("127.0.0.1", 0))?;
    Ok(format!("tcp/127.0.0.1:{}", probe.local_addr()?.port()))
}

/// Opens the process's Zenoh session.
pub(crate) fn open(role: Role<'_>) -> Result<zenoh::Session, NetError> {
    use zenoh::Wait;
    let what = match role {
        Role::Server { listen } => listen,
        Role::Taker { connect, .. } => connect,
    };
    let action = match role {
        Role::Server { .. } => "listen on",
        Role::Taker { .. } => "connect to",
    };
    zenoh::open(config(role)?)
        .wait()
        .map_err(|e| NetError::new(action, what, e))
}

#[cfg(test)]
mod tests;
