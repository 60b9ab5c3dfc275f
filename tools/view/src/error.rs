//! How a view fails.
//! Not for: how the view ends normally (see `command`).

/// Why a view could not start or went wrong.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// What to watch was given wrong, or is not there.
    #[error("{0}")]
    BadInput(String),
    /// Attaching to the run or drawing on the terminal failed.
    #[error("{0}")]
    Failed(String),
}

impl From<swarm_ipc::IpcError> for ViewError {
    fn from(e: swarm_ipc::IpcError) -> Self {
        if e.is_bad_input() {
            ViewError::BadInput(e.to_string())
        } else {
            ViewError::Failed(e.to_string())
        }
    }
}

pub type Result<T> = std::result::Result<T, ViewError>;
