//! What `swarm view` watches: a recorded run directory, or an active run of this
//! machine's namespace (named, the only one, or picked from a listing that shows each
//! run's directory).
//! Not for: attaching to it (see `live`) or reading it (see `replay`).

use super::live;
use super::replay;
use crate::error::{Result, ViewError};
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use swarm_ipc::{self as run_ipc, RunId};

/// What `swarm view` is asked to watch, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewOptions {
    /// A run id or a recorded run directory; `None`: the only active run of this
    /// machine's namespace, or (on a terminal) the one the user picks.
    pub target: Option<String>,
    /// Replay speed: simulated seconds per wall second, in (0, 1000].
    pub speed: f64,
}

/// What to watch, before anything is attached.
pub(super) enum Target {
    Live(RunId),
    Replay(Box<replay::Recording>, PathBuf),
}

/// An active run as the listing shows it.
fn describe(run: &RunId) -> String {
    match run_dir_of(run) {
        Some(d) => format!("{}  (run directory {})", run.0, d),
        None => run.0.clone(),
    }
}

/// The run directory of a run, from its world's command line.
fn run_dir_of(run: &RunId) -> Option<String> {
    for e in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(raw) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let args: Vec<String> = raw
            .split(|&b| b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        let has_id = args.windows(2).any(|w| w[0] == "--run-id" && w[1] == run.0);
        if has_id && args.iter().any(|a| a == "world") {
            if let Some(w) = args.windows(2).find(|w| w[0] == "--run-dir") {
                return Some(w[1].clone());
            }
        }
    }
    None
}

fn listing(runs: &[RunId]) -> String {
    runs.iter()
        .enumerate()
        .map(|(i, r)| format!("  {}. {}", i + 1, describe(r)))
        .collect::<Vec<_>>()
        .join("\n")
}

fn no_run_here(ns: &str, runs: &[RunId]) -> String {
    if runs.is_empty() {
        format!(
            "no run is active on this machine (namespace {ns:?}); start one with `swarm run`, \
             or give a recorded run directory"
        )
    } else {
        format!(
            "active runs (namespace {ns:?}):\n{}\nor give a recorded run directory",
            listing(runs)
        )
    }
}

/// Asks on the terminal which of several runs to watch.
fn choose(runs: &[RunId]) -> Result<RunId> {
    let mut out = std::io::stderr();
    let _ = writeln!(out, "active runs:\n{}", listing(runs));
    let _ = write!(out, "which one (1-{})? ", runs.len());
    let _ = out.flush();
    let mut line = String::new();
    std::io::stdin()
        .lock()
        .read_line(&mut line)
        .map_err(ViewError::Choice)?;
    let pick = line.trim();
    pick.parse::<usize>()
        .ok()
        .filter(|&k| (1..=runs.len()).contains(&k))
        .map(|k| runs[k - 1].clone())
        .or_else(|| runs.iter().find(|r| r.0 == pick).cloned())
        .ok_or_else(|| {
            ViewError::BadInput(format!(
                "{pick:?} is none of the runs: give a number from 1 to {}",
                runs.len()
            ))
        })
}

/// A replay speed is in (0, 1000] simulated seconds per wall second.
pub(super) fn check_speed(speed: f64) -> Result<()> {
    if !(speed.is_finite() && speed > 0.0 && speed <= 1000.0) {
        return Err(ViewError::BadInput(format!(
            "--speed {speed}: must be a number in (0, 1000]"
        )));
    }
    Ok(())
}

/// What `args` asks to watch: the recorded run directory, the active run named, the
/// only active run, or (on a terminal) the one the user picks. Bad input otherwise.
pub(super) fn target(args: &ViewOptions) -> Result<Target> {
    check_speed(args.speed)?;
    let ns = run_ipc::namespace()?;
    let runs = run_ipc::active_runs(&ns);
    let run = match &args.target {
        None => match runs.len() {
            0 => return Err(ViewError::BadInput(no_run_here(&ns, &runs))),
            1 => runs[0].clone(),
            _ if std::io::stdin().is_terminal() => choose(&runs)?,
            _ => {
                return Err(ViewError::BadInput(format!(
                    "several runs are active; name one: swarm view RUN_ID\n{}",
                    listing(&runs)
                )))
            }
        },
        Some(t) => {
            let p = Path::new(t);
            if p.is_dir() {
                if !replay::is_run_dir(p) {
                    return Err(ViewError::BadInput(format!(
                        "{t} is a directory but not a run directory (no config.toml and metrics.csv)"
                    )));
                }
                let rec = replay::Recording::load(p)?;
                return Ok(Target::Replay(Box::new(rec), p.to_path_buf()));
            }
            match RunId::parse(t) {
                Ok(id) if live::is_active(&id) => id,
                Ok(id) => {
                    return Err(ViewError::BadInput(format!(
                        "run {} is not active on this machine; {}",
                        id.0,
                        no_run_here(&ns, &runs)
                    )))
                }
                Err(_) => {
                    return Err(ViewError::BadInput(format!(
                    "{t:?} is neither a run directory nor a run id (<namespace><pid>x<hex>); {}",
                    no_run_here(&ns, &runs)
                )))
                }
            }
        }
    };
    Ok(Target::Live(run))
}
