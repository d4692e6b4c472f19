//! Imperfect argument exchange, simulated at the receiver: every transport delivers each
//! teammate's message, and the receiving taker's own seeded stream decides whether that
//! delivery was lost (independently, or in Gilbert–Elliott bursts) and it arrives `delay`
//! decisions late. Because the decision is the receiver's and the stream is drawn the same
//! number of times every decision, a lost message never stalls a lock-step run, and shared
//! memory and in-process give byte-identical runs for the same seed and settings. A missing
//! delivery is replaced by the `fallback`.

use aarl_protocol::{ArgumentBits, MAX_TAKERS};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

use crate::taker::Exchange;

/// Longest delay, in decisions, a channel can model.
pub const MAX_DELAY: u32 = 64;

/// What a taker uses for a teammate whose arguments did not arrive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Fallback {
    /// Derive the teammate's applicable arguments from my own observation.
    #[default]
    Local,
    /// Reuse what that teammate's last delivered message said (this episode; else none).
    Last,
    /// Treat the teammate as having no applicable arguments.
    None,
}

impl Fallback {
    pub fn name(self) -> &'static str {
        match self {
            Fallback::Local => "local",
            Fallback::Last => "last",
            Fallback::None => "none",
        }
    }
}

/// The `[exchange]` channel settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChannelConfig {
    /// Probability that one sender-to-receiver delivery is lost, 0 to 1.
    pub loss: f64,
    /// Decisions by which a delivery arrives late.
    pub delay: u32,
    /// Mean length of a loss burst in deliveries (Gilbert–Elliott); absent: independent losses.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub burst: Option<f64>,
    pub fallback: Fallback,
}

impl Default for ChannelConfig {
    fn default() -> Self {
        ChannelConfig {
            loss: 0.0,
            delay: 0,
            burst: None,
            fallback: Fallback::Local,
        }
    }
}

/// An `[exchange]` value out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("[exchange] {key} = {value}: expected {expected}")]
pub struct ChannelRangeError {
    pub key: &'static str,
    pub value: String,
    pub expected: String,
}

impl ChannelConfig {
    /// Whether every delivery arrives on time (the paper's setting).
    pub fn is_perfect(&self) -> bool {
        self.loss == 0.0 && self.delay == 0
    }

    pub fn validate(&self) -> Result<(), ChannelRangeError> {
        let bad = |key, value: String, expected: String| {
            Err(ChannelRangeError {
                key,
                value,
                expected,
            })
        };
        if !(0.0..=1.0).contains(&self.loss) {
            return bad("loss", self.loss.to_string(), "0 to 1".into());
        }
        if self.delay > MAX_DELAY {
            return bad(
                "delay",
                self.delay.to_string(),
                format!("0 to {MAX_DELAY} decisions"),
            );
        }
        if let Some(b) = self.burst {
            // Entering a burst from a good delivery has probability loss / (b (1 - loss)).
            let least = if self.loss < 1.0 {
                (self.loss / (1.0 - self.loss)).max(1.0)
            } else {
                1.0
            };
            if !(b.is_finite() && b >= least && b <= 1e6) {
                return bad(
                    "burst",
                    b.to_string(),
                    format!("a mean burst length from {least} (1 and loss/(1-loss)) to 1e6"),
                );
            }
        }
        Ok(())
    }
}

/// What `[exchange]` holds: the mode (`exchange = "arguments"` or `"local"` as before) and
/// the channel. Written as the plain mode when the channel is perfect, so existing
/// configurations read and write as they did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExchangeConfig {
    pub mode: Exchange,
    pub channel: ChannelConfig,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExchangeTable {
    #[serde(default)]
    mode: Exchange,
    #[serde(flatten)]
    channel: ChannelConfig,
}

impl Serialize for ExchangeConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.channel == ChannelConfig::default() {
            self.mode.serialize(s)
        } else {
            ExchangeTable {
                mode: self.mode,
                channel: self.channel,
            }
            .serialize(s)
        }
    }
}

impl<'de> Deserialize<'de> for ExchangeConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Either {
            Mode(Exchange),
            Table(ExchangeTable),
        }
        match Either::deserialize(d) {
            Ok(Either::Mode(mode)) => Ok(ExchangeConfig {
                mode,
                channel: ChannelConfig::default(),
            }),
            Ok(Either::Table(t)) => Ok(ExchangeConfig {
                mode: t.mode,
                channel: t.channel,
            }),
            Err(_) => Err(serde::de::Error::custom(
                "exchange: expected \"arguments\", \"local\" or a table with mode, loss, delay, \
                 burst, fallback",
            )),
        }
    }
}

