//! One run of the field server around a [`World`]: step the simulation, hand every taker its
//! observation at decision cycles, apply the actions that come back, and record finished
//! episodes. The takers sit behind [`TakerLink`], so the same loop runs over iceoryx2 shared
//! memory and over the in-process transport, which is why both write the same `episodes.csv`.

use crate::run::checkpoint::Checkpointer;
use crate::run::diagnostics::Diagnostics;
use crate::run::episodes::{EpisodeSink, EpisodeStats};
use crate::sim::world::World;
use crate::{ActionError, TakerControl};
use aarl_protocol::shm::StatsRecord;
use aarl_protocol::{ActionMsg, MAX_TAKERS, Observation};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Length of one cycle in real-time mode (rcssserver's simulator step).
pub const CYCLE: Duration = Duration::from_millis(100);

/// Why the takers could not answer a decision.
pub type LinkError = Box<dyn std::error::Error + Send + Sync>;

/// The takers as the server sees them.
pub trait TakerLink {
    /// Delivers `observations[i]` to taker `i` and collects its action into `actions[i]`.
    /// With `deadline = None` (lock-step) every taker must answer, within the link's own
    /// bounded timeout, or the call fails. With a deadline (real time), a taker that has not
    /// answered by then is left as `None` and keeps its previous macro action.
    fn decide(
        &mut self,
        observations: &[Observation],
        actions: &mut [Option<ActionMsg>],
        deadline: Option<Instant>,
    ) -> Result<(), LinkError>;

    /// Tells the takers the run is over.
    fn finish(&mut self) -> Result<(), LinkError>;

    /// The link's transport counters so far, for a checkpoint (`None`: it keeps none).
    fn exchange_record(&self) -> Option<StatsRecord> {
        None
    }
}

/// How long a run goes and how it is paced.
#[derive(Debug, Clone, Copy)]
pub struct SessionOptions<'a> {
    /// The run ends when the world reaches this cycle (a resumed world starts part-way).
    pub cycles: u64,
    /// Pace the run at 100 ms per cycle instead of lock-step.
    pub realtime: bool,
    /// Set by a signal handler: the run stops at the next cycle boundary.
    pub stop: &'a AtomicBool,
    /// The counters the run had at its checkpoint when it is resumed (else all 0).
    pub prior: SessionReport,
}

/// What the server counted during a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SessionReport {
    pub cycles: u64,
    pub decisions: u64,
    /// Decisions where the takers' grounded-extension digests differed.
    pub agreement_violations: u64,
    /// Of those, the decisions where some taker decided from arguments the channel lost or
    /// delayed (`[exchange]`); the others come from differing views.
    #[serde(default)]
    pub agreement_violations_channel: u64,
    /// Real-time decisions a taker missed (it kept its previous action).
    pub deadline_misses: u64,
    pub wall_seconds: f64,
    /// The run was stopped before `cycles` (signal).
    pub interrupted: bool,
    /// Tackling takers, their spread, the keepers' passes (`summary.json` `diagnostics`).
    #[serde(default)]
    pub diagnostics: Diagnostics,
}

#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("the takers did not answer decision cycle {cycle}: {source}")]
    Link { cycle: u64, source: LinkError },
    #[error("taker-{} sent an invalid action at cycle {cycle}: {source}", taker + 1)]
    Action {
        taker: usize,
        cycle: u64,
        source: ActionError,
    },
    #[error("writing episodes.csv: {0}")]
    Episodes(#[from] std::io::Error),
    #[error("a run with learning takers needs a taker link")]
    NoLink,
}

