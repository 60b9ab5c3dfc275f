//! The two tables of a sweep directory: `sweep.csv`, one row per finished run (the
//! varied keys, then [`RUN_COLUMNS`], then the metrics added after them), and `sweep-summary.csv`, one row per grid point
//! (the varied keys, `runs`, `failed`, then `<metric>_mean` and `<metric>_std` for each
//! of [`METRICS`](crate::METRICS)). Both are written through a temporary file renamed
//! over the old one, so that a reader never sees half of a table.
//! Not for: what goes in the rows (the sweep command computes them).

use crate::error::RunDirError;
use crate::summary::{METRICS, METRICS_IN_RUN_COLUMNS};
use std::collections::BTreeMap;
use std::path::Path;

/// The first columns of `sweep.csv` after the varied keys; the [`METRICS`] from
/// `METRICS_IN_RUN_COLUMNS` on follow them, in their order ([`later_metrics`]).
pub const RUN_COLUMNS: [&str; 15] = [
    "seed",
    "status",
    "error",
    "psi_scal_mean",
    "psi_vel_mean",
    "mean_nn_dist_mean",
    "min_dist_min",
    "collisions",
    "target_reached_s",
    "sim_s",
    "wall_s",
    "psi_scal_flocking_mean",
    "psi_vel_flocking_mean",
    "aoi_mean_s",
    "aoi_p99_s",
];

/// The indices into [`METRICS`] of the metrics `sweep.csv` has after [`RUN_COLUMNS`].
pub fn later_metrics() -> std::ops::Range<usize> {
    METRICS_IN_RUN_COLUMNS..METRICS.len()
}

/// The header of `sweep.csv` for these varied keys.
pub fn runs_header(keys: &[String]) -> Vec<String> {
    let mut h: Vec<String> = keys.to_vec();
    h.extend(RUN_COLUMNS.map(String::from));
    h.extend(later_metrics().map(|i| METRICS[i].key.to_string()));
    h
}

/// The header of `sweep-summary.csv` for these varied keys.
pub fn summary_header(keys: &[String]) -> Vec<String> {
    let mut h: Vec<String> = keys.to_vec();
    h.push("runs".into());
    h.push("failed".into());
    for m in METRICS.map(|m| m.key) {
        h.push(format!("{m}_mean"));
        h.push(format!("{m}_std"));
    }
    h
}

/// Writes a table (either of the two) through `<path>.tmp`, renamed over `path`.
pub fn write_table(
    path: &Path,
    header: &[String],
    rows: &[Vec<String>],
) -> Result<(), RunDirError> {
    let tmp = path.with_extension("csv.tmp");
    let fail = |e: csv::Error| RunDirError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    };
    let mut w = csv::Writer::from_path(&tmp).map_err(fail)?;
    w.write_record(header).map_err(fail)?;
    for r in rows {
        w.write_record(r).map_err(fail)?;
    }
    w.flush().map_err(RunDirError::io(path))?;
    drop(w);
    std::fs::rename(&tmp, path).map_err(RunDirError::io(path))
}

/// `sweep-summary.csv` read back: the varied keys, and per grid point their values and
/// every other column as a number (`None` where empty).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSummary {
    pub keys: Vec<String>,
    pub rows: Vec<SweepSummaryRow>,
}

/// One grid point of `sweep-summary.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSummaryRow {
    /// The values of the varied keys, as written.
    pub values: Vec<String>,
    /// `runs`, `failed` and the metric columns by name (`None` where empty or not finite).
    pub nums: BTreeMap<String, Option<f64>>,
}

impl SweepSummary {
    /// Reads `path`. The varied keys are the columns before `runs`.
    pub fn read(path: &Path) -> Result<SweepSummary, RunDirError> {
        let bad = |line: usize, what: String| RunDirError::Row {
            path: path.to_path_buf(),
            line,
            what,
        };
        let mut r = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(|e| bad(1, e.to_string()))?;
        let header: Vec<String> = r
            .headers()
            .map_err(|e| bad(1, e.to_string()))?
            .iter()
            .map(String::from)
            .collect();
        let runs = header
            .iter()
            .position(|h| h == "runs")
            .ok_or_else(|| RunDirError::Header {
                path: path.to_path_buf(),
                found: header.join(","),
                expected: "the varied keys, then runs,failed,<metric>_mean,<metric>_std,...",
            })?;
        let mut rows = Vec::new();
        for (k, rec) in r.records().enumerate() {
            let line = k + 2;
            let rec = rec.map_err(|e| bad(line, e.to_string()))?;
            let mut nums = BTreeMap::new();
            for (name, v) in header.iter().zip(rec.iter()).skip(runs) {
                let x = if v.is_empty() {
                    None
                } else {
                    let x = v
                        .parse::<f64>()
                        .map_err(|_| bad(line, format!("`{name}` = `{v}` is not a number")))?;
                    x.is_finite().then_some(x)
                };
                nums.insert(name.clone(), x);
            }
            rows.push(SweepSummaryRow {
                values: rec.iter().take(runs).map(String::from).collect(),
                nums,
            });
        }
        Ok(SweepSummary {
            keys: header[..runs].to_vec(),
            rows,
        })
    }
}

