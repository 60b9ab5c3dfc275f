//! `metrics.parquet` of a sweep directory: every run's metrics rows, each led by the
//! run's id, varied keys and seed, written run by run.
//! Not for: a run's own `metrics.parquet` (see `run_metrics`).

use super::engine::{Cell, Kind, TableWriter, Values};
use super::run_metrics::{metrics_specs, metrics_values};
use super::sweep_runs::{seed_i64, sweep_key_specs, SweepRun};
use crate::error::RunDirError;
use crate::metrics::MetricsRow;
use std::path::Path;

/// Writes a sweep's `metrics.parquet`: every run's metrics rows, each led by the run's
/// id, varied keys and seed ([`sweep_key_specs`]).
pub struct SweepMetricsWriter {
    keys: Vec<(String, Kind)>,
    w: TableWriter,
}

impl SweepMetricsWriter {
    pub fn create(
        path: &Path,
        keys: &[(String, Kind)],
        metadata: &[(String, String)],
    ) -> Result<SweepMetricsWriter, RunDirError> {
        let mut specs = sweep_key_specs(keys);
        specs.extend(metrics_specs());
        Ok(SweepMetricsWriter {
            keys: keys.to_vec(),
            w: TableWriter::create(path, specs, metadata)?,
        })
    }

    /// Appends the metrics rows of one run.
    pub fn append(&mut self, run: &SweepRun, rows: &[MetricsRow]) -> Result<(), RunDirError> {
        let n = rows.len();
        let mut cols = vec![Values::repeat(&Cell::Str(run.id.clone()), n)];
        for (k, (name, kind)) in self.keys.iter().enumerate() {
            let cell = run
                .values
                .get(k)
                .filter(|c| c.kind() == *kind)
                .ok_or_else(|| {
                    RunDirError::columnar(
                        &self.w.path,
                        format!("run {}: no {kind:?} value of {name}", run.id),
                    )
                })?;
            cols.push(Values::repeat(cell, n));
        }
        cols.push(Values::I64(vec![seed_i64(run.seed); n]));
        cols.extend(metrics_values(rows));
        self.w.append(&cols)
    }

    /// Finishes the file; returns the rows written.
    pub fn finish(self) -> Result<u64, RunDirError> {
        self.w.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columnar::engine::read_table;
    use crate::columnar::run_metrics::metrics_rows;
    use crate::columnar::sweep_runs::tests::{example_runs, sweep_keys};
    use crate::columnar::sweep_runs::RUN_ID;
    use crate::columnar::test_data::metrics_example;

    #[test]
    fn sweep_metrics_rows_carry_their_runs_keys() {
        let dir = tempfile::tempdir().unwrap();
        let (keys, runs, rows) = (sweep_keys(), example_runs(), metrics_example());
        let mp = dir.path().join("sweep-metrics.parquet");
        let mut w = SweepMetricsWriter::create(&mp, &keys, &[]).unwrap();
        w.append(&runs[0], &rows).unwrap();
        w.append(&runs[1], &rows[1..]).unwrap();
        assert_eq!(w.finish().unwrap(), 3);
        let t = read_table(&mp).unwrap();
        assert_eq!(
            t.column(RUN_ID),
            Some(&Values::Str(vec![
                "a/seed=1".into(),
                "a/seed=1".into(),
                "b/seed=2".into()
            ]))
        );
        assert_eq!(
            t.column("flocking.friction"),
            Some(&Values::F64(vec![20.0, 20.0, 0.5]))
        );
        let back = metrics_rows(&mp, &t).unwrap();
        assert_eq!(back, [rows.clone(), rows[1..].to_vec()].concat());
        // A run whose key has another type is refused.
        let mut w = SweepMetricsWriter::create(&mp, &keys, &[]).unwrap();
        let mut wrong = runs[0].clone();
        wrong.values[1] = Cell::F64(10.0);
        let e = w.append(&wrong, &rows).unwrap_err().to_string();
        assert!(e.contains("agents"), "{e}");
    }
}
