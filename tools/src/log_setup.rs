//! The log level of a user's command and of every process it starts: `-v` (counted)
//! sets `SWARM_LOG` for the children, else `SWARM_LOG` is taken as it is.
//! Not for: the log itself (see `swarm_ipc::log`).

use crate::error::Result;

/// Sets the level from `-v` (before any thread or child exists); a bad `SWARM_LOG` is
/// bad input.
pub fn log_setup(verbose: u8) -> Result<()> {
    if let Some(level) = swarm_ipc::log::Level::from_verbosity(verbose) {
        // Before any thread or child exists: the children inherit it.
        std::env::set_var(swarm_ipc::log::ENV, level.name());
    }
    swarm_ipc::log::check_env()?;
    swarm_ipc::log::init("supervisor");
    Ok(())
}
