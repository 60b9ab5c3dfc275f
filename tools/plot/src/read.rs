//! Reading the files that the figures are drawn from: a file's text, the fields of a
//! CSV line (plain, or with RFC 4180 quoting), optional numbers and named columns.
//! Every error is bad input naming the file, with the reader's error as its cause.
//! Not for: what the files mean (see each figure's module, and `run_info`).

use crate::error::{PlotError, Result};
use std::fs;
use std::path::Path;

/// Bad input: the user's directory or files are wrong (exit 2).
pub(super) fn input<T>(msg: String) -> Result<T> {
    Err(PlotError::BadInput(msg))
}

pub(super) fn read_text(path: &Path) -> Result<String> {
    fs::read_to_string(path).map_err(|source| PlotError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// The fields of one CSV line (no field of our files holds a comma; quotes are dropped).
pub(super) fn fields(line: &str) -> Vec<&str> {
    line.trim_end_matches(['\r', '\n'])
        .split(',')
        .map(|f| f.trim().trim_matches('"'))
        .collect()
}

/// An optional number: an empty field is `None`, as is a non-finite one.
pub(super) fn opt_num(f: &str) -> std::result::Result<Option<f64>, ()> {
    if f.is_empty() {
        return Ok(None);
    }
    let v: f64 = f.parse().map_err(|_| ())?;
    Ok(v.is_finite().then_some(v))
}
