//! The services of a run: their names, which side creates them, and their builders
//! with the settings both sides use (every limit from `limits`, so that iceoryx2 never
//! refuses an open for mismatched limits).
//! Not for: the loops that use the services (see `swarm_world::process` and
//! `swarm_agent::process`).

use crate::error::IpcError;
use crate::limits;
use iceoryx2::prelude::*;
use swarm_model::protocol::{Command, Fix, RadioMsg, SenseHeader, TelemetryAgent, TelemetryHeader};

/// Service names of a run. Names are relative to the run's prefix.
pub fn sense_name(agent: u32) -> String {
    format!("swarm/agent/{agent}/sense")
}
pub fn command_name(agent: u32) -> String {
    format!("swarm/agent/{agent}/command")
}
pub fn wake_name(agent: u32) -> String {
    format!("swarm/agent/{agent}/wake")
}
/// The shared event on which agent `i` tells the world it answered, with event id `i`.
pub const ANSWERED_NAME: &str = "swarm/answered";
/// The world's true state for viewers (`swarm view`), see [`telemetry_service`].
pub const TELEMETRY_NAME: &str = "swarm/telemetry";
/// Free mode: the blackboard of every robot's newest fix, keyed by agent id.
pub const FIXES_NAME: &str = "swarm/fixes";
/// The node name every viewer takes, so that a viewer can tell dead viewers' nodes
/// (which it may clean) from the run's own.
pub const VIEWER_NODE_NAME: &str = "viewer";

/// Which end of the services a process is: the world creates them, agents open them
/// (an agent never creates a service a dead world left behind).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    World,
    Agent,
}

pub type SenseService = iceoryx2::service::port_factory::publish_subscribe::PortFactory<
    ipc::Service,
    [RadioMsg],
    SenseHeader,
>;
pub type CommandService =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Command, ()>;
pub type EventService = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;
pub type FixesService = iceoryx2::service::port_factory::blackboard::PortFactory<ipc::Service, u32>;
pub type TelemetryService = iceoryx2::service::port_factory::publish_subscribe::PortFactory<
    ipc::Service,
    [TelemetryAgent],
    TelemetryHeader,
>;

fn name(s: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(s).map_err(|e| IpcError::Config {
        what: format!("bad service name {s:?}"),
        source: Box::new(e),
    })
}

fn opened<T, E: std::error::Error + Send + Sync + 'static>(
    r: Result<T, E>,
    side: Side,
    what: &str,
) -> Result<T, IpcError> {
    r.map_err(|e| {
        let (what, source) = (what.to_string(), Box::new(e) as crate::error::Cause);
        match side {
            Side::World => IpcError::Create { what, source },
            Side::Agent => IpcError::Open { what, source },
        }
    })
}

/// Agent `id`'s sense service, with the settings both sides use: subscribers may buffer
/// up to `buffer` samples ([`limits::sense_buffer`] of the run's configuration; an
/// opener asking for fewer is accepted).
pub fn sense_service(
    node: &Node<ipc::Service>,
    id: u32,
    buffer: usize,
    side: Side,
) -> Result<SenseService, IpcError> {
    let b = node
        .service_builder(&name(&sense_name(id))?)
        .publish_subscribe::<[RadioMsg]>()
        .user_header::<SenseHeader>()
        .max_publishers(limits::SENSE_PUBLISHERS)
        .max_subscribers(limits::SENSE_SUBSCRIBERS)
        .max_nodes(limits::PER_AGENT_NODES)
        .subscriber_max_buffer_size(buffer)
        .history_size(0)
        .enable_safe_overflow(true);
    let what = format!("the sense service of agent {id}");
    match side {
        Side::World => opened(b.open_or_create(), side, &what),
        Side::Agent => opened(b.open(), side, &what),
    }
}

/// Agent `id`'s command service, with the settings both sides use.
pub fn command_service(
    node: &Node<ipc::Service>,
    id: u32,
    side: Side,
) -> Result<CommandService, IpcError> {
    let b = node
        .service_builder(&name(&command_name(id))?)
        .publish_subscribe::<Command>()
        .max_publishers(limits::COMMAND_PUBLISHERS)
        .max_subscribers(limits::COMMAND_SUBSCRIBERS)
        .max_nodes(limits::PER_AGENT_NODES)
        .subscriber_max_buffer_size(limits::COMMAND_BUFFER)
        .history_size(0)
        .enable_safe_overflow(true);
    let what = format!("the command service of agent {id}");
    match side {
        Side::World => opened(b.open_or_create(), side, &what),
        Side::Agent => opened(b.open(), side, &what),
    }
}

