use super::layout::{self, Events, PubSub, ids};
use super::{
    CollectError, Domain, ExchangeStats, HandshakeError, IpcError, OpenError, SendError,
    ShmService, TakerSet, WaitStrategy,
};
use crate::{
    ActionMsg, ArgumentMsg, ControlKind, ControlMsg, Header, MAX_TAKERS, MessageError, Observation,
    SERVER_SENDER, TakerAction, service,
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
use std::time::{Duration, Instant};

/// The field server's end of a run: one observation publisher per taker, the action and hello
/// subscribers, the stop publisher, and the event ports that make them blocking.
///
/// Ports are declared before the node so they are dropped first.
#[derive(Debug)]
pub struct ServerPorts<S: Service> {
    run_id: u64,
    takers: usize,
    wait: WaitStrategy,
    stats: ExchangeStats,
    hello: TakerSet,
    /// The decision cycle whose first observation went out, and when (for the decision
    /// latency).
    decision: Option<(u64, Instant)>,
    last_cycle: u64,
    observations: Vec<Publisher<S, Observation, ()>>,
    actions: Subscriber<S, ActionMsg, ()>,
    control_up: Subscriber<S, ControlMsg, ()>,
    control_down: Publisher<S, ControlMsg, ()>,
    wake: Listener<S>,
    wake_takers: Vec<Notifier<S>>,
    services: Services<S>,
    /// Raised (by a signal handler) to end a wait early.
    abort: Option<Arc<AtomicBool>>,
    _node: Node<S>,
}

/// Kept for their dynamic configs: the readiness check counts the takers' ports.
#[derive(Debug)]
struct Services<S: Service> {
    observations: Vec<PubSub<S, Observation>>,
    arguments: Vec<PubSub<S, ArgumentMsg>>,
    actions: PubSub<S, ActionMsg>,
    control_down: PubSub<S, ControlMsg>,
    taker_wake: Vec<Events<S>>,
    server_wake: Events<S>,
    _control_up: PubSub<S, ControlMsg>,
}

impl<S: Service> Services<S> {
    fn all_ports_connected(&self, n: usize) -> bool {
        self.observations
            .iter()
            .all(|s| s.dynamic_config().number_of_subscribers() >= 1)
            && self.arguments.iter().all(|s| {
                let d = s.dynamic_config();
                d.number_of_publishers() >= 1 && d.number_of_subscribers() >= n - 1
            })
            && self.actions.dynamic_config().number_of_publishers() >= n
            && self.control_down.dynamic_config().number_of_subscribers() >= n
            && self.taker_wake.iter().all(|s| {
                let d = s.dynamic_config();
                d.number_of_listeners() >= 1 && d.number_of_notifiers() >= n
            })
            && self.server_wake.dynamic_config().number_of_notifiers() >= n
    }
}

pub(crate) fn check_takers(takers: usize) -> Result<(), OpenError> {
    if takers == 0 || takers > MAX_TAKERS {
        return Err(OpenError::Takers { got: takers });
    }
    Ok(())
}

impl<S: ShmService> ServerPorts<S> {
    /// Creates (or opens, if a taker came first) every service of the run, sized for
    /// `takers`, and the server's ports; then wakes any taker already waiting.
    pub fn create(
        domain: &Domain,
        takers: usize,
        wait: WaitStrategy,
    ) -> Result<ServerPorts<S>, OpenError> {
        check_takers(takers)?;
        let node = domain.node::<S>("aarl-server")?;
        let mut observation_services = Vec::with_capacity(takers);
        let mut observations = Vec::with_capacity(takers);
        let mut taker_wake_services = Vec::with_capacity(takers);
        let mut wake_takers = Vec::with_capacity(takers);
        let mut argument_services = Vec::with_capacity(takers);
        for i in 0..takers {
            let obs = layout::observations(&node, i, takers)?;
            observations.push(
                obs.publisher_builder()
                    .create()
                    .map_err(|e| IpcError::new("create publisher", &service::observation(i), e))?,
            );
            observation_services.push(obs);
            let wake = layout::taker_wake(&node, i, takers)?;
            wake_takers.push(
                wake.notifier_builder()
                    .create()
                    .map_err(|e| IpcError::new("create notifier", &service::taker_wake(i), e))?,
            );
            taker_wake_services.push(wake);
            argument_services.push(layout::arguments(&node, i, takers)?);
        }
        let action_service = layout::actions(&node, takers)?;
        let actions = action_service
            .subscriber_builder()
            .buffer_size(layout::ACTION_BUFFER)
            .create()
            .map_err(|e| IpcError::new("create subscriber", service::ACTIONS, e))?;
        let control_up_service = layout::control_up(&node, takers)?;
        let control_up = control_up_service
            .subscriber_builder()
            .buffer_size(layout::CONTROL_BUFFER)
            .create()
            .map_err(|e| IpcError::new("create subscriber", service::CONTROL_UP, e))?;
        let control_down_service = layout::control_down(&node, takers)?;
        let control_down = control_down_service
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::new("create publisher", service::CONTROL_DOWN, e))?;
        let server_wake_service = layout::server_wake(&node, takers)?;
        let wake = server_wake_service
            .listener_builder()
            .create()
            .map_err(|e| IpcError::new("create listener", service::SERVER_WAKE, e))?;
        let ports = ServerPorts {
            run_id: domain.run_id(),
            takers,
            wait,
            stats: ExchangeStats::default(),
            hello: TakerSet::EMPTY,
            decision: None,
            last_cycle: 0,
            observations,
            actions,
            control_up,
            control_down,
            wake,
            wake_takers,
            services: Services {
                observations: observation_services,
                arguments: argument_services,
                actions: action_service,
                control_down: control_down_service,
                taker_wake: taker_wake_services,
                server_wake: server_wake_service,
                _control_up: control_up_service,
            },
            abort: None,
            _node: node,
        };
        // A taker that opened before the server sees no hello subscriber yet and waits; this
        // tells it to look again.
        for (i, n) in ports.wake_takers.iter().enumerate() {
            n.notify_with_custom_event_id(ids::READY)
                .map_err(|e| IpcError::new("notify", &service::taker_wake(i), e))?;
        }
        Ok(ports)
    }

    pub fn takers(&self) -> usize {
        self.takers
    }

    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    pub fn wait_strategy(&self) -> WaitStrategy {
        self.wait
    }

    pub fn stats(&self) -> &ExchangeStats {
        &self.stats
    }

    /// Takers whose hello arrived.
    pub fn hello_received(&self) -> TakerSet {
        self.hello
    }

    /// Readiness handshake: returns once every taker's hello arrived and the services'
    /// dynamic configs show all of the takers' ports, so nothing published afterwards can be
    /// lost to a port that does not exist yet. Errors naming the takers still missing after
    /// `timeout`, or as soon as the abort flag ([`ServerPorts::abort_on`]) is raised.
    pub fn wait_for_takers(&mut self, timeout: Duration) -> Result<(), HandshakeError> {
        let start = Instant::now();
        let all = TakerSet::all(self.takers);
        let wait = self.wait;
        let aborted = || {
            self.abort
                .as_ref()
                .is_some_and(|a| a.load(Ordering::Relaxed))
        };
        let mut connected = false;
        wait.wait_until(&self.wake, start + timeout, || {
            drain_hellos(
                &self.control_up,
                self.run_id,
                self.takers,
                &mut self.hello,
                &mut self.stats,
            )?;
            connected = self.hello == all && self.services.all_ports_connected(self.takers);
            Ok(connected || aborted())
        })?;
        let (missing, waited) = (all.minus(self.hello), start.elapsed());
        match (connected, aborted()) {
            (true, _) => Ok(()),
            (false, true) => Err(HandshakeError::Aborted { missing, waited }),
            (false, false) => Err(HandshakeError::Timeout { missing, waited }),
        }
    }

    /// Publishes `obs` to taker `taker` and wakes it. The message goes out as given (the
    /// caller stamps the header); the first observation of a decision cycle starts that
    /// cycle's decision-latency clock.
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
        self.observations[taker]
            .send_copy(*obs)
            .map_err(|e| IpcError::new("send on", &service::observation(taker), e))?;
        self.wake_takers[taker]
            .notify_with_custom_event_id(ids::OBSERVATION)
            .map_err(|e| IpcError::new("notify", &service::taker_wake(taker), e))?;
        self.stats.observations_sent += 1;
        Ok(())
    }

    /// Waits until every taker's valid action for `cycle` is in `out[taker]` (`out` holds at
    /// least N entries). Invalid messages are rejected and counted. At the deadline, errors
    /// with the takers still missing; the other entries of `out` are then valid for `cycle`
    /// (a real-time server keeps the missing takers' previous actions).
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
        let wait = self.wait;
        let aborted = || {
            self.abort
                .as_ref()
                .is_some_and(|a| a.load(Ordering::Relaxed))
        };
        let ready = wait.wait_until(&self.wake, deadline, || {
            drain_actions(
                &self.actions,
                (self.run_id, n, cycle),
                (&mut got, &mut rejected),
                out,
                &mut self.stats,
            )?;
            Ok(got.union(rejected) == all || aborted())
        })?;
        if got != all && aborted() {
            return Err(CollectError::Aborted {
                what: "actions",
                cycle,
            });
        }
        let decision = self.decision;
        actions_outcome(
            (got, rejected, all),
            (cycle, start, decision),
            ready,
            &mut self.stats,
        )
    }

    /// Ends every wait for the takers early once `flag` is raised (the process's stop flag),
    /// with [`CollectError::Aborted`]: a stopped server must not sit out a lock-step timeout
    /// for takers that are gone.
    pub fn abort_on(&mut self, flag: Arc<AtomicBool>) {
        self.abort = Some(flag);
    }

    /// Tells every taker the run is over (they get [`super::Received::Stop`] once they have
    /// read the observations already sent).
    pub fn stop(&mut self) -> Result<(), SendError> {
        let header = Header::new(SERVER_SENDER, self.run_id, 0, self.last_cycle);
        self.control_down
            .send_copy(ControlMsg::new(
                header,
                ControlKind::Stop,
                self.takers as u32,
            ))
            .map_err(|e| IpcError::new("send on", service::CONTROL_DOWN, e))?;
        for (i, n) in self.wake_takers.iter().enumerate() {
            n.notify_with_custom_event_id(ids::STOP)
                .map_err(|e| IpcError::new("notify", &service::taker_wake(i), e))?;
        }
        Ok(())
    }
}

