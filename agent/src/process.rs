//! The `aarl-taker` process: one [`Taker`] behind its iceoryx2 or Zenoh ports. Per decision:
//! receive the observation, publish the applicable arguments, collect the teammates' arguments
//! for the same cycle, decide, publish the action. Every wait is bounded.

use crate::resume::{ResumeError, TakerCheckpointer};
use crate::run_file::{RunFileError, TakerRunFile};
use crate::taker::{Taker, TakerCounters, TakerError};
use aarl_protocol::Observation;
use aarl_protocol::net::NetTakerPorts;
use aarl_protocol::shm::{
    CollectError, Domain, OpenError, ReceiveError, Received, SendError, StatsRecord, TakerPorts,
    WaitStrategy, ipc,
};
use aarl_protocol::transport::TakerTransport;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What a taker reports to the launcher at the end of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TakerStats {
    pub taker: usize,
    pub counters: TakerCounters,
    pub exchange: StatsRecord,
}

/// Where taker `me` (0-based) writes its counters inside the run folder.
pub fn stats_path(run_dir: &Path, me: usize) -> PathBuf {
    run_dir
        .join("logs")
        .join(format!("taker-{}-stats.json", me + 1))
}

#[derive(Debug, thiserror::Error)]
pub enum ProcessError {
    #[error(transparent)]
    RunFile(#[from] RunFileError),
    #[error(transparent)]
    Taker(#[from] TakerError),
    #[error("opening the transport's ports: {0}")]
    Open(#[from] OpenError),
    #[error(transparent)]
    Receive(#[from] ReceiveError),
    #[error(transparent)]
    Send(#[from] SendError),
    #[error(transparent)]
    Collect(#[from] CollectError),
    #[error("resuming: {0}")]
    Resume(#[from] ResumeError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl ProcessError {
    pub fn is_bad_input(&self) -> bool {
        matches!(self, ProcessError::RunFile(_))
    }
}

/// How often a waiting taker looks at the stop flag.
const STOP_CHECK: Duration = Duration::from_millis(200);

/// Where a taker process belongs: its run, its place in it, and where it goes on from.
#[derive(Debug, Clone, Copy)]
pub struct TakerRun<'a> {
    /// The run's `config.toml`.
    pub config: &'a Path,
    pub run_id: u64,
    /// 0-based taker index.
    pub me: usize,
    /// The run folder (checkpoints go to `checkpoint/` there).
    pub out: &'a Path,
    /// Go on from the run's checkpoint taken at this cycle.
    pub resume: Option<u64>,
    /// Over the network: the server's Zenoh endpoint (`tcp/HOST:PORT`); else shared memory.
    pub connect: Option<&'a str>,
}

/// Runs taker `me` of the run until the server's stop (or `stop`); returns its counters.
/// Observations flagged `checkpoint` make it save its state first.
pub fn run(place: &TakerRun<'_>, stop: &Arc<AtomicBool>) -> Result<TakerStats, ProcessError> {
    let TakerRun {
        config,
        run_id,
        me,
        out,
        resume,
        connect,
    } = *place;
    let file = TakerRunFile::load(config)?;
    let arguments = file.argument_set()?;
    let mut taker = Taker::new(&file.setup(me, &arguments))?;
    let prior = match resume {
        Some(cycle) => crate::resume::restore(&mut taker, out, cycle, file.config_crc)?,
        None => None,
    };
    let checkpoints = TakerCheckpointer::new(out, me, file.config_crc, resume);
    let mut session = Session {
        taker,
        checkpoints,
        file: &file,
        stop,
    };
    let mut exchange = match connect {
        Some(endpoint) => {
            let patience = file.runtime.handshake_timeout();
            let ports = NetTakerPorts::open(endpoint, patience, run_id, me, file.takers)?;
            session.decide_until_stop(ports)?
        }
        None => {
            let domain = Domain::new(run_id)?;
            let wait = WaitStrategy::spin_then_block(file.runtime.spin());
            let ports = TakerPorts::<ipc::Service>::open(&domain, me, file.takers, wait)?;
            session.decide_until_stop(ports)?
        }
    };
    if let Some(prior) = &prior {
        exchange.merge(&aarl_protocol::shm::ExchangeStats::from_record(prior));
    }
    Ok(TakerStats {
        taker: me,
        counters: session.taker.counters(),
        exchange: exchange.to_record(),
    })
}

/// A taker process's decisions, whatever transport carries them.
struct Session<'a> {
    taker: Taker,
    checkpoints: TakerCheckpointer,
    file: &'a TakerRunFile,
    stop: &'a Arc<AtomicBool>,
}

impl Session<'_> {
    /// Per decision: receive, checkpoint if asked, exchange arguments, act; until the
    /// server's stop (or the process's). Returns the transport's counters.
    fn decide_until_stop<P: TakerTransport>(
        &mut self,
        mut ports: P,
    ) -> Result<aarl_protocol::shm::ExchangeStats, ProcessError> {
        let (file, stop, taker) = (self.file, self.stop, &mut self.taker);
        ports.abort_on(Arc::clone(stop));
        // The first observation comes once every taker has connected; then one comes every
        // decision, and a server silent for longer than the message timeout has stalled.
        let mut timeout = file
            .runtime
            .message_timeout()
            .max(file.runtime.handshake_timeout());
        let mut obs = Observation::default();
        loop {
            // Wait in slices so a stop signal is noticed even while the server is silent.
            let started = Instant::now();
            let give_up = started + timeout;
            let received = loop {
                let slice = (Instant::now() + STOP_CHECK).min(give_up);
                match ports.receive_observation(slice, &mut obs) {
                    Ok(r) => break r,
                    Err(ReceiveError::Timeout { .. }) if stop.load(Ordering::Relaxed) => {
                        break Received::Stop;
                    }
                    Err(ReceiveError::Timeout { .. }) if Instant::now() < give_up => {}
                    Err(ReceiveError::Timeout { .. }) => {
                        return Err(ReceiveError::Timeout {
                            waited: started.elapsed(),
                        }
                        .into());
                    }
                    Err(e) => return Err(e.into()),
                }
            };
            timeout = file.runtime.message_timeout();
            if received == Received::Stop || stop.load(Ordering::Relaxed) {
                break;
            }
            if obs.wants_checkpoint() {
                let exchange = Some(ports.stats().to_record());
                if let Err(e) = self.checkpoints.save(taker, obs.header.cycle, exchange) {
                    // The run goes on; a resume uses the checkpoint before this one.
                    tracing::warn!("checkpoint at cycle {} failed: {e}", obs.header.cycle);
                }
            }
            if let Some(own) = taker.observe(&obs) {
                ports.publish_arguments(&own)?;
                // Lock-step waits for everyone (a silent teammate fails the run); real time
                // decides at the exchange deadline with what has come.
                let wait = match file.realtime {
                    true => file.runtime.exchange_deadline(),
                    false => file.runtime.message_timeout(),
                };
                let deadline = Instant::now() + wait;
                let mut accept = |sender, bits: &_| taker.accept(sender, bits);
                match ports.collect_arguments(obs.header.cycle, deadline, &mut accept) {
                    Ok(()) => {}
                    Err(CollectError::Aborted { .. }) => break,
                    Err(CollectError::Missing { missing, .. }) if file.realtime => {
                        missing.iter().for_each(|s| taker.give_up(s));
                    }
                    Err(e) => return Err(e.into()),
                }
            }
            ports.publish_action(&taker.step()?)?;
        }
        Ok(ports.stats().clone())
    }
}