/// Agent `id`'s wake-up event, with the settings both sides use.
pub fn wake_service(
    node: &Node<ipc::Service>,
    id: u32,
    side: Side,
) -> Result<EventService, IpcError> {
    let b = node
        .service_builder(&name(&wake_name(id))?)
        .event()
        .max_notifiers(limits::WAKE_NOTIFIERS)
        .max_listeners(limits::WAKE_LISTENERS)
        .max_nodes(limits::PER_AGENT_NODES);
    let what = format!("the wake event of agent {id}");
    match side {
        Side::World => opened(b.open_or_create(), side, &what),
        Side::Agent => opened(b.open(), side, &what),
    }
}

/// The shared answered event of a run of `agents` agents (event id = agent id; id
/// `agents` is sent when a dead notifier is cleaned up).
pub fn answered_service(
    node: &Node<ipc::Service>,
    agents: usize,
    side: Side,
) -> Result<EventService, IpcError> {
    let b = node
        .service_builder(&name(ANSWERED_NAME)?)
        .event()
        .max_notifiers(limits::answered_notifiers(agents))
        .max_listeners(1)
        .max_nodes(limits::answered_notifiers(agents) + 2)
        .event_id_max_value(agents);
    match side {
        Side::World => opened(
            b.notifier_dead_event(EventId::new(agents)).open_or_create(),
            side,
            "the answered event",
        ),
        Side::Agent => opened(b.open(), side, "the answered event"),
    }
}

/// Free mode: the blackboard of every robot's newest [`Fix`], one entry per agent id
/// `0..agents`, written by the world every step and read by the agents when their
/// timers fire (a read is a copy out of shared memory: no syscall, nothing notified).
/// The world is its only writer, so an agent can never write a fix.
pub fn fixes_service(
    node: &Node<ipc::Service>,
    agents: usize,
    side: Side,
) -> Result<FixesService, IpcError> {
    let readers = limits::fixes_readers(agents);
    match side {
        Side::World => {
            let mut b = node
                .service_builder(&name(FIXES_NAME)?)
                .blackboard_creator::<u32>()
                .max_readers(readers)
                .max_nodes(readers + 2);
            for i in 0..agents as u32 {
                b = b.add::<Fix>(i, Fix::default());
            }
            opened(b.create(), side, "the fixes blackboard")
        }
        Side::Agent => opened(
            node.service_builder(&name(FIXES_NAME)?)
                .blackboard_opener::<u32>()
                .max_readers(readers)
                .max_nodes(readers + 2)
                .open(),
            side,
            "the fixes blackboard",
        ),
    }
}

/// The run's telemetry: the world publishes its true state as a `[TelemetryAgent]` slice
/// with a `TelemetryHeader`, any number of viewers up to
/// [`limits::TELEMETRY_SUBSCRIBERS`] subscribe. The world creates it (`Side::World`); a
/// viewer only opens it (`Side::Agent`), so a viewer never creates a service in a run
/// that does not exist. Safe overflow: a slow or stopped viewer loses old frames, the
/// world never waits; history 1: a new viewer gets the last frame at once.
pub fn telemetry_service(
    node: &Node<ipc::Service>,
    side: Side,
) -> Result<TelemetryService, IpcError> {
    let b = node
        .service_builder(&name(TELEMETRY_NAME)?)
        .publish_subscribe::<[TelemetryAgent]>()
        .user_header::<TelemetryHeader>()
        .max_publishers(limits::TELEMETRY_PUBLISHERS)
        .max_subscribers(limits::TELEMETRY_SUBSCRIBERS)
        .max_nodes(limits::TELEMETRY_NODES)
        .subscriber_max_buffer_size(limits::TELEMETRY_BUFFER)
        .subscriber_max_borrowed_samples(limits::TELEMETRY_BORROWED)
        .history_size(limits::TELEMETRY_HISTORY)
        .enable_safe_overflow(true);
    match side {
        Side::World => opened(b.open_or_create(), side, "the telemetry service"),
        Side::Agent => opened(b.open(), side, "the telemetry service"),
    }
}
