//! The sweep directory: where it goes, and its `sweep.toml` (the base resolved
//! configuration, the grid, `--seeds` and the `--agent-cmd` programs), which a rerun
//! with the same `--out` must match to resume it.
//! Not for: the run directories inside it (see `execute`) or the result CSVs (see
//! `results`).

use super::grid::Axis;
use crate::error::{Result, SwarmError};
use anyhow::{anyhow, Context};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use swarm_model::Config;
use swarm_rundir::Provenance;

/// `sweep.toml`: what the sweep is, so that it can be understood and resumed later.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct SweepFile {
    pub(super) seeds: u32,
    pub(super) vary: Vec<Axis>,
    /// The `--agent-cmd` programs of the runs, as given (empty: our agent). A run
    /// skipped on resume because it completed must have been made by the same programs.
    /// Absent in sweeps made before it was recorded, which then match any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) agent_cmd: Option<Vec<String>>,
    pub(super) base: Config,
    /// The invocation that created the sweep directory (absent in older sweeps; not part
    /// of what a rerun must match).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) provenance: Option<Provenance>,
}

impl SweepFile {
    /// What differs between `self` (the sweep.toml on disk) and `other` (this command),
    /// by name; empty if they describe the same sweep (the provenance does not count).
    fn differences(&self, other: &SweepFile) -> Vec<String> {
        let programs = match (&self.agent_cmd, &other.agent_cmd) {
            (Some(a), Some(b)) if a != b => Some(format!(
                "--agent-cmd (the sweep's runs were made with {}, this command gives {})",
                programs(a),
                programs(b)
            )),
            _ => None,
        };
        [
            (self.base != other.base).then(|| "base configuration".to_string()),
            (self.vary != other.vary).then(|| "grid (--vary)".to_string()),
            (self.seeds != other.seeds).then(|| "--seeds".to_string()),
            programs,
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

/// A list of `--agent-cmd` values as a reader would write it.
fn programs(cmds: &[String]) -> String {
    if cmds.is_empty() {
        return "our agent (no --agent-cmd)".into();
    }
    cmds.iter()
        .map(|c| format!("--agent-cmd {c:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

const SWEEP_TOML_HEADER: &str = "\
# A `swarm sweep`: the base resolved configuration, the grid (every combination of the
# `vary` values, the first key varying slowest) and the number of seeds per point; run s
# (0-based) of a point uses seed = base.seed + s. Results: sweep.csv, sweep-summary.csv.
# agent_cmd: the --agent-cmd programs of the runs (empty: swarm's own agent).
# [provenance]: the swarm build, command line, time and machine that created the sweep.
";

/// The sweep directory: `out`, or a fresh `runs/<timestamp>-sweep`.
pub(super) fn sweep_dir(out: Option<&Path>) -> PathBuf {
    match out {
        Some(p) => p.to_path_buf(),
        None => swarm_launch::fresh(&format!("{}-sweep", swarm_launch::timestamp())),
    }
}

/// A temporary file of a `sweep.toml` being created (by this or a concurrent part).
const TMP_PREFIX: &str = ".sweep.toml.";

/// Checks that `dir` is new, empty, or holds this same sweep; writes `sweep.toml` if it
/// is not there. Parts of a sharded sweep may do this at the same time on different
/// machines: the file is written under a name of this process's own and hard-linked to
/// `sweep.toml`, which fails if another part got there first, so there is one writer and
/// no reader ever sees half a file (link(2) is atomic on NFS as on local disks).
pub(super) fn prepare_dir(dir: &Path, file: &SweepFile) -> Result<()> {
    let toml_path = dir.join(swarm_rundir::files::SWEEP_TOML);
    if toml_path.exists() {
        return check_same(&toml_path, dir, file);
    }
    if dir.exists() {
        let entries = std::fs::read_dir(dir)
            .map_err(|e| SwarmError::bad(format!("cannot read {}: {e}", dir.display())))?;
        let foreign = entries.flatten().any(|e| {
            !e.file_name().to_string_lossy().starts_with(TMP_PREFIX)
                && e.file_name() != swarm_rundir::files::SWEEP_TOML
        });
        if foreign && !toml_path.exists() {
            return Err(SwarmError::bad(format!(
                "{} is not empty and holds no sweep.toml; choose another --out",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        SwarmError::bad(format!(
            "cannot create sweep directory {}: {e}",
            dir.display()
        ))
    })?;
    let text = toml::to_string(file)
        .map_err(|e| anyhow!("cannot serialise sweep.toml: {e}"))
        .map_err(SwarmError::Failed)?;
    let tmp = dir.join(format!(
        "{TMP_PREFIX}{}.{}",
        swarm_launch::host_name(),
        std::process::id()
    ));
    std::fs::write(&tmp, format!("{SWEEP_TOML_HEADER}{text}"))
        .with_context(|| format!("cannot write {}", tmp.display()))
        .map_err(SwarmError::Failed)?;
    let linked = std::fs::hard_link(&tmp, &toml_path);
    let _ = std::fs::remove_file(&tmp);
    match linked {
        Ok(()) => Ok(()),
        // Another part of the sweep wrote it first: it must describe this sweep.
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            check_same(&toml_path, dir, file)
        }
        Err(e) => Err(SwarmError::Failed(anyhow!(
            "cannot create {}: {e}",
            toml_path.display()
        ))),
    }
}

/// The `sweep.toml` at `toml_path` describes the sweep `file`, or a bad-input error
/// says what differs.
fn check_same(toml_path: &Path, dir: &Path, file: &SweepFile) -> Result<()> {
    let text = std::fs::read_to_string(toml_path)
        .map_err(|e| SwarmError::bad(format!("cannot read {}: {e}", toml_path.display())))?;
    let theirs: SweepFile = toml::from_str(&text).map_err(|e| {
        SwarmError::bad(format!(
            "{} is not a sweep.toml this version can read ({}); choose another --out or remove it",
            toml_path.display(),
            e.to_string().trim()
        ))
    })?;
    let what = theirs.differences(file);
    if what.is_empty() {
        return Ok(());
    }
    Err(SwarmError::bad(format!(
        "{} holds a different sweep (it differs from this command in: {}); choose another --out, or rerun the command that made it to resume it",
        dir.display(),
        what.join(", ")
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(agent_cmd: Option<Vec<String>>) -> SweepFile {
        SweepFile {
            seeds: 2,
            vary: Vec::new(),
            base: Config::default(),
            agent_cmd,
            provenance: None,
        }
    }

    #[test]
    fn other_agent_programs_make_another_sweep_and_an_old_file_matches_any() {
        let ours = file(Some(Vec::new()));
        let python = file(Some(vec!["python3 agent.py".into()]));
        assert!(ours.differences(&ours).is_empty());
        assert!(python.differences(&python).is_empty());
        let d = ours.differences(&python);
        assert_eq!(d.len(), 1, "{d:?}");
        assert!(
            d[0].contains("our agent (no --agent-cmd)")
                && d[0].contains("--agent-cmd \"python3 agent.py\""),
            "{d:?}"
        );
        let old = file(None);
        assert!(old.differences(&python).is_empty());
        assert!(python.differences(&old).is_empty());
        let mut other_seeds = file(Some(Vec::new()));
        other_seeds.seeds = 3;
        assert_eq!(ours.differences(&other_seeds), vec!["--seeds".to_string()]);
    }

    #[test]
    fn the_agent_programs_survive_a_round_trip_through_the_file() {
        let f = file(Some(vec!["0-1=python3 a.py".into(), "b".into()]));
        let back: SweepFile = toml::from_str(&toml::to_string(&f).unwrap()).unwrap();
        assert_eq!(back.agent_cmd, f.agent_cmd);
        let none: SweepFile = toml::from_str(&toml::to_string(&file(None)).unwrap()).unwrap();
        assert_eq!(none.agent_cmd, None);
    }
}
