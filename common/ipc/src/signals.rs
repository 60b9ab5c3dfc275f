//! SIGINT/SIGTERM as a flag that long loops poll, so that an interrupted run still
//! flushes what it recorded; used by the supervisor, the world and the agents alike.
//! Not for: child-process signalling.

use crate::sys;
use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: sys::Signal) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Installs the handler for SIGINT and SIGTERM (idempotent).
pub fn install() {
    // The handler only stores to an atomic, which is async-signal-safe.
    sys::handle_signal(sys::SIGINT, on_signal);
    sys::handle_signal(sys::SIGTERM, on_signal);
}

/// Whether SIGINT or SIGTERM arrived since start-up.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}
