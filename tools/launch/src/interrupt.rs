//! [`Interrupt`]: stopping a run from another thread (a front end's stop button, a
//! timeout, a test), as SIGINT/SIGTERM stop it: the run ends at its next step or check
//! with everything recorded so far and a summary whose status is `interrupted`.
//! Not for: the signal handler itself (see `swarm_ipc::signals`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A handle that interrupts the run it was given to; clones share it.
#[derive(Debug, Clone, Default)]
pub struct Interrupt(Arc<AtomicBool>);

impl Interrupt {
    /// A handle not set.
    pub fn new() -> Interrupt {
        Interrupt::default()
    }

    /// Asks the run to stop.
    pub fn interrupt(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether the run was asked to stop, by this handle or by SIGINT/SIGTERM (once
    /// `swarm_ipc::signals::install` has run).
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed) || swarm_ipc::signals::interrupted()
    }
}
