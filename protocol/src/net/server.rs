use super::keys::{Keys, Peer};
use super::taker::{Incoming, publisher, put, subscribe, watch_peers};
use super::{Role, open};
use crate::shm::server::{accept_action, actions_outcome, check_takers};
use crate::shm::{
    CollectError, ExchangeStats, HandshakeError, NetError, OpenError, RejectReason, SendError,
    TakerSet,
};
use crate::wire::{self, MAX_FRAME};
use crate::{ActionMsg, ControlKind, ControlMsg, Header, MessageError, Observation, SERVER_SENDER};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};

const SLICE: Duration = Duration::from_millis(50);

/// The server's end of a run over Zenoh: the same calls as [`crate::shm::ServerPorts`].
pub struct NetServerPorts {
    keys: Keys,
    takers: usize,
    stats: ExchangeStats,
    inbox: Receiver<Incoming>,
    hello: TakerSet,
    left: TakerSet,
    last_cycle: u64,
    /// Cycle and time of the first observation of the decision being collected.
    decision: Option<(u64, Instant)>,
    abort: Option<Arc<AtomicBool>>,
    buf: Box<[u8; MAX_FRAME]>,
    observations: Vec<Publisher<'static>>,
    stop_out: Publisher<'static>,
    _token: LivelinessToken,
    _subscribers: Vec<Subscriber<()>>,
    _session: zenoh::Session,
}

impl std::fmt::Debug for NetServerPorts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NetServerPorts")
            .field("run_id", &self.keys.run_id())
            .field("takers", &self.takers)
            .field("hello", &self.hello)
            .finish_non_exhaustive()
    }
}

impl NetServerPorts {
    /// Listens on `listen` and declares the server's ports for a run of `takers` takers.
    pub fn open(listen: &str, run_id: u64, takers: usize) -> Result<NetServerPorts, OpenError> {
        check_takers(takers)?;
        let session = open(Role::Server { listen })?;
        let keys = Keys::new(run_id);
        let (tx, inbox) = std::sync::mpsc::channel();
        let k = keys.clone();
        let subscribers = vec![
            subscribe(&session, keys.all_actions(), &tx, move |s| {
                Some(match k.index_in("act", s.key_expr().as_str()) {
                    Some(j) => Incoming::Action(j, s.payload().clone()),
                    None => Incoming::Foreign,
                })
            })?,
            watch_peers(&session, &keys, &tx)?,
        ];
        let observations = (0..takers)
            .map(|i| publisher(&session, keys.observation(i)))
            .collect::<Result<Vec<_>, _>>()?;
        let stop_out = publisher(&session, keys.stop())?;
        let token_key = keys.alive_server();
        let token = session
            .liveliness()
            .declare_token(token_key.clone())
            .wait()
            .map_err(|e| NetError::new("declare the token", &token_key, e))?;
        Ok(NetServerPorts {
            keys,
            takers,
            stats: ExchangeStats::default(),
            inbox,
            hello: TakerSet::EMPTY,
            left: TakerSet::EMPTY,
            last_cycle: 0,
            decision: None,
            abort: None,
            buf: Box::new([0; MAX_FRAME]),
            observations,
            stop_out,
            _token: token,
            _subscribers: subscribers,
            _session: session,
        })
    }

    pub fn stats(&self) -> &ExchangeStats {
        &self.stats
    }

    pub fn hello_received(&self) -> TakerSet {
        self.hello
    }

    pub fn abort_on(&mut self, flag: Arc<AtomicBool>) {
        self.abort = Some(flag);
    }

    fn aborted(&self) -> bool {
        self.abort
            .as_ref()
            .is_some_and(|a| a.load(Ordering::Relaxed))
    }

    /// Handles one incoming message; actions go to `collect` when one is under way.
    fn absorb(&mut self, m: Incoming, collect: Option<Collecting<'_>>) {
        match m {
            Incoming::Peer(Peer::Taker { me, takers }, alive) => {
                if me >= self.takers {
                    return self.stats.reject(&MessageError::Sender { got: me as u32 });
                }
                if takers != self.takers {
                    return self
                        .stats
                        .reject(&MessageError::Takers { got: takers as u32 });
                }
                if alive {
                    self.stats.control_messages_received += 1;
                    if self.hello.contains(me) || self.left.contains(me) {
                        return self.stats.reject(&MessageError::Duplicate {
                            sender: me as u32,
                            cycle: self.last_cycle,
                        });
                    }
                    self.hello = self.hello.with(me);
                } else {
                    self.left = self.left.with(me);
                }
            }
            Incoming::Action(j, bytes) => {
                let Some(c) = collect else {
                    // No decision is being collected: it cannot be for the current one.
                    return self.stats.reject(&MessageError::Stale {
                        got: 0,
                        expected: self.last_cycle,
                    });
                };
                match wire::decode_action(&bytes.to_bytes(), j as u32, self.keys.run_id()) {
                    Ok(msg) => accept_action(
                        &msg,
                        (self.keys.run_id(), self.takers, c.cycle),
                        (c.got, c.rejected),
                        c.out,
                        &mut self.stats,
                    ),
                    Err(_) => self.stats.rejected.count(RejectReason::Undecodable),
                }
            }
            Incoming::Peer(Peer::Server, _) => {}
            Incoming::Foreign
            | Incoming::Observation(_)
            | Incoming::Arguments(..)
            | Incoming::Stop(_) => self.stats.rejected.count(RejectReason::Undecodable),
        }
    }

