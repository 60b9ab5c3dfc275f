//! `swarm view [RUN_ID | DIR]`: a terminal view of a running flock (read-only, through
//! the world's telemetry service) or of a recorded run directory (replay with seek).
//!
//! It picks what to watch (`target`), owns the terminal (raw mode and the alternate
//! screen, restored on every way out: `q`, Ctrl-C, SIGTERM/SIGHUP, a panic; see
//! `command` and `terminal`), maps keys to actions (`keys`) and paces redraws to at most
//! 30 per second (`session`). What it shows (`model`) comes from a live run (`live`) or
//! a recorded one (`replay`), and is drawn (`draw`, with `map`, `panel`, `cells`) where
//! the `viewport` puts it.
//! Not for: the telemetry service (see `swarm-world`), or the files of a run directory
//! (see `rundir`).

mod cells;
mod command;
mod draw;
mod error;
#[cfg(test)]
mod fixtures;
mod keys;
mod live;
mod map;
mod model;
mod panel;
mod replay;
mod session;
mod target;
mod terminal;
mod viewport;

pub use command::{run, ViewOptions};
pub use error::{Result, ViewError};