/// One sender's messages in flight to this receiver.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Lane {
    /// Gilbert–Elliott state: in a loss burst.
    bad: bool,
    /// The last `delay + 1` messages: (decision, episode, bits, lost), newest last.
    in_flight: std::collections::VecDeque<(u64, u64, ArgumentBits, bool)>,
    /// The last message delivered this episode (for `fallback = "last"`).
    last: Option<(u64, ArgumentBits)>,
}

/// What arrived from one teammate for the current decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    OnTime(ArgumentBits),
    /// Sent `delay` decisions ago.
    Late(ArgumentBits),
    /// Lost on the way.
    Lost,
    /// Still on its way: at the start of an episode, a delayed message is of the last one.
    NotYet,
}

/// The receiving end of one taker's channels, one lane per teammate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Channel {
    config: ChannelConfig,
    rng: Pcg64Mcg,
    lanes: Vec<Lane>,
}

impl Channel {
    /// The channels into taker `me` of `takers`, seeded with `seed` (the receiver's own).
    pub fn new(config: ChannelConfig, takers: usize, seed: u64) -> Channel {
        let lane = Lane {
            bad: false,
            in_flight: std::collections::VecDeque::with_capacity(config.delay as usize + 2),
            last: None,
        };
        Channel {
            config,
            rng: Pcg64Mcg::seed_from_u64(seed),
            lanes: vec![lane; takers.min(MAX_TAKERS)],
        }
    }

    pub fn config(&self) -> &ChannelConfig {
        &self.config
    }

    /// Whether the delivery sent now from a sender in this lane's state is lost; draws the
    /// stream exactly once.
    fn lost(&mut self, sender: usize) -> bool {
        let u: f64 = self.rng.random();
        let c = self.config;
        let lane = &mut self.lanes[sender];
        match c.burst {
            None => u < c.loss,
            Some(_) if c.loss >= 1.0 => true,
            Some(b) => {
                lane.bad = if lane.bad {
                    u >= 1.0 / b
                } else {
                    u < c.loss / (b * (1.0 - c.loss))
                };
                lane.bad
            }
        }
    }

    /// Sender `sender`'s message of this receiver's decision number `decision` (episode
    /// `episode`) reached the transport; returns what is delivered to this decision.
    pub fn deliver(
        &mut self,
        sender: usize,
        decision: u64,
        episode: u64,
        bits: ArgumentBits,
    ) -> Delivery {
        let lost = self.lost(sender);
        let delay = u64::from(self.config.delay);
        let lane = &mut self.lanes[sender];
        lane.in_flight.push_back((decision, episode, bits, lost));
        while lane.in_flight.len() > delay as usize + 1 {
            lane.in_flight.pop_front();
        }
        if lane.last.is_some_and(|(e, _)| e != episode) {
            lane.last = None;
        }
        let due = lane
            .in_flight
            .front()
            .filter(|(d, e, _, _)| decision.checked_sub(*d) == Some(delay) && *e == episode);
        match due {
            None => Delivery::NotYet,
            Some(&(_, _, _, true)) => Delivery::Lost,
            Some(&(_, _, bits, false)) => {
                lane.last = Some((episode, bits));
                if delay == 0 {
                    Delivery::OnTime(bits)
                } else {
                    Delivery::Late(bits)
                }
            }
        }
    }

    /// The arguments of the teammate of a missing delivery under `fallback = "last"`.
    pub fn last(&self, sender: usize, episode: u64) -> Option<ArgumentBits> {
        self.lanes[sender]
            .last
            .filter(|(e, _)| *e == episode)
            .map(|(_, b)| b)
    }
}

/// The seed of taker `me`'s channel stream in a run seeded with `run_seed` (apart from its
/// exploration stream and the server's).
pub fn channel_seed(run_seed: u64, me: usize) -> u64 {
    aarl_protocol::seed::mix(
        run_seed
            .wrapping_add(0xC4A7_0000_0000_0000)
            .wrapping_add((me as u64 + 1).wrapping_mul(aarl_protocol::seed::GOLDEN)),
    )
}

