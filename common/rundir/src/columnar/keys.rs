//! The key–value metadata keys under which a Parquet file of `swarm export` carries the
//! text files of its run or sweep.
//! Not for: the metadata's values (the `swarm export` command reads them from the run).

/// Metadata key: the run's `config.toml`, as text.
pub const CONFIG_KEY: &str = "swarm.config";
/// Metadata key: the `provenance` object of the run's `summary.json`, as JSON text
/// (present only when the summary has one).
pub const PROVENANCE_KEY: &str = "swarm.provenance";
/// Metadata key: the run's whole `summary.json`, as text.
pub const SUMMARY_KEY: &str = "swarm.summary";
/// Metadata key: the sweep's `sweep.toml`, as text.
pub const SWEEP_KEY: &str = "swarm.sweep";