    /// Waits for the next message until `until` (in slices); false at the deadline.
    fn pump(&mut self, until: Instant, mut collect: Option<Collecting<'_>>) -> bool {
        let now = Instant::now();
        if now >= until {
            return false;
        }
        match self.inbox.recv_timeout((until - now).min(SLICE)) {
            Ok(m) => {
                self.absorb(m, collect.as_mut().map(Collecting::reborrow));
                while let Ok(m) = self.inbox.try_recv() {
                    self.absorb(m, collect.as_mut().map(Collecting::reborrow));
                }
            }
            Err(RecvTimeoutError::Timeout) | Err(RecvTimeoutError::Disconnected) => {}
        }
        true
    }

    /// Returns once every taker's liveliness token (its hello) is seen; errors naming the
    /// takers still missing after `timeout`.
    pub fn wait_for_takers(&mut self, timeout: Duration) -> Result<(), HandshakeError> {
        let start = Instant::now();
        let all = TakerSet::all(self.takers);
        while self.hello != all {
            let (missing, waited) = (all.minus(self.hello), start.elapsed());
            if self.aborted() {
                return Err(HandshakeError::Aborted { missing, waited });
            }
            if !self.pump(start + timeout, None) {
                return Err(HandshakeError::Timeout { missing, waited });
            }
        }
        Ok(())
    }

    pub fn publish_observation(
        &mut self,
        taker: usize,
        obs: &Observation,
    ) -> Result<(), SendError> {
        if taker >= self.takers {
            return Err(SendError::TakerIndex {
                me: taker,
                takers: self.takers,
            });
        }
        let cycle = obs.header.cycle;
        if obs.is_decision() && self.decision.map(|(c, _)| c) != Some(cycle) {
            self.decision = Some((cycle, Instant::now()));
        }
        self.last_cycle = cycle;
        let len = wire::encode_observation(obs, &mut self.buf);
        put(&self.observations[taker], &self.buf[..len])?;
        self.stats.wire_bytes_sent += len as u64;
        self.stats.observations_sent += 1;
        Ok(())
    }

    /// Waits until every taker's valid action for `cycle` is in `out[taker]`, as
    /// [`crate::shm::ServerPorts::collect_actions`]; a taker whose session closed ends the
    /// wait at once with [`CollectError::Left`] naming it.
    pub fn collect_actions(
        &mut self,
        cycle: u64,
        deadline: Instant,
        out: &mut [ActionMsg],
    ) -> Result<(), CollectError> {
        let n = self.takers;
        if out.len() < n {
            return Err(CollectError::Buffer {
                what: "action",
                got: out.len(),
                need: n,
            });
        }
        let start = Instant::now();
        let all = TakerSet::all(n);
        let mut got = TakerSet::EMPTY;
        let mut rejected = TakerSet::EMPTY;
        let mut ready = true;
        while got.union(rejected) != all {
            if self.aborted() {
                return Err(CollectError::Aborted {
                    what: "actions",
                    cycle,
                });
            }
            let left = self.left.intersect(all.minus(got));
            if !left.is_empty() {
                return Err(CollectError::Left {
                    what: "actions",
                    cycle,
                    left,
                });
            }
            let collecting = Collecting {
                cycle,
                got: &mut got,
                rejected: &mut rejected,
                out: &mut *out,
            };
            if !self.pump(deadline, Some(collecting)) {
                ready = false;
                break;
            }
        }
        let decision = self.decision;
        actions_outcome(
            (got, rejected, all),
            (cycle, start, decision),
            ready,
            &mut self.stats,
        )
    }

    /// Tells every taker the run is over, then waits (up to `linger`) for them to leave, so
    /// the stop is delivered before this process closes its connections.
    pub fn stop(&mut self, linger: Duration) -> Result<(), SendError> {
        // What the run's connections carried, read while they are still open.
        self.stats.tcp_bytes = super::tcp_bytes().unwrap_or(0);
        let header = Header::new(SERVER_SENDER, self.keys.run_id(), 0, self.last_cycle);
        let msg = ControlMsg::new(header, ControlKind::Stop, self.takers as u32);
        let len = wire::encode_control(&msg, &mut self.buf);
        put(&self.stop_out, &self.buf[..len])?;
        self.stats.wire_bytes_sent += len as u64;
        let until = Instant::now() + linger;
        while self.left != self.hello && self.pump(until, None) {}
        Ok(())
    }
}

/// The collection an incoming action belongs to.
struct Collecting<'a> {
    cycle: u64,
    got: &'a mut TakerSet,
    rejected: &'a mut TakerSet,
    out: &'a mut [ActionMsg],
}

impl Collecting<'_> {
    fn reborrow(&mut self) -> Collecting<'_> {
        Collecting {
            cycle: self.cycle,
            got: self.got,
            rejected: self.rejected,
            out: self.out,
        }
    }
}
