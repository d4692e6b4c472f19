use super::layout::{self, Events, PubSub, ids};
use super::pending::{Pending, Push};
use super::server::check_takers;
use super::{
    CollectError, Domain, ExchangeStats, IpcError, OpenError, ReceiveError, RejectReason,
    SendError, ShmService, TakerSet, WaitStrategy,
};
use crate::{
    ActionMsg, ArgumentBits, ArgumentMsg, ControlKind, ControlMsg, Header, MAX_TAKERS,
    MessageError, Observation, SERVER_SENDER, service,
};
use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::PortFactory;
use iceoryx2::service::Service;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// What [`TakerPorts::receive_observation`] delivered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Received {
    /// A valid observation is in the caller's buffer.
    Observation,
    /// The server ended the run (every observation sent before was delivered first).
    Stop,
}

/// One taker's end of a run: its observation and stop subscribers, its argument publisher and
/// its teammates' argument subscribers (one per sender), its action and hello publishers, and
/// the event ports that make them blocking.
///
/// Ports are declared before the node so they are dropped first.
#[derive(Debug)]
pub struct TakerPorts<S: Service> {
    run_id: u64,
    me: usize,
    takers: usize,
    wait: WaitStrategy,
    stats: ExchangeStats,
    stop_seen: bool,
    last_cycle: Option<u64>,
    /// Cycle and time of the last argument publication (start of the exchange latency).
    arguments_sent: Option<(u64, Instant)>,
    pending: [Pending; MAX_TAKERS],
    observations: Subscriber<S, Observation, ()>,
    control_down: Subscriber<S, ControlMsg, ()>,
    arguments_out: Publisher<S, ArgumentMsg, ()>,
    /// Indexed by sender; `None` at `me`.
    arguments_in: Vec<Option<Subscriber<S, ArgumentMsg, ()>>>,
    actions: Publisher<S, ActionMsg, ()>,
    hello: HelloPort<S>,
    wake: Listener<S>,
    wake_server: Notifier<S>,
    wake_teammates: Vec<Notifier<S>>,
    _services: Vec<Events<S>>,
    /// Raised (by a signal handler) to end a wait early.
    abort: Option<Arc<AtomicBool>>,
    _node: Node<S>,
}

