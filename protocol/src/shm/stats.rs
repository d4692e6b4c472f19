use crate::{ArgumentMsg, MessageError};
use hdrhistogram::Histogram;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Why a received message was dropped (one counter each).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RejectReason {
    Version,
    Run,
    /// For a cycle the receiver has already finished.
    Stale,
    /// For a cycle the receiver cannot be at yet (actions, observations out of order).
    Future,
    Sender,
    Observer,
    Takers,
    Action,
    Argument,
    ControlKind,
    Duplicate,
    /// A future-cycle argument message that found the sender's pending buffer full.
    Overflow,
    /// A flag byte outside 0/1.
    Flag,
    /// A network frame that does not decode (`wire`), or a key that names no participant.
    Undecodable,
}

impl RejectReason {
    pub const ALL: [RejectReason; 14] = [
        RejectReason::Version,
        RejectReason::Run,
        RejectReason::Stale,
        RejectReason::Future,
        RejectReason::Sender,
        RejectReason::Observer,
        RejectReason::Takers,
        RejectReason::Action,
        RejectReason::Argument,
        RejectReason::ControlKind,
        RejectReason::Duplicate,
        RejectReason::Overflow,
        RejectReason::Flag,
        RejectReason::Undecodable,
    ];

    pub const fn as_str(self) -> &'static str {
        match self {
            RejectReason::Version => "version",
            RejectReason::Run => "run",
            RejectReason::Stale => "stale",
            RejectReason::Future => "future",
            RejectReason::Sender => "sender",
            RejectReason::Observer => "observer",
            RejectReason::Takers => "takers",
            RejectReason::Action => "action",
            RejectReason::Argument => "argument",
            RejectReason::ControlKind => "control_kind",
            RejectReason::Duplicate => "duplicate",
            RejectReason::Overflow => "overflow",
            RejectReason::Flag => "flag",
            RejectReason::Undecodable => "undecodable",
        }
    }
}

impl From<&MessageError> for RejectReason {
    fn from(e: &MessageError) -> RejectReason {
        match e {
            MessageError::Version { .. } => RejectReason::Version,
            MessageError::Run { .. } => RejectReason::Run,
            MessageError::Stale { .. } => RejectReason::Stale,
            MessageError::Future { .. } => RejectReason::Future,
            MessageError::Duplicate { .. } => RejectReason::Duplicate,
            MessageError::Observer { .. } => RejectReason::Observer,
            MessageError::Sender { .. } => RejectReason::Sender,
            MessageError::ArgumentIndex { .. } => RejectReason::Argument,
            MessageError::ControlKind { .. } => RejectReason::ControlKind,
            MessageError::Action(_) => RejectReason::Action,
            MessageError::Takers { .. } => RejectReason::Takers,
            MessageError::Flag { .. } => RejectReason::Flag,
        }
    }
}

/// Rejected-message counters by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rejections {
    counts: [u64; RejectReason::ALL.len()],
}

impl Rejections {
    pub fn count(&mut self, reason: RejectReason) {
        self.counts[reason as usize] += 1;
    }

