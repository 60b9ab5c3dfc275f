//! Resume points: what a world needs to continue a run after its process died
//! (`swarm run --world-restart`, `swarm soak --world-restart`). The recorder writes one,
//! `resume.json` in the run directory, each time it has flushed its files, so a resume
//! point never runs ahead of what is on disk: the restarted world truncates
//! `trajectory.csv` and `metrics.csv` to the lengths it names and records on from there.
//! Not for: reproducing an uninterrupted run (see [`crate::World::restore`] for
//! what a restart loses).

use crate::run::averages::{AverageSums, RecordStats};
use crate::sim::radio::RadioStats;
use crate::sim::stats::{Snapshot, WorldStats};
use crate::sim::step::{RestoreError, World};
use serde::{Deserialize, Serialize};
use std::path::Path;
use swarm_model::aoi::AgeHistogram;
use swarm_model::vecmath::v3;

/// File name of the resume point in a run directory.
pub const RESUME_FILE: &str = swarm_rundir::files::RESUME;

/// Why a resume point cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// `resume.json` is missing or unreadable.
    #[error("cannot read the resume point {}", path.display())]
    Read {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// It is not a resume point of this version.
    #[error("{} is not a resume point", path.display())]
    Parse {
        path: std::path::PathBuf,
        #[source]
        source: serde_json::Error,
    },
}

/// The state of a run at one recorded instant, with the recorder's files and sums.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResumePoint {
    pub step: u64,
    pub t: f64,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f64; 3]>,
    pub collisions: u64,
    pub aoi: AgeHistogram,
    pub world: WorldStats,
    pub radio: RadioStats,
    pub sums: AverageSums,
    pub stats: RecordStats,
    /// Bytes of `trajectory.csv` (if recorded) and `metrics.csv` up to this instant.
    pub trajectory_bytes: Option<u64>,
    pub metrics_bytes: u64,
}

impl ResumePoint {
    /// Writes `dir/resume.json` atomically (a temporary file renamed over it), so a
    /// crash mid-write leaves the previous point intact.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let tmp = dir.join(format!("{RESUME_FILE}.tmp"));
        let text = serde_json::to_vec(self).map_err(std::io::Error::other)?;
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, dir.join(RESUME_FILE))
    }

    /// Puts `world` (new, of the same configuration) where this point left off, see
    /// [`World::restore`].
    pub fn apply(&self, world: &mut World) -> Result<(), RestoreError> {
        world.restore(&Snapshot {
            step: self.step,
            t: self.t,
            pos: self.pos.iter().map(|&a| v3(a)).collect(),
            vel: self.vel.iter().map(|&a| v3(a)).collect(),
            collisions: self.collisions,
            aoi: self.aoi.clone(),
            world: self.world,
            radio: self.radio,
        })
    }

    /// Reads `dir/resume.json`.
    pub fn read(dir: &Path) -> Result<ResumePoint, ResumeError> {
        let path = dir.join(RESUME_FILE);
        let text = std::fs::read(&path).map_err(|source| ResumeError::Read {
            path: path.clone(),
            source,
        })?;
        serde_json::from_slice(&text).map_err(|source| ResumeError::Parse { path, source })
    }
}
