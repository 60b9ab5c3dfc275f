//! The recorder: a thread that turns world snapshots into `trajectory.csv` and
//! `metrics.csv` and accumulates the time averages of `summary.json` (over the steady
//! state, `t >= record.steady_after`, and over the flocking state of target tracking,
//! from `steady_after` until the flock reaches the target), and the age-of-information
//! histogram the world keeps ([`AgeHistogram`], written to `aoi.csv`).
//!
//! Lossless by construction: snapshots travel over a bounded channel, so the world
//! blocks rather than outrun its recorder. Numbers are written in Rust's shortest
//! round-trip form, so equal runs give byte-identical files. Not for: computing
//! anything the world has not already decided (collisions come with the snapshot).

use crate::resume::{AverageSums, ResumePoint};
use crossbeam_channel::{bounded, Sender};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::thread::JoinHandle;
use swarm_model::grid::SpatialGrid;
use swarm_model::order::{psi_scal, psi_vel, spacing};
use swarm_model::vecmath::arr;
use swarm_model::{Config, Vec3};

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
    pub world: crate::world::WorldStats,
    pub radio: crate::radio::RadioStats,
}

/// Most age bins (steps) kept one by one; older ages are counted in `overflow`.
pub const AGE_BINS: usize = 1 << 16;

/// The age of the information agents used, in world steps (exact, so that equal runs
/// give equal histograms): for every committed command, per sender, the newest radio
/// message of the sense sample it answers; its age is the step at which the command takes
/// effect minus the step at which the message was emitted (its sender's tick). It sums
/// the injected delay (`radio.delay`, `radio.jitter`), the wait for the recipient's next
/// tick (clock phase, drift, jitter) and, in realtime, the OS latency of both agents'
/// answers. A held message that an agent reuses because no newer one arrived is not
/// counted again.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AgeHistogram {
    /// `counts[k]`: ages of `k` steps (`k < AGE_BINS`); grows to the largest age seen.
    pub counts: Vec<u64>,
    /// Ages of `AGE_BINS` steps or more.
    pub overflow: u64,
    pub total: u64,
    pub sum_steps: u64,
    pub max_steps: u64,
}

/// Age-of-information statistics (s) for `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AgeStats {
    /// Messages counted.
    pub count: u64,
    pub mean: f64,
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub max: f64,
}

impl AgeHistogram {
    /// Counts one age of `steps` world steps.
    pub fn add(&mut self, steps: u64) {
        if (steps as usize) < AGE_BINS {
            let k = steps as usize;
            if self.counts.len() <= k {
                self.counts.resize(k + 1, 0);
            }
            self.counts[k] += 1;
        } else {
            self.overflow += 1;
        }
        self.total += 1;
        self.sum_steps += steps;
        self.max_steps = self.max_steps.max(steps);
    }

