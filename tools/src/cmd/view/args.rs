//! The command line of `swarm view`.
//! Not for: what the options do (see `command`).

use clap::Args;

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A run id (see `swarm view` with no argument) or a recorded run directory.
    pub target: Option<String>,
    /// Replay speed: simulated seconds per wall second.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
}
