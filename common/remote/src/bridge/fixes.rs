//! Free mode, world → remote agents: their entries of the fixes blackboard, read by the
//! bridge as a local agent reads its own (a copy out of shared memory) and put on
//! `swarm/<run>/agent/<id>/fix` whenever one changed, so at most once per world step
//! (the world writes each entry once a step).
//! Not for: when to look (see `sense`, which polls them with the inboxes).

use super::shared::Shared;
use crate::error::RemoteError;
use crate::keys;
use crate::wire;
use iceoryx2::port::reader::{EntryHandle, Reader};
use iceoryx2::prelude::*;
use swarm_ipc::{self as run_ipc, IpcError, Side};
use swarm_model::protocol::Fix;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;
use zenoh::Wait;

/// One remote agent's entry, its key and the fix put last.
struct Entry {
    id: u32,
    handle: EntryHandle<ipc::Service, u32, Fix>,
    publisher: Publisher<'static>,
    last: Option<Fix>,
}

/// The remote agents' entries of the blackboard.
pub(super) struct Fixes {
    entries: Vec<Entry>,
    _reader: Reader<ipc::Service, u32>,
    _service: swarm_ipc::FixesService,
}

impl Fixes {
    pub(super) fn open(s: &Shared, node: &Node<ipc::Service>) -> Result<Fixes, RemoteError> {
        let service = run_ipc::fixes_service(node, s.cfg.agents as usize, Side::Agent)?;
        let reader = service
            .reader_builder()
            .create()
            .map_err(IpcError::port("cannot read the fixes blackboard"))?;
        let mut entries = Vec::new();
        for &id in &s.args.ids {
            let handle = reader.entry::<Fix>(&id).map_err(IpcError::port(
                "a remote agent's entry of the fixes blackboard is missing",
            ))?;
            // Drop, not Block: a link that cannot keep up loses fixes (the next one
            // supersedes them) instead of holding back every other agent's.
            let publisher = s
                .session
                .declare_publisher(keys::fix(&s.args.run_id.0, id))
                .congestion_control(CongestionControl::Drop)
                .express(true)
                .wait()
                .map_err(RemoteError::zenoh(format!(
                    "cannot declare the fix publisher of agent {id}"
                )))?;
            entries.push(Entry {
                id,
                handle,
                publisher,
                last: None,
            });
        }
        Ok(Fixes {
            entries,
            _reader: reader,
            _service: service,
        })
    }

    /// Puts every entry that changed since it was put last.
    pub(super) fn poll(&mut self) -> Result<(), RemoteError> {
        for e in &mut self.entries {
            let fix = *e.handle.get();
            if e.last == Some(fix) {
                continue;
            }
            e.publisher
                .put(wire::encode_fix(&fix))
                .wait()
                .map_err(RemoteError::zenoh(format!(
                    "cannot put agent {}'s fix",
                    e.id
                )))?;
            e.last = Some(fix);
        }
        Ok(())
    }
}
