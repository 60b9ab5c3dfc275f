//! The time averages of `summary.json` and their running sums: over the steady state
//! (`t >= record.steady_after`) and over the flocking state of target tracking (from
//! `steady_after` until the flock first has every agent within 2 r_CoM of the target),
//! the minimum distance of the whole run and when the target was reached, and the
//! steady-state means of the order parameters of Vásárhelyi et al. 2018 (clusters,
//! the arena, collisions; [`ConfinedSums`]).
//! Not for: writing rows (see `record`).

use crate::sim::stats::{ConfinedRow, Snapshot};
use serde::{Deserialize, Serialize};
use swarm_model::Vec3;
/// What the recorder accumulates for `summary.json`: `swarm_rundir`'s, which the
/// summary embeds.
pub use swarm_rundir::RecordStats;
use swarm_rundir::{ConfinedMeans, MetricsRow};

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
    confined: ConfinedSums,
}

/// The running sums of the steady-state means of Vásárhelyi et al. 2018's order
/// parameters: one term per recorded row with `t >= steady_after` (a row where a
/// quantity is undefined, such as the correlation within clusters when every agent is
/// alone, adds no term to its mean).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ConfinedSums {
    /// Steady rows with at least one agent, and the sums of the per-row fractions of N:
    /// the largest cluster, the isolated agents, the agents outside the arena.
    pub rows: u64,
    pub largest_frac: f64,
    pub isolated_frac: f64,
    pub outside_frac: f64,
    pub corr_within: f64,
    pub corr_within_rows: u64,
    pub close_pairs: f64,
    pub close_pairs_rows: u64,
    pub min_dist: f64,
    pub min_dist_rows: u64,
    /// Sum over the steady rows with an agent outside of the mean distance outside of the
    /// agents outside, and the number of those rows.
    pub outside_dist: f64,
    pub outside_dist_rows: u64,
    pub outside_dist_max: Option<f64>,
    /// Per agent: was it outside the arena at a steady row?
    pub ever_outside: Vec<bool>,
}

impl ConfinedSums {
    fn add(&mut self, m: &MetricsRow, c: &ConfinedRow) {
        if let Some(md) = m.min_dist {
            self.min_dist += md;
            self.min_dist_rows += 1;
        }
        if let Some(r) = c.close_pairs {
            self.close_pairs += r;
            self.close_pairs_rows += 1;
        }
        if let Some(r) = c.corr_within {
            self.corr_within += r;
            self.corr_within_rows += 1;
        }
        if c.agents == 0 {
            return;
        }
        let n = c.agents as f64;
        self.rows += 1;
        self.largest_frac += c.largest_cluster as f64 / n;
        self.isolated_frac += c.isolated as f64 / n;
        self.outside_frac += c.outside.len() as f64 / n;
        if self.ever_outside.len() < c.agents as usize {
            self.ever_outside.resize(c.agents as usize, false);
        }
        if !c.outside.is_empty() {
            let mut sum = 0.0;
            for &(i, d) in &c.outside {
                self.ever_outside[i as usize] = true;
                sum += d;
                self.outside_dist_max = Some(self.outside_dist_max.map_or(d, |x| x.max(d)));
            }
            self.outside_dist += sum / c.outside.len() as f64;
            self.outside_dist_rows += 1;
        }
    }

