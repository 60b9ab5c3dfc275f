//! `metrics.parquet` of a run directory: the columns of `metrics.csv`, values bit for
//! bit (an empty distance is a null); a sweep's `metrics.parquet` leads the same columns
//! with its runs' keys (see `sweep_metrics`).
//! Not for: `metrics.csv` itself (see [`metrics`](crate::metrics)).

use super::engine::{
    f64_column, i64_column, opt_column, read_table, write_table, Kind, Metadata, Spec, Table,
    Values,
};
use crate::error::RunDirError;
use crate::metrics::MetricsRow;
use std::path::Path;

/// The columns of `metrics.csv` as Parquet columns.
pub fn metrics_specs() -> Vec<Spec> {
    vec![
        Spec::new("t", Kind::F64),
        Spec::split("psi_scal", Kind::F64),
        Spec::split("psi_vel", Kind::F64),
        Spec::split("min_dist", Kind::OptF64),
        Spec::split("mean_nn_dist", Kind::OptF64),
        Spec::new("collisions", Kind::I64),
    ]
}

/// The columns of [`metrics_specs`] holding `rows`.
pub fn metrics_values(rows: &[MetricsRow]) -> Vec<Values> {
    vec![
        Values::F64(rows.iter().map(|r| r.t).collect()),
        Values::F64(rows.iter().map(|r| r.psi_scal).collect()),
        Values::F64(rows.iter().map(|r| r.psi_vel).collect()),
        Values::OptF64(rows.iter().map(|r| r.min_dist).collect()),
        Values::OptF64(rows.iter().map(|r| r.mean_nn_dist).collect()),
        Values::I64(
            rows.iter()
                .map(|r| i64::try_from(r.collisions).unwrap_or(i64::MAX))
                .collect(),
        ),
    ]
}

/// Writes a run's `metrics.parquet`. Returns the rows written.
pub fn write_metrics(
    path: &Path,
    rows: &[MetricsRow],
    metadata: &[(String, String)],
) -> Result<u64, RunDirError> {
    write_table(path, metrics_specs(), &metrics_values(rows), metadata)
}

/// The metrics rows of a table that holds the columns of [`metrics_specs`] (a run's
/// `metrics.parquet`, or a sweep's, whose other columns are ignored).
pub fn metrics_rows(path: &Path, t: &Table) -> Result<Vec<MetricsRow>, RunDirError> {
    let ts = f64_column(path, t, "t")?;
    let scal = f64_column(path, t, "psi_scal")?;
    let vel = f64_column(path, t, "psi_vel")?;
    let min = opt_column(path, t, "min_dist")?;
    let nn = opt_column(path, t, "mean_nn_dist")?;
    let coll = i64_column(path, t, "collisions")?;
    (0..ts.len())
        .map(|i| {
            Ok(MetricsRow {
                t: ts[i],
                psi_scal: scal[i],
                psi_vel: vel[i],
                min_dist: min[i],
                mean_nn_dist: nn[i],
                collisions: u64::try_from(coll[i]).map_err(|_| {
                    RunDirError::columnar(path, format!("row {i}: collisions {} < 0", coll[i]))
                })?,
            })
        })
        .collect()
}

/// Reads a run's `metrics.parquet` back into the rows of `metrics.csv`, with the file's
/// metadata.
pub fn read_metrics(path: &Path) -> Result<(Vec<MetricsRow>, Metadata), RunDirError> {
    let t = read_table(path)?;
    Ok((metrics_rows(path, &t)?, t.metadata))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columnar::test_data::{meta, metrics_example};

    #[test]
    fn metrics_with_empty_distances_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let rows = metrics_example();
        let p = dir.path().join("metrics.parquet");
        write_metrics(&p, &rows, &meta()).unwrap();
        assert_eq!(read_metrics(&p).unwrap(), (rows.clone(), meta()));
    }
}
