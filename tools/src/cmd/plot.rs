//! `swarm plot DIR`: its command line, handed to `swarm_plot`, and the files written
//! printed one per line.
//! Not for: the figures (see `swarm_plot`).

use crate::error::Result;
use std::path::PathBuf;

/// `swarm plot RUN_OR_SWEEP_DIR`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// A run directory (config.toml with metrics.csv and/or trajectory.csv) or a sweep
    /// directory (sweep-summary.csv).
    pub dir: PathBuf,
    /// Sweeps: the key on the x axis, e.g. flocking.friction (default: the first varied
    /// key with more than one value).
    #[arg(long, value_name = "KEY")]
    pub x: Option<String>,
    /// Sweeps: one line per value of this key (default: the next varied key with more
    /// than one value).
    #[arg(long, value_name = "KEY")]
    pub lines: Option<String>,
}

/// Plots `args.dir` and prints the path of every file written.
pub fn run(args: &PlotArgs) -> Result<()> {
    let opts = swarm_plot::PlotOptions {
        x: args.x.clone(),
        lines: args.lines.clone(),
    };
    let files = swarm_plot::plot_dir(&args.dir, &opts)?;
    for f in &files {
        println!("{}", f.display());
    }
    Ok(())
}
