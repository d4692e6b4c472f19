use super::keys::{Keys, Peer};
use super::{Role, open};
use crate::shm::pending::Pending;
use crate::shm::server::check_takers;
use crate::shm::taker::{Done, ObsContext, arguments_outcome, check_observation, keep_early, take};
use crate::shm::{
    CollectError, ExchangeStats, NetError, OpenError, ReceiveError, Received, RejectReason,
    SendError, TakerSet,
};
use crate::wire::{self, MAX_FRAME};
use crate::{
    ActionMsg, ArgumentBits, ArgumentMsg, ControlKind, MAX_TAKERS, MessageError, Observation,
    SERVER_SENDER,
};
use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::bytes::ZBytes;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::{Sample, SampleKind};

/// Observations kept while the taker is busy (real time can send a few before it reads).
const OBSERVATION_QUEUE: usize = 12;

/// Longest single wait, so a raised abort flag is seen promptly.
const SLICE: Duration = Duration::from_millis(50);

/// What the subscribers' callbacks hand to the taker, in arrival order.
#[derive(Debug)]
pub(super) enum Incoming {
    Observation(ZBytes),
    Arguments(usize, ZBytes),
    Action(usize, ZBytes),
    Stop(ZBytes),
    Peer(Peer, bool),
    /// A sample on a key of the run that names no participant.
    Foreign,
}

/// Subscribes `key`, handing every sample to `map` then to the inbox.
pub(super) fn subscribe(
    session: &zenoh::Session,
    key: String,
    tx: &Sender<Incoming>,
    map: impl Fn(&Sample) -> Option<Incoming> + Send + Sync + 'static,
) -> Result<Subscriber<()>, NetError> {
    let tx = tx.clone();
    session
        .declare_subscriber(key.clone())
        .callback(move |s| {
            if let Some(m) = map(&s) {
                let _ = tx.send(m);
            }
        })
        .wait()
        .map_err(|e| NetError::new("subscribe to", &key, e))
}

/// Watches the run's liveliness tokens (those already there too).
pub(super) fn watch_peers(
    session: &zenoh::Session,
    keys: &Keys,
    tx: &Sender<Incoming>,
) -> Result<Subscriber<()>, NetError> {
    let tx = tx.clone();
    let k = keys.clone();
    let key = keys.alive_all();
    session
        .liveliness()
        .declare_subscriber(key.clone())
        .history(true)
        .callback(move |s| {
            let alive = s.kind() == SampleKind::Put;
            let m = match k.peer(s.key_expr().as_str()) {
                Some(p) => Incoming::Peer(p, alive),
                None => Incoming::Foreign,
            };
            let _ = tx.send(m);
        })
        .wait()
        .map_err(|e| NetError::new("watch", &key, e))
}

/// A reliable publisher that sends at once (no batching: a decision is latency-bound).
pub(super) fn publisher(
    session: &zenoh::Session,
    key: String,
) -> Result<Publisher<'static>, NetError> {
    session
        .declare_publisher(key.clone())
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(|e| NetError::new("declare a publisher on", &key, e))
}

pub(super) fn put(p: &Publisher<'static>, bytes: &[u8]) -> Result<(), NetError> {
    p.put(bytes.to_vec())
        .wait()
        .map_err(|e| NetError::new("put on", p.key_expr().as_str(), e))
}

/// One taker's end of a run over Zenoh: the same calls as [`crate::shm::TakerPorts`].
///
/// Fields are declared before the session so its ports are undeclared first.
pub struct NetTakerPorts {
    keys: Keys,
    me: usize,
    takers: usize,
    stats: ExchangeStats,
    inbox: Receiver<Incoming>,
    observations: VecDeque<Observation>,
    pending: [Pending; MAX_TAKERS],
    stop_seen: bool,
    server_left: bool,
    left: TakerSet,
    last_cycle: Option<u64>,
    arguments_sent: Option<(u64, Instant)>,
    abort: Option<Arc<AtomicBool>>,
    buf: Box<[u8; MAX_FRAME]>,
    arguments_out: Publisher<'static>,
    actions_out: Publisher<'static>,
    _token: LivelinessToken,
    _subscribers: Vec<Subscriber<()>>,
    _session: zenoh::Session,
}

impl std::fmt::Debug for NetTakerPorts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NetTakerPorts")
            .field("run_id", &self.keys.run_id())
            .field("me", &self.me)
            .field("takers", &self.takers)
            .finish_non_exhaustive()
    }
}

