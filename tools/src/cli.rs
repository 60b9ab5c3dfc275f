//! The command line of DESIGN §6, as clap derive structs. Not for: what the commands
//! do (see `main.rs` and the modules it calls).

use crate::config_args::ConfigArgs;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "swarm",
    version,
    about = "Emulator of a flock of autonomous flying robots (Virágh et al. 2014)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one experiment and write its run directory.
    Run(RunArgs),
    /// Run a grid of experiments over config keys and seeds.
    Sweep(crate::sweep::SweepArgs),
    /// Plot a run or a sweep directory (PNG and SVG).
    Plot(crate::plot::PlotArgs),
    /// Measure the engine's speed (see docs/PERFORMANCE.md).
    Bench(BenchArgs),
    /// Watch a running flock (read-only), or replay a recorded run directory, in the terminal.
    View(crate::view::ViewArgs),
    /// A realtime run that samples its health, injects faults and gives a verdict.
    Soak(crate::soak::SoakArgs),
    /// Remove the iceoryx2 files of runs whose supervisor is gone.
    Clean,
    /// (internal) A busy process competing for a core (`swarm soak --hog`).
    #[command(hide = true)]
    Hog,
    /// (internal) Take the world role of a run.
    #[command(hide = true)]
    World {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// (internal) Take an agent role of a run.
    #[command(hide = true)]
    Agent {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    Lockstep,
    Realtime,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Time model (same as --set clock.mode=...).
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
    /// Run world and controllers in this one process (the reference engine).
    #[arg(long)]
    pub in_process: bool,
    /// Run directory (default runs/<timestamp>-<scenario>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Restart agent processes that die (multi-process runs).
    #[arg(long, value_enum, default_value = "on")]
    pub restart: OnOff,
    /// When the world process dies, restart it and every agent from the last resume
    /// point (`resume.json`) instead of stopping the run (multi-process runs).
    #[arg(long)]
    pub world_restart: bool,
    /// (testing) Start this agent as a hostile process that also sends malformed commands.
    #[arg(long, hide = true)]
    pub hostile: Vec<u32>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Only the quick in-process figures (skip the 600 s reference run).
    #[arg(long)]
    pub quick: bool,
    /// Write the report as JSON to this file as well.
    #[arg(long)]
    pub json: Option<PathBuf>,
}
