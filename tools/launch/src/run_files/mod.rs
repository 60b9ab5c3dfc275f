//! The files of a run directory (docs/DESIGN.md §7) that the tools write: where the directory
//! goes with its `config.toml` and `events.log` ([`directory`]), `summary.json`
//! ([`summary`]) with its provenance ([`provenance`]) and a soak's `soak.csv` ([`soak_csv`]). One place for these formats, so
//! that their writers (and, later, their readers) have one owner.
//! Not for: the trajectory, metrics and age-of-information files (the world's
//! recorder writes them), or the files of a sweep directory (see `cmd::sweep`).

pub mod directory;
pub mod provenance;
pub mod soak_csv;
pub mod summary;

pub use directory::{create, fresh, timestamp, EventLog};
pub use soak_csv::{Sample, SOAK_HEADER};
pub use summary::Summary;
