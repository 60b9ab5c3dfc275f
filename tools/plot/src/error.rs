//! How plotting a directory fails.
//! Not for: reading the run directory's files (see `swarm_rundir`).

/// Why a directory could not be plotted.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The directory or one of its files is not what a figure is drawn from.
    #[error("{0}")]
    BadInput(String),
    /// A figure could not be drawn or written.
    #[error("{0}")]
    Failed(String),
}

pub type Result<T> = std::result::Result<T, PlotError>;