/// How a collection of the takers' actions for `cycle` (begun at `start`; the decision's
/// first observation went out at `decision`) ended: all came, some were rejected, or some are
/// missing (`ready` false: at the deadline).
pub(crate) fn actions_outcome(
    (got, rejected, all): (TakerSet, TakerSet, TakerSet),
    (cycle, start, decision): (u64, Instant, Option<(u64, Instant)>),
    ready: bool,
    stats: &mut ExchangeStats,
) -> Result<(), CollectError> {
    stats.actions_received += got.len() as u64;
    if got == all {
        if let Some((c, t)) = decision
            && c == cycle
        {
            stats.record_decision(t.elapsed());
        }
        return Ok(());
    }
    if ready {
        return Err(CollectError::Rejected {
            what: "actions",
            cycle,
            rejected,
        });
    }
    stats.missed_deadlines += 1;
    Err(CollectError::Missing {
        what: "actions",
        cycle,
        missing: all.minus(got),
        waited: start.elapsed(),
    })
}

fn drain_hellos<S: Service>(
    control_up: &Subscriber<S, ControlMsg, ()>,
    run_id: u64,
    takers: usize,
    hello: &mut TakerSet,
    stats: &mut ExchangeStats,
) -> Result<(), IpcError> {
    while let Some(sample) = control_up
        .receive()
        .map_err(|e| IpcError::new("receive on", service::CONTROL_UP, e))?
    {
        let msg = *sample;
        drop(sample);
        stats.control_messages_received += 1;
        match check_hello(&msg, run_id, takers, *hello) {
            Ok(sender) => *hello = hello.with(sender),
            Err(e) => stats.reject(&e),
        }
    }
    Ok(())
}

