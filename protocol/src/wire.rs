//! The network encoding of the run's messages (the Zenoh transport): compact, versioned
//! bincode frames of the same [`crate::Header`]-stamped messages that cross shared memory.
//!
//! What a frame leaves out travels in its key expression instead (`aarl/<run>/args/<sender>`,
//! see `net::keys`): the run id and the sender. A receiver puts the header back together from
//! the key and the frame, then checks it exactly as over shared memory (version, run, sender,
//! cycle), so a message of another run or version is rejected and counted, never trusted.
//! Integers are variable-length (a cycle of a 20-hour run takes 5 bytes, an episode 3), an
//! argument set is its sorted indexes as gaps (one byte each for the few applicable ones), so
//! a taker's argument message is 10 to 16 bytes where the shared-memory struct is 72.
//! Observations keep their `f64`s exactly: the same seed gives the same `episodes.csv` over
//! every transport.

use crate::{
    ARGUMENT_WORDS, ActionMsg, ArgumentBits, ArgumentMsg, Body, ControlKind, ControlMsg, Header,
    MAX_KEEPERS, MAX_TAKERS, Observation, SERVER_SENDER,
};
use serde::de::{Error as _, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Longest frame (an observation of 8-Takeaway: 17 bodies of 5 `f64`s plus stamps).
pub const MAX_FRAME: usize = 1024;

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<MAX_FRAME>()
}

/// A frame that could not be read (counted as a rejected message by the transport).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WireError {
    #[error("undecodable {what} frame ({len} bytes): {detail}")]
    Decode {
        what: &'static str,
        len: usize,
        detail: String,
    },
    #[error("{what} frame has {extra} bytes after its end")]
    Trailing { what: &'static str, extra: usize },
}

/// A frame being written into a caller's buffer (no allocation once it has grown).
fn encode<T: Serialize>(value: &T, buf: &mut [u8; MAX_FRAME]) -> usize {
    bincode::serde::encode_into_slice(value, buf, config())
        .expect("every frame fits MAX_FRAME (the largest is an 8-Takeaway observation)")
}

fn decode<T: serde::de::DeserializeOwned>(
    what: &'static str,
    bytes: &[u8],
) -> Result<T, WireError> {
    let (value, used) =
        bincode::serde::decode_from_slice(bytes, config()).map_err(|e| WireError::Decode {
            what,
            len: bytes.len(),
            detail: e.to_string(),
        })?;
    if used != bytes.len() {
        return Err(WireError::Trailing {
            what,
            extra: bytes.len() - used,
        });
    }
    Ok(value)
}

/// An argument set as its set indexes, each as the gap from the one before: a handful of
/// applicable arguments out of 4N²+N cost a byte each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Sparse(ArgumentBits);

const BITS: usize = 64 * ARGUMENT_WORDS;

impl Serialize for Sparse {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let count: u32 = self.0.iter().map(|w| w.count_ones()).sum();
        // A length, then the gaps: a tuple keeps bincode from writing a second length.
        let mut t = s.serialize_tuple(1 + count as usize)?;
        t.serialize_element(&(count as u16))?;
        let mut next = 0u16;
        for i in 0..BITS {
            if self.0[i / 64] >> (i % 64) & 1 == 1 {
                t.serialize_element(&(i as u16 - next))?;
                next = i as u16 + 1;
            }
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Sparse {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Sparse, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Sparse;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a count and that many index gaps")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Sparse, A::Error> {
                let count: u16 = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::custom("count"))?;
                if count as usize > BITS {
                    return Err(A::Error::custom(format!(
                        "{count} arguments, at most {BITS}"
                    )));
                }
                let mut bits = ArgumentBits::default();
                let mut next = 0usize;
                for _ in 0..count {
                    let gap: u16 = seq.next_element()?.ok_or_else(|| A::Error::custom("gap"))?;
                    let i = next + gap as usize;
                    if i >= BITS {
                        return Err(A::Error::custom(format!("argument index {i} ≥ {BITS}")));
                    }
                    bits[i / 64] |= 1 << (i % 64);
                    next = i + 1;
                }
                Ok(Sparse(bits))
            }
        }
        // The real length is read from the data; the tuple bound is only the largest.
        d.deserialize_tuple(1 + BITS, V)
    }
}

