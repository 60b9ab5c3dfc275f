//! The health probe of a soak: every `--sample` seconds it asks the world for a
//! `Health` report and records it, with the memory and file descriptors of the run's
//! processes (from `/proc`) and its shared memory (from `/dev/shm`), as a row of
//! `soak.csv` and a progress line.
//! Not for: the format of `soak.csv` (see `rundir::soak_csv`) or judging the samples
//! (see `verdict`).

use super::args::SoakArgs;
use crate::error::Result;
use anyhow::Context;
use std::io::{IsTerminal, Write};
use std::os::unix::fs::MetadataExt;
use std::path::Path;
use std::time::Duration;
use swarm_ipc::{self as ipc, RunId};
use swarm_launch::Run;
use swarm_launch::{Sample, SOAK_HEADER};
use swarm_model::Config;
use swarm_world::Health;

/// Resident set size of a process (kB), from `/proc/<pid>/statm`.
pub fn rss_kb(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/statm")).ok()?;
    let pages: u64 = s.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * ipc::sys::page_size() / 1024)
}

/// A `kB` field of `/proc/<pid>/status`, e.g. `RssAnon:`.
pub fn status_kb(pid: u32, field: &str) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    line[field.len()..].split_whitespace().next()?.parse().ok()
}

/// Open file descriptors of a process.
pub fn fd_count(pid: u32) -> Option<u64> {
    Some(std::fs::read_dir(format!("/proc/{pid}/fd")).ok()?.count() as u64)
}

/// Bytes allocated and files of a run's shared memory (its `/dev/shm` entries, with the
/// iceoryx2 root directory walked).
pub fn shm_usage(run: &RunId) -> (u64, u64) {
    fn walk(p: &Path, bytes: &mut u64, files: &mut u64) {
        let Ok(m) = std::fs::symlink_metadata(p) else {
            return;
        };
        if m.is_dir() {
            if let Ok(d) = std::fs::read_dir(p) {
                for e in d.flatten() {
                    walk(&e.path(), bytes, files);
                }
            }
        } else {
            *bytes += m.blocks() * 512;
            *files += 1;
        }
    }
    let (mut bytes, mut files) = (0, 0);
    for e in ipc::files_of(run).entries {
        walk(&e, &mut bytes, &mut files);
    }
    (bytes, files)
}

/// A reaped-or-not child that has exited but not been waited for still shows in /proc.
pub(super) fn is_zombie(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| {
            s.rsplit_once(')')
                .map(|(_, r)| r.trim_start().starts_with('Z'))
        })
        .unwrap_or(false)
}

/// The faults so far, for the progress line: kills, kills flying again, stalls.
#[derive(Debug, Clone, Copy)]
pub(super) struct FaultCounts {
    pub(super) kills: usize,
    pub(super) kills_back: usize,
    pub(super) stalls: usize,
}

/// The health sampler of one soak.
pub(super) struct Probe {
    sample_every: Duration,
    next_sample: Duration,
    /// Wall duration of the run.
    wall: Duration,
    quiet: bool,
    tty: bool,
    csv: std::fs::File,
    pub(super) samples: Vec<Sample>,
    last_counts: (u64, u64),
}

