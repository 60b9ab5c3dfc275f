//! What the step pipeline counts and what it hands out: the world's counters and the
//! snapshot of the true state that the recorder, the telemetry and resume points take.
//! [`metrics_of`] computes a snapshot's order parameters.
//! Not for: turning them into files (see `run::record`, `swarm_rundir`).

use crate::sim::radio::RadioStats;
use swarm_model::aoi::AgeHistogram;
use swarm_model::grid::SpatialGrid;
use swarm_model::order::{psi_scal, psi_vel, spacing};
use swarm_model::Vec3;
use swarm_rundir::MetricsRow;

/// Counters of the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct WorldStats {
    /// Sense samples sent.
    pub agent_ticks: u64,
    /// Commands committed.
    pub commands: u64,
    pub rejected_commands: u64,
    /// Commands committed after the agent's next tick was already due.
    pub late_ticks: u64,
}

/// The true state of the flock at one recorded instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub step: u64,
    pub t: f64,
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    /// Collisions counted up to this instant.
    pub collisions: u64,
    /// Ages of information of every command committed up to this instant.
    pub aoi: AgeHistogram,
    /// The world's and the radio's counters (for a resume point).
    pub world: WorldStats,
    pub radio: RadioStats,
}

/// Computes the order parameters of a snapshot from true states.
pub fn metrics_of(s: &Snapshot, dims: usize, cell: f64, grid: &mut SpatialGrid) -> MetricsRow {
    let sp = spacing(&s.pos, dims, cell, grid);
    MetricsRow {
        t: s.t,
        psi_scal: psi_scal(&s.vel),
        psi_vel: psi_vel(&s.vel),
        min_dist: sp.map(|x| x.min_dist),
        mean_nn_dist: sp.map(|x| x.mean_nn_dist),
        collisions: s.collisions,
    }
}
