//! The recorder: a thread that turns world snapshots into `trajectory.csv` and
//! `metrics.csv` and accumulates the time averages of `summary.json` (over the steady
//! state, `t >= record.steady_after`, and over the flocking state of target tracking,
//! from `steady_after` until the flock reaches the target), and the age-of-information
//! histogram the world keeps (`AgeHistogram`, written to `aoi.csv`). The formats of the
//! files are `swarm_rundir`'s; the time averages are in `averages`.
//!
//! Lossless by construction: snapshots travel over a bounded channel, so the world
//! blocks rather than outrun its recorder. Numbers are written in Rust's shortest
//! round-trip form, so equal runs give byte-identical files. Not for: computing
//! anything the world has not already decided (collisions come with the snapshot).

use crate::run::averages::{AverageSums, Averages, RecordStats};
use crate::run::resume::ResumePoint;
use crate::sim::stats::{confined_of, metrics_of, ConfinedParams, Snapshot};
use crossbeam_channel::{bounded, Sender};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::thread::JoinHandle;
use swarm_model::aoi::AgeHistogram;
use swarm_model::grid::SpatialGrid;
use swarm_model::vecmath::arr;
use swarm_model::Config;
use swarm_rundir::{aoi, files, metrics, trajectory, TimeFormat};

struct Writer {
    traj: Option<BufWriter<File>>,
    metrics: BufWriter<File>,
    dims: usize,
    time: TimeFormat,
    cfg: Config,
    cell: f64,
    grid: SpatialGrid,
    confined: ConfinedParams,
    confined_grid: SpatialGrid,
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
            self.before_last = Some((traj, at(&self.metrics)?, self.avg.sums(), self.stats));
        }
        if let Some(w) = self.traj.as_mut() {
            trajectory::write_instant(w, self.time, s.t, &s.pos, &s.vel)?;
        }
        let m = metrics_of(s, self.dims, self.cell, &mut self.grid);
        metrics::write_row(&mut self.metrics, self.time, &m)?;
        let c = confined_of(s, &self.confined, m.min_dist, &mut self.confined_grid);
        self.avg
            .add(&mut self.stats, s, &m, &c, self.cfg.target_at(s.t));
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
                stats: *stats,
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
        self.stats.more.age_of_information_s = self.aoi.stats(|k| cfg.time_of(k));
        let mut w = BufWriter::new(File::create(&self.aoi_path)?);
        aoi::write(&mut w, &self.aoi, |k| cfg.time_of(k))?;
        w.flush()?;
        Ok(self.stats)
    }
}