/// Whether a config's exchange uses a channel at all.
pub fn applies(mode: Exchange, config: &ChannelConfig) -> bool {
    mode == Exchange::Arguments && !config.is_perfect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bits(v: u64) -> ArgumentBits {
        let mut b = ArgumentBits::default();
        b[0] = v;
        b
    }

    fn loss_rate(config: ChannelConfig) -> (f64, f64) {
        let mut ch = Channel::new(config, 2, 9);
        let (mut lost, mut bursts, mut prev) = (0u32, 0u32, false);
        let n = 200_000;
        for d in 0..n {
            let missing = ch.deliver(1, d, 0, bits(1)) == Delivery::Lost;
            lost += u32::from(missing);
            bursts += u32::from(missing && !prev);
            prev = missing;
        }
        (
            f64::from(lost) / n as f64,
            f64::from(lost) / f64::from(bursts.max(1)),
        )
    }

    #[test]
    fn losses_have_the_configured_rate_and_burst_length() {
        let (p, _) = loss_rate(ChannelConfig {
            loss: 0.3,
            ..ChannelConfig::default()
        });
        assert!((p - 0.3).abs() < 0.01, "{p}");
        let (p, burst) = loss_rate(ChannelConfig {
            loss: 0.3,
            burst: Some(5.0),
            ..ChannelConfig::default()
        });
        assert!((p - 0.3).abs() < 0.02, "{p}");
        assert!((burst - 5.0).abs() < 0.3, "{burst}");
        let (p, _) = loss_rate(ChannelConfig {
            loss: 1.0,
            burst: Some(3.0),
            ..ChannelConfig::default()
        });
        assert_eq!(p, 1.0);
    }

    #[test]
    fn a_delay_delivers_the_message_of_that_many_decisions_ago_within_the_episode() {
        let mut ch = Channel::new(
            ChannelConfig {
                delay: 2,
                ..ChannelConfig::default()
            },
            2,
            1,
        );
        assert_eq!(ch.deliver(0, 0, 0, bits(10)), Delivery::NotYet);
        assert_eq!(ch.deliver(0, 1, 0, bits(11)), Delivery::NotYet);
        assert_eq!(ch.deliver(0, 2, 0, bits(12)), Delivery::Late(bits(10)));
        assert_eq!(ch.deliver(0, 3, 0, bits(13)), Delivery::Late(bits(11)));
        assert_eq!(ch.last(0, 0), Some(bits(11)));
        // A new episode: what was sent in the last one is of no use.
        assert_eq!(ch.deliver(0, 4, 1, bits(20)), Delivery::NotYet);
        assert_eq!(ch.last(0, 1), None);
        assert_eq!(ch.deliver(0, 5, 1, bits(21)), Delivery::NotYet);
        assert_eq!(ch.deliver(0, 6, 1, bits(22)), Delivery::Late(bits(20)));
    }

    #[test]
    fn settings_read_as_the_plain_mode_or_a_table_and_are_checked() {
        #[derive(Deserialize, Serialize)]
        struct File {
            exchange: ExchangeConfig,
        }
        let plain: File = toml::from_str("exchange = \"local\"").unwrap();
        assert_eq!(plain.exchange.mode, Exchange::Local);
        assert!(plain.exchange.channel.is_perfect());
        assert_eq!(
            toml::to_string(&plain).unwrap().trim(),
            "exchange = \"local\""
        );
        let table: File = toml::from_str(
            "[exchange]\nloss = 0.25\ndelay = 1\nburst = 2.0\nfallback = \"last\"\n",
        )
        .unwrap();
        assert_eq!(table.exchange.mode, Exchange::Arguments);
        assert_eq!(table.exchange.channel.fallback, Fallback::Last);
        let again: File = toml::from_str(&toml::to_string(&table).unwrap()).unwrap();
        assert_eq!(again.exchange, table.exchange);
        assert!(toml::from_str::<File>("[exchange]\nlos = 0.1\n").is_err());
        for bad in [
            ChannelConfig {
                loss: 1.5,
                ..ChannelConfig::default()
            },
            ChannelConfig {
                delay: 1000,
                ..ChannelConfig::default()
            },
            ChannelConfig {
                loss: 0.9,
                burst: Some(2.0),
                ..ChannelConfig::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