impl<S: ShmService> TakerPorts<S> {
    /// Opens (or creates, if the server is not up yet) the run's services and taker `me`'s
    /// ports, then says hello as soon as the server listens (now, or during the first
    /// [`TakerPorts::receive_observation`]).
    pub fn open(
        domain: &Domain,
        me: usize,
        takers: usize,
        wait: WaitStrategy,
    ) -> Result<TakerPorts<S>, OpenError> {
        check_takers(takers)?;
        if me >= takers {
            return Err(OpenError::TakerIndex { me, takers });
        }
        let node = domain.node::<S>(&format!("aarl-taker-{me}"))?;
        let obs_service = layout::observations(&node, me, takers)?;
        let observations = obs_service
            .subscriber_builder()
            .buffer_size(layout::OBSERVATION_BUFFER)
            .create()
            .map_err(|e| IpcError::new("create subscriber", &service::observation(me), e))?;
        let down_service = layout::control_down(&node, takers)?;
        let control_down = down_service
            .subscriber_builder()
            .buffer_size(layout::CONTROL_BUFFER)
            .create()
            .map_err(|e| IpcError::new("create subscriber", service::CONTROL_DOWN, e))?;
        let mut arguments_out = None;
        let mut arguments_in = Vec::with_capacity(takers);
        for j in 0..takers {
            let svc = layout::arguments(&node, j, takers)?;
            if j == me {
                arguments_out =
                    Some(svc.publisher_builder().create().map_err(|e| {
                        IpcError::new("create publisher", &service::arguments(j), e)
                    })?);
                arguments_in.push(None);
            } else {
                arguments_in.push(Some(
                    svc.subscriber_builder()
                        .buffer_size(layout::ARGUMENT_BUFFER)
                        .create()
                        .map_err(|e| {
                            IpcError::new("create subscriber", &service::arguments(j), e)
                        })?,
                ));
            }
        }
        let arguments_out = arguments_out.expect("me < takers");
        let action_service = layout::actions(&node, takers)?;
        let actions = action_service
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::new("create publisher", service::ACTIONS, e))?;
        let control_up_service = layout::control_up(&node, takers)?;
        let control_up = control_up_service
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::new("create publisher", service::CONTROL_UP, e))?;
        let mut events = Vec::with_capacity(takers + 1);
        let mut wake = None;
        let mut wake_teammates = Vec::with_capacity(takers.saturating_sub(1));
        for j in 0..takers {
            let svc = layout::taker_wake(&node, j, takers)?;
            if j == me {
                wake =
                    Some(svc.listener_builder().create().map_err(|e| {
                        IpcError::new("create listener", &service::taker_wake(j), e)
                    })?);
            } else {
                wake_teammates.push(
                    svc.notifier_builder().create().map_err(|e| {
                        IpcError::new("create notifier", &service::taker_wake(j), e)
                    })?,
                );
            }
            events.push(svc);
        }
        let wake = wake.expect("me < takers");
        let server_wake = layout::server_wake(&node, takers)?;
        let wake_server = server_wake
            .notifier_builder()
            .create()
            .map_err(|e| IpcError::new("create notifier", service::SERVER_WAKE, e))?;
        events.push(server_wake);
        let mut ports = TakerPorts {
            run_id: domain.run_id(),
            me,
            takers,
            wait,
            stats: ExchangeStats::default(),
            stop_seen: false,
            last_cycle: None,
            arguments_sent: None,
            pending: [Pending::default(); MAX_TAKERS],
            observations,
            control_down,
            arguments_out,
            arguments_in,
            actions,
            hello: HelloPort {
                sent: false,
                service: control_up_service,
                publisher: control_up,
            },
            wake,
            wake_server,
            wake_teammates,
            _services: events,
            abort: None,
            _node: node,
        };
        ports
            .hello
            .try_send(&ports.wake_server, ports.run_id, ports.me, ports.takers)?;
        Ok(ports)
    }
}

/// The hello publisher and the service whose dynamic config says whether the server listens.
#[derive(Debug)]
struct HelloPort<S: Service> {
    sent: bool,
    service: PubSub<S, ControlMsg>,
    publisher: Publisher<S, ControlMsg, ()>,
}

impl<S: Service> HelloPort<S> {
    /// Sends the hello once the server's subscriber exists (a sample sent before would reach
    /// no one: history only travels when the publisher next updates its connections).
    fn try_send(
        &mut self,
        notifier: &Notifier<S>,
        run_id: u64,
        me: usize,
        takers: usize,
    ) -> Result<(), IpcError> {
        if self.sent || self.service.dynamic_config().number_of_subscribers() == 0 {
            return Ok(());
        }
        let header = Header::new(me as u32, run_id, 0, 0);
        self.publisher
            .send_copy(ControlMsg::new(header, ControlKind::Hello, takers as u32))
            .map_err(|e| IpcError::new("send on", service::CONTROL_UP, e))?;
        notifier
            .notify_with_custom_event_id(ids::HELLO)
            .map_err(|e| IpcError::new("notify", service::SERVER_WAKE, e))?;
        self.sent = true;
        Ok(())
    }
}

impl<S: ShmService> TakerPorts<S> {
    pub fn me(&self) -> usize {
        self.me
    }

    pub fn takers(&self) -> usize {
        self.takers
    }

    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    pub fn stats(&self) -> &ExchangeStats {
        &self.stats
    }

    /// Whether the hello went out (it waits for the server's subscriber).
    pub fn hello_sent(&self) -> bool {
        self.hello.sent
    }

