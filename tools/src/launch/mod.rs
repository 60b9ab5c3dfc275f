//! The launch layer: how one experiment is run, in-process by the reference engine
//! ([`engine`]) or as processes watched by the supervisor ([`supervisor`]), and how
//! this executable is re-executed in a role (`role`) or an external agent program is
//! started (`agent_cmd`).
//! Not for: the command line or what a command does with a run (see `cmd`), or the
//! files of a run directory (see `rundir`).

pub mod agent_cmd;
pub mod engine;
pub mod role;
pub mod supervisor;

pub use role::role;
