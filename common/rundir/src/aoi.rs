//! `aoi.csv`: `age_s,count`, the age-of-information histogram of a run, one row per age
//! (in world steps, printed in seconds) that occurred, then `overflow,<count>` if any age
//! was beyond the dense bins.
//! Not for: measuring the ages (the world does) or their statistics
//! (`swarm_model::aoi::AgeHistogram::stats`).

use crate::error::RunDirError;
use crate::rows::{count, data_lines, number, read_text};
use std::io::Write;
use std::path::Path;
use swarm_model::aoi::AgeHistogram;

/// The header line.
pub const HEADER: &str = "age_s,count";

/// Writes the whole file; `secs` turns steps into seconds (`Config::time_of`).
pub fn write(
    w: &mut impl Write,
    h: &AgeHistogram,
    secs: impl Fn(u64) -> f64,
) -> std::io::Result<()> {
    writeln!(w, "{HEADER}")?;
    for (k, &c) in h.counts.iter().enumerate() {
        if c > 0 {
            writeln!(w, "{},{c}", secs(k as u64))?;
        }
    }
    if h.overflow > 0 {
        writeln!(w, "overflow,{}", h.overflow)?;
    }
    Ok(())
}

/// The file read back: `(age_s, count)` per row, and the overflow count.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AoiTable {
    pub rows: Vec<(f64, u64)>,
    pub overflow: u64,
}

/// Parses `text` (the contents of `path`, named in errors).
pub fn parse(path: &Path, text: &str) -> Result<AoiTable, RunDirError> {
    let mut t = AoiTable::default();
    for (n, f) in data_lines(path, text, HEADER)? {
        let c = count(path, n, "count", f[1])?;
        if f[0].trim() == "overflow" {
            t.overflow = c;
        } else {
            t.rows.push((number(path, n, "age_s", f[0])?, c));
        }
    }
    Ok(t)
}

/// Reads `path`.
pub fn read(path: &Path) -> Result<AoiTable, RunDirError> {
    parse(path, &read_text(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::aoi::AGE_BINS;

    #[test]
    fn a_histogram_written_reads_back_by_hand() {
        let mut h = AgeHistogram::default();
        for _ in 0..90 {
            h.add(100);
        }
        for _ in 0..9 {
            h.add(120);
        }
        h.add(150);
        h.add(AGE_BINS as u64 + 5);
        let mut csv = Vec::new();
        write(&mut csv, &h, |k| k as f64 / 100.0).unwrap();
        let text = String::from_utf8(csv).unwrap();
        assert_eq!(text, "age_s,count\n1,90\n1.2,9\n1.5,1\noverflow,1\n");
        let t = parse(Path::new("aoi.csv"), &text).unwrap();
        assert_eq!(t.rows, vec![(1.0, 90), (1.2, 9), (1.5, 1)]);
        assert_eq!(t.overflow, 1);
    }
}
