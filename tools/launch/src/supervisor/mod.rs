//! The supervisor of a multi-process run: spawns the world and N agent processes,
//! relays agent deaths to the world and restarts agents, writes `events.log` and
//! `summary.json`, stops everything on Ctrl-C, and removes the run's shared memory.
//!
//! It holds no iceoryx2 resource itself, so no iceoryx2 file descriptor leaks into the
//! processes it spawns (every child also closes inherited descriptors before exec).
//!
//! One file per stage of a run, in the order a run goes through them: [`supervise`]
//! (the whole life of a run, as named stages), `setup` (the world process, the agent
//! processes), `watch` (the supervision loop and the [`Watch`] hook of `swarm soak`),
//! `restart` (of a dead agent, or of a dead world from its resume point) and
//! `teardown` (stopping every process, the summary); `run` holds the [`Run`] they share;
//! `bridge` is the process that carries the remote agents' services over zenoh.
//! Not for: the robots' traffic, which never passes through here.

mod bridge;
mod restart;
mod run;
mod setup;
mod supervise;
mod teardown;
mod watch;

pub use run::{Options, Run};
pub use setup::clean_stale;
pub(crate) use supervise::run_watched;
pub use watch::Watch;