impl NetTakerPorts {
    /// Connects to the server at `connect` (retrying for up to `patience`, so a taker may
    /// start first), declares taker `me`'s ports, then its liveliness token: the hello.
    pub fn open(
        connect: &str,
        patience: Duration,
        run_id: u64,
        me: usize,
        takers: usize,
    ) -> Result<NetTakerPorts, OpenError> {
        check_takers(takers)?;
        if me >= takers {
            return Err(OpenError::TakerIndex { me, takers });
        }
        let session = open(Role::Taker { connect, patience })?;
        let keys = Keys::new(run_id);
        let (tx, inbox) = std::sync::mpsc::channel();
        let mut subscribers = vec![
            subscribe(&session, keys.observation(me), &tx, |s| {
                Some(Incoming::Observation(s.payload().clone()))
            })?,
            subscribe(&session, keys.stop(), &tx, |s| {
                Some(Incoming::Stop(s.payload().clone()))
            })?,
        ];
        let k = keys.clone();
        subscribers.push(subscribe(
            &session,
            keys.all_arguments(),
            &tx,
            move |s| match k.index_in("args", s.key_expr().as_str()) {
                Some(j) if j == me => None,
                Some(j) => Some(Incoming::Arguments(j, s.payload().clone())),
                None => Some(Incoming::Foreign),
            },
        )?);
        subscribers.push(watch_peers(&session, &keys, &tx)?);
        let arguments_out = publisher(&session, keys.arguments(me))?;
        let actions_out = publisher(&session, keys.action(me))?;
        let token_key = keys.alive_taker(me, takers);
        let token = session
            .liveliness()
            .declare_token(token_key.clone())
            .wait()
            .map_err(|e| NetError::new("declare the token", &token_key, e))?;
        Ok(NetTakerPorts {
            keys,
            me,
            takers,
            stats: ExchangeStats::default(),
            inbox,
            observations: VecDeque::with_capacity(OBSERVATION_QUEUE),
            pending: [Pending::default(); MAX_TAKERS],
            stop_seen: false,
            server_left: false,
            left: TakerSet::EMPTY,
            last_cycle: None,
            arguments_sent: None,
            abort: None,
            buf: Box::new([0; MAX_FRAME]),
            arguments_out,
            actions_out,
            _token: token,
            _subscribers: subscribers,
            _session: session,
        })
    }

    pub fn stats(&self) -> &ExchangeStats {
        &self.stats
    }

    pub fn abort_on(&mut self, flag: Arc<AtomicBool>) {
        self.abort = Some(flag);
    }

    fn aborted(&self) -> bool {
        self.abort
            .as_ref()
            .is_some_and(|a| a.load(Ordering::Relaxed))
    }

    /// Waits up to `until` (in slices) for the next message and takes it in; false at the
    /// deadline.
    fn pump(&mut self, until: Instant) -> bool {
        let now = Instant::now();
        if now >= until {
            return false;
        }
        match self.inbox.recv_timeout((until - now).min(SLICE)) {
            Ok(m) => {
                self.absorb(m);
                // Whatever else is already there, in order.
                while let Ok(m) = self.inbox.try_recv() {
                    self.absorb(m);
                }
                true
            }
            Err(RecvTimeoutError::Timeout) => true,
            Err(RecvTimeoutError::Disconnected) => {
                self.server_left = true;
                true
            }
        }
    }

    fn absorb(&mut self, m: Incoming) {
        let run_id = self.keys.run_id();
        match m {
            Incoming::Observation(bytes) => {
                let obs = match wire::decode_observation(&bytes.to_bytes(), self.me as u32, run_id)
                {
                    Ok(o) => o,
                    Err(_) => return self.stats.rejected.count(RejectReason::Undecodable),
                };
                let ctx = ObsContext {
                    run_id,
                    me: self.me,
                    takers: self.takers,
                };
                if let Err(e) = check_observation(&obs, ctx, self.last_cycle) {
                    return self.stats.reject(&e);
                }
                if let Some(last) = self.last_cycle {
                    self.stats.observation_gaps += obs.header.cycle - last - 1;
                }
                self.last_cycle = Some(obs.header.cycle);
                if self.observations.len() == OBSERVATION_QUEUE {
                    self.observations.pop_front();
                    self.stats.observation_gaps += 1;
                }
                self.observations.push_back(obs);
            }
            Incoming::Arguments(j, bytes) => {
                let bytes = bytes.to_bytes();
                let msg = match wire::decode_arguments(&bytes, j as u32, run_id) {
                    Ok(m) => m,
                    Err(_) => return self.stats.rejected.count(RejectReason::Undecodable),
                };
                if let Err(e) = msg.header.check_origin(run_id) {
                    return self.stats.reject(&e);
                }
                if j >= self.takers {
                    return self.stats.reject(&MessageError::Sender { got: j as u32 });
                }
                self.stats.argument_wire_bytes += bytes.len() as u64;
                keep_early(&mut self.pending[j], &msg, &mut self.stats);
            }
            Incoming::Stop(bytes) => {
                self.stats.control_messages_received += 1;
                let check = wire::decode_control(&bytes.to_bytes(), SERVER_SENDER, run_id)
                    .map_err(|_| None)
                    .and_then(|msg| {
                        msg.header.check_origin(run_id).map_err(Some)?;
                        if msg.kind() == Some(ControlKind::Stop) {
                            Ok(())
                        } else {
                            Err(Some(MessageError::ControlKind { got: msg.kind }))
                        }
                    });
                match check {
                    Ok(()) => self.stop_seen = true,
                    Err(Some(e)) => self.stats.reject(&e),
                    Err(None) => self.stats.rejected.count(RejectReason::Undecodable),
                }
            }
            Incoming::Peer(Peer::Server, alive) => self.server_left |= !alive,
            Incoming::Peer(Peer::Taker { me, .. }, false) if me != self.me => {
                self.left = self.left.with(me);
            }
            Incoming::Peer(..) | Incoming::Action(..) => {}
            Incoming::Foreign => self.stats.rejected.count(RejectReason::Undecodable),
        }
    }

