//! The free-mode link of a local agent process ([`IpcLink`]): its entry of the fixes
//! blackboard, its inbox subscriber, its command publisher and wake listener (`Ports`),
//! and the world's pid to see it gone. The machine has one clock, so the world's instants
//! are this machine's.
//! Not for: the loop (see `free`), the lockstep and realtime ports' use (see `process`).

use crate::error::AgentError;
use crate::free_link::FreeLink;
use crate::ports::Ports;
use iceoryx2::prelude::*;
use std::time::Duration;
use swarm_ipc::{self as run_ipc, IpcError, Side};
use swarm_model::protocol::{Command, Fix, RadioMsg, SenseHeader};

type FixEntry = iceoryx2::port::reader::EntryHandle<ipc::Service, u32, Fix>;

/// The agent's reader of the fixes blackboard, on its own entry.
struct FixReader {
    entry: FixEntry,
    _reader: iceoryx2::port::reader::Reader<ipc::Service, u32>,
    _service: swarm_ipc::FixesService,
}

impl FixReader {
    fn open(node: &Node<ipc::Service>, id: u32, agents: usize) -> Result<FixReader, IpcError> {
        let service = run_ipc::fixes_service(node, agents, Side::Agent)?;
        let reader = service
            .reader_builder()
            .create()
            .map_err(IpcError::port("cannot read the fixes blackboard"))?;
        let entry = reader.entry::<Fix>(&id).map_err(IpcError::port(
            "my entry of the fixes blackboard is missing",
        ))?;
        Ok(FixReader {
            entry,
            _reader: reader,
            _service: service,
        })
    }
}

/// A local free agent's link to its world over iceoryx2.
pub(crate) struct IpcLink<'a> {
    fixes: FixReader,
    ports: &'a Ports,
    world_pid: u32,
}

impl IpcLink<'_> {
    pub(crate) fn open<'a>(
        node: &Node<ipc::Service>,
        ports: &'a Ports,
        id: u32,
        agents: usize,
        world_pid: u32,
    ) -> Result<IpcLink<'a>, IpcError> {
        Ok(IpcLink {
            fixes: FixReader::open(node, id, agents)?,
            ports,
            world_pid,
        })
    }
}

impl FreeLink for IpcLink<'_> {
    type Error = AgentError;

    fn fix(&mut self) -> Fix {
        *self.fixes.entry.get()
    }

    fn drain_inbox(
        &mut self,
        each: &mut dyn FnMut(&SenseHeader, &[RadioMsg]) -> bool,
    ) -> Result<(), AgentError> {
        while let Some(sample) = self
            .ports
            .sense
            .receive()
            .map_err(IpcError::port("cannot receive an inbox sample"))?
        {
            if !each(sample.user_header(), sample.payload()) {
                break;
            }
        }
        Ok(())
    }

    fn hello(&mut self, c: &Command) -> Result<(), AgentError> {
        Ok(self.ports.send(c)?)
    }

    fn publish(&mut self, c: &Command) -> Result<(), AgentError> {
        Ok(self.ports.publish(c)?)
    }

    fn wait_world(&mut self, timeout: Duration) {
        self.ports.wait_woken(timeout);
    }

    fn check_world(&mut self) -> Result<(), AgentError> {
        if run_ipc::process_alive(self.world_pid) {
            Ok(())
        } else {
            Err(AgentError::WorldGone(self.world_pid))
        }
    }

    fn local_ns(&self, world_ns: u64) -> u64 {
        world_ns
    }
}
