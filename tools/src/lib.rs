//! `swarm-tools`: everything behind the `swarm` command, the supervisor side of swarm.
//!
//! Read it top-down; each layer uses only the layers below it:
//!
//! * [`cmd`]: one module per subcommand (`run`, `sweep`, `plot`, `export`, `bench`,
//!   `view`, `soak`, `clean`, `manual`), each holding its clap arguments and its logic (for
//!   `plot` and `view`, the `swarm-plot` and `swarm-view` crates'); `main.rs` parses the
//!   command line and calls the command's `run`. No command uses another.
//! * `config_args` ([`ConfigArgs`]): the configuration options shared by `run`, `sweep`
//!   and `soak`, resolved into a validated configuration.
//! * `log_setup` ([`log_setup`]): the log level of the command and of every process it
//!   starts (`-v`, `SWARM_LOG`).
//! * `roles` ([`role_main`]): the hidden roles a run re-executes its program in, for
//!   `swarm` and for the Python package's role runner alike.
//! * `error` ([`SwarmError`]): how a command ends, and its exit code (2 bad input, 1
//!   failed, 130 interrupted).
//!
//! How one experiment runs (the in-process engine, the supervised processes, each being
//! this executable re-executed in a role) and the run-directory files the tools write
//! are the `swarm-launch` crate's: every command that starts a run is one of its users.
//!
//! Only [`cmd`] and the names re-exported here are public: `main.rs` and the tests use
//! nothing else.
//! Not for: the model itself (see `swarm-world` and `swarm-agent`), or the messages and
//! shared memory between the processes of a run (see `swarm-ipc`).

pub mod cmd;
mod config_args;
mod error;
mod log_setup;
mod roles;

pub use config_args::ConfigArgs;
pub use error::{Result, SwarmError};
pub use log_setup::log_setup;
pub use roles::role_main;
pub use swarm_launch::{role_args, Summary};