    /// Waits for the next valid observation (copied into `out`) or the server's stop, until
    /// `deadline`. Observations for another run, version, taker or N, from a non-server
    /// sender, or for a cycle not after the last one are rejected and counted.
    pub fn receive_observation(
        &mut self,
        deadline: Instant,
        out: &mut Observation,
    ) -> Result<Received, ReceiveError> {
        let start = Instant::now();
        let wait = self.wait;
        let mut received = None;
        let ready = wait.wait_until(&self.wake, deadline, || {
            self.hello
                .try_send(&self.wake_server, self.run_id, self.me, self.takers)?;
            let ctx = ObsContext {
                run_id: self.run_id,
                me: self.me,
                takers: self.takers,
            };
            if next_observation(
                &self.observations,
                ctx,
                &mut self.last_cycle,
                out,
                &mut self.stats,
            )? {
                received = Some(Received::Observation);
                return Ok(true);
            }
            if !self.stop_seen {
                self.stop_seen = drain_stop(&self.control_down, self.run_id, &mut self.stats)?;
                // The stop was sent after the last observation: look once more, so an
                // observation that arrived between the two checks is not overtaken.
                if self.stop_seen
                    && next_observation(
                        &self.observations,
                        ctx,
                        &mut self.last_cycle,
                        out,
                        &mut self.stats,
                    )?
                {
                    received = Some(Received::Observation);
                    return Ok(true);
                }
            }
            if self.stop_seen {
                received = Some(Received::Stop);
            }
            Ok(self.stop_seen)
        })?;
        match received {
            Some(r) if ready => {
                if r == Received::Observation {
                    self.stats.observations_received += 1;
                }
                Ok(r)
            }
            _ => {
                self.stats.missed_deadlines += 1;
                Err(ReceiveError::Timeout {
                    waited: start.elapsed(),
                })
            }
        }
    }

    /// Publishes this taker's argument message as given (the caller stamps the header) and
    /// wakes the teammates; starts the exchange-latency clock for its cycle.
    pub fn publish_arguments(&mut self, msg: &ArgumentMsg) -> Result<(), SendError> {
        self.arguments_sent = Some((msg.header.cycle, Instant::now()));
        self.arguments_out
            .send_copy(*msg)
            .map_err(|e| IpcError::new("send on", &service::arguments(self.me), e))?;
        for n in &self.wake_teammates {
            n.notify_with_custom_event_id(ids::ARGUMENTS)
                .map_err(|e| IpcError::new("notify", "teammate wake", e))?;
        }
        self.stats.argument_messages_sent += 1;
        Ok(())
    }

    /// Waits until every teammate's argument message for `cycle` has been handed to
    /// `accept(sender, bits)`, which keeps the bits and says whether they name only arguments
    /// that sender can have; a message it refuses is rejected.
    ///
    /// Messages for an earlier cycle are dropped as stale; messages for a later cycle are kept
    /// (a teammate may already be one decision ahead) and used by the call for that cycle. A
    /// teammate whose next message is for a later cycle skipped this one, so the call ends
    /// early instead of waiting for a message that cannot come. Errors name the teammates
    /// whose message is missing (at the deadline, or skipped) or was rejected.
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
        for j in need.iter() {
            let (found, stale) = self.pending[j].take(cycle);
            for _ in 0..stale {
                self.stats.rejected.count(RejectReason::Stale);
            }
            if let Some(bits) = found {
                take(j, bits, &mut accept, &mut done, &mut self.stats);
            } else if self.pending[j].len() > 0 {
                // Only messages read past to reach an earlier cycle are kept, so j is beyond
                // this one.
                done.skipped = done.skipped.with(j);
            }
        }
        let wait = self.wait;
        let run_id = self.run_id;
        let abort = self.abort.clone();
        let aborted = || abort.as_ref().is_some_and(|a| a.load(Ordering::Relaxed));
        let ready = wait.wait_until(&self.wake, deadline, || {
            if aborted() {
                return Ok(true);
            }
            for j in need.minus(done.settled()).iter() {
                let Some(sub) = &self.arguments_in[j] else {
                    continue;
                };
                drain_arguments(
                    sub,
                    (run_id, j, cycle),
                    &mut self.pending[j],
                    &mut accept,
                    &mut done,
                    &mut self.stats,
                )?;
            }
            Ok(done.settled() == need)
        })?;
        if done.got != need && aborted() {
            return Err(CollectError::Aborted {
                what: "arguments",
                cycle,
            });
        }
        let sent = self.arguments_sent;
        arguments_outcome(done, need, (cycle, start, sent), ready, &mut self.stats)
    }

    /// Ends every wait for the teammates early once `flag` is raised (the process's stop
    /// flag), with [`CollectError::Aborted`].
    pub fn abort_on(&mut self, flag: Arc<AtomicBool>) {
        self.abort = Some(flag);
    }

    /// Publishes this taker's action as given (the caller stamps the header) and wakes the
    /// server.
    pub fn publish_action(&mut self, msg: &ActionMsg) -> Result<(), SendError> {
        self.actions
            .send_copy(*msg)
            .map_err(|e| IpcError::new("send on", service::ACTIONS, e))?;
        self.wake_server
            .notify_with_custom_event_id(ids::ACTION)
            .map_err(|e| IpcError::new("notify", service::SERVER_WAKE, e))?;
        self.stats.actions_sent += 1;
        Ok(())
    }
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct ObsContext {
    pub(crate) run_id: u64,
    pub(crate) me: usize,
    pub(crate) takers: usize,
}

