//! `--transport in-process`: the server's session loop and the takers' decision code in one
//! process, exchanging arguments by direct calls in the same order as over shared memory, so
//! a seed gives the same `episodes.csv` either way.

use aarl_agent::Taker;
use aarl_protocol::shm::ExchangeStats;
use aarl_protocol::{ActionMsg, ArgumentBits, Header, MAX_TAKERS, Observation};
use aarl_server::run::session::{LinkError, TakerLink};

#[derive(Debug)]
pub struct InProcessLink {
    takers: Vec<Taker>,
    bits: [Option<ArgumentBits>; MAX_TAKERS],
    inbox: [ArgumentBits; MAX_TAKERS],
    /// Only the decision latency (all takers' decide, by direct calls); nothing is sent.
    stats: ExchangeStats,
}

impl InProcessLink {
    pub fn new(takers: Vec<Taker>) -> InProcessLink {
        InProcessLink {
            takers,
            bits: [None; MAX_TAKERS],
            inbox: [ArgumentBits::default(); MAX_TAKERS],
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
        let n = self.takers.len();
        let started = std::time::Instant::now();
        for (i, taker) in self.takers.iter_mut().enumerate() {
            self.bits[i] = taker.observe(&observations[i]);
        }
        for (i, taker) in self.takers.iter_mut().enumerate() {
            // What taker i would have received from its teammates (its own slot stays 0).
            for (j, slot) in self.inbox[..n].iter_mut().enumerate() {
                *slot = match self.bits[j] {
                    Some(bits) if j != i => bits,
                    _ => ArgumentBits::default(),
                };
            }
            let decision = taker.decide(&self.inbox[..n])?;
            let h = observations[i].header;
            actions[i] = Some(ActionMsg {
                header: Header::new(i as u32, h.run_id, h.episode, h.cycle),
                action: decision.action.code(),
                _pad: 0,
                grounded_digest: decision.grounded_digest,
            });
        }
        self.stats.record_decision(started.elapsed());
        Ok(())
    }

    fn finish(&mut self) -> Result<(), LinkError> {
        Ok(())
    }
}
