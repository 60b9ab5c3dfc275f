//! `swarm soak`: a realtime multi-process run that samples its own health into
//! `soak.csv`, injects faults on a schedule (SIGKILL or SIGSTOP of random agents, busy
//! competitors on every core, a SIGKILL of the world), logs each fault and its recovery
//! in `events.log`, and ends with a verdict in `soak.json` (exit 0 pass, 1 fail).
//!
//! It acts through the supervisor's `Watch` hook and reads `/proc` and `/dev/shm`;
//! it holds no iceoryx2 resource.
//!
//! Its parts, one file each: `soaker` (the `Watch`) with `probe` (the health
//! samples) and `faults` (the injections and the hogs), and `verdict`; `command` runs
//! them in order.
//! Not for: supervising (see `launch::supervisor`), or the figures of a run
//! (`summary.json` is written as for `swarm run`).

mod args;
mod command;
mod faults;
mod probe;
mod soaker;
mod verdict;

pub use args::SoakArgs;
pub use command::run;
pub use faults::hog;