/// Takes the next valid observation off the queue (later ones stay queued).
fn next_observation<S: Service>(
    sub: &Subscriber<S, Observation, ()>,
    ctx: ObsContext,
    last_cycle: &mut Option<u64>,
    out: &mut Observation,
    stats: &mut ExchangeStats,
) -> Result<bool, IpcError> {
    while let Some(sample) = sub
        .receive()
        .map_err(|e| IpcError::new("receive on", &service::observation(ctx.me), e))?
    {
        match check_observation(&sample, ctx, *last_cycle) {
            Ok(()) => {
                let cycle = sample.header.cycle;
                if let Some(last) = *last_cycle {
                    stats.observation_gaps += cycle - last - 1;
                }
                *last_cycle = Some(cycle);
                *out = *sample;
                return Ok(true);
            }
            Err(e) => stats.reject(&e),
        }
    }
    Ok(false)
}

pub(crate) fn check_observation(
    obs: &Observation,
    ctx: ObsContext,
    last_cycle: Option<u64>,
) -> Result<(), MessageError> {
    obs.check(ctx.run_id, ctx.takers)?;
    if obs.observer as usize != ctx.me {
        return Err(MessageError::Observer {
            got: obs.observer,
            expected: ctx.me as u32,
        });
    }
    if let Some(last) = last_cycle
        && obs.header.cycle <= last
    {
        return Err(MessageError::Stale {
            got: obs.header.cycle,
            expected: last + 1,
        });
    }
    Ok(())
}

/// Drains the stop channel; true once a valid stop arrived.
fn drain_stop<S: Service>(
    sub: &Subscriber<S, ControlMsg, ()>,
    run_id: u64,
    stats: &mut ExchangeStats,
) -> Result<bool, IpcError> {
    let mut stop = false;
    while let Some(sample) = sub
        .receive()
        .map_err(|e| IpcError::new("receive on", service::CONTROL_DOWN, e))?
    {
        stats.control_messages_received += 1;
        let check = sample.header.check_origin(run_id).and_then(|()| {
            if sample.header.sender != SERVER_SENDER {
                Err(MessageError::Sender {
                    got: sample.header.sender,
                })
            } else if sample.kind() != Some(ControlKind::Stop) {
                Err(MessageError::ControlKind { got: sample.kind })
            } else {
                Ok(())
            }
        });
        match check {
            Ok(()) => stop = true,
            Err(e) => stats.reject(&e),
        }
    }
    Ok(stop)
}

