//! The subcommands of `swarm`, one module each, holding its clap arguments and, but for
//! `plot` and `view` (whose logic is the `swarm-plot` and `swarm-view` crates'), its logic;
//! each has an entry point `run` that `main.rs` calls. A command starts runs through
//! `swarm-launch` and reads run directories through `swarm-rundir`, never through another
//! command.
//! Not for: how an experiment runs (see `swarm-launch`), or the files of a run directory
//! (see `swarm-rundir`, and `swarm-launch`'s `run_files` for those the tools write).

pub mod bench;
pub mod clean;
pub mod export;
pub mod manual;
pub mod plot;
pub mod run;
pub mod soak;
pub mod sweep;
pub mod view;
