//! How plotting a directory fails: bad input (the directory, or a file in it, is not
//! what a figure is drawn from) or a figure that could not be drawn or written.
//! Not for: the errors of the run directory's own readers (see `swarm_rundir`), which
//! are kept as the cause.

use std::path::PathBuf;

/// Why a directory could not be plotted.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The directory, or a file in it, is not what a figure is drawn from: the message
    /// says which and why.
    #[error("{0}")]
    BadInput(String),
    /// A file of the directory could not be read.
    #[error("{}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file of the directory does not hold what this version writes.
    #[error(transparent)]
    Data(#[from] swarm_rundir::RunDirError),
    /// The font compiled into the crate could not be registered with plotters.
    #[error("the embedded font tools/plot/assets/DejaVuSans.ttf could not be loaded")]
    Font,
    /// A figure could not be drawn into, or written to, this file.
    #[error("{}", path.display())]
    Draw {
        path: PathBuf,
        #[source]
        source: DrawError,
    },
}

impl PlotError {
    /// Whether the user's directory is at fault (the `swarm` command exits with 2), not
    /// the drawing.
    pub fn is_bad_input(&self) -> bool {
        match self {
            PlotError::BadInput(_) | PlotError::Read { .. } | PlotError::Data(_) => true,
            PlotError::Font | PlotError::Draw { .. } => false,
        }
    }
}

/// A plotters backend's error, as its text: the backends' error types differ (the
/// bitmap's, the SVG's), and plotters does not bound them `'static`, so they cannot be
/// kept as a boxed cause.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(pub(crate) String);

pub type Result<T> = std::result::Result<T, PlotError>;