    pub fn get(&self, reason: RejectReason) -> u64 {
        self.counts[reason as usize]
    }

    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Non-zero counters in [`RejectReason::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (RejectReason, u64)> + '_ {
        RejectReason::ALL
            .iter()
            .map(|&r| (r, self.get(r)))
            .filter(|&(_, n)| n > 0)
    }

    pub fn merge(&mut self, other: &Rejections) {
        for (a, b) in self.counts.iter_mut().zip(other.counts) {
            *a += b;
        }
    }
}

/// Largest latency the histograms resolve (longer ones saturate): 60 s in nanoseconds.
const MAX_LATENCY_NS: u64 = 60_000_000_000;

fn latency_histogram() -> Histogram<u64> {
    // Fixed bounds: recording never resizes, so it never allocates.
    Histogram::new_with_bounds(1, MAX_LATENCY_NS, 3).expect("valid histogram bounds")
}

/// What one participant's ports sent, received, rejected and how long the exchanges took.
/// The server fills the observation/action/decision fields, a taker the observation/argument/
/// action/exchange ones; [`ExchangeStats::merge`] sums them over processes.
#[derive(Debug, Clone)]
pub struct ExchangeStats {
    pub observations_sent: u64,
    pub observations_received: u64,
    /// Cycles a taker never saw (its observation queue overflowed).
    pub observation_gaps: u64,
    pub argument_messages_sent: u64,
    /// Valid teammate messages used (deliveries).
    pub argument_messages_received: u64,
    /// Bytes of those deliveries as encoded frames (network transport; 0 over shared memory,
    /// which copies the fixed struct).
    pub argument_wire_bytes: u64,
    /// Bytes of every frame this participant sent (network transport; 0 over shared memory).
    pub wire_bytes_sent: u64,
    /// The server over the network: what its TCP connections carried both ways (every
    /// frame of the run passes through it; Zenoh framing included, TCP/IP headers not).
    pub tcp_bytes: u64,
    pub actions_sent: u64,
    pub actions_received: u64,
    pub control_messages_received: u64,
    /// Waits that ended at their deadline.
    pub missed_deadlines: u64,
    pub rejected: Rejections,
    /// Taker: publish of its arguments → all teammates' arguments for that cycle received.
    exchange_latency_ns: Histogram<u64>,
    /// Server: first observation of a decision cycle published → all actions received.
    decision_latency_ns: Histogram<u64>,
}

impl Default for ExchangeStats {
    fn default() -> ExchangeStats {
        ExchangeStats {
            observations_sent: 0,
            observations_received: 0,
            observation_gaps: 0,
            argument_messages_sent: 0,
            argument_messages_received: 0,
            argument_wire_bytes: 0,
            wire_bytes_sent: 0,
            tcp_bytes: 0,
            actions_sent: 0,
            actions_received: 0,
            control_messages_received: 0,
            missed_deadlines: 0,
            rejected: Rejections::default(),
            exchange_latency_ns: latency_histogram(),
            decision_latency_ns: latency_histogram(),
        }
    }
}

fn nanos(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX).max(1)
}

impl ExchangeStats {
    pub fn reject(&mut self, error: &MessageError) {
        self.rejected.count(error.into());
    }

    pub fn record_exchange(&mut self, latency: Duration) {
        self.exchange_latency_ns.saturating_record(nanos(latency));
    }

    pub fn record_decision(&mut self, latency: Duration) {
        self.decision_latency_ns.saturating_record(nanos(latency));
    }

    pub fn exchange_latency_ns(&self) -> &Histogram<u64> {
        &self.exchange_latency_ns
    }

    pub fn decision_latency_ns(&self) -> &Histogram<u64> {
        &self.decision_latency_ns
    }

    /// Bytes of argument payload delivered to teammates.
    pub fn argument_payload_bytes(&self) -> u64 {
        if self.argument_wire_bytes > 0 {
            return self.argument_wire_bytes;
        }
        self.argument_messages_received * std::mem::size_of::<ArgumentMsg>() as u64
    }

    /// Adds another participant's figures (histograms with the same bounds add exactly).
    pub fn merge(&mut self, other: &ExchangeStats) {
        self.observations_sent += other.observations_sent;
        self.observations_received += other.observations_received;
        self.observation_gaps += other.observation_gaps;
        self.argument_messages_sent += other.argument_messages_sent;
        self.argument_messages_received += other.argument_messages_received;
        self.argument_wire_bytes += other.argument_wire_bytes;
        self.wire_bytes_sent += other.wire_bytes_sent;
        self.tcp_bytes += other.tcp_bytes;
        self.actions_sent += other.actions_sent;
        self.actions_received += other.actions_received;
        self.control_messages_received += other.control_messages_received;
        self.missed_deadlines += other.missed_deadlines;
        self.rejected.merge(&other.rejected);
        self.exchange_latency_ns
            .add(&other.exchange_latency_ns)
            .expect("histograms share bounds");
        self.decision_latency_ns
            .add(&other.decision_latency_ns)
            .expect("histograms share bounds");
    }

    /// A serialisable copy, so a taker process can hand its figures to whoever writes
    /// `summary.json` (a log line, a file); [`ExchangeStats::from_record`] restores it.
    pub fn to_record(&self) -> StatsRecord {
        StatsRecord {
            observations_sent: self.observations_sent,
            observations_received: self.observations_received,
            observation_gaps: self.observation_gaps,
            argument_messages_sent: self.argument_messages_sent,
            argument_messages_received: self.argument_messages_received,
            argument_wire_bytes: self.argument_wire_bytes,
            wire_bytes_sent: self.wire_bytes_sent,
            tcp_bytes: self.tcp_bytes,
            actions_sent: self.actions_sent,
            actions_received: self.actions_received,
            control_messages_received: self.control_messages_received,
            missed_deadlines: self.missed_deadlines,
            rejected: self.rejected.iter().collect(),
            exchange_latency_ns: buckets(&self.exchange_latency_ns),
            decision_latency_ns: buckets(&self.decision_latency_ns),
        }
    }

    pub fn from_record(record: &StatsRecord) -> ExchangeStats {
        let mut stats = ExchangeStats {
            observations_sent: record.observations_sent,
            observations_received: record.observations_received,
            observation_gaps: record.observation_gaps,
            argument_messages_sent: record.argument_messages_sent,
            argument_messages_received: record.argument_messages_received,
            argument_wire_bytes: record.argument_wire_bytes,
            wire_bytes_sent: record.wire_bytes_sent,
            tcp_bytes: record.tcp_bytes,
            actions_sent: record.actions_sent,
            actions_received: record.actions_received,
            control_messages_received: record.control_messages_received,
            missed_deadlines: record.missed_deadlines,
            ..ExchangeStats::default()
        };
        for &(reason, n) in &record.rejected {
            stats.rejected.counts[reason as usize] += n;
        }
        for &(v, n) in &record.exchange_latency_ns {
            stats
                .exchange_latency_ns
                .saturating_record_n(v.clamp(1, MAX_LATENCY_NS), n);
        }
        for &(v, n) in &record.decision_latency_ns {
            stats
                .decision_latency_ns
                .saturating_record_n(v.clamp(1, MAX_LATENCY_NS), n);
        }
        stats
    }
}

fn buckets(h: &Histogram<u64>) -> Vec<(u64, u64)> {
    h.iter_recorded()
        .map(|v| (v.value_iterated_to(), v.count_at_value()))
        .collect()
}

/// [`ExchangeStats`] as plain data (histograms as `(value_ns, count)` buckets).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StatsRecord {
    pub observations_sent: u64,
    pub observations_received: u64,
    pub observation_gaps: u64,
    pub argument_messages_sent: u64,
    pub argument_messages_received: u64,
    #[serde(default)]
    pub argument_wire_bytes: u64,
    #[serde(default)]
    pub wire_bytes_sent: u64,
    #[serde(default)]
    pub tcp_bytes: u64,
    pub actions_sent: u64,
    pub actions_received: u64,
    pub control_messages_received: u64,
    pub missed_deadlines: u64,
    pub rejected: Vec<(RejectReason, u64)>,
    pub exchange_latency_ns: Vec<(u64, u64)>,
    pub decision_latency_ns: Vec<(u64, u64)>,
}

/// `{mean, p50, p99, max}` in microseconds (all 0 for an empty histogram).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LatencySummary {
    pub mean: f64,
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

impl LatencySummary {
    pub fn from_ns(h: &Histogram<u64>) -> LatencySummary {
        if h.is_empty() {
            return LatencySummary::default();
        }
        let us = |ns: u64| ns as f64 / 1_000.0;
        LatencySummary {
            mean: h.mean() / 1_000.0,
            p50: us(h.value_at_quantile(0.5)),
            p99: us(h.value_at_quantile(0.99)),
            max: us(h.max()),
        }
    }
}

/// The `messages` object of `summary.json`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MessageSummary {
    /// Argument messages delivered to teammates (decisions × N × (N−1) in lock-step).
    pub argument_messages: u64,
    pub argument_payload_bytes: u64,
    /// Delivered argument bytes per decision and taker ((N−1) × message size in lock-step).
    pub bytes_per_decision_per_taker: f64,
    /// Payload of one delivery: the 72-byte struct over shared memory, the
    /// encoded frame (`wire`) over Zenoh, whose framing and TCP/IP headers come on top.
    #[serde(default)]
    pub payload_bytes_per_delivery: f64,
    /// Over Zenoh: everything the run's TCP connections carried per decision and taker
    /// (observations, arguments in and relayed out, actions, Zenoh's framing and keep-alives;
    /// not TCP/IP headers); 0 over shared memory and in-process.
    #[serde(default)]
    pub tcp_bytes_per_decision_per_taker: f64,
    pub exchange_latency_us: LatencySummary,
    pub decision_latency_us: LatencySummary,
}

impl MessageSummary {
    /// From the stats merged over all processes of a run.
    pub fn new(merged: &ExchangeStats, decisions: u64, takers: usize) -> MessageSummary {
        let per = decisions as f64 * takers as f64;
        let bytes = merged.argument_payload_bytes();
        MessageSummary {
            argument_messages: merged.argument_messages_received,
            argument_payload_bytes: bytes,
            bytes_per_decision_per_taker: if per > 0.0 { bytes as f64 / per } else { 0.0 },
            tcp_bytes_per_decision_per_taker: if per > 0.0 {
                merged.tcp_bytes as f64 / per
            } else {
                0.0
            },
            payload_bytes_per_delivery: match merged.argument_messages_received {
                0 => 0.0,
                n => bytes as f64 / n as f64,
            },
            exchange_latency_us: LatencySummary::from_ns(&merged.exchange_latency_ns),
            decision_latency_us: LatencySummary::from_ns(&merged.decision_latency_ns),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_round_trip_and_merge() {
        let mut a = ExchangeStats {
            argument_messages_received: 6,
            ..ExchangeStats::default()
        };
        a.rejected.count(RejectReason::Stale);
        for us in [10, 20, 30, 4000] {
            a.record_exchange(Duration::from_micros(us));
        }
        let b = ExchangeStats::from_record(&a.to_record());
        assert_eq!(b.argument_messages_received, 6);
        assert_eq!(b.rejected.get(RejectReason::Stale), 1);
        assert_eq!(b.exchange_latency_ns().len(), 4);
        assert_eq!(
            LatencySummary::from_ns(b.exchange_latency_ns()),
            LatencySummary::from_ns(a.exchange_latency_ns())
        );
        let mut m = a.clone();
        m.merge(&b);
        assert_eq!(m.argument_messages_received, 12);
        assert_eq!(m.rejected.total(), 2);
        let s = MessageSummary::new(&m, 2, 3);
        assert_eq!(s.argument_messages, 12);
        assert_eq!(
            s.argument_payload_bytes,
            12 * std::mem::size_of::<ArgumentMsg>() as u64
        );
        assert!((s.exchange_latency_us.max - 4000.0).abs() < 4.0);
        assert_eq!(s.decision_latency_us, LatencySummary::default());
    }
}
