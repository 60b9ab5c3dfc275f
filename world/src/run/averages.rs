//! The time averages of `summary.json` and their running sums: over the steady state
//! (`t >= record.steady_after`) and over the flocking state of target tracking (from
//! `steady_after` until the flock first has every agent within 2 r_CoM of the target),
//! the minimum distance of the whole run and when the target was reached.
//! Not for: writing rows (see `record`).

use crate::sim::stats::Snapshot;
use serde::{Deserialize, Serialize};
use swarm_model::aoi::AgeStats;
use swarm_model::Vec3;
use swarm_rundir::MetricsRow;

/// What the recorder accumulated for `summary.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RecordStats {
    pub rows: u64,
    /// Time averages over `t >= record.steady_after`.
    pub psi_scal_mean: Option<f64>,
    pub psi_vel_mean: Option<f64>,
    pub mean_nn_dist_mean: Option<f64>,
    /// Over the whole run.
    pub min_dist_min: Option<f64>,
    /// First recorded time at which every agent was within 2 r_CoM of the target.
    pub target_reached_s: Option<f64>,
    /// Time averages over the flocking state, `steady_after <= t < target_reached_s`
    /// (the whole run from `steady_after` if the target is never reached).
    #[serde(default)]
    pub psi_scal_flocking_mean: Option<f64>,
    #[serde(default)]
    pub psi_vel_flocking_mean: Option<f64>,
    /// Age of information (s) up to the last recorded instant, see [`AgeHistogram`].
    #[serde(default)]
    pub age_of_information_s: Option<AgeStats>,
}

/// The running sums behind [`RecordStats`]: which rows count in which average.
#[derive(Debug, Clone)]
pub(crate) struct Averages {
    steady_after: f64,
    /// 2 r_CoM: the end of the flocking state (Section 5.2).
    reach_radius: f64,
    steady: [f64; 2],
    steady_rows: u64,
    nn: f64,
    nn_rows: u64,
    flocking: [f64; 2],
    flocking_rows: u64,
}

impl Averages {
    pub(crate) fn new(steady_after: f64, reach_radius: f64) -> Self {
        Averages {
            steady_after,
            reach_radius,
            steady: [0.0; 2],
            steady_rows: 0,
            nn: 0.0,
            nn_rows: 0,
            flocking: [0.0; 2],
            flocking_rows: 0,
        }
    }

    /// Takes one row `m` of the snapshot `s`, with the target at `trg`.
    pub(crate) fn add(&mut self, st: &mut RecordStats, s: &Snapshot, m: &MetricsRow, trg: Vec3) {
        st.rows += 1;
        if let Some(md) = m.min_dist {
            st.min_dist_min = Some(st.min_dist_min.map_or(md, |x: f64| x.min(md)));
        }
        if st.target_reached_s.is_none() {
            let r = self.reach_radius;
            if !s.pos.is_empty() && s.pos.iter().all(|p| (p - trg).norm() <= r) {
                st.target_reached_s = Some(s.t);
            }
        }
        if s.t >= self.steady_after - 1e-9 {
            self.steady[0] += m.psi_scal;
            self.steady[1] += m.psi_vel;
            self.steady_rows += 1;
            if let Some(nn) = m.mean_nn_dist {
                self.nn += nn;
                self.nn_rows += 1;
            }
            // The row at which the target is reached already belongs to the hovering.
            if st.target_reached_s.is_none() {
                self.flocking[0] += m.psi_scal;
                self.flocking[1] += m.psi_vel;
                self.flocking_rows += 1;
            }
        }
    }

    pub(crate) fn sums(&self) -> AverageSums {
        AverageSums {
            steady: self.steady,
            steady_rows: self.steady_rows,
            nn: self.nn,
            nn_rows: self.nn_rows,
            flocking: self.flocking,
            flocking_rows: self.flocking_rows,
        }
    }

    pub(crate) fn resumed(mut self, s: &AverageSums) -> Self {
        self.steady = s.steady;
        self.steady_rows = s.steady_rows;
        self.nn = s.nn;
        self.nn_rows = s.nn_rows;
        self.flocking = s.flocking;
        self.flocking_rows = s.flocking_rows;
        self
    }

