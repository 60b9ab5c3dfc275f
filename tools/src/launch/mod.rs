//! The launch layer: how one experiment is run, in-process by the reference engine
//! ([`engine`]) or as processes watched by the supervisor ([`supervisor`]), and how
//! this executable is re-executed in a role (`role`) or an external agent program is
//! started (`agent_cmd`); the progress line of a run on a terminal (`progress`).
//! Not for: the command line or what a command does with a run (see `cmd`), or the
//! files of a run directory (see `rundir`).

pub mod agent_cmd;
pub mod engine;
pub mod progress;
pub mod role;
pub mod supervisor;

pub use role::role;

/// The log level of a user's command and of every process it starts: `-v` (counted)
/// sets `SWARM_LOG` for the children, else `SWARM_LOG` is taken as it is; a bad value
/// is bad input.
pub fn log_setup(verbose: u8) -> crate::error::Result<()> {
    if let Some(level) = swarm_ipc::log::Level::from_verbosity(verbose) {
        // Before any thread or child exists: the children inherit it.
        std::env::set_var(swarm_ipc::log::ENV, level.name());
    }
    swarm_ipc::log::check_env()?;
    swarm_ipc::log::init("supervisor");
    Ok(())
}