/// Runs the session; episodes are appended to `episodes` (flushed per row) and counted in
/// `stats` as they end, so whatever happens later, finished episodes are on disk. With
/// `checkpoints`, a decision cycle it finds due is saved (server half here, the takers' halves
/// by the takers on the flagged observation) before the takers see it.
pub fn run(
    world: &mut World,
    mut link: Option<&mut dyn TakerLink>,
    episodes: &mut dyn EpisodeSink,
    stats: &mut EpisodeStats,
    opts: SessionOptions<'_>,
    mut checkpoints: Option<&mut Checkpointer>,
) -> Result<SessionReport, SessionError> {
    let n = world.n();
    let external = world.config().taker_control == TakerControl::Learning;
    if external && link.is_none() {
        return Err(SessionError::NoLink);
    }
    let mut observations = [Observation::default(); MAX_TAKERS];
    let mut actions: [Option<ActionMsg>; MAX_TAKERS] = [None; MAX_TAKERS];
    let mut report = SessionReport {
        interrupted: false,
        ..opts.prior
    };
    let start = Instant::now();
    let first_cycle = world.cycle();
    episodes.begin(world)?;
    while world.cycle() < opts.cycles {
        if opts.stop.load(Ordering::Relaxed) {
            report.interrupted = true;
            break;
        }
        let done = world.cycle() - first_cycle;
        let checkpoint = world.decision_due()
            && match checkpoints.as_deref_mut() {
                Some(c) if c.due(stats) => {
                    let now = SessionReport {
                        cycles: world.cycle(),
                        wall_seconds: opts.prior.wall_seconds + start.elapsed().as_secs_f64(),
                        ..report
                    };
                    let exchange = link.as_deref().and_then(|l| l.exchange_record());
                    save_checkpoint(c, world, &now, stats, exchange)
                }
                _ => false,
            };
        if external && world.decision_due() {
            let cycle = world.cycle();
            for (i, obs) in observations[..n].iter_mut().enumerate() {
                world.observe(i, obs);
                obs.checkpoint = u8::from(checkpoint);
            }
            actions[..n].fill(None);
            let deadline = opts.realtime.then(|| start + CYCLE * (done as u32 + 1));
            if let Some(link) = link.as_deref_mut()
                && let Err(source) = link.decide(&observations[..n], &mut actions[..n], deadline)
            {
                // A stop during the wait ends the run as a stop at a cycle boundary would.
                if opts.stop.load(Ordering::Relaxed) {
                    report.interrupted = true;
                    break;
                }
                return Err(SessionError::Link { cycle, source });
            }
            report.decisions += 1;
            let mut digest = None;
            let mut disagree = false;
            let mut affected = false;
            for (taker, msg) in actions[..n].iter().enumerate() {
                let Some(msg) = msg else {
                    report.deadline_misses += 1;
                    tracing::warn!(
                        cycle,
                        "taker {} missed the decision deadline; it keeps its last action",
                        taker + 1
                    );
                    continue;
                };
                if *digest.get_or_insert(msg.grounded_digest) != msg.grounded_digest {
                    disagree = true;
                }
                affected |= msg.channel_affected();
                world
                    .set_taker_action(taker, msg)
                    .map_err(|source| SessionError::Action {
                        taker,
                        cycle,
                        source,
                    })?;
            }
            if disagree {
                report.agreement_violations += 1;
                if affected {
                    report.agreement_violations_channel += 1;
                }
            }
            report.diagnostics.decision(world);
            episodes.decision(&observations[..n], &actions[..n]);
        }
        let (cycle, passes) = (world.cycle(), Diagnostics::before_step(world));
        let ended = world.step();
        let reason = ended.map(|r| r.reason);
        report.diagnostics.stepped(world, &passes, cycle, reason);
        if let Some(record) = ended {
            stats.add(&record);
            episodes.record(&record)?;
        }
        episodes.cycle(world)?;
        if opts.realtime {
            let due = start + CYCLE * (done as u32 + 1);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
    }
    report.cycles = world.cycle();
    report.wall_seconds = opts.prior.wall_seconds + start.elapsed().as_secs_f64();
    if let Some(link) = link {
        // A link that cannot say goodbye is not worth failing a finished run for: the takers
        // also stop when their own bounded waits run out.
        if let Err(err) = link.finish() {
            tracing::warn!("could not tell the takers the run is over: {err}");
        }
    }
    Ok(report)
}

/// Writes the server's half of a checkpoint; whether it was written. A run is worth more than
/// its checkpoint: a failed one is a warning, and the run goes on without it.
fn save_checkpoint(
    c: &mut Checkpointer,
    world: &World,
    report: &SessionReport,
    stats: &EpisodeStats,
    exchange: Option<StatsRecord>,
) -> bool {
    match c.save(world, report, stats, exchange) {
        Ok(()) => true,
        Err(e) => {
            tracing::warn!("checkpoint at cycle {} failed: {e}", world.cycle());
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WorldConfig;
    use crate::run::episodes::EpisodeWriter;
    use aarl_protocol::TakerAction;

    /// Every taker always tackles and reports the same digest except taker 1 at odd decisions.
    struct Scripted {
        calls: u64,
        disagree: bool,
    }

    impl TakerLink for Scripted {
        fn decide(
            &mut self,
            observations: &[Observation],
            actions: &mut [Option<ActionMsg>],
            _deadline: Option<Instant>,
        ) -> Result<(), LinkError> {
            self.calls += 1;
            for (i, (obs, slot)) in observations.iter().zip(actions.iter_mut()).enumerate() {
                assert!(obs.is_decision());
                let digest = if self.disagree && i == 1 && self.calls % 2 == 1 {
                    7
                } else {
                    1
                };
                *slot = Some(ActionMsg::new(
                    obs.header,
                    TakerAction::TackleBall,
                    None,
                    digest,
                ));
            }
            Ok(())
        }

        fn finish(&mut self) -> Result<(), LinkError> {
            Ok(())
        }
    }

    // 3-Takeaway: three tackling takers end episodes within a few hundred cycles.
    fn run_with(disagree: bool, cycles: u64) -> (SessionReport, Vec<u8>, u64) {
        let config = WorldConfig {
            takers: 3,
            ..WorldConfig::default()
        };
        let mut world = World::new(&config, 3).unwrap();
        let mut link = Scripted { calls: 0, disagree };
        let mut csv = EpisodeWriter::new(Vec::new()).unwrap();
        let mut stats = EpisodeStats::new(cycles);
        let stop = AtomicBool::new(false);
        let opts = SessionOptions {
            cycles,
            realtime: false,
            stop: &stop,
            prior: SessionReport::default(),
        };
        let report = run(
            &mut world,
            Some(&mut link),
            &mut csv,
            &mut stats,
            opts,
            None,
        )
        .unwrap();
        (report, csv.into_inner(), link.calls)
    }

    #[test]
    fn decisions_happen_at_decision_cycles_and_disagreements_are_counted() {
        let (report, csv, calls) = run_with(true, 2_000);
        assert_eq!(report.cycles, 2_000);
        assert_eq!(report.decisions, calls);
        // At least one decision every 5 cycles (episode starts add more).
        assert!(report.decisions >= 400, "{}", report.decisions);
        assert_eq!(report.agreement_violations, calls.div_ceil(2));
        let text = String::from_utf8(csv).unwrap();
        assert!(
            text.lines().count() > 1,
            "some episode of always-tackling takers ends"
        );
        let (agreeing, _, _) = run_with(false, 2_000);
        assert_eq!(agreeing.agreement_violations, 0);
    }

    #[test]
    fn a_stop_request_ends_the_run_early() {
        let config = WorldConfig {
            takers: 2,
            ..WorldConfig::default()
        };
        let mut world = World::new(&config, 3).unwrap();
        let mut link = Scripted {
            calls: 0,
            disagree: false,
        };
        let mut csv = EpisodeWriter::new(Vec::new()).unwrap();
        let mut stats = EpisodeStats::new(100);
        let stop = AtomicBool::new(true);
        let opts = SessionOptions {
            cycles: 100,
            realtime: false,
            stop: &stop,
            prior: SessionReport::default(),
        };
        let report = run(
            &mut world,
            Some(&mut link),
            &mut csv,
            &mut stats,
            opts,
            None,
        )
        .unwrap();
        assert!(report.interrupted);
        assert_eq!(report.cycles, 0);
    }

    #[test]
    fn learning_takers_without_a_link_are_refused() {
        let mut world = World::new(&WorldConfig::default(), 1).unwrap();
        let mut csv = EpisodeWriter::new(Vec::new()).unwrap();
        let mut stats = EpisodeStats::new(10);
        let stop = AtomicBool::new(false);
        let opts = SessionOptions {
            cycles: 10,
            realtime: false,
            stop: &stop,
            prior: SessionReport::default(),
        };
        assert!(matches!(
            run(&mut world, None, &mut csv, &mut stats, opts, None),
            Err(SessionError::NoLink)
        ));
    }
}
