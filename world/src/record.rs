//! The recorder: a thread that turns world snapshots into `trajectory.csv` and
//! `metrics.csv` and accumulates the time averages of `summary.json`.
//!
//! Lossless by construction: snapshots travel over a bounded channel, so the world
//! blocks rather than outrun its recorder. Numbers are written in Rust's shortest
//! round-trip form, so equal runs give byte-identical files. Not for: computing
//! anything the world has not already decided (collisions come with the snapshot).

use crossbeam_channel::{bounded, Sender};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::thread::JoinHandle;
use swarm_common::grid::SpatialGrid;
use swarm_common::order::{psi_scal, psi_vel, spacing};
use swarm_common::{Config, Vec3};

/// The true state of the flock at one recorded instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub step: u64,
    pub t: f64,
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    /// Collisions counted up to this instant.
    pub collisions: u64,
}

/// Header of `trajectory.csv`.
pub const TRAJECTORY_HEADER: &str = "t,agent,x,y,z,vx,vy,vz";
/// Header of `metrics.csv`.
pub const METRICS_HEADER: &str = "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions";

/// One row of `metrics.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsRow {
    pub t: f64,
    pub psi_scal: f64,
    pub psi_vel: f64,
    /// `None` with fewer than two agents (written as an empty field).
    pub min_dist: Option<f64>,
    pub mean_nn_dist: Option<f64>,
    pub collisions: u64,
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
}

/// Decimal places that print every multiple of `dt` exactly (e.g. 2 for 0.01).
fn time_decimals(dt: f64) -> usize {
    for d in 0..=9 {
        let scaled = dt * 10f64.powi(d as i32);
        if (scaled - scaled.round()).abs() < 1e-9 * scaled.max(1.0) {
            return d;
        }
    }
    9
}

struct Writer {
    traj: Option<BufWriter<File>>,
    metrics: BufWriter<File>,
    dims: usize,
    decimals: usize,
    steady_after: f64,
    cfg: Config,
    /// 2 r_CoM: the end of the flocking state (Section 5.2).
    reach_radius: f64,
    cell: f64,
    grid: SpatialGrid,
    sums: [f64; 3],
    steady_rows: u64,
    nn_rows: u64,
    stats: RecordStats,
}

