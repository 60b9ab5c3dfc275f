//! `swarm-view`: a terminal view of a running flock (read-only, through the world's
//! telemetry service) or of a recorded run directory (replay with seek). `swarm view`
//! is its command line; any front end can call it.
//!
//! The API:
//!
//! * [`run`]: `swarm view [RUN_ID | DIR]` as [`ViewOptions`] says: a recorded run
//!   directory, the active run named, the only active run, or one picked from a listing.
//! * [`replay`]: a recorded run directory at a given speed; [`watch`]: a live run of
//!   this machine, named by its [`RunId`].
//! * [`ViewError`]: why a view could not start or went wrong;
//!   [`ViewError::is_bad_input`] tells what the user asked for wrong from a failure
//!   while watching. Its causes: [`RecordingError`] (with [`TrajectoryError`]) for a
//!   recording, [`AttachError`] for a live run.
//!
//! Each takes over the terminal until `q`, Ctrl-C, SIGTERM/SIGHUP or the terminal's end,
//! and restores it on every way out (a panic too); standard output must be a terminal.
//! A live view's end is said on stderr (`swarm view: run ... ended (completed)`).
//!
//! It picks what to watch (`target`), owns the terminal (raw mode and the alternate
//! screen, restored on every way out: `q`, Ctrl-C, SIGTERM/SIGHUP, a panic; see
//! `command` and `terminal`), maps keys to actions (`keys`) and paces redraws to at most
//! 30 per second (`session`). What it shows (`model`) comes from a live run (`live`) or
//! a recorded one (`replay`), and is drawn (`draw`, with `map`, `panel`, `cells`) where
//! the `viewport` puts it; `error` says how it fails.
//! Not for: the telemetry service (see `swarm-world`), the files of a run directory
//! (see `swarm-rundir`), or the command line (see `swarm-tools`' `cmd::view`).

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

pub use command::{replay, run, watch};
pub use error::{AttachError, RecordingError, Result, TrajectoryError, ViewError};
pub use swarm_ipc::RunId;
pub use target::ViewOptions;
