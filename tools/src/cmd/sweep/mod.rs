//! `swarm sweep`: one experiment per point of a parameter grid and per seed, run in
//! parallel in-process (or with `--processes`, as multi-process `swarm run` children),
//! into one sweep directory that can be resumed and read later:
//!
//! * `sweep.toml`: the base resolved configuration, the grid (`--vary`, linked keys as
//!   one axis) and `--seeds`, and the provenance of the invocation that created it; a
//!   rerun with the same `--out` must describe the same sweep (provenance aside);
//! * `<point>/seed=<seed>/`: one ordinary run directory per run (docs/DESIGN.md §7), where
//!   `<point>` is `key=value,key=value` in `--vary` order (characters other than
//!   letters, digits and `.+-_` become `_`; `base` when nothing is varied);
//! * `sweep.csv`: one row per finished run, `sweep-summary.csv`: one row per grid
//!   point, both in grid order (the first `--vary` varies slowest), then seed, whatever
//!   `--jobs` is.
//!
//! Run `s` (0-based) of every point uses seed `base seed + s`. A run whose directory
//! holds a `summary.json` with status `completed` (and the run's own `config.toml`) is
//! not run again. That is also how the parts of a sharded sweep (`--shard K/N`, see
//! `shard`) and the runs of `--list` (see `list`) come together: they write run
//! directories only, and the same command without `--shard`/`--list` writes the tables.
//!
//! The stages, one file each: `plan` (with `grid` and `shard`), `sweep_dir`, `execute`
//! (reading runs back through `swarm_rundir::Summary`) or `list`, `results`; `command`
//! runs them in order.
//! Not for: running one experiment (see `launch`) or plotting the results (see
//! `cmd::plot`).

mod args;
mod command;
mod execute;
mod grid;
mod list;
mod plan;
mod results;
mod shard;
mod sweep_dir;

pub use args::SweepArgs;
pub use command::{run, run_with};
pub use grid::{expand_grid, Point};
pub use shard::Shard;
