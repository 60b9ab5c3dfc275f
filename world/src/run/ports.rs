//! The world's iceoryx2 ports of a run: per agent a sense publisher, a command
//! subscriber and a wake notifier, the shared answered listener, in free mode the
//! writer of the fixes blackboard with an entry per agent; and removing the ports of
//! dead agent nodes.
//! Not for: what travels through them (see `exchange`).

use super::error::ExchangeError;
use super::sense_port::SensePort;
use crate::sim::step::World;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use swarm_ipc::{self as run_ipc, limits, IpcError, Side};
use swarm_model::config::{ClockMode, Config};
use swarm_model::delivered::Delivered;
use swarm_model::protocol::{Command, Fix, SenseHeader, PROTOCOL_VERSION, SENSE_FLAG_SHUTDOWN};

type CommandSub = Subscriber<ipc::Service, Command, ()>;
type FixEntry = iceoryx2::port::writer::EntryHandleMut<ipc::Service, u32, Fix>;

/// Free mode: the world's writer of the fixes blackboard and its handle on each entry.
pub(super) struct FixWriter {
    pub(super) entries: Vec<FixEntry>,
    // Declared after the entries, so that they are dropped first.
    _writer: iceoryx2::port::writer::Writer<ipc::Service, u32>,
    _service: swarm_ipc::FixesService,
}

impl FixWriter {
    fn create(node: &Node<ipc::Service>, n: usize) -> Result<FixWriter, IpcError> {
        let service = run_ipc::fixes_service(node, n, Side::World)?;
        let writer = service
            .writer_builder()
            .create()
            .map_err(IpcError::port("cannot create the fixes writer"))?;
        let entries = (0..n as u32)
            .map(|i| {
                writer
                    .entry::<Fix>(&i)
                    .map_err(IpcError::port("cannot get a fixes blackboard entry"))
            })
            .collect::<Result<Vec<_>, IpcError>>()?;
        Ok(FixWriter {
            entries,
            _writer: writer,
            _service: service,
        })
    }

    /// Publishes agent `id`'s fix (a copy into shared memory; nobody is notified).
    pub(super) fn write(&self, id: u32, fix: Fix) {
        self.entries[id as usize].update_with_copy(fix);
    }
}

/// The world's end of every service.
pub(super) struct Ports {
    pub(super) sense: Vec<SensePort>,
    pub(super) command: Vec<CommandSub>,
    pub(super) wake: Vec<Notifier<ipc::Service>>,
    pub(super) answered: Listener<ipc::Service>,
    /// Free mode only.
    pub(super) fixes: Option<FixWriter>,
}

impl Ports {
    /// Creates every port, the shared services (answered, in free mode the fixes) first;
    /// `created(k)` is called after agent `k - 1`'s, when agents `0..k` may open theirs,
    /// and says whether to go on: `None` when it said stop (what was created is dropped).
    pub(super) fn create(
        node: &Node<ipc::Service>,
        cfg: &Config,
        mut created: impl FnMut(usize) -> bool,
    ) -> Result<Option<Ports>, IpcError> {
        let n = cfg.agents as usize;
        let answered = run_ipc::answered_service(node, n, Side::World)?
            .listener_builder()
            .create()
            .map_err(IpcError::port("cannot create the answered listener"))?;
        let fixes = match cfg.clock.mode {
            ClockMode::Free => Some(FixWriter::create(node, n)?),
            _ => None,
        };
        let mut ports = Ports {
            sense: Vec::with_capacity(n),
            command: Vec::with_capacity(n),
            wake: Vec::with_capacity(n),
            answered,
            fixes,
        };
        let buffer = limits::sense_buffer(cfg);
        // Read once for all agents: `SWARM_SENSE_SLICE` overrides the initial room.
        let room = limits::sense_slice_override()?.unwrap_or(limits::sense_initial_slice(cfg));
        for i in 0..n as u32 {
            let sense =
                SensePort::create(run_ipc::sense_service(node, i, buffer, Side::World)?, room)?;
            let command = run_ipc::command_service(node, i, Side::World)?
                .subscriber_builder()
                .buffer_size(limits::COMMAND_BUFFER)
                .create()
                .map_err(IpcError::port("cannot create a command subscriber"))?;
            let wake = run_ipc::wake_service(node, i, Side::World)?
                .notifier_builder()
                .create()
                .map_err(IpcError::port("cannot create a wake notifier"))?;
            ports.sense.push(sense);
            ports.command.push(command);
            ports.wake.push(wake);
            if !created(i as usize + 1) {
                return Ok(None);
            }
        }
        Ok(Some(ports))
    }

    /// Publishes a sense sample to agent `id` without waking it (free mode's inbox).
    /// Returns whether it reached a subscriber.
    pub(super) fn publish<M: Delivered + ?Sized>(
        &mut self,
        id: u32,
        h: &SenseHeader,
        msgs: &M,
    ) -> Result<bool, ExchangeError> {
        self.sense[id as usize].publish(id, h, msgs)
    }

    /// Publishes a sense sample to agent `id` and wakes it.
    /// Returns whether the sample reached a subscriber and the wake-up a listener:
    /// iceoryx2 reports a connection it could not establish (for instance when file
    /// descriptors ran out) only as zero deliveries.
    pub(super) fn send<M: Delivered + ?Sized>(
        &mut self,
        id: u32,
        h: &SenseHeader,
        msgs: &M,
    ) -> Result<bool, ExchangeError> {
        let delivered = self.publish(id, h, msgs)?;
        let woken = self.wake[id as usize]
            .notify()
            .map_err(IpcError::port("cannot wake an agent"))?;
        Ok(delivered && woken > 0)
    }

    /// Connects every sense publisher to its agent's subscriber before the clock starts
    /// (see `SensePort::connect`); an agent that cannot be reached is found by the
    /// first send, as before.
    pub(super) fn connect_all(&self) {
        for (i, s) in self.sense.iter().enumerate() {
            if let Err(e) = s.connect() {
                swarm_ipc::debug!("agent {i}: {e}");
            }
        }
    }

    /// Tells every agent the run is over (in free mode on its fix too).
    pub(super) fn shutdown_all(&mut self, world: &World) {
        for i in 0..self.sense.len() as u32 {
            if let Some(f) = &self.fixes {
                f.write(
                    i,
                    Fix {
                        flags: SENSE_FLAG_SHUTDOWN,
                        ..world.fix_of(i)
                    },
                );
            }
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

    /// Whether a command from agent `id` waits (a look into shared memory, no system
    /// call); a broken connection does not (the supervisor or the timeout reports it).
    pub(super) fn has_command(&self, id: u32) -> bool {
        self.command[id as usize].has_samples().unwrap_or(false)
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