impl Probe {
    /// A probe writing `dir/soak.csv` (created now, with its header).
    pub(super) fn new(args: &SoakArgs, cfg: &Config, dir: &Path) -> Result<Probe> {
        let path = dir.join(swarm_rundir::files::SOAK_CSV);
        let mut csv = std::fs::File::create(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        writeln!(csv, "{SOAK_HEADER}")
            .with_context(|| format!("cannot write {}", path.display()))?;
        let d = |s: f64| Duration::from_secs_f64(s);
        Ok(Probe {
            sample_every: d(args.sample),
            next_sample: Duration::ZERO,
            wall: d(cfg.duration / cfg.clock.speed),
            quiet: args.quiet,
            tty: std::io::stderr().is_terminal(),
            csv,
            samples: Vec::new(),
            last_counts: (0, 0),
        })
    }

    /// Whether a sample is due `now` (wall time since the run began); if so, the next
    /// one is scheduled.
    pub(super) fn due(&mut self, now: Duration) -> bool {
        if now >= self.next_sample {
            self.next_sample += self.sample_every;
            return true;
        }
        false
    }

    /// Records the world's `health` report as the sample at `wall_s` (since the run
    /// began): a row of `soak.csv` and, unless `--quiet`, a progress line on stderr
    /// that also counts the faults so far.
    pub(super) fn record(
        &mut self,
        run: &Run<'_>,
        health: Health,
        wall_s: f64,
        faults: FaultCounts,
    ) {
        let world_pid = run.world_pid();
        let me = std::process::id();
        let mut agents_sum = 0;
        let mut agents_max = 0;
        let mut running = 0;
        let mut fds = fd_count(world_pid).unwrap_or(0) + fd_count(me).unwrap_or(0);
        for id in 0..run.agents() {
            if let Some(pid) = run.agent_pid(id) {
                running += 1;
                let r = rss_kb(pid).unwrap_or(0);
                agents_sum += r;
                agents_max = agents_max.max(r);
                fds += fd_count(pid).unwrap_or(0);
            }
        }
        let (shm_bytes, shm_files) = shm_usage(run.run_id());
        let (ticks, late) = (health.world.agent_ticks, health.world.late_ticks);
        let d_ticks = ticks.saturating_sub(self.last_counts.0);
        let d_late = late.saturating_sub(self.last_counts.1);
        self.last_counts = (ticks, late);
        let s = Sample {
            wall_s,
            rss_world_kb: rss_kb(world_pid).unwrap_or(0),
            rss_world_anon_kb: status_kb(world_pid, "RssAnon:").unwrap_or(0),
            rss_world_shmem_kb: status_kb(world_pid, "RssShmem:").unwrap_or(0),
            rss_supervisor_kb: rss_kb(me).unwrap_or(0),
            rss_agents_sum_kb: agents_sum,
            rss_agents_max_kb: agents_max,
            fds,
            shm_bytes,
            shm_files,
            agents_running: running,
            restarts: run.restarts(),
            late_tick_rate: if d_ticks > 0 {
                d_late as f64 / d_ticks as f64
            } else {
                0.0
            },
            health,
        };
        // A full disk must not stop the soak; the verdict still comes from memory.
        let _ = writeln!(self.csv, "{}", s.csv_row());
        if !self.quiet {
            let h = &s.health;
            let p99 = h
                .latency_us
                .map(|l| format!("{:.2} ms", l.p99 / 1000.0))
                .unwrap_or_else(|| "-".into());
            let line = format!(
                "soak {:>6.0}/{:.0} s  rss {:.1} MB  fds {}  shm {:.1} MB/{} files  p99 {p99}  late {:.2} %  kills {}/{} back  stalls {}  restarts {}  collisions {}",
                wall_s,
                self.wall.as_secs_f64(),
                s.rss_total_kb() as f64 / 1024.0,
                s.fds,
                s.shm_bytes as f64 / 1_048_576.0,
                s.shm_files,
                s.late_tick_rate * 100.0,
                faults.kills_back,
                faults.kills,
                faults.stalls,
                s.restarts,
                h.collisions,
            );
            if self.tty {
                eprint!("\r\x1b[2K{line}");
            } else {
                eprintln!("{line}");
            }
        }
        self.samples.push(s);
    }

    /// Ends the progress line that a terminal shows in place.
    pub(super) fn end_progress(&self) {
        if self.tty && !self.quiet {
            eprintln!();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn own_process_is_measured() {
        let me = std::process::id();
        assert!(rss_kb(me).unwrap() > 100);
        assert!(fd_count(me).unwrap() >= 3);
        assert!(rss_kb(u32::MAX).is_none());
        assert!(!is_zombie(me));
    }
}