/// Why recording failed. What was written before stays on disk.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// A file of the run directory could not be created (or, resuming, reopened).
    #[error("cannot open {}", path.display())]
    Open {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Writing or flushing the run directory failed (disk full, directory gone).
    #[error("cannot write the run directory")]
    Write(#[source] std::io::Error),
    /// The recorder thread could not be started.
    #[error("cannot start the recorder thread")]
    Thread(#[source] std::io::Error),
    /// The recorder thread is gone (it stopped on a write error, reported by `finish`).
    #[error("the recorder thread stopped (disk full?)")]
    Stopped,
    /// The recorder thread panicked (a bug).
    #[error("the recorder thread panicked")]
    Panicked,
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
    pub fn start(dir: &Path, cfg: &Config) -> Result<Recorder, RecordError> {
        Recorder::start_with(dir, cfg, false, None)
    }

    /// [`start`](Self::start), writing resume points if `write_resume`, and continuing
    /// the files of `resume` (truncated to its lengths, no new headers) if given.
    pub fn start_with(
        dir: &Path,
        cfg: &Config,
        write_resume: bool,
        resume: Option<&ResumePoint>,
    ) -> Result<Recorder, RecordError> {
        let create = |name: &str| -> Result<BufWriter<File>, RecordError> {
            let path = dir.join(name);
            let f = match resume {
                None => File::create(&path),
                Some(p) => {
                    let keep = if name == files::METRICS {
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
            .map_err(|source| RecordError::Open { path, source })?;
            Ok(BufWriter::with_capacity(1 << 20, f))
        };
        let mut traj = if cfg.record_every().is_some() {
            Some(create(files::TRAJECTORY)?)
        } else {
            None
        };
        let mut metrics_w = create(files::METRICS)?;
        let io = RecordError::Write;
        if resume.is_none() {
            if let Some(w) = traj.as_mut() {
                trajectory::write_header(w).map_err(io)?;
            }
            metrics::write_header(&mut metrics_w).map_err(io)?;
        }
        let mut avg = Averages::new(cfg.record.steady_after, 2.0 * cfg.target.r_com);
        let mut stats = RecordStats::default();
        let mut aoi = AgeHistogram::default();
        if let Some(p) = resume {
            avg = avg.resumed(&p.sums);
            stats = p.stats;
            aoi = p.aoi.clone();
        }
        let every = cfg
            .record_every()
            .unwrap_or_else(|| ((cfg.robot.sensor_period / cfg.clock.dt).round() as u64).max(1));
        let mut w = Writer {
            traj,
            metrics: metrics_w,
            dims: cfg.dims(),
            time: TimeFormat::for_step(cfg.clock.dt),
            cfg: cfg.clone(),
            cell: cfg.flocking.r0.max(cfg.metrics.collision_distance).max(1.0),
            grid: SpatialGrid::new(),
            confined: ConfinedParams::of(cfg),
            confined_grid: SpatialGrid::new(),
            avg,
            aoi,
            aoi_path: dir.join(files::AOI),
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
                    // On an error the writer is dropped, and dropping it flushes every
                    // file that still takes writes: what was taken is kept.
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
            .map_err(RecordError::Thread)?;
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
    pub fn record(&self, s: Snapshot) -> Result<(), RecordError> {
        let tx = self.tx.as_ref().expect("recorder still open");
        tx.send(s).map_err(|_| RecordError::Stopped)
    }

    /// Flushes everything and returns the accumulated statistics.
    pub fn finish(mut self) -> Result<RecordStats, RecordError> {
        drop(self.tx.take());
        let h = self.handle.take().expect("recorder not finished twice");
        h.join()
            .map_err(|_| RecordError::Panicked)?
            .map_err(RecordError::Write)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::radio::RadioStats;
    use crate::sim::stats::WorldStats;
    use swarm_model::Vec3;

    fn config(agents: u32) -> Config {
        let mut c = Config::default();
        c.agents = agents;
        c.duration = 1000.0;
        c
    }

    fn snapshot(step: u64, agents: usize) -> Snapshot {
        let t = step as f64 * 0.01;
        Snapshot {
            step,
            t,
            pos: (0..agents)
                .map(|i| Vec3::new(i as f64 * 10.0, t, 0.0))
                .collect(),
            vel: vec![Vec3::new(1.0, 0.0, 0.0); agents],
            collisions: 0,
            aoi: AgeHistogram::default(),
            world: WorldStats::default(),
            radio: RadioStats::default(),
        }
    }

    #[test]
    fn a_slow_reader_loses_nothing_the_world_waits_for_it() {
        // trajectory.csv is a FIFO read by a deliberately slow reader: the bounded
        // channel fills and `record` blocks, but every row arrives, in order.
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join(files::TRAJECTORY);
        let ok = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(ok.success());
        let reader = std::thread::spawn(move || {
            use std::io::Read;
            let mut f = File::open(&fifo).unwrap();
            let (mut text, mut buf) = (Vec::new(), [0u8; 4096]);
            loop {
                let n = f.read(&mut buf).unwrap();
                if n == 0 {
                    break text;
                }
                text.extend_from_slice(&buf[..n]);
                std::thread::sleep(std::time::Duration::from_micros(300));
            }
        });
        let (agents, rows) = (50, 400u64);
        let cfg = config(agents as u32);
        let rec = Recorder::start(dir.path(), &cfg).unwrap();
        for k in 0..rows {
            rec.record(snapshot(k * rec.every(), agents)).unwrap();
        }
        let stats = rec.finish().unwrap();
        let text = String::from_utf8(reader.join().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(stats.rows, rows);
        assert_eq!(lines.len() as u64, 1 + rows * agents as u64);
        // Rows in order: instant k, agent i at line 1 + k·agents + i.
        for k in [0, 1, rows / 2, rows - 1] {
            for i in [0, agents - 1] {
                let line = lines[1 + k as usize * agents + i];
                let t = TimeFormat::for_step(0.01).show(k as f64 * rec_every(&cfg) as f64 * 0.01);
                assert!(line.starts_with(&format!("{t},{i},")), "{line}");
            }
        }
    }

    fn rec_every(cfg: &Config) -> u64 {
        cfg.record_every().unwrap()
    }

    #[test]
    fn a_full_disk_is_a_clear_error_and_the_other_file_keeps_its_rows() {
        // metrics.csv is /dev/full: the first flush fails with ENOSPC. The error says
        // so, and the trajectory rows taken before it are on disk.
        let dir = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink("/dev/full", dir.path().join(files::METRICS)).unwrap();
        let cfg = config(3);
        let rec = Recorder::start(dir.path(), &cfg).unwrap();
        let mut refused = None;
        // metrics.csv buffers 1 MiB (about 21 000 rows) before its first write fails.
        for k in 0..200_000u64 {
            if let Err(e) = rec.record(snapshot(k * rec.every(), 3)) {
                refused = Some((k, e));
                break;
            }
        }
        let e = rec.finish().unwrap_err();
        assert!(matches!(e, RecordError::Write(_)), "{e:?}");
        let msg = swarm_ipc::chain(&e);
        assert!(
            msg.contains("cannot write the run directory: caused by No space left"),
            "{msg}"
        );
        let (k, e) = refused.expect("the recorder stops taking snapshots once it failed");
        assert!(matches!(e, RecordError::Stopped), "{e:?}");
        let traj = std::fs::read_to_string(dir.path().join(files::TRAJECTORY)).unwrap();
        let rows = traj.lines().count() as u64 - 1;
        // The rows of every snapshot the recorder took before it failed are there, whole:
        // it took all but the ones still queued (the channel holds 64) when it stopped,
        // so at least k − 65 instants of 3 rows. (Dropping the failed writer flushes the
        // trajectory's buffer, up to 1 MiB or ~14 000 instants, which would be lost else.)
        assert!(traj.ends_with('\n'));
        assert_eq!(rows % 3, 0, "{rows} rows");
        let instants = rows / 3;
        assert!(
            instants + 65 >= k && instants <= k,
            "{instants} instants on disk, {k} sent"
        );
    }

    #[test]
    fn a_vanished_run_directory_is_a_clear_error_at_start() {
        let dir = tempfile::tempdir().unwrap();
        let gone = dir.path().join("gone");
        let e = Recorder::start(&gone, &config(2)).map(|_| ()).unwrap_err();
        assert!(matches!(e, RecordError::Open { .. }), "{e:?}");
        assert!(e.to_string().contains("gone/trajectory.csv"), "{e}");
    }
}
