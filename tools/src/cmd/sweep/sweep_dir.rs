//! The sweep directory: where it goes, and its `sweep.toml` (the base resolved
//! configuration, the grid and `--seeds`), which a rerun with the same `--out` must
//! match to resume it.
//! Not for: the run directories inside it (see `execute`) or the result CSVs (see
//! `results`).

use super::grid::Axis;
use crate::error::{Result, SwarmError};
use crate::rundir;
use anyhow::{anyhow, Context};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use swarm_model::Config;

/// `sweep.toml`: what the sweep is, so that it can be understood and resumed later.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct SweepFile {
    pub(super) seeds: u32,
    pub(super) vary: Vec<Axis>,
    pub(super) base: Config,
}

const SWEEP_TOML_HEADER: &str = "\
# A `swarm sweep`: the base resolved configuration, the grid (every combination of the
# `vary` values, the first key varying slowest) and the number of seeds per point; run s
# (0-based) of a point uses seed = base.seed + s. Results: sweep.csv, sweep-summary.csv.
";

/// The sweep directory: `out`, or a fresh `runs/<timestamp>-sweep`.
pub(super) fn sweep_dir(out: Option<&Path>) -> PathBuf {
    match out {
        Some(p) => p.to_path_buf(),
        None => rundir::fresh(&format!("{}-sweep", rundir::timestamp())),
    }
}

/// Checks that `dir` is new, empty, or holds this same sweep; then writes `sweep.toml`.
pub(super) fn prepare_dir(dir: &Path, file: &SweepFile) -> Result<()> {
    let bad = |m: String| SwarmError::BadInput(m);
    let toml_path = dir.join(swarm_rundir::files::SWEEP_TOML);
    if toml_path.exists() {
        let text = std::fs::read_to_string(&toml_path)
            .map_err(|e| bad(format!("cannot read {}: {e}", toml_path.display())))?;
        let theirs: SweepFile = toml::from_str(&text).map_err(|e| {
            bad(format!(
                "{} is not a sweep.toml this version can read ({}); choose another --out or remove it",
                toml_path.display(),
                e.to_string().trim()
            ))
        })?;
        if theirs != *file {
            let what: Vec<&str> = [
                (theirs.base != file.base, "base configuration"),
                (theirs.vary != file.vary, "grid (--vary)"),
                (theirs.seeds != file.seeds, "--seeds"),
            ]
            .into_iter()
            .filter_map(|(differs, w)| differs.then_some(w))
            .collect();
            return Err(bad(format!(
                "{} holds a different sweep (it differs from this command in: {}); choose another --out, or rerun the command that made it to resume it",
                dir.display(),
                what.join(", ")
            )));
        }
    } else if dir.exists() {
        let mut entries = std::fs::read_dir(dir)
            .map_err(|e| bad(format!("cannot read {}: {e}", dir.display())))?;
        if entries.next().is_some() {
            return Err(bad(format!(
                "{} is not empty and holds no sweep.toml; choose another --out",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        bad(format!(
            "cannot create sweep directory {}: {e}",
            dir.display()
        ))
    })?;
    let text = toml::to_string(file)
        .map_err(|e| anyhow!("cannot serialise sweep.toml: {e}"))
        .map_err(SwarmError::Failed)?;
    std::fs::write(&toml_path, format!("{SWEEP_TOML_HEADER}{text}"))
        .with_context(|| format!("cannot write {}", toml_path.display()))
        .map_err(SwarmError::Failed)?;
    Ok(())
}
