//! The takers behind a transport's ports (iceoryx2 shared memory or Zenoh): the server's
//! [`TakerLink`] over any [`ServerTransport`].

use crate::run::session::{LinkError, TakerLink};
use aarl_protocol::shm::CollectError;
use aarl_protocol::transport::ServerTransport;
use aarl_protocol::{ActionMsg, MAX_TAKERS, Observation};
use std::time::{Duration, Instant};

#[derive(Debug)]
pub struct PortsLink<P> {
    ports: P,
    timeout: Duration,
    buffer: [ActionMsg; MAX_TAKERS],
}

impl<P: ServerTransport> PortsLink<P> {
    /// `timeout` bounds each lock-step wait for the takers' actions.
    pub fn new(ports: P, timeout: Duration) -> PortsLink<P> {
        PortsLink {
            ports,
            timeout,
            buffer: [ActionMsg::default(); MAX_TAKERS],
        }
    }

    pub fn ports(&self) -> &P {
        &self.ports
    }
}

impl<P: ServerTransport> TakerLink for PortsLink<P> {
    fn decide(
        &mut self,
        observations: &[Observation],
        actions: &mut [Option<ActionMsg>],
        deadline: Option<Instant>,
    ) -> Result<(), LinkError> {
        let Some(first) = observations.first() else {
            return Ok(());
        };
        let cycle = first.header.cycle;
        for (i, obs) in observations.iter().enumerate() {
            self.ports.publish_observation(i, obs)?;
        }
        let until = deadline.unwrap_or_else(|| Instant::now() + self.timeout);
        match self.ports.collect_actions(cycle, until, &mut self.buffer) {
            Ok(()) => {
                for (slot, msg) in actions.iter_mut().zip(&self.buffer) {
                    *slot = Some(*msg);
                }
                Ok(())
            }
            // Real time: whoever answered in time is applied, the others keep their action.
            Err(CollectError::Missing { missing, .. }) if deadline.is_some() => {
                for (i, (slot, msg)) in actions.iter_mut().zip(&self.buffer).enumerate() {
                    *slot = (!missing.contains(i) && msg.header.cycle == cycle).then_some(*msg);
                }
                Ok(())
            }
            Err(e) => Err(e.into()),
        }
    }

    fn finish(&mut self) -> Result<(), LinkError> {
        self.ports.stop()?;
        Ok(())
    }

    fn exchange_record(&self) -> Option<aarl_protocol::shm::StatsRecord> {
        Some(self.ports.stats().to_record())
    }
}
