//! The Parquet files of `swarm export`, written **and** read here: `trajectory.parquet`
//! and `metrics.parquet` of a run directory (the columns of `trajectory.csv` and
//! `metrics.csv`, values bit for bit; a 2D run without `z` and `vz`), and of a sweep
//! directory `runs.parquet` (one row per run: its id, the varied keys as typed columns,
//! seed, status, error, agents and every summary metric of [`METRICS`](crate::METRICS))
//! and `metrics.parquet` (every run's metrics rows, led by its id, varied keys and seed).
//! The run's `config.toml`, its `summary.json` (and the provenance in it) or the sweep's
//! `sweep.toml` ride along as key–value metadata of the file ([`CONFIG_KEY`],
//! [`SUMMARY_KEY`], [`PROVENANCE_KEY`], [`SWEEP_KEY`]).
//!
//! | what | module |
//! | --- | --- |
//! | the table engine: typed columns, the writer, the reader ([`TableWriter`], [`read_table`]) | `engine` |
//! | the metadata keys | `keys` |
//! | a run's `trajectory.parquet` | `run_trajectory` |
//! | a run's `metrics.parquet` | `run_metrics` |
//! | a sweep's `runs.parquet`, and the key columns that lead a sweep's rows | `sweep_runs` |
//! | a sweep's `metrics.parquet` | `sweep_metrics` |
//!
//! Not for: the CSV files (see [`trajectory`](crate::trajectory),
//! [`metrics`](crate::metrics)), finding the runs of a sweep or what goes in the rows
//! (the `swarm export` command decides).

mod engine;
mod keys;
mod run_metrics;
mod run_trajectory;
mod sweep_metrics;
mod sweep_runs;
#[cfg(test)]
mod test_data;

pub use engine::{
    read_table, write_table, Cell, Column, Kind, Metadata, Spec, Table, TableWriter, Values,
    ROW_GROUP_ROWS,
};
pub use keys::{CONFIG_KEY, PROVENANCE_KEY, SUMMARY_KEY, SWEEP_KEY};
pub use run_metrics::{metrics_rows, metrics_specs, metrics_values, read_metrics, write_metrics};
pub use run_trajectory::{read_trajectory, trajectory_specs, write_trajectory};
pub use sweep_metrics::SweepMetricsWriter;
pub use sweep_runs::{runs_specs, sweep_key_specs, write_runs, SweepRun, RUN_ID};
