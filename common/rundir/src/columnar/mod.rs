//! The Parquet files of `swarm export` (see `engine`).
//! Not for: the CSV files.

mod engine;

pub use engine::*;
