//! The world's iceoryx2 ports of a run: per agent a sense publisher, a command
//! subscriber and a wake notifier, the shared answered listener; and removing the ports
//! of dead agent nodes.
//! Not for: what travels through them (see `exchange`).

use crate::sim::step::World;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use swarm_ipc::{self as run_ipc, err, limits, Side};
use swarm_model::protocol::{
    Command, RadioMsg, SenseHeader, PROTOCOL_VERSION, SENSE_FLAG_SHUTDOWN,
};

type SensePub = Publisher<ipc::Service, [RadioMsg], SenseHeader>;
type CommandSub = Subscriber<ipc::Service, Command, ()>;

/// The world's end of every service.
pub(super) struct Ports {
    pub(super) sense: Vec<SensePub>,
    pub(super) command: Vec<CommandSub>,
    pub(super) wake: Vec<Notifier<ipc::Service>>,
    pub(super) answered: Listener<ipc::Service>,
}

impl Ports {
    pub(super) fn create(node: &Node<ipc::Service>, n: usize) -> Result<Ports, String> {
        let answered = run_ipc::answered_service(node, n, Side::World)?
            .listener_builder()
            .create()
            .map_err(err("cannot create the answered listener"))?;
        let mut ports = Ports {
            sense: Vec::with_capacity(n),
            command: Vec::with_capacity(n),
            wake: Vec::with_capacity(n),
            answered,
        };
        for i in 0..n as u32 {
            let sense = run_ipc::sense_service(node, i, Side::World)?
                .publisher_builder()
                .initial_max_slice_len(limits::SENSE_INITIAL_SLICE)
                .allocation_strategy(AllocationStrategy::PowerOfTwo)
                .backpressure_strategy(BackpressureStrategy::DiscardData)
                .create()
                .map_err(err("cannot create a sense publisher"))?;
            let command = run_ipc::command_service(node, i, Side::World)?
                .subscriber_builder()
                .buffer_size(limits::COMMAND_BUFFER)
                .create()
                .map_err(err("cannot create a command subscriber"))?;
            let wake = run_ipc::wake_service(node, i, Side::World)?
                .notifier_builder()
                .create()
                .map_err(err("cannot create a wake notifier"))?;
            ports.sense.push(sense);
            ports.command.push(command);
            ports.wake.push(wake);
        }
        Ok(ports)
    }

    /// Publishes a sense sample to agent `id` and wakes it.
    /// Returns whether the sample reached a subscriber and the wake-up a listener:
    /// iceoryx2 reports a connection it could not establish (for instance when file
    /// descriptors ran out) only as zero deliveries.
    pub(super) fn send(&self, id: u32, h: &SenseHeader, msgs: &[RadioMsg]) -> Result<bool, String> {
        let i = id as usize;
        let mut sample = self.sense[i]
            .loan_slice_uninit(msgs.len())
            .map_err(err("cannot loan a sense sample"))?;
        *sample.user_header_mut() = *h;
        let sample = sample.write_from_fn(|k| msgs[k]);
        let delivered = sample.send().map_err(err("cannot send a sense sample"))?;
        let woken = self.wake[i].notify().map_err(err("cannot wake an agent"))?;
        Ok(delivered > 0 && woken > 0)
    }

    /// Tells every agent the run is over.
    pub(super) fn shutdown_all(&self, world: &World) {
        for i in 0..self.sense.len() as u32 {
            let h = SenseHeader {
                version: PROTOCOL_VERSION,
                agent: i,
                t: world.time(),
                step: world.step(),
                flags: SENSE_FLAG_SHUTDOWN,
                ..Default::default()
            };
            let _ = self.send(i, &h, &[]);
        }
    }

    /// Takes every command waiting from agent `id`.
    pub(super) fn receive(&self, id: u32, out: &mut Vec<Command>) {
        out.clear();
        let sub = &self.command[id as usize];
        // A receive error means a broken connection to a dying agent: stop reading it;
        // the supervisor or the timeout reports the agent.
        while let Ok(Some(s)) = sub.receive() {
            out.push(*s.payload());
        }
    }
}

/// Removes the stale iceoryx2 resources of dead nodes; returns how many were removed.
pub(super) fn clean_dead_nodes(iox: &iceoryx2::config::Config) -> u32 {
    let mut removed = 0;
    let _ = Node::<ipc::Service>::list(iox, |state| {
        if let NodeState::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                removed += 1;
            }
        }
        CallbackProgression::Continue
    });
    removed
}