fn check_hello(
    msg: &ControlMsg,
    run_id: u64,
    takers: usize,
    hello: TakerSet,
) -> Result<usize, MessageError> {
    msg.header.check_origin(run_id)?;
    if msg.kind() != Some(ControlKind::Hello) {
        return Err(MessageError::ControlKind { got: msg.kind });
    }
    let sender = msg.header.sender as usize;
    if sender >= takers {
        return Err(MessageError::Sender {
            got: msg.header.sender,
        });
    }
    if msg.takers as usize != takers {
        return Err(MessageError::Takers { got: msg.takers });
    }
    if hello.contains(sender) {
        return Err(MessageError::Duplicate {
            sender: msg.header.sender,
            cycle: msg.header.cycle,
        });
    }
    Ok(sender)
}

fn drain_actions<S: Service>(
    actions: &Subscriber<S, ActionMsg, ()>,
    (run_id, takers, cycle): (u64, usize, u64),
    (got, rejected): (&mut TakerSet, &mut TakerSet),
    out: &mut [ActionMsg],
    stats: &mut ExchangeStats,
) -> Result<(), IpcError> {
    while let Some(sample) = actions
        .receive()
        .map_err(|e| IpcError::new("receive on", service::ACTIONS, e))?
    {
        let msg = *sample;
        drop(sample);
        accept_action(&msg, (run_id, takers, cycle), (got, rejected), out, stats);
    }
    Ok(())
}

/// Checks one action message while collecting `cycle`: stored in `out[sender]` or rejected.
pub(crate) fn accept_action(
    msg: &ActionMsg,
    (run_id, takers, cycle): (u64, usize, u64),
    (got, rejected): (&mut TakerSet, &mut TakerSet),
    out: &mut [ActionMsg],
    stats: &mut ExchangeStats,
) {
    if let Err(e) = msg.header.check(run_id, cycle) {
        stats.reject(&e);
        return;
    }
    let sender = msg.header.sender as usize;
    if sender >= takers {
        stats.reject(&MessageError::Sender {
            got: msg.header.sender,
        });
        return;
    }
    if got.contains(sender) {
        stats.reject(&MessageError::Duplicate {
            sender: msg.header.sender,
            cycle,
        });
        return;
    }
    if let Err(e) = TakerAction::from_code(msg.action, takers) {
        stats.reject(&e.into());
        *rejected = rejected.with(sender);
        return;
    }
    out[sender] = *msg;
    *got = got.with(sender);
    *rejected = rejected.without(sender);
}
