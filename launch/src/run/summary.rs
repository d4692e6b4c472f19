//! `summary.json` of a run: the contract's fields, from the episodes, the server's counters and
//! the takers' counters.

use super::config::RunConfig;
use aarl_agent::process::TakerStats;
use aarl_protocol::shm::{ExchangeStats, MessageSummary};
use aarl_server::EpisodeRecord;
use aarl_server::run::diagnostics::DiagnosticsSummary;
use aarl_server::run::episodes::{EndCounts, EpisodeStats, parse_episodes};
use aarl_server::run::session::SessionReport;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `summary.json` of a run (the contract's fields). Written atomically at the end of a run, so
/// its presence marks a complete one; `aarl experiment` reads it back (fields an older file
/// lacks read as their defaults).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct RunSummary {
    pub takers: usize,
    pub strategy: String,
    pub transport: String,
    pub exchange: String,
    pub observation: String,
    pub seed: u64,
    pub realtime: bool,
    pub simulated_hours: f64,
    pub cycles: u64,
    pub episodes: u64,
    pub decisions: u64,
    pub mean_episode_seconds: f64,
    pub final_mean_episode_seconds: f64,
    /// Whole run, process start-up and shutdown included.
    pub wall_seconds: f64,
    /// Simulated cycles per second of the server's loop (start-up excluded).
    pub cycles_per_second: f64,
    pub grounded_nonempty_fraction: Option<f64>,
    pub agreement_violations: u64,
    /// `agreement_violations` split by cause: `channel` (some taker decided from arguments the
    /// `[exchange]` channel lost or delayed) and `views` (the takers saw the state differently).
    pub agreement_violations_by_cause: ViolationCauses,
    /// The simulated `[exchange]` channel and what it did (absent when perfect).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub channel: Option<ChannelSummary>,
    pub deadline_misses: u64,
    /// Real time: teammate argument deliveries the takers stopped waiting for at their
    /// exchange deadline (`[runtime] exchange_deadline_ms`), deciding with the fallback.
    #[serde(default)]
    pub arguments_given_up: u64,
    pub rejected_messages: u64,
    pub end_reasons: EndCounts,
    pub messages: MessageSummary,
    /// What `episodes.csv` held when the run finished, so that a resume or an experiment can
    /// tell a complete run from one whose file was cut or changed since (`None` in summaries
    /// of older versions, which cannot be checked).
    pub episodes_csv: Option<EpisodesCheck>,
    /// Takers tackling per decision, their spread, the keepers' passes and the episodes taken
    /// before the first pass (the server's counts).
    pub diagnostics: DiagnosticsSummary,
}

/// Disagreements by what caused them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ViolationCauses {
    pub channel: u64,
    pub views: u64,
}

/// What an imperfect `[exchange]` channel did over a run, summed over the takers.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ChannelSummary {
    pub loss: f64,
    pub delay: u32,
    pub burst: Option<f64>,
    pub fallback: String,
    /// Teammate deliveries expected (one per teammate per decision per taker), and of those
    /// lost, arrived late, and not yet arrived (a delayed message of the previous episode).
    pub deliveries_attempted: u64,
    pub deliveries_lost: u64,
    pub deliveries_late: u64,
    pub deliveries_not_yet: u64,
    /// Taker decisions where a fallback stood in for some teammate's arguments.
    pub fallback_decisions: u64,
    /// Taker decisions whose recommended action differed from a perfect exchange's, and
    /// that as a fraction of all taker decisions.
    pub recommendation_differs: u64,
    pub recommendation_differs_fraction: f64,
}

/// The record of a finished `episodes.csv` in `summary.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EpisodesCheck {
    pub episodes: u64,
    pub last_end_cycle: u64,
    /// CRC-32 (ISO-HDLC, as zlib and gzip compute it) of the file's bytes, 8 hex digits.
    pub crc32: String,
}

impl EpisodesCheck {
    /// The record of the file at `path` as it is now.
    pub fn of(path: &Path) -> anyhow::Result<EpisodesCheck> {
        Ok(read_finished(path)?.1)
    }

    fn new(bytes: &[u8], rows: &[EpisodeRecord]) -> EpisodesCheck {
        EpisodesCheck {
            episodes: rows.len() as u64,
            last_end_cycle: rows.last().map_or(0, |r| r.end_cycle),
            crc32: format!("{:08x}", crc32fast::hash(bytes)),
        }
    }

    /// Why the run folder's `episodes.csv` is not the one this record describes (`None`
    /// when it is).
    pub fn mismatch(&self, path: &Path) -> Option<String> {
        match EpisodesCheck::of(path) {
            Err(e) => Some(format!("{e:#}")),
            Ok(now) if now == *self => None,
            Ok(now) => Some(format!(
                "episodes.csv holds {} episodes ending at cycle {} (crc32 {}), its summary.json \
                 recorded {} ending at cycle {} (crc32 {})",
                now.episodes,
                now.last_end_cycle,
                now.crc32,
                self.episodes,
                self.last_end_cycle,
                self.crc32
            )),
        }
    }
}