/// `sweep.csv` read back, as far as a reader needs it to find each run: the varied keys
/// (the columns before `seed`), and per row their values as written, the seed, the status
/// and the error (the metric columns are the runs' own `summary.json` figures).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRuns {
    pub keys: Vec<String>,
    pub rows: Vec<SweepRunRow>,
}

/// One run of `sweep.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRunRow {
    /// Its line in the file (the header is line 1).
    pub line: usize,
    /// The values of the varied keys, as written.
    pub values: Vec<String>,
    pub seed: u64,
    pub status: String,
    pub error: String,
}

impl SweepRuns {
    /// Reads `path`: a header of the varied keys then [`RUN_COLUMNS`] and the later
    /// metrics (or, as sweeps wrote before those existed, [`RUN_COLUMNS`] alone), one row
    /// per run.
    pub fn read(path: &Path) -> Result<SweepRuns, RunDirError> {
        let bad = |line: usize, what: String| row_error(path, line, what);
        let (mut r, header) = open_table(path)?;
        let seed = header.iter().position(|h| h == "seed");
        let now = runs_header(&[]);
        let Some(seed) = seed.filter(|&i| {
            header[i..].iter().eq(now.iter()) || header[i..].iter().eq(RUN_COLUMNS.iter())
        }) else {
            return Err(RunDirError::Header {
                path: path.to_path_buf(),
                found: header.join(","),
                expected: "the varied keys, then seed,status,error,psi_scal_mean,...",
            });
        };
        let mut rows = Vec::new();
        for (k, rec) in r.records().enumerate() {
            let line = k + 2;
            let rec = rec.map_err(|e| bad(line, e.to_string()))?;
            let field = |i: usize| rec.get(i).unwrap_or("").to_string();
            let s = field(seed);
            rows.push(SweepRunRow {
                line,
                values: (0..seed).map(field).collect(),
                seed: s
                    .parse()
                    .map_err(|_| bad(line, format!("seed {s:?} is not a seed")))?,
                status: field(seed + 1),
                error: field(seed + 2),
            });
        }
        Ok(SweepRuns {
            keys: header[..seed].to_vec(),
            rows,
        })
    }
}