/// How a collection of the teammates' arguments for `cycle` (begun at `start`; this taker
/// published its own at `sent`) ended: all came, some were rejected, or some are missing
/// (`ready` false: at the deadline).
pub(crate) fn arguments_outcome(
    done: Done,
    need: TakerSet,
    (cycle, start, sent): (u64, Instant, Option<(u64, Instant)>),
    ready: bool,
    stats: &mut ExchangeStats,
) -> Result<(), CollectError> {
    if done.got == need {
        let t0 = match sent {
            Some((c, t)) if c == cycle => t,
            _ => start,
        };
        stats.record_exchange(t0.elapsed());
        return Ok(());
    }
    let missing = need.minus(done.got).minus(done.rejected);
    if missing.is_empty() {
        return Err(CollectError::Rejected {
            what: "arguments",
            cycle,
            rejected: done.rejected,
        });
    }
    if !ready {
        stats.missed_deadlines += 1;
    }
    Err(CollectError::Missing {
        what: "arguments",
        cycle,
        missing,
        waited: start.elapsed(),
    })
}

/// Which teammates are settled for the cycle being collected.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Done {
    pub(crate) got: TakerSet,
    pub(crate) rejected: TakerSet,
    /// Already past this cycle (their next message is for a later one).
    pub(crate) skipped: TakerSet,
}

impl Done {
    pub(crate) fn settled(&self) -> TakerSet {
        self.got.union(self.rejected).union(self.skipped)
    }
}

pub(crate) fn take(
    sender: usize,
    bits: ArgumentBits,
    accept: &mut impl FnMut(u32, &ArgumentBits) -> bool,
    done: &mut Done,
    stats: &mut ExchangeStats,
) {
    if accept(sender as u32, &bits) {
        done.got = done.got.with(sender);
        stats.argument_messages_received += 1;
    } else {
        stats.reject(&MessageError::ArgumentIndex { index: sender });
        done.rejected = done.rejected.with(sender);
    }
}

/// Reads sender `j`'s queue up to its message for `cycle`; later messages stay queued, or go
/// to `pending` if they had to be read to get past them.
fn drain_arguments<S: Service>(
    sub: &Subscriber<S, ArgumentMsg, ()>,
    (run_id, j, cycle): (u64, usize, u64),
    pending: &mut Pending,
    accept: &mut impl FnMut(u32, &ArgumentBits) -> bool,
    done: &mut Done,
    stats: &mut ExchangeStats,
) -> Result<(), IpcError> {
    while let Some(sample) = sub
        .receive()
        .map_err(|e| IpcError::new("receive on", &service::arguments(j), e))?
    {
        let msg = *sample;
        drop(sample);
        if route_argument(&msg, (run_id, j, cycle), pending, accept, done, stats) {
            return Ok(());
        }
    }
    Ok(())
}

/// Checks one message of sender `j` while collecting `cycle`: used now, kept for a later
/// cycle, or rejected. True once `j` is settled for `cycle` (stop reading its queue).
pub(crate) fn route_argument(
    msg: &ArgumentMsg,
    (run_id, j, cycle): (u64, usize, u64),
    pending: &mut Pending,
    accept: &mut impl FnMut(u32, &ArgumentBits) -> bool,
    done: &mut Done,
    stats: &mut ExchangeStats,
) -> bool {
    if let Err(e) = msg.header.check_origin(run_id) {
        stats.reject(&e);
        return false;
    }
    if msg.header.sender as usize != j {
        stats.reject(&MessageError::Sender {
            got: msg.header.sender,
        });
        return false;
    }
    let c = msg.header.cycle;
    if c < cycle {
        stats.reject(&MessageError::Stale {
            got: c,
            expected: cycle,
        });
        return false;
    }
    if c > cycle {
        keep_early(pending, msg, stats);
        done.skipped = done.skipped.with(j);
        return true;
    }
    take(j, msg.bits, accept, done, stats);
    true
}

/// Keeps a message for a later cycle than the one being collected.
pub(crate) fn keep_early(pending: &mut Pending, msg: &ArgumentMsg, stats: &mut ExchangeStats) {
    match pending.push(msg.header.cycle, msg.bits) {
        Push::Stored => {}
        Push::Duplicate => stats.reject(&MessageError::Duplicate {
            sender: msg.header.sender,
            cycle: msg.header.cycle,
        }),
        Push::DroppedOldest => stats.rejected.count(RejectReason::Overflow),
    }
}
