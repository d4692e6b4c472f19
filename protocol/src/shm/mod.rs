//! The iceoryx2 shared-memory transport of one run: the server's and the takers' ports and the
//! lock-step exchange (observation → teammates' arguments → action) on top of them.
//!
//! Generic over the iceoryx2 service type: production uses `ipc::Service` (one process per
//! participant), unit tests use `local::Service` with one thread per participant. Every wait is
//! bounded by a caller-supplied deadline (signal handling is left to the binaries), and nothing
//! allocates per message once the ports are open.

mod domain;
mod error;
mod layout;
pub(crate) mod pending;
pub(crate) mod server;
mod stats;
pub(crate) mod taker;
mod taker_set;
mod wait;

#[cfg(test)]
mod tests;

pub use domain::{
    Domain, ROOT_BASE, claim_domain, domain_leftovers, remove_domain_resources, sweep_dead_domains,
};
pub use error::{
    CollectError, HandshakeError, IpcError, NetError, OpenError, ReceiveError, SendError,
};
pub use pending::PENDING_PER_SENDER;
pub use server::ServerPorts;
pub use stats::{
    ExchangeStats, LatencySummary, MessageSummary, RejectReason, Rejections, StatsRecord,
};
pub use taker::{Received, TakerPorts};
pub use taker_set::TakerSet;
/// The service types the ports run on (`ipc::Service` in production, `local::Service` in one
/// process): iceoryx2's `Service` whose listener is a file descriptor. Named `Service` so
/// generic code writes `S: shm::Service`.
pub use wait::ShmService as Service;
pub use wait::{ShmService, WaitStrategy};

/// Re-exported so binaries can name the service types without depending on iceoryx2 directly.
pub use iceoryx2::service::{ipc, local};