/// A sweep table's CSV reader, past its header, and the header; an error is line 1's.
fn open_table(path: &Path) -> Result<(csv::Reader<std::fs::File>, Vec<String>), RunDirError> {
    let mut r = csv::ReaderBuilder::new()
        .from_path(path)
        .map_err(|e| row_error(path, 1, e.to_string()))?;
    let header = r
        .headers()
        .map_err(|e| row_error(path, 1, e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    Ok((r, header))
}

/// What is wrong with line `line` of the table `path`.
fn row_error(path: &Path, line: usize, what: String) -> RunDirError {
    RunDirError::Row {
        path: path.to_path_buf(),
        line,
        what,
    }
}

/// Either table of a sweep directory (`sweep.csv` or `sweep-summary.csv`) read whole,
/// every field as written, for a reader that wants every column (the Python package's
/// sweep table): the header, and the rows, each as long as the header.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl SweepTable {
    /// Reads `path`, a table [`write_table`] wrote.
    pub fn read(path: &Path) -> Result<SweepTable, RunDirError> {
        let (mut r, header) = open_table(path)?;
        let mut rows = Vec::new();
        for (k, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| row_error(path, k + 2, e.to_string()))?;
            rows.push(rec.iter().map(String::from).collect());
        }
        Ok(SweepTable { header, rows })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_reads_back_whole_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.csv");
        let header = runs_header(&["target.position".to_string()]);
        let mut row = vec![
            "[1,2,3]".to_string(),
            "1".into(),
            "failed".into(),
            "a, \"b\"".into(),
        ];
        row.resize(header.len(), String::new());
        write_table(&path, &header, std::slice::from_ref(&row)).unwrap();
        let t = SweepTable::read(&path).unwrap();
        assert_eq!(t.header, header);
        assert_eq!(t.rows, [row]);
        std::fs::write(&path, "a,b\n1\n").unwrap();
        let e = SweepTable::read(&path).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
    }

    #[test]
    fn a_summary_table_written_reads_back_with_its_keys_and_empty_fields() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep-summary.csv");
        let keys = vec!["flocking.friction".to_string(), "clock.phase".to_string()];
        let header = summary_header(&keys);
        assert_eq!(header.len(), 2 + 2 + 2 * METRICS.len());
        assert_eq!(&header[2..5], ["runs", "failed", "psi_scal_mean_mean"]);
        let mut row = vec!["20".to_string(), "a,b".to_string(), "3".into(), "1".into()];
        row.extend((0..2 * METRICS.len()).map(|i| {
            if i == 1 {
                String::new()
            } else {
                format!("{}", i as f64 / 3.0)
            }
        }));
        write_table(&path, &header, std::slice::from_ref(&row)).unwrap();
        assert!(!dir.path().join("sweep-summary.csv.tmp").exists());
        let s = SweepSummary::read(&path).unwrap();
        assert_eq!(s.keys, keys);
        assert_eq!(s.rows[0].values, ["20", "a,b"]);
        assert_eq!(s.rows[0].nums["runs"], Some(3.0));
        assert_eq!(s.rows[0].nums["psi_scal_mean_std"], None);
        assert_eq!(s.rows[0].nums["psi_vel_mean_mean"], Some(2.0 / 3.0));
        std::fs::write(&path, "a,b\n1,2\n").unwrap();
        assert!(matches!(
            SweepSummary::read(&path),
            Err(RunDirError::Header { .. })
        ));
        std::fs::write(&path, "k,runs\n1,x\n").unwrap();
        let e = SweepSummary::read(&path).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("`runs` = `x`"), "{e}");
    }

    #[test]
    fn the_runs_table_reads_back_its_keys_seeds_and_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.csv");
        let keys = vec!["target.position".to_string(), "agents".to_string()];
        let row = |v: &str, seed: &str, status: &str, error: &str| {
            let mut r = vec![v.to_string(), "10".into(), seed.into(), status.into()];
            r.push(error.into());
            let width = RUN_COLUMNS.len() + later_metrics().len();
            r.extend(std::iter::repeat_n(String::new(), width - 3));
            r
        };
        let rows = [
            row("[100,0,0]", "1", "completed", ""),
            row("[200,0,0]", "2", "failed", "boom, \"quoted\""),
        ];
        write_table(&path, &runs_header(&keys), &rows).unwrap();
        let r = SweepRuns::read(&path).unwrap();
        assert_eq!(r.keys, keys);
        assert_eq!(r.rows[1].values, ["[200,0,0]", "10"]);
        assert_eq!((r.rows[1].seed, r.rows[1].line), (2, 3));
        assert_eq!(r.rows[1].status, "failed");
        assert_eq!(r.rows[1].error, "boom, \"quoted\"");
        std::fs::write(&path, "agents,seed,status\n").unwrap();
        assert!(matches!(
            SweepRuns::read(&path),
            Err(RunDirError::Header { .. })
        ));
        // A sweep.csv of before the later metrics existed still reads.
        let mut old = keys.join(",");
        old.push(',');
        old.push_str(&RUN_COLUMNS.join(","));
        old.push_str("\n\"[1,0,0]\",3,4,completed,");
        old.push_str(&",".repeat(RUN_COLUMNS.len() - 3));
        std::fs::write(&path, old).unwrap();
        let r = SweepRuns::read(&path).unwrap();
        assert_eq!((r.keys.len(), r.rows[0].seed), (2, 4));
        let mut bad = runs_header(&keys).join(",");
        bad.push_str("\n1,2,x");
        bad.push_str(&",".repeat(RUN_COLUMNS.len() + later_metrics().len() - 1));
        std::fs::write(&path, bad).unwrap();
        let e = SweepRuns::read(&path).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("\"x\""), "{e}");
    }

    #[test]
    fn the_runs_table_has_the_varied_keys_then_its_columns() {
        let h = runs_header(&["agents".to_string()]);
        assert_eq!(h[0], "agents");
        assert_eq!(h[1..1 + RUN_COLUMNS.len()], RUN_COLUMNS.map(String::from));
        // Every metric is a column: the first ten among RUN_COLUMNS, the rest after.
        for m in METRICS {
            assert_eq!(h.iter().filter(|c| **c == m.key).count(), 1, "{}", m.key);
        }
        assert_eq!(h.len(), 1 + RUN_COLUMNS.len() + later_metrics().len());
        assert_eq!(h.last().unwrap(), METRICS[METRICS.len() - 1].key);
    }
}
