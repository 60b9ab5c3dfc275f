//! (temporary, until the launch layer has its own errors) The errors of the moved launch code.
//! Not for: the exit codes of the `swarm` command (see `swarm-tools`).

#[derive(Debug, thiserror::Error)]
pub enum SwarmError {
    /// A configuration, argument or file the user gave is wrong.
    #[error("{0}")]
    BadInput(String),
    /// Something failed while running.
    #[error("{0:#}")]
    Failed(#[from] anyhow::Error),
    /// Stopped by SIGINT/SIGTERM.
    #[error("interrupted")]
    Interrupted,
}

impl From<swarm_model::config::ConfigError> for SwarmError {
    fn from(e: swarm_model::config::ConfigError) -> Self {
        SwarmError::BadInput(e.to_string())
    }
}

impl From<swarm_world::InitError> for SwarmError {
    fn from(e: swarm_world::InitError) -> Self {
        SwarmError::BadInput(e.to_string())
    }
}

impl From<swarm_ipc::IpcError> for SwarmError {
    fn from(e: swarm_ipc::IpcError) -> Self {
        if e.is_bad_input() {
            SwarmError::BadInput(e.to_string())
        } else {
            SwarmError::Failed(anyhow::anyhow!(e.to_string()))
        }
    }
}

impl From<swarm_world::RecordError> for SwarmError {
    fn from(e: swarm_world::RecordError) -> Self {
        SwarmError::Failed(anyhow::anyhow!(e.to_string()))
    }
}

impl From<swarm_world::driver::LoopError> for SwarmError {
    fn from(e: swarm_world::driver::LoopError) -> Self {
        SwarmError::Failed(anyhow::anyhow!(e.to_string()))
    }
}

impl From<swarm_rundir::RunDirError> for SwarmError {
    fn from(e: swarm_rundir::RunDirError) -> Self {
        SwarmError::Failed(anyhow::anyhow!(e.to_string()))
    }
}

pub type Result<T> = std::result::Result<T, SwarmError>;
