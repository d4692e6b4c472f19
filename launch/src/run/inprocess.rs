//! `--transport in-process`: the server's session loop and the takers' decision code in one
//! process. The link runs each taker's [`Taker::observe`] / [`Taker::accept`] /
//! [`Taker::step`] as the taker processes do over shared memory, delivering every argument
//! message by a direct call, so a seed gives the same `episodes.csv` either way.

use aarl_agent::Taker;
use aarl_agent::resume::TakerCheckpointer;
use aarl_protocol::shm::ExchangeStats;
use aarl_protocol::{ActionMsg, ArgumentMsg, MAX_TAKERS, Observation};
use aarl_server::run::session::{LinkError, TakerLink};

#[derive(Debug)]
pub struct InProcessLink {
    takers: Vec<Taker>,
    /// One per taker: each saves its half of a checkpoint as its process would.
    checkpoints: Vec<TakerCheckpointer>,
    published: [Option<ArgumentMsg>; MAX_TAKERS],
    /// Only the decision latency (all takers' decisions, by direct calls); nothing is sent.
    stats: ExchangeStats,
}

/// A taker refused a teammate's argument message (only a bug can cause it in one process).
#[derive(Debug, thiserror::Error)]
#[error("taker-{} refused the arguments of taker-{} at cycle {cycle}", receiver + 1, sender + 1)]
pub struct Refused {
    receiver: usize,
    sender: usize,
    cycle: u64,
}

impl InProcessLink {
    pub fn new(takers: Vec<Taker>, checkpoints: Vec<TakerCheckpointer>) -> InProcessLink {
        InProcessLink {
            takers,
            checkpoints,
            published: [None; MAX_TAKERS],
            stats: ExchangeStats::default(),
        }
    }

    pub fn takers(&self) -> &[Taker] {
        &self.takers
    }

    pub fn stats(&self) -> &ExchangeStats {
        &self.stats
    }
}

impl TakerLink for InProcessLink {
    fn decide(
        &mut self,
        observations: &[Observation],
        actions: &mut [Option<ActionMsg>],
        _deadline: Option<std::time::Instant>,
    ) -> Result<(), LinkError> {
        let started = std::time::Instant::now();
        for ((taker, obs), checkpoints) in self
            .takers
            .iter()
            .zip(observations)
            .zip(&mut self.checkpoints)
        {
            if obs.wants_checkpoint()
                && let Err(e) = checkpoints.save(taker, obs.header.cycle, None)
            {
                tracing::warn!("checkpoint at cycle {} failed: {e}", obs.header.cycle);
            }
        }
        for (i, taker) in self.takers.iter_mut().enumerate() {
            self.published[i] = taker.observe(&observations[i]);
        }
        for (i, taker) in self.takers.iter_mut().enumerate() {
            for (j, msg) in self.published[..observations.len()].iter().enumerate() {
                if let Some(msg) = msg.filter(|_| j != i)
                    && !taker.accept(msg.header.sender, &msg.bits)
                {
                    let cycle = msg.header.cycle;
                    return Err(Box::new(Refused {
                        receiver: i,
                        sender: j,
                        cycle,
                    }));
                }
            }
            actions[i] = Some(taker.step()?);
        }
        self.stats.record_decision(started.elapsed());
        Ok(())
    }

    fn finish(&mut self) -> Result<(), LinkError> {
        Ok(())
    }
}
