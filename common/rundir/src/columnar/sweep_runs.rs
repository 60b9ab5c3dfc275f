//! `runs.parquet` of a sweep directory: one row per run, its id, the varied keys as
//! typed columns, seed, status, error, agents and every summary metric of
//! [`METRICS`]; and the columns that lead every row of a sweep's tables
//! ([`sweep_key_specs`]).
//! Not for: finding the runs of a sweep (the `swarm export` command does).

use super::engine::{write_table, Cell, Kind, Spec, Values};
use crate::error::RunDirError;
use crate::summary::METRICS;
use std::path::Path;

/// Column of the sweep tables: the run's directory relative to the sweep directory
/// (`<point>/seed=<seed>`).
pub const RUN_ID: &str = "run";

/// The columns that lead every row of a sweep's tables: the run id, each varied key with
/// its type, and the seed.
pub fn sweep_key_specs(keys: &[(String, Kind)]) -> Vec<Spec> {
    let mut s = vec![Spec::new(RUN_ID, Kind::Str)];
    s.extend(keys.iter().map(|(k, kind)| Spec::new(k, *kind)));
    s.push(Spec::new("seed", Kind::I64));
    s
}

/// One run of a sweep as `runs.parquet` holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// Its directory relative to the sweep directory.
    pub id: String,
    /// The value of each varied key, in the order of the keys.
    pub values: Vec<Cell>,
    pub seed: u64,
    /// `completed`, `failed` (or `interrupted`), as `sweep.csv` says.
    pub status: String,
    /// Why it failed (empty otherwise).
    pub error: String,
    pub agents: u32,
    /// Each of [`METRICS`], in order (`None` where the run has none).
    pub metrics: Vec<Option<f64>>,
}

/// The columns of `runs.parquet` for these varied keys: [`sweep_key_specs`], `status`,
/// `error`, `agents` (unless `agents` is itself a varied key), then every metric of
/// [`METRICS`].
pub fn runs_specs(keys: &[(String, Kind)]) -> Vec<Spec> {
    let mut s = sweep_key_specs(keys);
    s.push(Spec::new("status", Kind::Str));
    s.push(Spec::new("error", Kind::Str));
    if !keys.iter().any(|(k, _)| k == "agents") {
        s.push(Spec::new("agents", Kind::I64));
    }
    s.extend(METRICS.iter().map(|m| Spec::new(m.key, Kind::OptF64)));
    s
}

pub(super) fn seed_i64(seed: u64) -> i64 {
    // Seeds are at most 2^63 - 1 (the configuration's range).
    i64::try_from(seed).unwrap_or(i64::MAX)
}

/// Writes `runs.parquet`: one row per run, in the order given. Returns the rows written.
pub fn write_runs(
    path: &Path,
    keys: &[(String, Kind)],
    runs: &[SweepRun],
    metadata: &[(String, String)],
) -> Result<u64, RunDirError> {
    let specs = runs_specs(keys);
    let mut cols = vec![Values::Str(runs.iter().map(|r| r.id.clone()).collect())];
    for (k, (name, kind)) in keys.iter().enumerate() {
        let mut v = Values::empty(*kind);
        for r in runs {
            let cell = r
                .values
                .get(k)
                .filter(|c| c.kind() == *kind)
                .ok_or_else(|| {
                    RunDirError::columnar(
                        path,
                        format!("run {}: no {kind:?} value of {name}", r.id),
                    )
                })?;
            v.extend(&Values::repeat(cell, 1));
        }
        cols.push(v);
    }
    cols.push(Values::I64(runs.iter().map(|r| seed_i64(r.seed)).collect()));
    cols.push(Values::Str(runs.iter().map(|r| r.status.clone()).collect()));
    cols.push(Values::Str(runs.iter().map(|r| r.error.clone()).collect()));
    if !keys.iter().any(|(k, _)| k == "agents") {
        cols.push(Values::I64(
            runs.iter().map(|r| i64::from(r.agents)).collect(),
        ));
    }
    for i in 0..METRICS.len() {
        cols.push(Values::OptF64(
            runs.iter()
                .map(|r| r.metrics.get(i).copied().flatten())
                .collect(),
        ));
    }
    write_table(path, specs, &cols, metadata)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::columnar::engine::read_table;

    /// The varied keys of a small sweep: a float, `agents` itself, a string.
    pub(crate) fn sweep_keys() -> Vec<(String, Kind)> {
        vec![
            ("flocking.friction".to_string(), Kind::F64),
            ("agents".to_string(), Kind::I64),
            ("clock.phase".to_string(), Kind::Str),
        ]
    }

    /// Two runs of it, every metric but `mean_nn_dist_mean` set to its index.
    pub(crate) fn example_runs() -> Vec<SweepRun> {
        let run = |id: &str, friction: f64, seed: u64| SweepRun {
            id: id.into(),
            values: vec![Cell::F64(friction), Cell::I64(10), Cell::Str("sync".into())],
            seed,
            status: "completed".into(),
            error: String::new(),
            agents: 10,
            metrics: (0..METRICS.len())
                .map(|i| (i != 2).then_some(i as f64))
                .collect(),
        };
        vec![run("a/seed=1", 20.0, 1), run("b/seed=2", 0.5, 2)]
    }

    #[test]
    fn runs_carry_their_typed_keys_and_every_metric() {
        let dir = tempfile::tempdir().unwrap();
        let rp = dir.path().join("runs.parquet");
        write_runs(&rp, &sweep_keys(), &example_runs(), &[]).unwrap();
        let t = read_table(&rp).unwrap();
        assert_eq!(
            t.column("flocking.friction"),
            Some(&Values::F64(vec![20.0, 0.5]))
        );
        assert_eq!(t.column("agents"), Some(&Values::I64(vec![10, 10])));
        assert_eq!(
            t.column("clock.phase"),
            Some(&Values::Str(vec!["sync".into(), "sync".into()]))
        );
        assert_eq!(t.column("seed"), Some(&Values::I64(vec![1, 2])));
        // `agents` is a varied key here, so it is not repeated.
        assert_eq!(t.columns.iter().filter(|c| c.name == "agents").count(), 1);
        assert_eq!(
            t.column("mean_nn_dist_mean"),
            Some(&Values::OptF64(vec![None, None]))
        );
        assert_eq!(
            t.column("collisions"),
            Some(&Values::OptF64(vec![Some(4.0); 2]))
        );
    }
}
