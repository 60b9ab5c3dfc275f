//! Waiting for a run or sweep going on on a thread of its own, the Python way: the GIL
//! released except for short moments every [`SLICE`] to let Python handle its signals
//! (Ctrl-C becomes `KeyboardInterrupt` here, which stops the run) and to tell a Python
//! callable how far it is (the progress bar of `swarm.run`, tqdm's or a plain line,
//! drawn in Python).
//! Not for: drawing the bar (see `swarm/__init__.py`), or how a run stops (see
//! `swarm_launch::Interrupt`).

use pyo3::prelude::*;
use std::time::{Duration, Instant};

/// How long the GIL is released at a time while waiting: the latency of Ctrl-C.
pub const SLICE: Duration = Duration::from_millis(50);

/// How often the progress callable is called.
const EVERY: Duration = Duration::from_millis(200);

/// Waits until `done()` says so, with the GIL released, calling `progress` (if given)
/// with `(t, duration)` of `at()` every [`EVERY`] and checking Python's signals every
/// [`SLICE`]. Gives the first exception raised (Ctrl-C's `KeyboardInterrupt`, or the progress
/// callable's own), without waiting further: the caller
/// stops the run and waits for its end.
pub fn wait(
    py: Python<'_>,
    done: &(dyn Fn() -> bool + Sync),
    at: &(dyn Fn() -> (f64, f64) + Sync),
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let mut told = Instant::now();
    loop {
        let finished = py.detach(|| {
            let until = Instant::now() + SLICE;
            while !done() {
                let now = Instant::now();
                if now >= until {
                    return false;
                }
                std::thread::sleep((until - now).min(Duration::from_millis(2)));
            }
            true
        });
        if finished {
            return Ok(());
        }
        py.check_signals()?;
        if let Some(p) = progress {
            if told.elapsed() >= EVERY {
                told = Instant::now();
                let (t, total) = at();
                p.call1((t, total))?;
            }
        }
    }
}
