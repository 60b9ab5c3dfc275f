//! Every integration test of the workspace, in one binary: one module per crate, one
//! file per area. The helpers they share are the `swarm_e2e` library's.
//!
//! The tests that start processes or need the machine quiet hold
//! `swarm_e2e::serial::serial()` for their whole length, so they run one at a time across
//! all modules; the tests that only compute in this process run in parallel. The `e2e`
//! tests and the command tests of `tools::sweep` run the release `swarm` executable
//! (`swarm_e2e::run::swarm_bin`): `cargo build --release` first, as the README's test
//! command does.

/// docs/ARCHITECTURE.md's code map against the modules of every crate.
mod code_map;

/// The agent's equations and `Agent::on_sense`, and the first draws of its clock.
mod agent {
    mod clock;
    mod properties;
}

/// The world: Eq. (1), resume points, the noise and clock statistics.
mod world {
    mod properties;
    mod resume;
    mod statistics;
}

/// The tools library: age of information, Parquet export, the launch API, plots, the
/// Python package's pytest tests, the paper's scenarios, sweeps (and their cluster side: shards, `--list`, linked axes,
/// provenance).
mod tools {
    mod aoi;
    mod export;
    mod launch_api;
    mod plot;
    mod python_package;
    mod scenarios;
    mod sweep;
    mod sweep_cluster;
}

/// The real `swarm` executable end to end: bad input, the command's contract, hostile
/// processes, multi-process runs, free mode, soaks, the terminal view, the bench's rows
/// with remote agents.
mod e2e {
    mod agent_cmd;
    mod bad_input;
    mod bench;
    mod cli;
    mod conveniences;
    mod free;
    mod intruder;
    mod processes;
    mod python;
    mod python_helper;
    mod python_remote;
    mod remote;
    mod remote_netns;
    mod remote_world;
    mod soak;
    mod supervision;
    mod view;
}