/// Reads a finished `episodes.csv` back (the server wrote it), once: its episodes and the
/// record of the file for `summary.json`.
fn read_finished(path: &Path) -> anyhow::Result<(Vec<EpisodeRecord>, EpisodesCheck)> {
    let bytes = std::fs::read(path).with_context(|| path.display().to_string())?;
    let rows = parse_episodes(&bytes, &path.display().to_string())?;
    let check = EpisodesCheck::new(&bytes, &rows);
    Ok((rows, check))
}

/// Episode statistics of a finished `episodes.csv` over a run of `total_cycles`, and the
/// file's record.
pub fn episode_stats(
    path: &Path,
    total_cycles: u64,
) -> anyhow::Result<(EpisodeStats, EpisodesCheck)> {
    let (rows, check) = read_finished(path)?;
    let mut stats = EpisodeStats::new(total_cycles);
    for record in &rows {
        stats.add(record);
    }
    Ok((stats, check))
}

/// Everything the summary is computed from.
#[derive(Debug)]
pub struct SummaryInputs<'a> {
    pub config: &'a RunConfig,
    pub session: &'a SessionReport,
    pub episodes: &'a EpisodeStats,
    pub wall_seconds: f64,
    /// Transport counters merged over the server and every taker (empty in-process).
    pub exchange: &'a ExchangeStats,
    pub takers: &'a [TakerStats],
    pub episodes_csv: Option<&'a EpisodesCheck>,
}

fn channel_summary(inputs: &SummaryInputs<'_>) -> Option<ChannelSummary> {
    let c = inputs.config;
    let ch = c.exchange.channel;
    if !(aarl_agent::channel::applies(c.exchange.mode, &ch) && c.strategy.uses_arguments()) {
        return None;
    }
    let mut out = ChannelSummary {
        loss: ch.loss,
        delay: ch.delay,
        burst: ch.burst,
        fallback: ch.fallback.name().into(),
        ..ChannelSummary::default()
    };
    let mut decisions = 0;
    for t in inputs.takers {
        let k = &t.counters;
        out.deliveries_attempted += k.deliveries_attempted;
        out.deliveries_lost += k.deliveries_lost;
        out.deliveries_late += k.deliveries_late;
        out.deliveries_not_yet += k.deliveries_not_yet;
        out.fallback_decisions += k.fallback_decisions;
        out.recommendation_differs += k.recommendation_differs;
        decisions += k.decisions;
    }
    out.recommendation_differs_fraction = if decisions == 0 {
        0.0
    } else {
        out.recommendation_differs as f64 / decisions as f64
    };
    Some(out)
}

pub fn summarize(inputs: &SummaryInputs<'_>) -> RunSummary {
    let c = inputs.config;
    let s = inputs.session;
    let grounded_nonempty_fraction = (c.strategy.uses_arguments()).then(|| {
        // Every taker computes the same framework when arguments are exchanged; the mean
        // over takers also covers the local exchange, where views may differ.
        let (nonempty, decisions) = inputs.takers.iter().fold((0u64, 0u64), |(a, b), t| {
            (a + t.counters.grounded_nonempty, b + t.counters.decisions)
        });
        if decisions == 0 {
            0.0
        } else {
            nonempty as f64 / decisions as f64
        }
    });
    RunSummary {
        takers: c.takers,
        strategy: c.strategy.name().into(),
        transport: c.transport.name().into(),
        exchange: c.exchange.mode.name().into(),
        observation: c.observation.as_str().into(),
        seed: c.seed,
        realtime: c.realtime,
        simulated_hours: aarl_protocol::hours_of(s.cycles),
        cycles: s.cycles,
        episodes: inputs.episodes.episodes(),
        decisions: s.decisions,
        mean_episode_seconds: inputs.episodes.mean_seconds(),
        final_mean_episode_seconds: inputs.episodes.final_mean_seconds(),
        wall_seconds: inputs.wall_seconds,
        cycles_per_second: if s.wall_seconds > 0.0 {
            s.cycles as f64 / s.wall_seconds
        } else {
            0.0
        },
        grounded_nonempty_fraction,
        agreement_violations: s.agreement_violations,
        agreement_violations_by_cause: ViolationCauses {
            channel: s.agreement_violations_channel,
            views: s.agreement_violations - s.agreement_violations_channel,
        },
        channel: channel_summary(inputs),
        deadline_misses: s.deadline_misses,
        arguments_given_up: inputs
            .takers
            .iter()
            .map(|t| t.counters.deliveries_given_up)
            .sum(),
        rejected_messages: inputs.exchange.rejected.total(),
        end_reasons: inputs.episodes.ends(),
        messages: MessageSummary::new(inputs.exchange, s.decisions, c.takers),
        episodes_csv: inputs.episodes_csv.cloned(),
        diagnostics: s.diagnostics.summary(
            c.takers,
            inputs.episodes.episodes(),
            inputs.episodes.ends().taken,
        ),
    }
}
