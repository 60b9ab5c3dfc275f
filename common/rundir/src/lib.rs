//! `swarm-rundir`: the files a run leaves, each with one owner that writes **and** reads
//! it, so that a header, a column or a file name exists once.
//!
//! | file | owner |
//! | --- | --- |
//! | every file name of a run, sweep and soak directory | [`files`] |
//! | `trajectory.csv` (`t,agent,x,y,z,vx,vy,vz`) | [`trajectory`] |
//! | `metrics.csv` (`t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions`) | [`metrics`] |
//! | `aoi.csv` (`age_s,count`) | [`aoi`] |
//! | `summary.json` and the list of summary metrics a sweep tabulates | [`summary`] |
//! | the `provenance` of `summary.json` and `sweep.toml` | [`provenance`] |
//! | the `remote` object of `summary.json` (runs with agents on other machines) | [`remote`] |
//! | `sweep.csv`, `sweep-summary.csv` | [`sweep`] |
//! | the Parquet files of `swarm export`: a run's `trajectory.parquet` and `metrics.parquet`, a sweep's `runs.parquet` and `metrics.parquet` | [`columnar`] |
//!
//! Numbers are written in Rust's shortest round-trip form and times to the precision of
//! `clock.dt` ([`TimeFormat`]), so equal runs give byte-identical files and reading a
//! file back gives the very numbers that were written.
//!
//! Not for: deciding what to record or when (the world's recorder does), computing the
//! order parameters (see `swarm_model::order`).

pub mod aoi;
pub mod columnar;
mod error;
pub mod files;
pub mod metrics;
pub mod provenance;
pub mod remote;
mod rows;
pub mod summary;
pub mod sweep;
mod time;
pub mod trajectory;

pub use error::RunDirError;
pub use metrics::MetricsRow;
pub use provenance::Provenance;
pub use summary::{
    ConfinedMeans, FreeTiming, Latency, Messages, Metric, MoreMeans, OrderMeans, Pacing,
    RecordStats, Summary, METRICS,
};
pub use time::TimeFormat;
pub use trajectory::TrajectoryRow;
