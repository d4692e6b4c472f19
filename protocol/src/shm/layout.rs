//! How the run's services are sized. Server and takers all call these same functions with the
//! same N and use `open_or_create`, so whoever comes first creates each service with the
//! settings everyone else requires, and no process has to wait for another to start.

use super::IpcError;
use crate::{ActionMsg, ArgumentMsg, ControlMsg, DECISION_PERIOD, Observation, service};
use iceoryx2::node::Node;
use iceoryx2::port::event_id::EventId;
use iceoryx2::prelude::{ServiceName, ZeroCopySend};
use iceoryx2::service::Service;
use iceoryx2::service::port_factory::{event, publish_subscribe};

pub(crate) type PubSub<S, T> = publish_subscribe::PortFactory<S, T, ()>;
pub(crate) type Events<S> = event::PortFactory<S>;

/// Per-connection queue of observations a taker has not read yet. In lock-step the server
/// publishes up to `DECISION_PERIOD` cycles (the non-decision ones do not wait for the takers)
/// plus an episode-end observation before it waits again; twice that leaves margin for a slow
/// taker. A taker sees an overflow as a cycle gap and counts it.
pub const OBSERVATION_BUFFER: usize = 2 * DECISION_PERIOD as usize + 2;
/// Per-sender queue of argument messages: one per decision in lock-step; more only matter in
/// real-time mode, where old ones are stale anyway.
pub const ARGUMENT_BUFFER: usize = 4;
/// Per-taker queue of actions at the server (one per decision in lock-step).
pub const ACTION_BUFFER: usize = 4;
/// Hello and stop are sent once per taker per run; a few more absorb a misbehaving peer.
pub const CONTROL_BUFFER: usize = 4;

/// Event ids. The waits re-check every subscriber after each wake-up, so the ids only document
/// why a notification was sent.
pub(crate) mod ids {
    use super::EventId;
    pub const OBSERVATION: EventId = EventId::new(1);
    pub const ARGUMENTS: EventId = EventId::new(2);
    pub const STOP: EventId = EventId::new(3);
    pub const READY: EventId = EventId::new(4);
    pub const HELLO: EventId = EventId::new(5);
    pub const ACTION: EventId = EventId::new(6);
    pub const MAX: usize = 7;
}

fn name(text: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(text).map_err(|e| IpcError::new("name service", text, e))
}

/// One node per process: the server and N takers.
fn nodes(takers: usize) -> usize {
    takers + 1
}

/// One pub-sub service of the run, sized for `publishers` senders and `subscribers` readers
/// with a per-reader queue of `buffer`; a full queue drops its oldest message.
fn pubsub<S: Service, T>(
    node: &Node<S>,
    text: &str,
    (publishers, subscribers): (usize, usize),
    buffer: usize,
    takers: usize,
) -> Result<PubSub<S, T>, IpcError>
where
    T: std::fmt::Debug + ZeroCopySend + 'static,
{
    node.service_builder(&name(text)?)
        .publish_subscribe::<T>()
        .max_publishers(publishers)
        .max_subscribers(subscribers)
        .max_nodes(nodes(takers))
        .subscriber_max_buffer_size(buffer)
        .history_size(0)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(|e| IpcError::new("open or create", text, e))
}

pub(crate) fn observations<S: Service>(
    node: &Node<S>,
    taker: usize,
    takers: usize,
) -> Result<PubSub<S, Observation>, IpcError> {
    pubsub(
        node,
        &service::observation(taker),
        (1, 1),
        OBSERVATION_BUFFER,
        takers,
    )
}

pub(crate) fn arguments<S: Service>(
    node: &Node<S>,
    sender: usize,
    takers: usize,
) -> Result<PubSub<S, ArgumentMsg>, IpcError> {
    let readers = takers.saturating_sub(1).max(1);
    pubsub(
        node,
        &service::arguments(sender),
        (1, readers),
        ARGUMENT_BUFFER,
        takers,
    )
}

pub(crate) fn actions<S: Service>(
    node: &Node<S>,
    takers: usize,
) -> Result<PubSub<S, ActionMsg>, IpcError> {
    pubsub(node, service::ACTIONS, (takers, 1), ACTION_BUFFER, takers)
}

pub(crate) fn control_up<S: Service>(
    node: &Node<S>,
    takers: usize,
) -> Result<PubSub<S, ControlMsg>, IpcError> {
    pubsub(
        node,
        service::CONTROL_UP,
        (takers, 1),
        CONTROL_BUFFER,
        takers,
    )
}

pub(crate) fn control_down<S: Service>(
    node: &Node<S>,
    takers: usize,
) -> Result<PubSub<S, ControlMsg>, IpcError> {
    pubsub(
        node,
        service::CONTROL_DOWN,
        (1, takers),
        CONTROL_BUFFER,
        takers,
    )
}

/// Wakes taker `taker`: notified by the server and by the N−1 teammates.
pub(crate) fn taker_wake<S: Service>(
    node: &Node<S>,
    taker: usize,
    takers: usize,
) -> Result<Events<S>, IpcError> {
    let text = service::taker_wake(taker);
    node.service_builder(&name(&text)?)
        .event()
        .max_listeners(1)
        .max_notifiers(takers)
        .max_nodes(nodes(takers))
        .event_id_max_value(ids::MAX)
        .open_or_create()
        .map_err(|e| IpcError::new("open or create", &text, e))
}

/// Wakes the server: notified by the N takers.
pub(crate) fn server_wake<S: Service>(
    node: &Node<S>,
    takers: usize,
) -> Result<Events<S>, IpcError> {
    node.service_builder(&name(service::SERVER_WAKE)?)
        .event()
        .max_listeners(1)
        .max_notifiers(takers)
        .max_nodes(nodes(takers))
        .event_id_max_value(ids::MAX)
        .open_or_create()
        .map_err(|e| IpcError::new("open or create", service::SERVER_WAKE, e))
}
