//! The one error type of reading and writing run files.
//! Not for: errors of the run itself (see the crates that run it).

use std::path::PathBuf;

/// Why a run file could not be written or read back.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The file does not start with the header this version writes.
    #[error("{}: the header is {found:?}, expected {expected:?}", path.display())]
    Header {
        path: PathBuf,
        found: String,
        expected: &'static str,
    },
    /// A JSON file does not hold what this version writes.
    #[error("{}: {detail}", path.display())]
    Json { path: PathBuf, detail: String },
    /// A Parquet file could not be written or read back, or a table does not hold what
    /// this version writes.
    #[error("{}: {detail}", path.display())]
    Columnar { path: PathBuf, detail: String },
    /// A row does not parse: its line number (1-based, the header is line 1) and why.
    #[error("{}: line {line}: {what}", path.display())]
    Row {
        path: PathBuf,
        line: usize,
        what: String,
    },
}

impl RunDirError {
    /// The file the error is about.
    pub fn path(&self) -> &std::path::Path {
        match self {
            RunDirError::Io { path, .. }
            | RunDirError::Header { path, .. }
            | RunDirError::Json { path, .. }
            | RunDirError::Columnar { path, .. }
            | RunDirError::Row { path, .. } => path,
        }
    }

    /// A Parquet file or table at `path` that does not hold what this version writes,
    /// and why.
    pub(crate) fn columnar(path: &std::path::Path, detail: String) -> RunDirError {
        RunDirError::Columnar {
            path: path.to_path_buf(),
            detail,
        }
    }

    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> RunDirError + '_ {
        move |source| RunDirError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
