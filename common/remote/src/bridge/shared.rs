//! What every part of the bridge shares: the run's arguments and configuration, the
//! zenoh session, the gate, the record, the stop flag; and the bridge's iceoryx2 node.
//! Not for: what the parts do with it (see the others of `bridge`).

use super::record::Record;
use crate::error::RemoteError;
use crate::gate::Gate;
use iceoryx2::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use swarm_ipc::{signals, BridgeArgs, IpcError};
use swarm_model::config::Config;

/// How long a thread waits before it looks at the stop flag again.
pub(super) const POLL: Duration = Duration::from_millis(200);

/// What every part of the bridge shares.
pub(super) struct Shared {
    pub(super) args: BridgeArgs,
    pub(super) cfg: Config,
    pub(super) session: zenoh::Session,
    pub(super) gate: Gate,
    /// What the links measured and counted, per remote agent.
    pub(super) record: Record,
    /// Set by whichever thread ends first: the others end too.
    pub(super) stop: AtomicBool,
}

impl Shared {
    pub(super) fn stopping(&self) -> bool {
        self.stop.load(Ordering::Relaxed) || signals::interrupted()
    }
}

/// A thread's result, the others told to stop.
pub(super) fn ended(s: &Shared, r: Result<(), RemoteError>) -> Result<(), RemoteError> {
    s.stop.store(true, Ordering::Relaxed);
    r
}

pub(super) fn node(iox: &iceoryx2::config::Config) -> Result<Node<ipc::Service>, RemoteError> {
    Ok(NodeBuilder::new()
        .name(&NodeName::new("bridge").map_err(IpcError::port("bad node name"))?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(iox)
        .create::<ipc::Service>()
        .map_err(IpcError::port("cannot create the bridge's iceoryx2 node"))?)
}