#[derive(Debug, Serialize, Deserialize)]
struct Stamp {
    version: u32,
    episode: u64,
    cycle: u64,
}

impl Stamp {
    fn of(h: &Header) -> Stamp {
        Stamp {
            version: h.version,
            episode: h.episode,
            cycle: h.cycle,
        }
    }

    fn header(&self, sender: u32, run_id: u64) -> Header {
        Header {
            version: self.version,
            sender,
            run_id,
            episode: self.episode,
            cycle: self.cycle,
        }
    }
}

#[derive(Debug, Serialize, Deserialize)]
struct ArgsFrame {
    stamp: Stamp,
    bits: Sparse,
}

/// Encodes a taker's argument message (sender and run go in the key); returns its length.
pub fn encode_arguments(msg: &ArgumentMsg, buf: &mut [u8; MAX_FRAME]) -> usize {
    let frame = ArgsFrame {
        stamp: Stamp::of(&msg.header),
        bits: Sparse(msg.bits),
    };
    encode(&frame, buf)
}

/// Reads an argument frame that came on `sender`'s key of run `run_id`.
pub fn decode_arguments(bytes: &[u8], sender: u32, run_id: u64) -> Result<ArgumentMsg, WireError> {
    let f: ArgsFrame = decode("argument", bytes)?;
    Ok(ArgumentMsg::new(f.stamp.header(sender, run_id), f.bits.0))
}

#[derive(Debug, Serialize, Deserialize)]
struct ActionFrame {
    stamp: Stamp,
    action: u32,
    /// Keeper id + 1, 0 for none (one byte where `NO_KEEPER` would take five).
    keeper: u32,
    /// Fixed width: a digest is as long as its bits.
    digest: [u8; 8],
    flags: u32,
}

pub fn encode_action(msg: &ActionMsg, buf: &mut [u8; MAX_FRAME]) -> usize {
    let frame = ActionFrame {
        stamp: Stamp::of(&msg.header),
        action: msg.action,
        keeper: msg.keeper.wrapping_add(1),
        digest: msg.grounded_digest.to_le_bytes(),
        flags: msg.flags,
    };
    encode(&frame, buf)
}

pub fn decode_action(bytes: &[u8], sender: u32, run_id: u64) -> Result<ActionMsg, WireError> {
    let f: ActionFrame = decode("action", bytes)?;
    Ok(ActionMsg {
        header: f.stamp.header(sender, run_id),
        action: f.action,
        keeper: f.keeper.wrapping_sub(1),
        grounded_digest: u64::from_le_bytes(f.digest),
        flags: f.flags,
        _pad: 0,
    })
}

#[derive(Debug, Serialize, Deserialize)]
struct ControlFrame {
    stamp: Stamp,
    kind: u32,
    takers: u32,
}

/// The server's stop (the only control message on the network; hellos are liveliness tokens).
pub fn encode_control(msg: &ControlMsg, buf: &mut [u8; MAX_FRAME]) -> usize {
    let frame = ControlFrame {
        stamp: Stamp::of(&msg.header),
        kind: msg.kind,
        takers: msg.takers,
    };
    encode(&frame, buf)
}

