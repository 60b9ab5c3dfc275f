//! The errors the `swarm` command ends with, and their exit codes (docs/DESIGN.md §6):
//! 2 bad input, 1 anything else, 130 interrupted. Every library error is kept as it is
//! (never turned into its text), so that the one line the user sees,
//! [`SwarmError::message`], names every cause down to iceoryx2's or the system's own
//! words. Not for: error text of the model crates (they bring their own).

use std::process::ExitCode;

#[derive(Debug, thiserror::Error)]
pub enum SwarmError {
    /// A configuration, argument or file the user gave is wrong (said in our words).
    #[error("{0}")]
    BadInput(String),
    /// A configuration, argument or file the user gave is wrong, as a library found it
    /// (the library's error, with its causes).
    #[error(transparent)]
    BadInputError(Box<dyn std::error::Error + Send + Sync>),
    /// Something failed while running.
    #[error("{0:#}")]
    Failed(#[from] anyhow::Error),
    /// Stopped by SIGINT/SIGTERM.
    #[error("interrupted")]
    Interrupted,
}

impl SwarmError {
    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(self.exit_code_u8())
    }

    /// The exit code as a number: 2 bad input, 1 failed, 130 interrupted.
    pub fn exit_code_u8(&self) -> u8 {
        match self {
            SwarmError::BadInput(_) | SwarmError::BadInputError(_) => 2,
            SwarmError::Failed(_) => 1,
            SwarmError::Interrupted => 130,
        }
    }

    /// Whether the user gave something invalid (exit 2), in the CLI's words or a library's.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, SwarmError::BadInput(_) | SwarmError::BadInputError(_))
    }

    /// Bad input said in the CLI's own words.
    pub fn bad(message: impl Into<String>) -> SwarmError {
        SwarmError::BadInput(message.into())
    }

    /// Bad input that a library found: its error itself, with every cause.
    pub fn bad_input(e: impl std::error::Error + Send + Sync + 'static) -> SwarmError {
        SwarmError::BadInputError(Box::new(e))
    }

    /// The one line the user sees after `swarm: `: what failed, each cause once, the root
    /// after `caused by` (`swarm_ipc::chain`).
    pub fn message(&self) -> String {
        match self {
            // `{:#}` of the display already names the causes: the chain walks them instead.
            SwarmError::Failed(e) => swarm_ipc::chain(e.as_ref()),
            other => swarm_ipc::chain(other),
        }
    }
}

impl From<swarm_model::config::ConfigError> for SwarmError {
    fn from(e: swarm_model::config::ConfigError) -> Self {
        SwarmError::bad_input(e)
    }
}

impl From<swarm_world::InitError> for SwarmError {
    fn from(e: swarm_world::InitError) -> Self {
        SwarmError::bad_input(e)
    }
}

impl From<swarm_ipc::IpcError> for SwarmError {
    fn from(e: swarm_ipc::IpcError) -> Self {
        if e.is_bad_input() {
            SwarmError::bad_input(e)
        } else {
            SwarmError::Failed(anyhow::Error::new(e))
        }
    }
}

impl From<swarm_ipc::RoleArgsError> for SwarmError {
    fn from(e: swarm_ipc::RoleArgsError) -> Self {
        SwarmError::bad_input(e)
    }
}

impl From<swarm_world::RecordError> for SwarmError {
    fn from(e: swarm_world::RecordError) -> Self {
        SwarmError::Failed(anyhow::Error::new(e))
    }
}

impl<E: std::error::Error + Send + Sync + 'static> From<swarm_world::driver::LoopError<E>>
    for SwarmError
{
    fn from(e: swarm_world::driver::LoopError<E>) -> Self {
        SwarmError::Failed(anyhow::Error::new(e))
    }
}

impl From<swarm_rundir::RunDirError> for SwarmError {
    fn from(e: swarm_rundir::RunDirError) -> Self {
        SwarmError::Failed(anyhow::Error::new(e))
    }
}

/// The launch layer's error keeps its kind (bad input 2, interrupted 130, else 1) and,
/// itself as the cause.
impl From<swarm_launch::LaunchError> for SwarmError {
    fn from(e: swarm_launch::LaunchError) -> Self {
        if e.is_interrupted() {
            SwarmError::Interrupted
        } else if e.is_bad_input() {
            SwarmError::bad_input(e)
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

pub type Result<T> = std::result::Result<T, SwarmError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_keeps_every_cause_and_the_kind_its_exit_code() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such thing");
        let e = SwarmError::Failed(anyhow::Error::new(io).context("cannot read x"));
        assert_eq!(e.message(), "cannot read x: caused by no such thing");
        assert_eq!(e.exit_code(), ExitCode::from(1));
        let e = SwarmError::from(swarm_ipc::IpcError::BadRunId("X".into()));
        assert_eq!(e.exit_code(), ExitCode::from(2));
        assert_eq!(
            e.message(),
            "run id \"X\" is not of the form <namespace><pid>x<hex>"
        );
        let e = SwarmError::from(swarm_ipc::IpcError::Port {
            what: "cannot notify".into(),
            source: Box::new(std::io::Error::other("the root")),
        });
        assert_eq!(e.message(), "cannot notify: caused by the root");
        assert_eq!(e.exit_code(), ExitCode::from(1));
    }
}
