//! The agent's end of its services: its sense subscriber (the world's samples, or in
//! free mode its radio inbox), its command publisher, its wake listener (in free mode
//! only the start of the run comes through it) and its notifier on the shared answered event.
//! Not for: what goes through them (see `process` and `free`).

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::time::Duration;
use swarm_ipc::{self as run_ipc, limits, IpcError, Side};
use swarm_model::config::Config;
use swarm_model::protocol::{Command, RadioMsg, SenseHeader};

pub(crate) struct Ports {
    pub(crate) sense: Subscriber<ipc::Service, [RadioMsg], SenseHeader>,
    command: Publisher<ipc::Service, Command, ()>,
    /// Lockstep and realtime: every sample; free mode: once, when the run starts.
    wake: Listener<ipc::Service>,
    answered: Notifier<ipc::Service>,
}

impl Ports {
    pub(crate) fn open(
        node: &Node<ipc::Service>,
        id: u32,
        cfg: &Config,
    ) -> Result<Ports, IpcError> {
        let agents = cfg.agents as usize;
        let buffer = limits::sense_buffer(cfg);
        let sense = run_ipc::sense_service(node, id, buffer, Side::Agent)?
            .subscriber_builder()
            .buffer_size(buffer)
            .create()
            .map_err(IpcError::port("cannot subscribe to my sense service"))?;
        let command = run_ipc::command_service(node, id, Side::Agent)?
            .publisher_builder()
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(IpcError::port(
                "cannot publish on my command service (another process holds it?)",
            ))?;
        let wake = run_ipc::wake_service(node, id, Side::Agent)?
            .listener_builder()
            .create()
            .map_err(IpcError::port("cannot listen on my wake event"))?;
        let answered = run_ipc::answered_service(node, agents, Side::Agent)?
            .notifier_builder()
            .default_event_id(EventId::new(id as usize))
            .create()
            .map_err(IpcError::port("cannot notify on the answered event"))?;
        Ok(Ports {
            sense,
            command,
            wake,
            answered,
        })
    }

    /// Sleeps until the world notifies the wake event or `timeout` passes (or a signal
    /// arrives), and takes the notification.
    pub(crate) fn wait_woken(&self, timeout: Duration) {
        let _ = run_ipc::wait_and_take(&self.wake, timeout, |_| {});
    }

    /// Sends a command and notifies the world.
    pub(crate) fn send(&self, c: &Command) -> Result<(), IpcError> {
        self.publish(c)?;
        self.answered
            .notify()
            .map_err(IpcError::port("cannot notify the world"))?;
        Ok(())
    }

    /// Sends a command without notifying anyone (free mode: the world reads its
    /// commands every step).
    pub(crate) fn publish(&self, c: &Command) -> Result<(), IpcError> {
        self.command
            .send_copy(*c)
            .map_err(IpcError::port("cannot send a command"))?;
        Ok(())
    }
}
