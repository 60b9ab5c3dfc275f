//! `swarm-tools`: the supervisor side of swarm, behind the thin `swarm` binary.
//!
//! Resolves configurations from the command line, runs the in-process engine, records
//! run directories (DESIGN §7), and benchmarks. Not for: the model itself (see
//! `swarm-world` and `swarm-agent`).

pub mod bench;
pub mod cli;
pub mod config_args;
pub mod error;
pub mod launch;
/// The in-process engine, also at its old path.
pub use launch::engine;
pub mod plot;
pub mod rundir;
/// Re-exported so that the tools' modules keep their short path.
pub use swarm_common::signals;
pub mod soak;
pub mod sweep;
pub mod view;
