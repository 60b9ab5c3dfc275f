//! `swarm-tools`: the supervisor side of swarm, behind the thin `swarm` binary.
//!
//! Resolves configurations from the command line, runs the in-process engine, records
//! run directories (DESIGN §7), and benchmarks. Not for: the model itself (see
//! `swarm-world` and `swarm-agent`).

pub mod cmd;
pub mod config_args;
pub mod error;
pub mod launch;
pub mod rundir;

/// The in-process engine, also at its old path.
pub use launch::engine;
