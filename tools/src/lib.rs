//! `swarm-tools`: everything behind the `swarm` command, the supervisor side of swarm.
//!
//! Read it top-down; each layer uses only the layers below it:
//!
//! * [`cmd`]: one module per subcommand (`run`, `sweep`, `plot`, `export`, `bench`,
//!   `view`, `soak`, `clean`), each holding its clap arguments and its logic; `main.rs` parses
//!   the command line and calls the command's `run`. No command uses another.
//! * `launch`: how one experiment runs: the in-process reference engine ([`engine`]), or
//!   processes under the supervisor (set up, watch, restart, tear down), each process
//!   being this executable re-executed in a role.
//! * `config_args` ([`ConfigArgs`]): the configuration options shared by `run`, `sweep`
//!   and `soak`, resolved into a validated configuration.
//! * `rundir`: the files of a run directory that the tools write (`config.toml`,
//!   `events.log`, `summary.json` as [`Summary`], `soak.csv`).
//! * `error` ([`SwarmError`]): how a command ends, and its exit code (2 bad input, 1
//!   failed, 130 interrupted).
//!
//! Only [`cmd`] and the names re-exported here are public: `main.rs` and the tests use
//! nothing else.
//! Not for: the model itself (see `swarm-world` and `swarm-agent`), or the messages and
//! shared memory between the processes of a run (see `swarm-common`).

pub mod cmd;
mod config_args;
mod error;

pub use config_args::ConfigArgs;
pub use error::{Result, SwarmError};
pub use swarm_launch::engine;
pub use swarm_launch::log_setup;
pub use swarm_launch::role::role_args;
pub use swarm_launch::run_files::Summary;
