//! The errors the `swarm` command ends with, and their exit codes (docs/DESIGN.md §6):
//! 2 bad input, 1 anything else, 130 interrupted. Not for: error text of the model
//! crates (they bring their own).

use std::process::ExitCode;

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

impl SwarmError {
    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(match self {
            SwarmError::BadInput(_) => 2,
            SwarmError::Failed(_) => 1,
            SwarmError::Interrupted => 130,
        })
    }
}

/// The two ways to make a bad-input error (exit 2) in the CLI.
impl SwarmError {
    /// Bad input said in the CLI's own words.
    pub fn bad(message: impl Into<String>) -> SwarmError {
        SwarmError::BadInput(message.into())
    }

    /// Bad input that a library found: its message with every cause, `what: why: ...`.
    pub fn bad_input(e: impl std::error::Error + Send + Sync + 'static) -> SwarmError {
        SwarmError::BadInput(format!("{:#}", anyhow::Error::new(e)))
    }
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

/// The launch layer's error keeps its kind (bad input 2, interrupted 130, else 1) and,
/// for a failure, itself as the cause. (`BadInput` holds the text, the whole chain.)
impl From<swarm_launch::LaunchError> for SwarmError {
    fn from(e: swarm_launch::LaunchError) -> Self {
        if e.is_interrupted() {
            SwarmError::Interrupted
        } else if e.is_bad_input() {
            SwarmError::BadInput(format!("{:#}", anyhow::Error::new(e)))
        } else {
            SwarmError::Failed(anyhow::Error::new(e))
        }
    }
}

impl From<swarm_launch::AgentCmdError> for SwarmError {
    fn from(e: swarm_launch::AgentCmdError) -> Self {
        swarm_launch::LaunchError::from(e).into()
    }
}

pub type Result<T> = std::result::Result<T, SwarmError>;

impl From<swarm_plot::PlotError> for SwarmError {
    fn from(e: swarm_plot::PlotError) -> Self {
        if e.is_bad_input() {
            SwarmError::bad_input(e)
        } else {
            SwarmError::Failed(anyhow::Error::new(e))
        }
    }
}

impl From<swarm_view::ViewError> for SwarmError {
    fn from(e: swarm_view::ViewError) -> Self {
        if e.is_bad_input() {
            SwarmError::bad_input(e)
        } else {
            SwarmError::Failed(anyhow::Error::new(e))
        }
    }
}
