//! SIGINT/SIGTERM as a flag that long loops poll, so that an interrupted run still
//! flushes what it recorded; used by the supervisor, the world and the agents alike.
//! Not for: child-process signalling.

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Installs the handler for SIGINT and SIGTERM (idempotent).
pub fn install() {
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
    }
}

/// Whether SIGINT or SIGTERM arrived since start-up.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}