    /// Waits for the next valid observation (into `out`) or the server's stop, until
    /// `deadline`; the same checks as over shared memory.
    pub fn receive_observation(
        &mut self,
        deadline: Instant,
        out: &mut Observation,
    ) -> Result<Received, ReceiveError> {
        let start = Instant::now();
        loop {
            if let Some(obs) = self.observations.pop_front() {
                *out = obs;
                self.stats.observations_received += 1;
                return Ok(Received::Observation);
            }
            if self.stop_seen {
                return Ok(Received::Stop);
            }
            if self.server_left {
                return Err(ReceiveError::ServerLeft);
            }
            if !self.pump(deadline) {
                self.stats.missed_deadlines += 1;
                return Err(ReceiveError::Timeout {
                    waited: start.elapsed(),
                });
            }
        }
    }

    /// Publishes this taker's argument message (the caller stamps the header).
    pub fn publish_arguments(&mut self, msg: &ArgumentMsg) -> Result<(), SendError> {
        self.arguments_sent = Some((msg.header.cycle, Instant::now()));
        let len = wire::encode_arguments(msg, &mut self.buf);
        put(&self.arguments_out, &self.buf[..len])?;
        self.stats.wire_bytes_sent += len as u64;
        self.stats.argument_messages_sent += 1;
        Ok(())
    }

    /// Waits until every teammate's argument message for `cycle` went to `accept`, as
    /// [`crate::shm::TakerPorts::collect_arguments`] does; a teammate whose session closed
    /// ends the wait at once with [`CollectError::Left`].
    pub fn collect_arguments(
        &mut self,
        cycle: u64,
        deadline: Instant,
        mut accept: impl FnMut(u32, &ArgumentBits) -> bool,
    ) -> Result<(), CollectError> {
        let start = Instant::now();
        let need = TakerSet::teammates(self.takers, self.me);
        if need.is_empty() {
            return Ok(());
        }
        let mut done = Done::default();
        let mut ready = true;
        loop {
            for j in need.minus(done.settled()).iter() {
                let (found, stale) = self.pending[j].take(cycle);
                for _ in 0..stale {
                    self.stats.rejected.count(RejectReason::Stale);
                }
                if let Some(bits) = found {
                    take(j, bits, &mut accept, &mut done, &mut self.stats);
                } else if self.pending[j].len() > 0 {
                    done.skipped = done.skipped.with(j);
                }
            }
            if done.settled() == need {
                break;
            }
            if self.aborted() {
                return Err(CollectError::Aborted {
                    what: "arguments",
                    cycle,
                });
            }
            let left = self.left.intersect(need.minus(done.settled()));
            if !left.is_empty() {
                return Err(CollectError::Left {
                    what: "arguments",
                    cycle,
                    left,
                });
            }
            if self.server_left {
                return Err(CollectError::ServerLeft {
                    what: "arguments",
                    cycle,
                });
            }
            if !self.pump(deadline) {
                ready = false;
                break;
            }
        }
        let sent = self.arguments_sent;
        arguments_outcome(done, need, (cycle, start, sent), ready, &mut self.stats)
    }

    /// Publishes this taker's action (the caller stamps the header).
    pub fn publish_action(&mut self, msg: &ActionMsg) -> Result<(), SendError> {
        let len = wire::encode_action(msg, &mut self.buf);
        put(&self.actions_out, &self.buf[..len])?;
        self.stats.wire_bytes_sent += len as u64;
        self.stats.actions_sent += 1;
        Ok(())
    }
}
