//! Finding a run's files in `/dev/shm`: the runs of a namespace that are alive, those
//! whose supervisor is dead (stale), and removing a dead run's files.
//! Not for: deciding when a run is dead enough to clean (the supervisor and `swarm
//! clean` decide).

use crate::process::process_alive as pid_alive;
use crate::run::{split_run_id, RunId, SHM_DIR};
use std::path::PathBuf;

/// A leftover run found on this machine: its files and directories in `/dev/shm`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StaleRun {
    pub id: String,
    pub entries: Vec<PathBuf>,
}

/// Runs of `namespace` whose supervisor is no longer alive, with their files.
pub fn find_runs(namespace: &str) -> Vec<StaleRun> {
    use std::collections::BTreeMap;
    let mut runs: BTreeMap<String, StaleRun> = BTreeMap::new();
    if let Ok(dir) = std::fs::read_dir(SHM_DIR) {
        for e in dir.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some((id, _)) = name.split_once('_') else {
                continue;
            };
            match split_run_id(id) {
                Some((ns, pid)) if ns == namespace && !pid_alive(pid) => {}
                _ => continue,
            }
            runs.entry(id.to_string())
                .or_insert_with(|| StaleRun {
                    id: id.to_string(),
                    entries: vec![],
                })
                .entries
                .push(e.path());
        }
    }
    runs.into_values().collect()
}

/// Removes every file and directory of a run; returns how many entries went. Only call
/// it when no process of the run is alive.
pub fn remove_run_files(run: &StaleRun) -> std::io::Result<usize> {
    let mut n = 0;
    for p in &run.entries {
        let r = if p.is_dir() {
            std::fs::remove_dir_all(p)
        } else {
            std::fs::remove_file(p)
        };
        match r {
            Ok(()) => n += 1,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// All entries of one run id (alive or not), for the supervisor's own final cleanup.
pub fn files_of(run: &RunId) -> StaleRun {
    let prefix = run.prefix();
    let entries = std::fs::read_dir(SHM_DIR)
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
                .map(|e| e.path())
                .collect()
        })
        .unwrap_or_default();
    StaleRun {
        id: run.0.clone(),
        entries,
    }
}

/// Runs of `namespace` whose supervisor is alive, by id (sorted). A run is listed once it
/// has a file in `/dev/shm`, that is from the moment its world created its services.
pub fn active_runs(namespace: &str) -> Vec<RunId> {
    let mut ids: Vec<String> = std::fs::read_dir(SHM_DIR)
        .map(|d| {
            d.flatten()
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    let (id, _) = name.split_once('_')?;
                    match split_run_id(id) {
                        Some((ns, pid)) if ns == namespace && pid_alive(pid) => {
                            Some(id.to_string())
                        }
                        _ => None,
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    ids.sort();
    ids.dedup();
    ids.into_iter().map(RunId).collect()
}
