//! The one guard of the tests that start processes or need the machine quiet: realtime
//! runs, timeouts, wall-time and leftover checks, `swarm clean`. Every such test, in any
//! module, holds it for its whole length, so they run one at a time. Tests that only
//! compute in the test process do not take it and run in parallel.

use std::sync::{Mutex, MutexGuard};

static SERIAL: Mutex<()> = Mutex::new(());

/// Waits until no other test holds the guard; the guard is given back when dropped, also
/// when the test holding it panicked.
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}