    fn finish(&self, st: &mut ConfinedMeans) {
        let mean = |sum: f64, n: u64| (n > 0).then(|| sum / n as f64);
        st.vel_corr_cluster_mean = mean(self.corr_within, self.corr_within_rows);
        st.largest_cluster_frac_mean = mean(self.largest_frac, self.rows);
        st.isolated_frac_mean = mean(self.isolated_frac, self.rows);
        st.outside_frac_mean = mean(self.outside_frac, self.rows);
        st.outside_ever_frac = (self.rows > 0).then(|| {
            let ever = self.ever_outside.iter().filter(|&&b| b).count();
            ever as f64 / self.ever_outside.len() as f64
        });
        // No agent outside at any steady row: 0 m outside, on average and at most.
        st.outside_dist_mean =
            mean(self.outside_dist, self.outside_dist_rows).or((self.rows > 0).then_some(0.0));
        st.outside_dist_max = self.outside_dist_max.or((self.rows > 0).then_some(0.0));
        st.collision_ratio_mean = mean(self.close_pairs, self.close_pairs_rows);
        st.min_dist_mean = mean(self.min_dist, self.min_dist_rows);
    }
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
            confined: ConfinedSums::default(),
        }
    }

    /// Takes one row `m` (and `c`) of the snapshot `s`, with the target at `trg`.
    pub(crate) fn add(
        &mut self,
        st: &mut RecordStats,
        s: &Snapshot,
        m: &MetricsRow,
        c: &ConfinedRow,
        trg: Vec3,
    ) {
        st.rows += 1;
        if let Some(md) = m.min_dist {
            let min = st.order.min_dist_min;
            st.order.min_dist_min = Some(min.map_or(md, |x: f64| x.min(md)));
        }
        if st.more.target_reached_s.is_none() {
            let r = self.reach_radius;
            if !s.pos.is_empty() && s.pos.iter().all(|p| (p - trg).norm() <= r) {
                st.more.target_reached_s = Some(s.t);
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
            self.confined.add(m, c);
            // The row at which the target is reached already belongs to the hovering.
            if st.more.target_reached_s.is_none() {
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
            confined: self.confined.clone(),
        }
    }

    pub(crate) fn resumed(mut self, s: &AverageSums) -> Self {
        self.steady = s.steady;
        self.steady_rows = s.steady_rows;
        self.nn = s.nn;
        self.nn_rows = s.nn_rows;
        self.flocking = s.flocking;
        self.flocking_rows = s.flocking_rows;
        self.confined = s.confined.clone();
        self
    }

    pub(crate) fn finish(&self, st: &mut RecordStats) {
        let mean = |sum: f64, n: u64| (n > 0).then(|| sum / n as f64);
        st.order.psi_scal_mean = mean(self.steady[0], self.steady_rows);
        st.order.psi_vel_mean = mean(self.steady[1], self.steady_rows);
        st.order.mean_nn_dist_mean = mean(self.nn, self.nn_rows);
        st.more.psi_scal_flocking_mean = mean(self.flocking[0], self.flocking_rows);
        st.more.psi_vel_flocking_mean = mean(self.flocking[1], self.flocking_rows);
        self.confined.finish(&mut st.more.confined);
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
    /// Absent from resume points of older versions.
    #[serde(default)]
    pub confined: ConfinedSums,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::stats::{confined_of, metrics_of, ConfinedParams};
    use swarm_model::aoi::AgeHistogram;
    use swarm_model::grid::SpatialGrid;

    /// r_c = 10 m, arena of side 100 (walls at ±50 m), collisions below 3 m.
    const PARAMS: ConfinedParams = ConfinedParams {
        dims: 2,
        range: 10.0,
        arena_size: 100.0,
        collision_distance: 3.0,
    };

    fn snap<const N: usize>(t: f64, pos: [[f64; 2]; N], vel: [[f64; 2]; N]) -> Snapshot {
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

    /// The statistics of `rows` averaged from `steady_after`, with the target at the
    /// origin (2 r_CoM = 10 m), as the recorder computes them row by row, and the sums
    /// behind them.
    fn averaged(steady_after: f64, rows: &[Snapshot]) -> (RecordStats, Averages) {
        let mut avg = Averages::new(steady_after, 10.0);
        let mut st = RecordStats::default();
        let mut grid = SpatialGrid::new();
        for s in rows {
            let m = metrics_of(s, 2, 8.0, &mut grid);
            let c = confined_of(s, &PARAMS, m.min_dist, &mut grid);
            avg.add(&mut st, s, &m, &c, Vec3::zeros());
        }
        avg.finish(&mut st);
        (st, avg)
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
        let (st, _) = averaged(1.0, &rows);
        assert_eq!(st.rows, 5);
        assert_eq!(st.more.target_reached_s, Some(3.0));
        // Flocking state: t = 1 and 2 only.
        assert_eq!(st.more.psi_scal_flocking_mean, Some(-0.5));
        assert_eq!(st.more.psi_vel_flocking_mean, Some(1.5));
        // Steady state: t = 1..4, hovering included.
        assert_eq!(st.order.psi_scal_mean, Some(0.25));
        assert_eq!(st.order.psi_vel_mean, Some(1.0));
        assert_eq!(st.order.min_dist_min, Some(7.0));
    }

    #[test]
    fn flocking_state_is_empty_when_the_flock_starts_at_the_target() {
        let near = [[3.0, 0.0], [-4.0, 0.0]];
        let rows = [0.0, 1.0].map(|t| snap(t, near, [[1.0, 0.0], [1.0, 0.0]]));
        let (st, _) = averaged(0.0, &rows);
        assert_eq!(st.more.target_reached_s, Some(0.0));
        assert_eq!(st.more.psi_scal_flocking_mean, None);
        assert_eq!(st.order.psi_scal_mean, Some(1.0));
    }

    #[test]
    fn the_order_parameters_of_vasarhelyi_2018_by_hand() {
        // Three agents, r_c = 10, walls at ±50, collisions below 3 m, means from t = 1.
        // t=0 (before the steady state): agent 1 is 150 m outside; it must count nowhere.
        // t=1: clusters {0,1} {2}; agent 2 is 2 m outside; no close pair; min 6 m;
        //      velocities (1,0) (0,1) (1,0): within clusters only pair 01, correlation 0.
        // t=2: one cluster; nobody outside; pairs 01 and 12 at 2 m are close (2 of 3);
        //      min 2 m; all parallel: correlation 1.
        // t=3: everyone alone (correlation undefined); agent 0 at (53,-54) is 5 m from
        //      the corner, agent 2 at (0,57) 7 m outside; min distance 57 m (1–2).
        let par = [[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]];
        let rows = [
            snap(0.0, [[0.0, 0.0], [0.0, 200.0], [4.0, 0.0]], par),
            snap(
                1.0,
                [[0.0, 0.0], [6.0, 0.0], [52.0, 0.0]],
                [[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
            ),
            snap(2.0, [[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]], par),
            snap(3.0, [[53.0, -54.0], [0.0, 0.0], [0.0, 57.0]], par),
        ];
        let (st, avg) = averaged(1.0, &rows);
        let near = |x: Option<f64>, want: f64| {
            let x = x.expect("a value");
            assert!((x - want).abs() < 1e-12, "{x} != {want}");
        };
        // Largest cluster 2/3, 3/3, 1/3 of N; isolated 1/3, 0, 3/3.
        near(st.more.confined.largest_cluster_frac_mean, 2.0 / 3.0);
        near(st.more.confined.isolated_frac_mean, 4.0 / 9.0);
        // Outside: 1/3, 0, 2/3 of N; agents 0 and 2 at some steady row, 1 never.
        near(st.more.confined.outside_frac_mean, 1.0 / 3.0);
        near(st.more.confined.outside_ever_frac, 2.0 / 3.0);
        // Mean distance outside at the rows with someone outside: 2 and (5 + 7) / 2.
        near(st.more.confined.outside_dist_mean, 4.0);
        near(st.more.confined.outside_dist_max, 7.0);
        // Correlation within clusters at t = 1 and 2 only.
        near(st.more.confined.vel_corr_cluster_mean, 0.5);
        near(st.more.confined.collision_ratio_mean, 2.0 / 9.0);
        near(st.more.confined.min_dist_mean, 65.0 / 3.0);
        // The minimum over the whole run: 2 m at t = 2.
        assert_eq!(st.order.min_dist_min, Some(2.0));
        // A recorder resumed from these sums (through a resume point's JSON) finishes
        // with the same figures.
        let json = serde_json::to_string(&avg.sums()).unwrap();
        let back: AverageSums = serde_json::from_str(&json).unwrap();
        assert_eq!(back, avg.sums());
        let mut resumed = RecordStats::default();
        Averages::new(1.0, 10.0).resumed(&back).finish(&mut resumed);
        assert_eq!(confined_figures(&resumed), confined_figures(&st));
        assert!(confined_figures(&st).iter().all(Option::is_some));
    }

    fn confined_figures(st: &RecordStats) -> [Option<f64>; 9] {
        [
            st.more.confined.vel_corr_cluster_mean,
            st.more.confined.largest_cluster_frac_mean,
            st.more.confined.isolated_frac_mean,
            st.more.confined.outside_frac_mean,
            st.more.confined.outside_ever_frac,
            st.more.confined.outside_dist_mean,
            st.more.confined.outside_dist_max,
            st.more.confined.collision_ratio_mean,
            st.more.confined.min_dist_mean,
        ]
    }

    #[test]
    fn a_flock_that_stays_inside_is_zero_metres_outside() {
        let (st, _) = averaged(
            0.0,
            &[snap(
                0.0,
                [[0.0, 0.0], [30.0, 0.0]],
                [[1.0, 0.0], [0.0, 1.0]],
            )],
        );
        assert_eq!(
            (
                st.more.confined.outside_frac_mean,
                st.more.confined.outside_ever_frac
            ),
            (Some(0.0), Some(0.0))
        );
        assert_eq!(
            (
                st.more.confined.outside_dist_mean,
                st.more.confined.outside_dist_max
            ),
            (Some(0.0), Some(0.0))
        );
        // Two agents 30 m apart with r_c = 10: both alone, no pair to correlate.
        assert_eq!(st.more.confined.isolated_frac_mean, Some(1.0));
        assert_eq!(st.more.confined.vel_corr_cluster_mean, None);
        // An older resume point without these sums reads with empty ones.
        let old = r#"{"steady":[1.0,2.0],"steady_rows":1,"nn":0.0,"nn_rows":0,
            "flocking":[0.0,0.0],"flocking_rows":0}"#;
        let sums: AverageSums = serde_json::from_str(old).unwrap();
        assert_eq!(sums.confined, ConfinedSums::default());
    }
}