pub fn decode_control(bytes: &[u8], sender: u32, run_id: u64) -> Result<ControlMsg, WireError> {
    let f: ControlFrame = decode("control", bytes)?;
    let kind = match f.kind {
        1 => ControlKind::Hello,
        _ => ControlKind::Stop,
    };
    let mut msg = ControlMsg::new(f.stamp.header(sender, run_id), kind, f.takers);
    // An unknown kind stays as sent, so the receiver's check rejects it.
    msg.kind = f.kind;
    Ok(msg)
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct BodyFrame {
    pos: [f64; 2],
    vel: [f64; 2],
    body_deg: f64,
}

impl From<&Body> for BodyFrame {
    fn from(b: &Body) -> BodyFrame {
        BodyFrame {
            pos: b.pos,
            vel: b.vel,
            body_deg: b.body_deg,
        }
    }
}

impl From<BodyFrame> for Body {
    fn from(b: BodyFrame) -> Body {
        Body {
            pos: b.pos,
            vel: b.vel,
            body_deg: b.body_deg,
        }
    }
}

const MAX_BODIES: usize = MAX_KEEPERS + MAX_TAKERS;

/// The N+1 keepers then the N takers, as many as the run has.
#[derive(Debug, Clone, Copy)]
struct Bodies {
    len: usize,
    items: [Body; MAX_BODIES],
}

impl Serialize for Bodies {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(1 + self.len)?;
        t.serialize_element(&(self.len as u8))?;
        for b in &self.items[..self.len] {
            t.serialize_element(&BodyFrame::from(b))?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Bodies {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Bodies, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Bodies;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a count and that many bodies")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Bodies, A::Error> {
                let len: u8 = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::custom("count"))?;
                let len = len as usize;
                if len > MAX_BODIES {
                    return Err(A::Error::custom(format!(
                        "{len} bodies, at most {MAX_BODIES}"
                    )));
                }
                let mut items = [Body::default(); MAX_BODIES];
                for item in &mut items[..len] {
                    let b: BodyFrame = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::custom("body"))?;
                    *item = b.into();
                }
                Ok(Bodies { len, items })
            }
        }
        d.deserialize_tuple(1 + MAX_BODIES, V)
    }
}

#[derive(Debug, Serialize, Deserialize)]
struct ObservationFrame {
    stamp: Stamp,
    takers: u32,
    decision_due: u8,
    end: u8,
    checkpoint: u8,
    episode_cycle: u64,
    ball: BodyFrame,
    bodies: Bodies,
}

/// Encodes the observation for its observer (the observer and run go in the key).
pub fn encode_observation(obs: &Observation, buf: &mut [u8; MAX_FRAME]) -> usize {
    let n = obs.n();
    let mut items = [Body::default(); MAX_BODIES];
    items[..n + 1].copy_from_slice(obs.keepers());
    items[n + 1..2 * n + 1].copy_from_slice(obs.takers());
    let frame = ObservationFrame {
        stamp: Stamp::of(&obs.header),
        takers: obs.takers,
        decision_due: obs.decision_due,
        end: obs.end,
        checkpoint: obs.checkpoint,
        episode_cycle: obs.episode_cycle,
        ball: BodyFrame::from(&obs.ball),
        bodies: Bodies {
            len: 2 * n + 1,
            items,
        },
    };
    encode(&frame, buf)
}

