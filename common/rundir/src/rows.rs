//! Reading the rows of a CSV run file back: the header check, the numbers, and the one
//! tolerance every reader shares (the last line of a killed run's file may be cut short).
//! Not for: any one file's columns (see its module).

use crate::error::RunDirError;
use std::path::Path;

/// The data lines of `text` (1-based line numbers, blank lines skipped) after checking
/// its header, each split into fields. A last line with the wrong number of fields is
/// a write cut short by a kill and is dropped; anywhere else it is an error.
pub(crate) fn data_lines<'a>(
    path: &Path,
    text: &'a str,
    header: &'static str,
) -> Result<Vec<(usize, Vec<&'a str>)>, RunDirError> {
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    if first.trim() != header {
        return Err(RunDirError::Header {
            path: path.to_path_buf(),
            found: first.to_string(),
            expected: header,
        });
    }
    let width = header.split(',').count();
    let total = text.lines().count();
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let n = i + 2;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != width {
            if n == total {
                break;
            }
            return Err(row_error(
                path,
                n,
                format!("{} fields, expected {width}", f.len()),
            ));
        }
        out.push((n, f));
    }
    Ok(out)
}

pub(crate) fn row_error(path: &Path, line: usize, what: String) -> RunDirError {
    RunDirError::Row {
        path: path.to_path_buf(),
        line,
        what,
    }
}

/// A finite or non-finite number of column `name`.
pub(crate) fn number(path: &Path, line: usize, name: &str, s: &str) -> Result<f64, RunDirError> {
    s.trim()
        .parse()
        .map_err(|_| row_error(path, line, format!("{name} {s:?} is not a number")))
}

/// A number, or `None` for an empty field.
pub(crate) fn optional(
    path: &Path,
    line: usize,
    name: &str,
    s: &str,
) -> Result<Option<f64>, RunDirError> {
    if s.trim().is_empty() {
        Ok(None)
    } else {
        number(path, line, name, s).map(Some)
    }
}

/// A non-negative integer of column `name`.
pub(crate) fn count(path: &Path, line: usize, name: &str, s: &str) -> Result<u64, RunDirError> {
    s.trim()
        .parse()
        .map_err(|_| row_error(path, line, format!("{name} {s:?} is not a count")))
}

/// The whole of `path` as text.
pub(crate) fn read_text(path: &Path) -> Result<String, RunDirError> {
    std::fs::read_to_string(path).map_err(RunDirError::io(path))
}
