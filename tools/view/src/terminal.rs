//! The terminal of `swarm view` beyond what ratatui does: the signals that end a view
//! (SIGINT/SIGTERM, and SIGHUP when the terminal goes away), noticing a terminal that
//! hung up without a SIGHUP, and waiting for input on it.
//! Not for: drawing (see `draw`) or what a key does (see `keys`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use swarm_ipc::sys;

static HANGUP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_hangup(_: sys::Signal) {
    HANGUP.store(true, Ordering::SeqCst);
}

/// SIGINT/SIGTERM through the shared flag, SIGHUP (the terminal went away) through
/// ours: the loop sees them and leaves cleanly, letting go of the run's shared memory.
pub(super) fn install_signals() {
    swarm_ipc::signals::install();
    // The handler only stores to an atomic, which is async-signal-safe.
    sys::handle_signal(sys::SIGHUP, on_hangup);
}

pub(super) fn signalled() -> bool {
    swarm_ipc::signals::interrupted() || HANGUP.load(Ordering::SeqCst) || terminal_gone()
}

/// Whether the terminal hung up (its emulator or tmux server went away). Not every
/// such end sends this process a SIGHUP, and crossterm then only reads end-of-file.
pub(super) fn terminal_gone() -> bool {
    sys::poll_fd(0, Duration::ZERO).gone
}

/// Waits up to `d` for input on the terminal (or its hang-up, or a signal such as
/// SIGWINCH); returns whether the terminal has something to read.
pub(super) fn wait_for_input(d: Duration) -> bool {
    let ms = d.as_millis().clamp(1, 1000) as u64;
    sys::poll_fd(0, Duration::from_millis(ms)).readable
}
