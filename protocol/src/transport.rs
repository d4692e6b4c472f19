//! What a taker process needs from a transport, so one decision loop runs over shared memory
//! ([`crate::shm::TakerPorts`]) and over the network ([`crate::net::NetTakerPorts`]).

use crate::shm::{CollectError, ExchangeStats, ReceiveError, Received, SendError};
use crate::{ActionMsg, ArgumentBits, ArgumentMsg, Observation};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// A taker's end of a run; every wait is bounded by its deadline.
pub trait TakerTransport {
    /// The next valid observation (into `out`) or the server's stop.
    fn receive_observation(
        &mut self,
        deadline: Instant,
        out: &mut Observation,
    ) -> Result<Received, ReceiveError>;
    fn publish_arguments(&mut self, msg: &ArgumentMsg) -> Result<(), SendError>;
    /// Hands every teammate's arguments for `cycle` to `accept`.
    fn collect_arguments(
        &mut self,
        cycle: u64,
        deadline: Instant,
        accept: &mut dyn FnMut(u32, &ArgumentBits) -> bool,
    ) -> Result<(), CollectError>;
    fn publish_action(&mut self, msg: &ActionMsg) -> Result<(), SendError>;
    fn stats(&self) -> &ExchangeStats;
    /// Ends waits for teammates early once `flag` is raised.
    fn abort_on(&mut self, flag: Arc<AtomicBool>);
}

impl<S: crate::shm::ShmService> TakerTransport for crate::shm::TakerPorts<S> {
    fn receive_observation(
        &mut self,
        deadline: Instant,
        out: &mut Observation,
    ) -> Result<Received, ReceiveError> {
        crate::shm::TakerPorts::receive_observation(self, deadline, out)
    }
    fn publish_arguments(&mut self, msg: &ArgumentMsg) -> Result<(), SendError> {
        crate::shm::TakerPorts::publish_arguments(self, msg)
    }
    fn collect_arguments(
        &mut self,
        cycle: u64,
        deadline: Instant,
        accept: &mut dyn FnMut(u32, &ArgumentBits) -> bool,
    ) -> Result<(), CollectError> {
        crate::shm::TakerPorts::collect_arguments(self, cycle, deadline, accept)
    }
    fn publish_action(&mut self, msg: &ActionMsg) -> Result<(), SendError> {
        crate::shm::TakerPorts::publish_action(self, msg)
    }
    fn stats(&self) -> &ExchangeStats {
        crate::shm::TakerPorts::stats(self)
    }
    fn abort_on(&mut self, flag: Arc<AtomicBool>) {
        crate::shm::TakerPorts::abort_on(self, flag)
    }
}

impl TakerTransport for crate::net::NetTakerPorts {
    fn receive_observation(
        &mut self,
        deadline: Instant,
        out: &mut Observation,
    ) -> Result<Received, ReceiveError> {
        crate::net::NetTakerPorts::receive_observation(self, deadline, out)
    }
    fn publish_arguments(&mut self, msg: &ArgumentMsg) -> Result<(), SendError> {
        crate::net::NetTakerPorts::publish_arguments(self, msg)
    }
    fn collect_arguments(
        &mut self,
        cycle: u64,
        deadline: Instant,
        accept: &mut dyn FnMut(u32, &ArgumentBits) -> bool,
    ) -> Result<(), CollectError> {
        crate::net::NetTakerPorts::collect_arguments(self, cycle, deadline, accept)
    }
    fn publish_action(&mut self, msg: &ActionMsg) -> Result<(), SendError> {
        crate::net::NetTakerPorts::publish_action(self, msg)
    }
    fn stats(&self) -> &ExchangeStats {
        crate::net::NetTakerPorts::stats(self)
    }
    fn abort_on(&mut self, flag: Arc<AtomicBool>) {
        crate::net::NetTakerPorts::abort_on(self, flag)
    }
}

/// The server's end of a run, so the server's session loop runs over every transport.
pub trait ServerTransport {
    fn publish_observation(&mut self, taker: usize, obs: &Observation) -> Result<(), SendError>;
    /// Every taker's valid action for `cycle` into `out[taker]`, or the takers missing.
    fn collect_actions(
        &mut self,
        cycle: u64,
        deadline: Instant,
        out: &mut [ActionMsg],
    ) -> Result<(), CollectError>;
    /// Tells the takers the run is over.
    fn stop(&mut self) -> Result<(), SendError>;
    fn stats(&self) -> &ExchangeStats;
}

impl<S: crate::shm::ShmService> ServerTransport for crate::shm::ServerPorts<S> {
    fn publish_observation(&mut self, taker: usize, obs: &Observation) -> Result<(), SendError> {
        crate::shm::ServerPorts::publish_observation(self, taker, obs)
    }
    fn collect_actions(
        &mut self,
        cycle: u64,
        deadline: Instant,
        out: &mut [ActionMsg],
    ) -> Result<(), CollectError> {
        crate::shm::ServerPorts::collect_actions(self, cycle, deadline, out)
    }
    fn stop(&mut self) -> Result<(), SendError> {
        crate::shm::ServerPorts::stop(self)
    }
    fn stats(&self) -> &ExchangeStats {
        crate::shm::ServerPorts::stats(self)
    }
}

/// How long a stopping server waits for the takers to read its stop and leave.
pub const STOP_LINGER: std::time::Duration = std::time::Duration::from_secs(2);

impl ServerTransport for crate::net::NetServerPorts {
    fn publish_observation(&mut self, taker: usize, obs: &Observation) -> Result<(), SendError> {
        crate::net::NetServerPorts::publish_observation(self, taker, obs)
    }
    fn collect_actions(
        &mut self,
        cycle: u64,
        deadline: Instant,
        out: &mut [ActionMsg],
    ) -> Result<(), CollectError> {
        crate::net::NetServerPorts::collect_actions(self, cycle, deadline, out)
    }
    fn stop(&mut self) -> Result<(), SendError> {
        crate::net::NetServerPorts::stop(self, STOP_LINGER)
    }
    fn stats(&self) -> &ExchangeStats {
        crate::net::NetServerPorts::stats(self)
    }
}