    /// The `q`-quantile in steps, nearest rank (the smallest age with at least
    /// `ceil(q · total)` ages at or below it); an overflowed rank reports the maximum.
    /// `None` when empty.
    pub fn quantile_steps(&self, q: f64) -> Option<u64> {
        if self.total == 0 {
            return None;
        }
        let rank = ((q * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0;
        for (k, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return Some(k as u64);
            }
        }
        Some(self.max_steps)
    }

    /// Mean, percentiles and maximum in seconds; `secs` turns steps into seconds
    /// (`Config::time_of`). `None` when no message was counted.
    pub fn stats(&self, secs: impl Fn(u64) -> f64) -> Option<AgeStats> {
        let q = |x| secs(self.quantile_steps(x).unwrap_or(0));
        (self.total > 0).then(|| AgeStats {
            count: self.total,
            mean: secs(1) * self.sum_steps as f64 / self.total as f64,
            p50: q(0.50),
            p90: q(0.90),
            p99: q(0.99),
            max: secs(self.max_steps),
        })
    }

    /// `aoi.csv`: `age_s,count` for every non-empty bin, then `overflow` if any.
    fn write_csv(&self, w: &mut impl Write, secs: impl Fn(u64) -> f64) -> std::io::Result<()> {
        writeln!(w, "{AOI_HEADER}")?;
        for (k, &c) in self.counts.iter().enumerate() {
            if c > 0 {
                writeln!(w, "{},{c}", secs(k as u64))?;
            }
        }
        if self.overflow > 0 {
            writeln!(w, "overflow,{}", self.overflow)?;
        }
        Ok(())
    }
}

/// Header of `trajectory.csv`.
pub const TRAJECTORY_HEADER: &str = "t,agent,x,y,z,vx,vy,vz";
/// Header of `metrics.csv`.
pub const METRICS_HEADER: &str = "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions";
/// Header of `aoi.csv`.
pub const AOI_HEADER: &str = "age_s,count";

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
struct Averages {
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
    fn new(steady_after: f64, reach_radius: f64) -> Self {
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
    fn add(&mut self, st: &mut RecordStats, s: &Snapshot, m: &MetricsRow, trg: Vec3) {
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

    fn sums(&self) -> AverageSums {
        AverageSums {
            steady: self.steady,
            steady_rows: self.steady_rows,
            nn: self.nn,
            nn_rows: self.nn_rows,
            flocking: self.flocking,
            flocking_rows: self.flocking_rows,
        }
    }

    fn resumed(mut self, s: &AverageSums) -> Self {
        self.steady = s.steady;
        self.steady_rows = s.steady_rows;
        self.nn = s.nn;
        self.nn_rows = s.nn_rows;
        self.flocking = s.flocking;
        self.flocking_rows = s.flocking_rows;
        self
    }

    fn finish(&self, st: &mut RecordStats) {
        let mean = |sum: f64, n: u64| (n > 0).then(|| sum / n as f64);
        st.psi_scal_mean = mean(self.steady[0], self.steady_rows);
        st.psi_vel_mean = mean(self.steady[1], self.steady_rows);
        st.mean_nn_dist_mean = mean(self.nn, self.nn_rows);
        st.psi_scal_flocking_mean = mean(self.flocking[0], self.flocking_rows);
        st.psi_vel_flocking_mean = mean(self.flocking[1], self.flocking_rows);
    }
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
    cfg: Config,
    cell: f64,
    grid: SpatialGrid,
    avg: Averages,
    /// The world's age histogram as of the last snapshot.
    aoi: AgeHistogram,
    aoi_path: std::path::PathBuf,
    stats: RecordStats,
    /// Where resume points go (with `--world-restart`), and the last row written.
    resume_dir: Option<std::path::PathBuf>,
    last: Option<Snapshot>,
    /// The files' lengths and the sums just before the last row was written: a world
    /// restarted at the last row's step writes that row again.
    before_last: Option<(Option<u64>, u64, AverageSums, RecordStats)>,
}

impl Writer {
    fn write(&mut self, s: &Snapshot) -> std::io::Result<()> {
        if self.resume_dir.is_some() {
            let at = |w: &BufWriter<File>| -> std::io::Result<u64> {
                Ok(w.get_ref().metadata()?.len() + w.buffer().len() as u64)
            };
            let traj = match self.traj.as_ref() {
                Some(w) => Some(at(w)?),
                None => None,
            };
            self.before_last = Some((
                traj,
                at(&self.metrics)?,
                self.avg.sums(),
                self.stats.clone(),
            ));
        }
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
        self.avg
            .add(&mut self.stats, s, &m, self.cfg.target_at(s.t));
        self.aoi.clone_from(&s.aoi);
        Ok(())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if let Some(w) = self.traj.as_mut() {
            w.flush()?;
        }
        self.metrics.flush()?;
        if let (Some(dir), Some(s), Some((traj, metrics, sums, stats))) =
            (&self.resume_dir, &self.last, &self.before_last)
        {
            let p = ResumePoint {
                step: s.step,
                t: s.t,
                pos: s.pos.iter().map(arr).collect(),
                vel: s.vel.iter().map(arr).collect(),
                collisions: s.collisions,
                aoi: s.aoi.clone(),
                world: s.world,
                radio: s.radio,
                sums: sums.clone(),
                stats: stats.clone(),
                trajectory_bytes: *traj,
                metrics_bytes: *metrics,
            };
            p.write(dir)?;
        }
        Ok(())
    }

    fn finish(mut self) -> std::io::Result<RecordStats> {
        self.flush()?;
        self.avg.finish(&mut self.stats);
        let cfg = &self.cfg;
        self.stats.age_of_information_s = self.aoi.stats(|k| cfg.time_of(k));
        let mut w = BufWriter::new(File::create(&self.aoi_path)?);
        self.aoi.write_csv(&mut w, |k| cfg.time_of(k))?;
        w.flush()?;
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
        Recorder::start_with(dir, cfg, false, None)
    }

    /// [`start`](Self::start), writing resume points if `write_resume`, and continuing
    /// the files of `resume` (truncated to its lengths, no new headers) if given.
    pub fn start_with(
        dir: &Path,
        cfg: &Config,
        write_resume: bool,
        resume: Option<&ResumePoint>,
    ) -> Result<Recorder, String> {
        let create = |name: &str| -> Result<BufWriter<File>, String> {
            let path = dir.join(name);
            let f = match resume {
                None => File::create(&path),
                Some(p) => {
                    let keep = if name == "metrics.csv" {
                        Some(p.metrics_bytes)
                    } else {
                        p.trajectory_bytes
                    };
                    std::fs::OpenOptions::new()
                        .write(true)
                        .open(&path)
                        .and_then(|mut f| {
                            use std::io::Seek;
                            let keep = keep.ok_or_else(|| {
                                std::io::Error::other("the resume point has no length for it")
                            })?;
                            f.set_len(keep)?;
                            f.seek(std::io::SeekFrom::End(0))?;
                            Ok(f)
                        })
                }
            }
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
            Ok(BufWriter::with_capacity(1 << 20, f))
        };
        let mut traj = if cfg.record_every().is_some() {
            Some(create("trajectory.csv")?)
        } else {
            None
        };
        let mut metrics = create("metrics.csv")?;
        let io = |e: std::io::Error| format!("cannot write the run directory: {e}");
        if resume.is_none() {
            if let Some(w) = traj.as_mut() {
                writeln!(w, "{TRAJECTORY_HEADER}").map_err(io)?;
            }
            writeln!(metrics, "{METRICS_HEADER}").map_err(io)?;
        }
        let mut avg = Averages::new(cfg.record.steady_after, 2.0 * cfg.target.r_com);
        let mut stats = RecordStats::default();
        let mut aoi = AgeHistogram::default();
        if let Some(p) = resume {
            avg = avg.resumed(&p.sums);
            stats = p.stats.clone();
            aoi = p.aoi.clone();
        }
        let every = cfg
            .record_every()
            .unwrap_or_else(|| ((cfg.robot.sensor_period / cfg.clock.dt).round() as u64).max(1));
        let mut w = Writer {
            traj,
            metrics,
            dims: cfg.dims(),
            decimals: time_decimals(cfg.clock.dt),
            cfg: cfg.clone(),
            cell: cfg.flocking.r0.max(cfg.metrics.collision_distance).max(1.0),
            grid: SpatialGrid::new(),
            avg,
            aoi,
            aoi_path: dir.join("aoi.csv"),
            stats,
            resume_dir: write_resume.then(|| dir.to_path_buf()),
            last: None,
            before_last: None,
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
                    if w.resume_dir.is_some() {
                        w.last = Some(s);
                    }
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

    #[test]
    fn age_histogram_percentiles_by_hand() {
        let mut h = AgeHistogram::default();
        assert_eq!(h.stats(|k| k as f64), None);
        // 100 ages: 90 of 100 steps, 9 of 120, 1 of 150.
        for _ in 0..90 {
            h.add(100);
        }
        for _ in 0..9 {
            h.add(120);
        }
        h.add(150);
        let s = h.stats(|k| k as f64 / 100.0).unwrap();
        assert_eq!(s.count, 100);
        assert_eq!((s.p50, s.p90, s.p99, s.max), (1.0, 1.0, 1.2, 1.5));
        assert!((s.mean - 1.023).abs() < 1e-12, "mean {}", s.mean);
        let mut csv = Vec::new();
        h.write_csv(&mut csv, |k| k as f64 / 100.0).unwrap();
        assert_eq!(
            String::from_utf8(csv).unwrap(),
            "age_s,count\n1,90\n1.2,9\n1.5,1\n"
        );
        // Beyond the dense bins: counted as overflow, the maximum stays exact.
        h.add(AGE_BINS as u64 + 5);
        assert_eq!(h.overflow, 1);
        assert_eq!(h.quantile_steps(1.0), Some(AGE_BINS as u64 + 5));
        assert_eq!(h.counts.len(), 151);
    }

    #[test]
    fn time_decimals_by_dt() {
        assert_eq!(time_decimals(0.01), 2);
        assert_eq!(time_decimals(0.1), 1);
        assert_eq!(time_decimals(1.0), 0);
        assert_eq!(time_decimals(0.005), 3);
        assert_eq!(time_decimals(0.25), 2);
    }
}