/// Reads an observation frame that came on taker `observer`'s key of run `run_id`.
pub fn decode_observation(
    bytes: &[u8],
    observer: u32,
    run_id: u64,
) -> Result<Observation, WireError> {
    let f: ObservationFrame = decode("observation", bytes)?;
    let n = (f.takers as usize).min(MAX_TAKERS);
    if f.bodies.len != 2 * n + 1 {
        return Err(WireError::Decode {
            what: "observation",
            len: bytes.len(),
            detail: format!("{} bodies for {} takers", f.bodies.len, f.takers),
        });
    }
    let mut obs = Observation {
        header: f.stamp.header(SERVER_SENDER, run_id),
        observer,
        takers: f.takers,
        decision_due: f.decision_due,
        end: f.end,
        checkpoint: f.checkpoint,
        episode_cycle: f.episode_cycle,
        ball: f.ball.into(),
        ..Observation::default()
    };
    obs.keepers[..n + 1].copy_from_slice(&f.bodies.items[..n + 1]);
    obs.takers_state[..n].copy_from_slice(&f.bodies.items[n + 1..2 * n + 1]);
    Ok(obs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TakerAction;

    fn header(sender: u32) -> Header {
        Header::new(sender, 0xdead_beef_1234_5678, 4_321, 719_995)
    }

    #[test]
    fn arguments_round_trip_compactly() {
        let mut bits = ArgumentBits::default();
        for i in [3usize, 17, 18, 40, 263] {
            bits[i / 64] |= 1 << (i % 64);
        }
        let msg = ArgumentMsg::new(header(2), bits);
        let mut buf = [0; MAX_FRAME];
        let len = encode_arguments(&msg, &mut buf);
        // version 1 + episode 3 + cycle 5 + count 1 + five gaps below 251, a byte each.
        assert_eq!(len, 1 + 3 + 5 + 1 + 5);
        let back = decode_arguments(&buf[..len], 2, msg.header.run_id).unwrap();
        assert_eq!(back, msg);
        // A typical 3-Takeaway message: a few arguments in the first word.
        let mut few = ArgumentBits::default();
        few[0] = 0b1010_0000_0100;
        let len = encode_arguments(&ArgumentMsg::new(header(0), few), &mut buf);
        assert!(len <= 16, "{len} bytes");
        let empty = encode_arguments(
            &ArgumentMsg::new(header(0), ArgumentBits::default()),
            &mut buf,
        );
        assert_eq!(empty, 10);
    }

    #[test]
    fn actions_observations_and_stops_round_trip() {
        let mut buf = [0; MAX_FRAME];
        for (action, keeper) in [
            (TakerAction::TackleBall, None),
            (TakerAction::MarkKeeper(2), Some(3)),
        ] {
            let mut msg = ActionMsg::new(header(1), action, keeper, 0x0123_4567_89ab_cdef);
            msg.flags = ActionMsg::FELL_BACK;
            let len = encode_action(&msg, &mut buf);
            assert_eq!(
                decode_action(&buf[..len], 1, msg.header.run_id).unwrap(),
                msg
            );
        }
        let mut obs = Observation {
            header: header(SERVER_SENDER),
            observer: 1,
            takers: 3,
            decision_due: 1,
            end: 2,
            checkpoint: 1,
            episode_cycle: 77,
            ..Observation::default()
        };
        obs.ball.pos = [1.0 / 3.0, -19.999];
        for (i, k) in obs.keepers[..4].iter_mut().enumerate() {
            k.vel = [i as f64 * 0.1, f64::MIN_POSITIVE];
        }
        obs.takers_state[2].body_deg = -179.5;
        let len = encode_observation(&obs, &mut buf);
        let back = decode_observation(&buf[..len], 1, obs.header.run_id).unwrap();
        assert_eq!(back.header, obs.header);
        assert_eq!(
            (back.ball, back.keepers, back.takers_state),
            (obs.ball, obs.keepers, obs.takers_state)
        );
        assert_eq!(
            (
                back.episode_cycle,
                back.end,
                back.checkpoint,
                back.decision_due
            ),
            (77, 2, 1, 1)
        );
        let stop = ControlMsg::new(header(SERVER_SENDER), ControlKind::Stop, 3);
        let len = encode_control(&stop, &mut buf);
        assert_eq!(
            decode_control(&buf[..len], SERVER_SENDER, stop.header.run_id).unwrap(),
            stop
        );
    }

    #[test]
    fn damaged_frames_are_errors_not_panics() {
        let mut buf = [0; MAX_FRAME];
        let mut bits = ArgumentBits::default();
        bits[0] = 0xff;
        let len = encode_arguments(&ArgumentMsg::new(header(0), bits), &mut buf);
        for cut in 0..len {
            assert!(decode_arguments(&buf[..cut], 0, 1).is_err(), "cut at {cut}");
        }
        let mut long = buf[..len].to_vec();
        long.push(0);
        assert!(matches!(
            decode_arguments(&long, 0, 1),
            Err(WireError::Trailing { .. })
        ));
        // An index past the bitset.
        let bad = [4u8, 0, 0, 1, 251, 0x40, 0x01];
        assert!(decode_arguments(&bad, 0, 1).is_err());
        // An observation whose body count does not match its N.
        let obs = Observation {
            takers: 2,
            ..Observation::default()
        };
        let len = encode_observation(&obs, &mut buf);
        // The count byte precedes 5 bodies of 5 f64s.
        assert_eq!(buf[len - 5 * 40 - 1], 5);
        buf[len - 5 * 40 - 1] = 9;
        assert!(decode_observation(&buf[..len], 0, 1).is_err());
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..2_000 {
            let n = (x % 40) as usize;
            let junk: Vec<u8> = (0..n).map(|i| (x >> (i % 8 * 8)) as u8).collect();
            let _ = decode_arguments(&junk, 0, 1);
            let _ = decode_action(&junk, 0, 1);
            let _ = decode_observation(&junk, 0, 1);
            let _ = decode_control(&junk, 0, 1);
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        }
    }
}
