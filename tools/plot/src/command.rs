//! Plotting a directory: which kind it is (a run or a sweep), and the figures of each:
//! a run's trajectories, time series and (of a soak) soak figure, or a sweep's metric
//! figures; returns every file written.
//! Not for: drawing them (see `trajectory`, `timeseries`, `soak`, `sweep`).

use super::figure::write_figure;
use super::read::input;
use super::run_info::RunInfo;
use super::soak::soak_figures;
use super::sweep::sweep_figures;
use super::timeseries::{read_metrics, TimeseriesFigure, TIMESERIES_SIZE};
use super::trajectory::{read_trajectory, TrajectoryFigure, TRAJECTORIES_SIZE};
use crate::error::{PlotError, Result};
use std::fs;
use std::path::{Path, PathBuf};

/// How a sweep is drawn (`swarm plot --x KEY --lines KEY`); a run directory takes
/// neither.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PlotOptions {
    /// The varied key on the x axis (default: the first varied key with more than one
    /// value).
    pub x: Option<String>,
    /// One line per value of this varied key (default: the next varied key with more
    /// than one value).
    pub lines: Option<String>,
}

/// Plots `dir`, a run or a sweep directory, and returns the files written.
pub fn plot_dir(dir: &Path, opts: &PlotOptions) -> Result<Vec<PathBuf>> {
    let (x, lines) = (opts.x.as_deref(), opts.lines.as_deref());
    match kind(dir)? {
        DirKind::Run => {
            if x.is_some() || lines.is_some() {
                return Err(PlotError::BadInput(format!(
                    "{}: --x and --lines apply to sweep directories (sweep-summary.csv), \
                     this is a run directory",
                    dir.display()
                )));
            }
            run_figures(dir)
        }
        DirKind::Sweep => sweep_figures(dir, x, lines),
    }
}

/// Writes `trajectories.{png,svg}` (when trajectory.csv exists) and `timeseries.{png,svg}`
/// (when metrics.csv exists) into the run directory `dir`; returns the files written.
pub fn plot_run(dir: &Path) -> Result<Vec<PathBuf>> {
    match kind(dir)? {
        DirKind::Run => run_figures(dir),
        DirKind::Sweep => input(format!(
            "{}: this is a sweep directory (it holds sweep-summary.csv), not a run directory",
            dir.display()
        )),
    }
}

/// Writes `<metric>.{png,svg}` for every metric of `dir/sweep-summary.csv` that has data;
/// `x` and `lines` name varied keys (`--x`, `--lines`). Returns the files written.
pub fn plot_sweep(dir: &Path, x: Option<&str>, lines: Option<&str>) -> Result<Vec<PathBuf>> {
    match kind(dir)? {
        DirKind::Sweep => sweep_figures(dir, x, lines),
        DirKind::Run => input(format!(
            "{}: this is a run directory, not a sweep directory (no sweep-summary.csv)",
            dir.display()
        )),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DirKind {
    Run,
    Sweep,
}

const EXPECTED: &str = "expected a run directory (config.toml with metrics.csv or \
                        trajectory.csv) or a sweep directory (sweep-summary.csv)";

fn kind(dir: &Path) -> Result<DirKind> {
    let meta = match fs::metadata(dir) {
        Ok(m) => m,
        Err(e) => {
            return input(format!(
                "{}: cannot read it ({e}); {EXPECTED}",
                dir.display()
            ))
        }
    };
    if !meta.is_dir() {
        return input(format!("{}: not a directory; {EXPECTED}", dir.display()));
    }
    if let Err(e) = fs::read_dir(dir) {
        return input(format!(
            "{}: cannot list it ({e}); {EXPECTED}",
            dir.display()
        ));
    }
    if dir.join(swarm_rundir::files::SWEEP_SUMMARY_CSV).is_file() {
        return Ok(DirKind::Sweep);
    }
    let has_data = dir.join(swarm_rundir::files::METRICS).is_file()
        || dir.join(swarm_rundir::files::TRAJECTORY).is_file();
    if dir.join(swarm_rundir::files::CONFIG).is_file() && has_data {
        return Ok(DirKind::Run);
    }
    input(format!(
        "{}: neither a run nor a sweep directory; {EXPECTED}",
        dir.display()
    ))
}

fn run_figures(dir: &Path) -> Result<Vec<PathBuf>> {
    let info = RunInfo::read(&dir.join(swarm_rundir::files::CONFIG))?;
    let mut out = Vec::new();
    let traj = dir.join(swarm_rundir::files::TRAJECTORY);
    if traj.is_file() {
        let tracks = read_trajectory(&traj, &info)?;
        let fig = TrajectoryFigure::new(&info, tracks);
        out.extend(write_figure(&fig, dir, "trajectories", TRAJECTORIES_SIZE)?);
    } else {
        eprintln!(
            "swarm plot: {}: no trajectory.csv (record.interval = 0?): no trajectories figure",
            dir.display()
        );
    }
    if dir.join(swarm_rundir::files::SOAK_CSV).is_file() {
        out.extend(soak_figures(dir)?);
    }
    let metrics = dir.join(swarm_rundir::files::METRICS);
    if metrics.is_file() {
        let m = read_metrics(&metrics)?;
        let fig = TimeseriesFigure {
            info: info.clone(),
            m,
        };
        out.extend(write_figure(&fig, dir, "timeseries", TIMESERIES_SIZE)?);
    } else {
        eprintln!(
            "swarm plot: {}: no metrics.csv: no time-series figure",
            dir.display()
        );
    }
    Ok(out)
}