impl Writer {
    fn write(&mut self, s: &Snapshot) -> std::io::Result<()> {
        let d = self.decimals;
        if let Some(w) = self.traj.as_mut() {
            for (i, (p, v)) in s.pos.iter().zip(&s.vel).enumerate() {
                writeln!(
                    w,
                    "{:.d$},{i},{},{},{},{},{},{}",
                    s.t, p.x, p.y, p.z, v.x, v.y, v.z
                )?;
            }
        }
        let m = metrics_of(s, self.dims, self.cell, &mut self.grid);
        let opt = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
        writeln!(
            self.metrics,
            "{:.d$},{},{},{},{},{}",
            m.t,
            m.psi_scal,
            m.psi_vel,
            opt(m.min_dist),
            opt(m.mean_nn_dist),
            m.collisions
        )?;
        let st = &mut self.stats;
        st.rows += 1;
        if let Some(md) = m.min_dist {
            st.min_dist_min = Some(st.min_dist_min.map_or(md, |x: f64| x.min(md)));
        }
        if s.t >= self.steady_after - 1e-9 {
            self.sums[0] += m.psi_scal;
            self.sums[1] += m.psi_vel;
            self.steady_rows += 1;
            if let Some(nn) = m.mean_nn_dist {
                self.sums[2] += nn;
                self.nn_rows += 1;
            }
        }
        if st.target_reached_s.is_none() {
            let (trg, r) = (self.cfg.target_at(s.t), self.reach_radius);
            if !s.pos.is_empty() && s.pos.iter().all(|p| (p - trg).norm() <= r) {
                st.target_reached_s = Some(s.t);
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if let Some(w) = self.traj.as_mut() {
            w.flush()?;
        }
        self.metrics.flush()
    }

    fn finish(mut self) -> std::io::Result<RecordStats> {
        self.flush()?;
        if self.steady_rows > 0 {
            let n = self.steady_rows as f64;
            self.stats.psi_scal_mean = Some(self.sums[0] / n);
            self.stats.psi_vel_mean = Some(self.sums[1] / n);
        }
        if self.nn_rows > 0 {
            self.stats.mean_nn_dist_mean = Some(self.sums[2] / self.nn_rows as f64);
        }
        Ok(self.stats)
    }
}

/// A running recorder thread.
pub struct Recorder {
    tx: Option<Sender<Snapshot>>,
    handle: Option<JoinHandle<std::io::Result<RecordStats>>>,
    every: u64,
}

impl Recorder {
    /// Starts recording into `dir`. Rows are taken every `record.interval`; with
    /// `record.interval = 0` there is no trajectory and metrics rows come every
    /// `robot.sensor_period`.
    pub fn start(dir: &Path, cfg: &Config) -> Result<Recorder, String> {
        let create = |name: &str| -> Result<BufWriter<File>, String> {
            let path = dir.join(name);
            let f = File::create(&path)
                .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            Ok(BufWriter::with_capacity(1 << 20, f))
        };
        let mut traj = if cfg.record_every().is_some() {
            Some(create("trajectory.csv")?)
        } else {
            None
        };
        let mut metrics = create("metrics.csv")?;
        let io = |e: std::io::Error| format!("cannot write the run directory: {e}");
        if let Some(w) = traj.as_mut() {
            writeln!(w, "{TRAJECTORY_HEADER}").map_err(io)?;
        }
        writeln!(metrics, "{METRICS_HEADER}").map_err(io)?;
        let every = cfg
            .record_every()
            .unwrap_or_else(|| ((cfg.robot.sensor_period / cfg.clock.dt).round() as u64).max(1));
        let mut w = Writer {
            traj,
            metrics,
            dims: cfg.dims(),
            decimals: time_decimals(cfg.clock.dt),
            steady_after: cfg.record.steady_after,
            cfg: cfg.clone(),
            reach_radius: 2.0 * cfg.target.r_com,
            cell: cfg.flocking.r0.max(cfg.metrics.collision_distance).max(1.0),
            grid: SpatialGrid::new(),
            sums: [0.0; 3],
            steady_rows: 0,
            nn_rows: 0,
            stats: RecordStats::default(),
        };
        let (tx, rx) = bounded::<Snapshot>(64);
        let handle = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                // Flush whenever the world pauses (realtime runs, the end of a lockstep
                // burst), at most 5 times a second: a killed world loses little.
                let mut flushed = std::time::Instant::now();
                for s in rx.iter() {
                    w.write(&s)?;
                    if rx.is_empty() && flushed.elapsed() >= std::time::Duration::from_millis(200) {
                        w.flush()?;
                        flushed = std::time::Instant::now();
                    }
                }
                w.finish()
            })
            .map_err(|e| format!("cannot start the recorder thread: {e}"))?;
        Ok(Recorder {
            tx: Some(tx),
            handle: Some(handle),
            every,
        })
    }

    /// Steps between rows.
    pub fn every(&self) -> u64 {
        self.every
    }

    /// Whether step `k` is recorded.
    pub fn is_due(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }

    /// Hands one snapshot to the recorder thread (blocks while it is behind).
    pub fn record(&self, s: Snapshot) -> Result<(), String> {
        let tx = self.tx.as_ref().expect("recorder still open");
        tx.send(s)
            .map_err(|_| "the recorder thread stopped (disk full?)".to_string())
    }

    /// Flushes everything and returns the accumulated statistics.
    pub fn finish(mut self) -> Result<RecordStats, String> {
        drop(self.tx.take());
        let h = self.handle.take().expect("recorder not finished twice");
        h.join()
            .map_err(|_| "the recorder thread panicked".to_string())?
            .map_err(|e| format!("cannot write the run directory: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_decimals_by_dt() {
        assert_eq!(time_decimals(0.01), 2);
        assert_eq!(time_decimals(0.1), 1);
        assert_eq!(time_decimals(1.0), 0);
        assert_eq!(time_decimals(0.005), 3);
        assert_eq!(time_decimals(0.25), 2);
    }
}
