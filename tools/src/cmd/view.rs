//! The command line of `swarm view`, handed to `swarm_view`.
//! Not for: what the options do (see `swarm_view`).

use crate::error::Result;
use clap::Args;

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A run id (see `swarm view` with no argument) or a recorded run directory.
    pub target: Option<String>,
    /// Replay speed: simulated seconds per wall second.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
}

/// `swarm view`: the live or recorded run of `args`, in the terminal.
pub fn run(args: &ViewArgs) -> Result<()> {
    swarm_view::run(&swarm_view::ViewOptions {
        target: args.target.clone(),
        speed: args.speed,
    })?;
    Ok(())
}
