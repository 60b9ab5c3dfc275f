//! What the free-mode loop needs of its transport ([`FreeLink`]): its robot's newest fix,
//! its radio inbox, a way to say hello and to publish commands, a wait for the world's
//! start, whether the world is gone, and the world's clock on this machine's. Two
//! implementations: the local one over iceoryx2 (`free_ipc`) and the remote one over
//! zenoh (in `swarm-remote`).
//! Not for: the loop itself (see `free`).

use crate::controller::ControllerError;
use std::time::Duration;
use swarm_model::protocol::{Command, Fix, RadioMsg, SenseHeader};

/// The free-mode agent's end of its world, whatever carries it.
pub trait FreeLink {
    /// Why the link failed (the world gone is one of them), or the controller did.
    type Error: std::error::Error + From<ControllerError>;

    /// My robot's newest fix (all zero before the world published one).
    fn fix(&mut self) -> Fix;

    /// Gives each inbox sample that arrived since the last call, oldest first, to `each`
    /// while it returns `true`.
    fn drain_inbox(
        &mut self,
        each: &mut dyn FnMut(&SenseHeader, &[RadioMsg]) -> bool,
    ) -> Result<(), Self::Error>;

    /// Sends a hello and tells the world it is there.
    fn hello(&mut self, c: &Command) -> Result<(), Self::Error>;

    /// Sends a command without telling anyone (the world reads its commands every step).
    fn publish(&mut self, c: &Command) -> Result<(), Self::Error>;

    /// Blocks until the world says it has started (its one wake-up), `timeout` passes or
    /// a signal arrives.
    fn wait_world(&mut self, timeout: Duration);

    /// `Err` when the world is gone for good (the loop asks about every 500 ms).
    fn check_world(&mut self) -> Result<(), Self::Error>;

    /// The world's `CLOCK_MONOTONIC` instant `world_ns` on this machine's clock.
    fn local_ns(&self, world_ns: u64) -> u64;
}