    pub(crate) fn finish(&self, st: &mut RecordStats) {
        let mean = |sum: f64, n: u64| (n > 0).then(|| sum / n as f64);
        st.psi_scal_mean = mean(self.steady[0], self.steady_rows);
        st.psi_vel_mean = mean(self.steady[1], self.steady_rows);
        st.mean_nn_dist_mean = mean(self.nn, self.nn_rows);
        st.psi_scal_flocking_mean = mean(self.flocking[0], self.flocking_rows);
        st.psi_vel_flocking_mean = mean(self.flocking[1], self.flocking_rows);
    }
}

/// The running sums of the recorder's time averages (see `record`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AverageSums {
    pub steady: [f64; 2],
    pub steady_rows: u64,
    pub nn: f64,
    pub nn_rows: u64,
    pub flocking: [f64; 2],
    pub flocking_rows: u64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::stats::metrics_of;
    use swarm_model::aoi::AgeHistogram;
    use swarm_model::grid::SpatialGrid;

    fn snap(t: f64, pos: [[f64; 2]; 2], vel: [[f64; 2]; 2]) -> Snapshot {
        let v = |a: [f64; 2]| Vec3::new(a[0], a[1], 0.0);
        Snapshot {
            step: (t * 100.0) as u64,
            t,
            pos: pos.iter().map(|&p| v(p)).collect(),
            vel: vel.iter().map(|&x| v(x)).collect(),
            collisions: 0,
            aoi: AgeHistogram::default(),
            world: Default::default(),
            radio: Default::default(),
        }
    }

    #[test]
    fn flocking_state_means_stop_where_the_target_is_reached() {
        // Two agents, target at the origin, reached within 2 r_CoM = 10 m; averages from
        // t = 1. Rows (ψ_scal, ψ_vel): t=0 (1, 1) before the steady state; t=1
        // perpendicular (0, 1); t=2 antiparallel (-1, 2); t=3 both within 10 m, parallel
        // (1, 0.5): the target is reached, hovering; t=4 (1, 0.5).
        let far = [[50.0, 0.0], [60.0, 0.0]];
        let near = [[3.0, 0.0], [-4.0, 0.0]];
        let rows = [
            snap(0.0, far, [[1.0, 0.0], [1.0, 0.0]]),
            snap(1.0, far, [[1.0, 0.0], [0.0, 1.0]]),
            snap(2.0, far, [[2.0, 0.0], [-2.0, 0.0]]),
            snap(3.0, near, [[0.5, 0.0], [0.5, 0.0]]),
            snap(4.0, near, [[0.0, 0.5], [0.0, 0.5]]),
        ];
        let mut avg = Averages::new(1.0, 10.0);
        let mut st = RecordStats::default();
        let mut grid = SpatialGrid::new();
        for s in &rows {
            let m = metrics_of(s, 2, 8.0, &mut grid);
            avg.add(&mut st, s, &m, Vec3::zeros());
        }
        avg.finish(&mut st);
        assert_eq!(st.rows, 5);
        assert_eq!(st.target_reached_s, Some(3.0));
        // Flocking state: t = 1 and 2 only.
        assert_eq!(st.psi_scal_flocking_mean, Some(-0.5));
        assert_eq!(st.psi_vel_flocking_mean, Some(1.5));
        // Steady state: t = 1..4, hovering included.
        assert_eq!(st.psi_scal_mean, Some(0.25));
        assert_eq!(st.psi_vel_mean, Some(1.0));
        assert_eq!(st.min_dist_min, Some(7.0));
    }

    #[test]
    fn flocking_state_is_empty_when_the_flock_starts_at_the_target() {
        let near = [[3.0, 0.0], [-4.0, 0.0]];
        let mut avg = Averages::new(0.0, 10.0);
        let mut st = RecordStats::default();
        let mut grid = SpatialGrid::new();
        for t in [0.0, 1.0] {
            let s = snap(t, near, [[1.0, 0.0], [1.0, 0.0]]);
            let m = metrics_of(&s, 2, 8.0, &mut grid);
            avg.add(&mut st, &s, &m, Vec3::zeros());
        }
        avg.finish(&mut st);
        assert_eq!(st.target_reached_s, Some(0.0));
        assert_eq!(st.psi_scal_flocking_mean, None);
        assert_eq!(st.psi_scal_mean, Some(1.0));
    }
}
