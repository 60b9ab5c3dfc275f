//! `metrics.csv`: `t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions`, the order
//! parameters of the flock at every recorded instant (ψ_scal Eq. 11, ψ_vel Eq. 12, from
//! true velocities; distances empty with fewer than two agents; collisions so far).
//! Not for: computing them (the world's recorder does, with `swarm_model::order`).

use crate::error::RunDirError;
use crate::rows::{count, data_lines, number, optional, read_text};
use crate::time::TimeFormat;
use std::io::Write;
use std::path::Path;

/// The header line.
pub const HEADER: &str = "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions";

/// One row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsRow {
    pub t: f64,
    pub psi_scal: f64,
    pub psi_vel: f64,
    /// `None` with fewer than two agents (written as an empty field).
    pub min_dist: Option<f64>,
    pub mean_nn_dist: Option<f64>,
    pub collisions: u64,
}

/// Writes the header line.
pub fn write_header(w: &mut impl Write) -> std::io::Result<()> {
    writeln!(w, "{HEADER}")
}

/// Writes one row.
pub fn write_row(w: &mut impl Write, time: TimeFormat, m: &MetricsRow) -> std::io::Result<()> {
    let opt = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
    let d = time.decimals();
    writeln!(
        w,
        "{:.d$},{},{},{},{},{}",
        m.t,
        m.psi_scal,
        m.psi_vel,
        opt(m.min_dist),
        opt(m.mean_nn_dist),
        m.collisions
    )
}

/// Every row of `text` (the contents of `path`, named in errors).
pub fn parse(path: &Path, text: &str) -> Result<Vec<MetricsRow>, RunDirError> {
    data_lines(path, text, HEADER)?
        .into_iter()
        .map(|(n, f)| {
            Ok(MetricsRow {
                t: number(path, n, "t", f[0])?,
                psi_scal: number(path, n, "psi_scal", f[1])?,
                psi_vel: number(path, n, "psi_vel", f[2])?,
                min_dist: optional(path, n, "min_dist", f[3])?,
                mean_nn_dist: optional(path, n, "mean_nn_dist", f[4])?,
                collisions: count(path, n, "collisions", f[5])?,
            })
        })
        .collect()
}

/// Reads `path`.
pub fn read(path: &Path) -> Result<Vec<MetricsRow>, RunDirError> {
    parse(path, &read_text(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_rows_read_back_exactly_with_empty_distances() {
        let rows = [
            MetricsRow {
                t: 0.1,
                psi_scal: 0.123456789012345,
                psi_vel: 2.0 / 3.0,
                min_dist: Some(7.5),
                mean_nn_dist: Some(1e-300),
                collisions: 4,
            },
            MetricsRow {
                t: 0.2,
                psi_scal: 1.0,
                psi_vel: 0.0,
                min_dist: None,
                mean_nn_dist: None,
                collisions: 0,
            },
        ];
        let mut buf = Vec::new();
        write_header(&mut buf).unwrap();
        for r in &rows {
            write_row(&mut buf, TimeFormat::for_step(0.01), r).unwrap();
        }
        let text = String::from_utf8(buf).unwrap();
        assert!(text.ends_with("\n0.20,1,0,,,0\n"), "{text}");
        assert_eq!(parse(Path::new("metrics.csv"), &text).unwrap(), rows);
    }

    #[test]
    fn bad_numbers_name_their_column_and_line() {
        let p = Path::new("metrics.csv");
        let e = parse(p, &format!("{HEADER}\n0.1,1,x,,,0\n0.2,1,1,,,0\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("psi_vel \"x\""), "{e}");
        let e = parse(p, &format!("{HEADER}\n0.1,1,1,,,-3\n0.2,1,1,,,0\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("collisions \"-3\""), "{e}");
    }
}
