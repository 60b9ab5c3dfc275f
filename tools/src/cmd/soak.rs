//! `swarm soak`: a realtime multi-process run that samples its own health into
//! `soak.csv`, injects faults on a schedule (SIGKILL or SIGSTOP of random agents, busy
//! competitors on every core, a SIGKILL of the world), logs each fault and its recovery
//! in `events.log`, and ends with a verdict in `soak.json` (exit 0 pass, 1 fail).
//!
//! It acts through the supervisor's [`Watch`] hook and reads `/proc` and `/dev/shm`;
//! it holds no iceoryx2 resource. Not for: supervising (see `supervisor`), or the
//! figures of a run (`summary.json` is written as for `swarm run`).

use crate::config_args::ConfigArgs;
use crate::error::{Result, SwarmError};
use crate::launch;
use crate::launch::supervisor::{self, Run, Watch};
use crate::rundir;
use crate::rundir::{Sample, SOAK_HEADER};
use anyhow::{anyhow, Context};
use clap::Args;
use rand::RngExt;
use serde::Serialize;
use std::io::{IsTerminal, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};
use swarm_common::ipc::{self, RunId};
use swarm_common::rng::{stream, SimRng, Stream};
use swarm_common::signals;
use swarm_common::Config;
use swarm_world::control::ToSupervisor;
use swarm_world::report::Health;

/// A positive, finite number of seconds (for clap).
fn seconds(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "{s:?} is not a positive number of seconds (e.g. 10 or 0.5)"
        )),
    }
}

#[derive(Debug, Args)]
pub struct SoakArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Seconds of wall time between two health samples (rows of soak.csv).
    #[arg(long, default_value = "10", value_parser = seconds, allow_negative_numbers = true)]
    pub sample: f64,
    /// SIGKILL a random agent every S seconds (it must be flying again within 2 s).
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub kill_every: Option<f64>,
    /// SIGSTOP a random agent every S seconds, for --stall-for seconds, then SIGCONT.
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub stall_every: Option<f64>,
    /// How long a stalled agent stays stopped.
    #[arg(long, value_name = "S", default_value = "3", value_parser = seconds, allow_negative_numbers = true)]
    pub stall_for: f64,
    /// Run one busy competing process per core for the whole soak.
    #[arg(long)]
    pub hog: bool,
    /// SIGKILL the world once, S seconds into the run.
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub world_kill_at: Option<f64>,
    /// When the world dies, restart it and every agent from the last resume point
    /// (otherwise the soak stops, keeping what was recorded).
    #[arg(long)]
    pub world_restart: bool,
    /// Seconds after which memory growth is judged (default: 20 % of the run).
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub warmup: Option<f64>,
    /// Run directory (default runs/<timestamp>-<scenario>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors and the verdict.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The limit of the recovery thresholds (s).
pub const RECOVERY_LIMIT_S: f64 = 2.0;
/// The limit of the memory threshold (%).
pub const RSS_GROWTH_LIMIT_PCT: f64 = 5.0;
/// Growth of the world's private memory below this (kB) passes whatever its percentage:
/// after its first few dozen agent restarts the world's heap takes one step of about
/// 1 MB and stays flat after (docs/RELIABILITY.md), which is more than 5 % of a small
/// world's heap but no leak. A leak shows as growth beyond this within a soak.
pub const WORLD_PRIVATE_SLACK_KB: u64 = 2048;
/// No fault is injected this close to the end, so every recovery can be judged.
const QUIET_END: Duration = Duration::from_secs(3);

/// Resident set size of a process (kB), from `/proc/<pid>/statm`.
pub fn rss_kb(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/statm")).ok()?;
    let pages: u64 = s.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(1) as u64;
    Some(pages * page / 1024)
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

/// An injected SIGKILL of an agent and when it flew again.
#[derive(Debug, Clone, Serialize)]
pub struct Kill {
    pub agent: u32,
    pub at_s: f64,
    pub recovered_after_s: Option<f64>,
}

/// An injected SIGSTOP/SIGCONT of an agent.
#[derive(Debug, Clone, Serialize)]
pub struct Stall {
    pub agent: u32,
    pub at_s: f64,
    /// Whether the world put it on failsafe while it was stopped.
    pub timed_out: bool,
    /// From SIGCONT until it flew under its own controller again.
    pub recovered_after_s: Option<f64>,
    #[serde(skip)]
    pid: u32,
    #[serde(skip)]
    resume_at: Instant,
    #[serde(skip)]
    resumed_at: Option<Instant>,
}

/// The fault schedule and the health sampler of one soak.
pub struct Soaker {
    sample_every: Duration,
    kill_every: Option<Duration>,
    stall_every: Option<Duration>,
    stall_for: Duration,
    world_kill_at: Option<Duration>,
    /// Wall duration of the run.
    wall: Duration,
    quiet: bool,
    rng: SimRng,
    start: Option<Instant>,
    next_sample: Duration,
    next_kill: Duration,
    next_stall: Duration,
    csv: std::fs::File,
    pub samples: Vec<Sample>,
    pub kills: Vec<Kill>,
    pub stalls: Vec<Stall>,
    kill_started: Vec<Option<Instant>>,
    pub world_killed_at: Option<f64>,
    /// When the world was killed, and how long until a restarted world flew again.
    world_killed: Option<Instant>,
    pub world_recovered_after_s: Option<f64>,
    /// Every pid of the run seen while sampling, checked for survivors at the end.
    pub pids: std::collections::BTreeSet<u32>,
    pub run_id: Option<RunId>,
    last_counts: (u64, u64),
    tty: bool,
}

impl Soaker {
    pub fn new(args: &SoakArgs, cfg: &Config, dir: &Path) -> Result<Soaker> {
        let path = dir.join("soak.csv");
        let mut csv = std::fs::File::create(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        writeln!(csv, "{SOAK_HEADER}")
            .with_context(|| format!("cannot write {}", path.display()))?;
        let d = |s: f64| Duration::from_secs_f64(s);
        Ok(Soaker {
            sample_every: d(args.sample),
            kill_every: args.kill_every.map(d),
            stall_every: args.stall_every.map(d),
            stall_for: d(args.stall_for),
            world_kill_at: args.world_kill_at.map(d),
            wall: d(cfg.duration / cfg.clock.speed),
            quiet: args.quiet,
            rng: stream(cfg.seed, Stream::Faults, 0),
            start: None,
            next_sample: Duration::ZERO,
            next_kill: args.kill_every.map(d).unwrap_or(Duration::MAX),
            next_stall: args.stall_every.map(d).unwrap_or(Duration::MAX),
            csv,
            samples: Vec::new(),
            kills: Vec::new(),
            stalls: Vec::new(),
            kill_started: vec![None; cfg.agents as usize],
            world_killed_at: None,
            world_killed: None,
            world_recovered_after_s: None,
            pids: Default::default(),
            run_id: None,
            last_counts: (0, 0),
            tty: std::io::stderr().is_terminal(),
        })
    }

    fn since_start(&self) -> Duration {
        self.start.map(|s| s.elapsed()).unwrap_or_default()
    }

    /// A random agent that is running and neither stalled nor recovering from a fault.
    fn victim(&mut self, run: &Run<'_>) -> Option<(u32, u32)> {
        let busy = |id: u32| {
            self.kill_started[id as usize].is_some()
                || self
                    .stalls
                    .iter()
                    .any(|s| s.agent == id && s.recovered_after_s.is_none())
        };
        let free: Vec<(u32, u32)> = (0..run.agents())
            .filter(|&id| !busy(id))
            .filter_map(|id| run.agent_pid(id).map(|p| (id, p)))
            .collect();
        if free.is_empty() {
            return None;
        }
        Some(free[self.rng.random_range(0..free.len())])
    }

    fn inject(&mut self, run: &mut Run<'_>, now: Duration) {
        // No agent fault close before the end or the world's death: each is judged alone.
        let world_kill_near = self
            .world_kill_at
            .is_some_and(|at| now + self.stall_for + QUIET_END >= at && now <= at + QUIET_END);
        let quiet_end = now + QUIET_END >= self.wall || world_kill_near;
        if now >= self.next_kill {
            self.next_kill += self.kill_every.unwrap_or(Duration::MAX);
            if !quiet_end {
                if let Some((id, pid)) = self.victim(run) {
                    // SAFETY: signalling a child of this process.
                    unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
                    run.event(&format!("fault: SIGKILL agent {id} pid={pid}"));
                    self.kill_started[id as usize] = Some(Instant::now());
                    self.kills.push(Kill {
                        agent: id,
                        at_s: now.as_secs_f64(),
                        recovered_after_s: None,
                    });
                }
            }
        }
        if now >= self.next_stall {
            self.next_stall += self.stall_every.unwrap_or(Duration::MAX);
            if now + self.stall_for + QUIET_END < self.wall && !world_kill_near {
                if let Some((id, pid)) = self.victim(run) {
                    // SAFETY: signalling a child of this process.
                    unsafe { libc::kill(pid as libc::pid_t, libc::SIGSTOP) };
                    run.event(&format!(
                        "fault: SIGSTOP agent {id} pid={pid} for {:.1} s",
                        self.stall_for.as_secs_f64()
                    ));
                    self.stalls.push(Stall {
                        agent: id,
                        at_s: now.as_secs_f64(),
                        timed_out: false,
                        recovered_after_s: None,
                        pid,
                        resume_at: Instant::now() + self.stall_for,
                        resumed_at: None,
                    });
                }
            }
        }
        let mut resumed = Vec::new();
        for s in &mut self.stalls {
            if s.resumed_at.is_none() && Instant::now() >= s.resume_at {
                // SAFETY: signalling a child of this process.
                unsafe { libc::kill(s.pid as libc::pid_t, libc::SIGCONT) };
                s.resumed_at = Some(Instant::now());
                resumed.push((s.agent, s.timed_out));
                if !s.timed_out {
                    // It never missed its deadline for long: it flew on all along.
                    s.recovered_after_s = Some(0.0);
                }
            }
        }
        for (id, timed_out) in resumed {
            run.event(&format!(
                "fault end: SIGCONT agent {id}{}",
                if timed_out {
                    " (it timed out: waiting for it to rejoin)"
                } else {
                    " (it never timed out)"
                }
            ));
        }
        if let Some(at) = self.world_kill_at {
            if now >= at && self.world_killed_at.is_none() {
                let pid = run.world_pid();
                // SAFETY: signalling a child of this process.
                unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
                self.world_killed_at = Some(now.as_secs_f64());
                self.world_killed = Some(Instant::now());
                run.event(&format!("fault: SIGKILL world pid={pid}"));
            }
        }
    }

    /// Resumes every stalled agent (at the end, so that none stays stopped).
    pub fn resume_all(&mut self) {
        for s in &mut self.stalls {
            if s.resumed_at.is_none() {
                // SAFETY: signalling a child of this process (or a reaped pid: harmless
                // within the instant between its exit and the end of the soak).
                unsafe { libc::kill(s.pid as libc::pid_t, libc::SIGCONT) };
                s.resumed_at = Some(Instant::now());
            }
        }
    }

    fn sample(&mut self, run: &Run<'_>, health: Health) {
        let wall_s = self.since_start().as_secs_f64();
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
            let recovered = self
                .kills
                .iter()
                .filter(|k| k.recovered_after_s.is_some())
                .count();
            let line = format!(
                "soak {:>6.0}/{:.0} s  rss {:.1} MB  fds {}  shm {:.1} MB/{} files  p99 {p99}  late {:.2} %  kills {}/{} back  stalls {}  restarts {}  collisions {}",
                wall_s,
                self.wall.as_secs_f64(),
                s.rss_total_kb() as f64 / 1024.0,
                s.fds,
                s.shm_bytes as f64 / 1_048_576.0,
                s.shm_files,
                s.late_tick_rate * 100.0,
                recovered,
                self.kills.len(),
                self.stalls.len(),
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
}

impl Watch for Soaker {
    fn tick(&mut self, run: &mut Run<'_>) {
        if self.start.is_none() {
            self.start = Some(Instant::now());
            self.run_id = Some(run.run_id().clone());
        }
        self.pids.insert(run.world_pid());
        if let (Some(at), None, true) = (
            self.world_killed,
            self.world_recovered_after_s,
            run.world_restarts > 0,
        ) {
            let after = at.elapsed().as_secs_f64();
            self.world_recovered_after_s = Some(after);
            run.event(&format!(
                "recovery: a restarted world and all {} agents flying again {after:.3} s after the world's SIGKILL",
                run.agents()
            ));
        }
        for id in 0..run.agents() {
            if let Some(pid) = run.agent_pid(id) {
                self.pids.insert(pid);
            }
        }
        let now = self.since_start();
        if now >= self.next_sample {
            self.next_sample += self.sample_every;
            run.request_health();
        }
        self.inject(run, now);
    }

    fn on_world(&mut self, run: &mut Run<'_>, m: &ToSupervisor) {
        match m {
            ToSupervisor::Health { health } => self.sample(run, (**health).clone()),
            ToSupervisor::Rejoined { agent, .. } => {
                let id = *agent as usize;
                if let Some(at) = self.kill_started.get_mut(id).and_then(|k| k.take()) {
                    let after = at.elapsed().as_secs_f64();
                    if let Some(k) = self.kills.iter_mut().rev().find(|k| k.agent == *agent) {
                        k.recovered_after_s = Some(after);
                    }
                    run.event(&format!(
                        "recovery: agent {agent} flying again {after:.3} s after its SIGKILL"
                    ));
                }
                if let Some(s) = self
                    .stalls
                    .iter_mut()
                    .rev()
                    .find(|s| s.agent == *agent && s.recovered_after_s.is_none())
                {
                    if let Some(at) = s.resumed_at {
                        let after = at.elapsed().as_secs_f64();
                        s.recovered_after_s = Some(after);
                        run.event(&format!(
                            "recovery: agent {agent} flying again {after:.3} s after its SIGCONT"
                        ));
                    }
                }
            }
            ToSupervisor::AgentTimeout { agent, .. } => {
                if let Some(s) = self
                    .stalls
                    .iter_mut()
                    .rev()
                    .find(|s| s.agent == *agent && s.resumed_at.is_none())
                {
                    s.timed_out = true;
                }
            }
            ToSupervisor::Done { .. } => self.resume_all(),
            _ => {}
        }
    }
}

/// One threshold of the verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Threshold {
    pub name: &'static str,
    pub pass: bool,
    pub detail: String,
}

/// Growth (%) of a memory figure `of` from just after warm-up to the end: the medians
/// of the first and of the last three samples after `warmup_s`, taken only from samples
/// with every agent running (a killed agent's successor starts small). Returns the
/// growth, the baseline and the final value; `None` with fewer than two samples.
pub fn growth_pct(
    samples: &[Sample],
    warmup_s: f64,
    of: fn(&Sample) -> u64,
) -> Option<(f64, u64, u64)> {
    let full = samples.iter().map(|s| s.agents_running).max().unwrap_or(0);
    let after: Vec<u64> = samples
        .iter()
        .filter(|s| s.wall_s >= warmup_s && s.agents_running == full)
        .map(of)
        .collect();
    if after.len() < 2 {
        return None;
    }
    let k = (after.len() / 2).clamp(1, 3);
    let median = |v: &[u64]| {
        let mut v = v.to_vec();
        v.sort_unstable();
        v[v.len() / 2]
    };
    let base = median(&after[..k]);
    let last = median(&after[after.len() - k..]);
    let pct = if base == 0 {
        0.0
    } else {
        (last as f64 - base as f64) / base as f64 * 100.0
    };
    Some((pct, base, last))
}

/// `soak.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    pub pass: bool,
    /// "completed", "world killed: stopped", "world died", "failed", "interrupted".
    pub status: String,
    pub message: Option<String>,
    pub agents: u32,
    pub wall_s: f64,
    pub warmup_s: f64,
    pub samples: usize,
    pub hog: bool,
    pub thresholds: Vec<Threshold>,
    pub kills: Vec<Kill>,
    pub stalls: Vec<Stall>,
    pub world_killed_at_s: Option<f64>,
    pub world_recovered_after_s: Option<f64>,
    pub leftover_shm_entries: Vec<String>,
    pub leftover_processes: Vec<u32>,
}

/// Judges a finished soak.
pub fn judge(
    soaker: &Soaker,
    outcome: &std::result::Result<(), String>,
    warmup_s: f64,
    agents_exited_alone: Option<bool>,
    leftover_shm: Vec<String>,
    leftover_procs: Vec<u32>,
) -> Vec<Threshold> {
    let mut t = Vec::new();
    let world_detail = match (&soaker.world_killed_at, outcome) {
        (None, Ok(())) => (true, "the world ran to the end".to_string()),
        (None, Err(e)) if e == "interrupted" => (
            false,
            "interrupted (Ctrl-C or SIGTERM) before the end: the soak is incomplete".to_string(),
        ),
        (None, Err(e)) => (false, format!("the run failed: {e}")),
        (Some(at), Ok(())) => match soaker.world_recovered_after_s {
            Some(after) => (
                true,
                format!(
                    "the world was killed on purpose at {at:.1} s and restarted from its resume point; flying again after {after:.2} s"
                ),
            ),
            None => (
                false,
                format!("the world was killed on purpose at {at:.1} s, yet the run went on without a restart"),
            ),
        },
        (Some(at), r) => {
            let alone = agents_exited_alone.unwrap_or(false);
            (
                alone && r.is_err(),
                format!(
                    "the world was killed on purpose at {at:.1} s; the supervisor stopped the run{}",
                    if alone {
                        " and every agent exited by itself"
                    } else {
                        ", but agents had to be stopped by the supervisor"
                    }
                ),
            )
        }
    };
    t.push(Threshold {
        name: "world_never_crashed",
        pass: world_detail.0,
        detail: world_detail.1,
    });
    let recovery = |name, what: &str, items: Vec<Option<f64>>| {
        let total = items.len();
        let back: Vec<f64> = items.iter().flatten().copied().collect();
        let late = back.iter().filter(|&&s| s > RECOVERY_LIMIT_S).count();
        let max = back.iter().copied().fold(0.0, f64::max);
        Threshold {
            name,
            pass: back.len() == total && late == 0,
            detail: format!(
                "{} of {total} {what} flying again, {late} later than {RECOVERY_LIMIT_S} s; slowest {max:.3} s",
                back.len()
            ),
        }
    };
    t.push(recovery(
        "killed_agents_flying_within_2s",
        "killed agents",
        soaker.kills.iter().map(|k| k.recovered_after_s).collect(),
    ));
    t.push(recovery(
        "stalled_agents_flying_within_2s_of_sigcont",
        "stalled agents",
        soaker.stalls.iter().map(|s| s.recovered_after_s).collect(),
    ));
    let memory = [
        (
            "rss_growth_after_warmup_below_5pct",
            "total RSS (world, supervisor, agents)",
            Sample::rss_total_kb as fn(&Sample) -> u64,
        ),
        (
            "world_private_rss_growth_after_warmup_below_5pct_or_2mb",
            "the world's private RSS",
            |s: &Sample| s.rss_world_anon_kb,
        ),
    ];
    for (k, (name, what, of)) in memory.into_iter().enumerate() {
        let slack = if k == 1 { WORLD_PRIVATE_SLACK_KB } else { 0 };
        t.push(match growth_pct(&soaker.samples, warmup_s, of) {
            Some((pct, base, last)) => Threshold {
                name,
                pass: pct < RSS_GROWTH_LIMIT_PCT || last < base + slack,
                detail: format!(
                    "{what}: {:.1} MB after warm-up, {:.1} MB at the end: {pct:+.2} % (limit {RSS_GROWTH_LIMIT_PCT} %{})",
                    base as f64 / 1024.0,
                    last as f64 / 1024.0,
                    if slack > 0 {
                        format!(" or {} MB", slack / 1024)
                    } else {
                        String::new()
                    }
                ),
            },
            None => Threshold {
                name,
                pass: soaker.world_killed_at.is_some(),
                detail: format!(
                    "fewer than two samples after the warm-up of {warmup_s:.0} s: not judged{}",
                    if soaker.world_killed_at.is_some() {
                        " (the run was stopped early on purpose)"
                    } else {
                        "; use a longer --duration or a shorter --sample"
                    }
                ),
            },
        });
    }
    t.push(Threshold {
        name: "nothing_left_after_the_end",
        pass: leftover_shm.is_empty() && leftover_procs.is_empty(),
        detail: format!(
            "{} shared-memory entries and {} processes of the run left",
            leftover_shm.len(),
            leftover_procs.len()
        ),
    });
    t
}

/// Busy processes competing for every core: the hidden `swarm hog` role.
fn start_hogs(run_log: &mut Vec<String>) -> Result<Vec<Child>> {
    let n = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    let mut hogs = Vec::new();
    for _ in 0..n {
        let c = launch::role(&["hog".to_string()])?
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .map_err(|e| anyhow!("cannot start a hog process: {e}"))?;
        run_log.push(format!("fault: hog process pid={} (busy loop)", c.id()));
        hogs.push(c);
    }
    Ok(hogs)
}

/// The hidden `swarm hog` role: spins until its parent dies or it is killed.
pub fn hog() -> ! {
    ipc::die_with_parent();
    let mut x: u64 = 1;
    loop {
        x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
    }
}

/// `swarm soak`.
pub fn run(args: &SoakArgs) -> Result<()> {
    let cfg = args.cfg.resolve(&["clock.mode=realtime".to_string()])?;
    let wall = cfg.duration / cfg.clock.speed;
    if let Some(at) = args.world_kill_at {
        if at >= wall {
            return Err(SwarmError::BadInput(format!(
                "--world-kill-at {at}: the run lasts {wall} s of wall time; choose a time below it"
            )));
        }
    }
    if args.stall_every.is_some() && cfg.agents < 2 && args.kill_every.is_some() {
        eprintln!("swarm soak: with one agent, kills and stalls take turns on it");
    }
    swarm_world::init::initial_state(&cfg)?;
    signals::install();
    let dir = rundir::create(args.out.as_deref(), &cfg)?;
    let abs = std::fs::canonicalize(&dir)
        .map_err(|e| anyhow!("cannot resolve {}: {e}", dir.display()))?;
    let mut soaker = Soaker::new(args, &cfg, &abs)?;
    let mut pre = Vec::new();
    let mut hogs = if args.hog {
        start_hogs(&mut pre)?
    } else {
        Vec::new()
    };
    {
        let mut log = rundir::EventLog::open(&abs)?;
        for l in &pre {
            log.log(0.0, l);
        }
    }
    let opts = supervisor::Options {
        restart: true,
        hostile: Vec::new(),
        quiet: args.quiet,
        world_restart: args.world_restart,
    };
    let result = supervisor::run_watched(&cfg, &abs, &opts, Some(&mut soaker));
    soaker.resume_all();
    for h in &mut hogs {
        let _ = h.kill();
        let _ = h.wait();
    }
    if soaker.tty && !args.quiet {
        eprintln!();
    }
    let events = std::fs::read_to_string(abs.join("events.log")).unwrap_or_default();
    let (outcome, status, interrupted) = match &result {
        Ok(_) => (Ok(()), "completed".to_string(), false),
        Err(SwarmError::Interrupted) => (
            Err("interrupted".to_string()),
            "interrupted".to_string(),
            true,
        ),
        Err(e) => (
            Err(e.to_string()),
            if soaker.world_killed_at.is_some() {
                "world killed: stopped".to_string()
            } else {
                "failed".to_string()
            },
            false,
        ),
    };
    let alone = soaker
        .world_killed_at
        .map(|_| events.contains("every agent exited by itself"));
    let leftover_shm: Vec<String> = soaker
        .run_id
        .as_ref()
        .map(|r| {
            ipc::files_of(r)
                .entries
                .iter()
                .map(|p| p.display().to_string())
                .collect()
        })
        .unwrap_or_default();
    let mut all_pids: Vec<u32> = soaker.pids.iter().copied().collect();
    all_pids.extend(hogs.iter().map(|h| h.id()));
    let leftover_procs: Vec<u32> = all_pids
        .into_iter()
        .filter(|&p| ipc::process_alive(p) && !is_zombie(p))
        .collect();
    let warmup_s = args.warmup.unwrap_or(wall * 0.2);
    let thresholds = judge(
        &soaker,
        &outcome,
        warmup_s,
        alone,
        leftover_shm.clone(),
        leftover_procs.clone(),
    );
    let pass = !interrupted && thresholds.iter().all(|t| t.pass);
    let verdict = Verdict {
        pass,
        status,
        message: outcome.err(),
        agents: cfg.agents,
        wall_s: soaker.since_start().as_secs_f64(),
        warmup_s,
        samples: soaker.samples.len(),
        hog: args.hog,
        thresholds,
        kills: soaker.kills.clone(),
        stalls: soaker.stalls.clone(),
        world_killed_at_s: soaker.world_killed_at,
        world_recovered_after_s: soaker.world_recovered_after_s,
        leftover_shm_entries: leftover_shm,
        leftover_processes: leftover_procs,
    };
    let path = abs.join("soak.json");
    let text = serde_json::to_string_pretty(&verdict).map_err(|e| anyhow!("soak.json: {e}"))?;
    std::fs::write(&path, text + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    println!(
        "soak {}: {} ({} samples, {} kills, {} stalls) in {}",
        if pass { "PASSED" } else { "FAILED" },
        verdict.status,
        verdict.samples,
        verdict.kills.len(),
        verdict.stalls.len(),
        dir.display()
    );
    for t in &verdict.thresholds {
        println!(
            "  [{}] {}: {}",
            if t.pass { "pass" } else { "FAIL" },
            t.name,
            t.detail
        );
    }
    if interrupted {
        return Err(SwarmError::Interrupted);
    }
    if pass {
        Ok(())
    } else {
        Err(SwarmError::Failed(anyhow!(
            "the soak failed; see {}",
            path.display()
        )))
    }
}

/// A reaped-or-not child that has exited but not been waited for still shows in /proc.
fn is_zombie(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| {
            s.rsplit_once(')')
                .map(|(_, r)| r.trim_start().starts_with('Z'))
        })
        .unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_world::report::Pacing;

    fn sample(wall_s: f64, rss: u64) -> Sample {
        Sample {
            wall_s,
            rss_world_kb: rss,
            rss_world_anon_kb: rss / 2,
            rss_world_shmem_kb: 0,
            rss_supervisor_kb: 0,
            rss_agents_sum_kb: 0,
            rss_agents_max_kb: 0,
            fds: 0,
            shm_bytes: 0,
            shm_files: 0,
            agents_running: 0,
            restarts: 0,
            late_tick_rate: 0.0,
            health: Health {
                t: wall_s,
                world: Default::default(),
                radio: Default::default(),
                collisions: 0,
                latency_us: None,
                pacing: Pacing::default(),
                active: 0,
            },
        }
    }

    #[test]
    fn rss_growth_compares_medians_after_warmup() {
        // Warm-up samples (10 and 20 s) are ignored; then 100,101,99 ... 104,106,105.
        let s: Vec<Sample> = [(10.0, 10), (20.0, 50), (30.0, 100), (40.0, 101), (50.0, 99)]
            .into_iter()
            .chain([(60.0, 104), (70.0, 106), (80.0, 105)])
            .map(|(t, r)| sample(t, r))
            .collect();
        let (pct, base, last) = growth_pct(&s, 25.0, Sample::rss_total_kb).unwrap();
        assert_eq!((base, last), (100, 105));
        assert!((pct - 5.0).abs() < 1e-12);
        assert!(growth_pct(&s[..3], 25.0, Sample::rss_total_kb).is_none());
        // The world's private memory is judged on its own (half of rss_world here).
        let (pct, base, _) = growth_pct(&s, 25.0, |s| s.rss_world_anon_kb).unwrap();
        assert_eq!(base, 50);
        assert!((pct - 4.0).abs() < 1e-12, "{pct}");
        // Shrinking memory is negative growth.
        let s: Vec<Sample> = [(1.0, 200), (2.0, 100)].map(|(t, r)| sample(t, r)).to_vec();
        assert_eq!(growth_pct(&s, 0.0, Sample::rss_total_kb).unwrap().0, -50.0);
        // Samples with an agent missing (just killed) are left out.
        let mut s: Vec<Sample> = [(1.0, 100), (2.0, 80), (3.0, 100)]
            .map(|(t, r)| sample(t, r))
            .to_vec();
        for x in &mut s {
            x.agents_running = 10;
        }
        s[1].agents_running = 9;
        s[1].rss_world_kb = 1;
        assert_eq!(growth_pct(&s, 0.0, Sample::rss_total_kb).unwrap().0, 0.0);
    }

    fn soaker(dir: &Path) -> Soaker {
        let args = SoakArgs {
            cfg: ConfigArgs::default(),
            sample: 1.0,
            kill_every: Some(5.0),
            stall_every: None,
            stall_for: 3.0,
            hog: false,
            world_kill_at: None,
            world_restart: false,
            warmup: None,
            out: None,
            quiet: true,
        };
        Soaker::new(&args, &Config::default(), dir).unwrap()
    }

    fn verdict(s: &Soaker, name: &str) -> Threshold {
        judge(s, &Ok(()), 0.0, None, vec![], vec![])
            .into_iter()
            .find(|t| t.name == name)
            .unwrap()
    }

    #[test]
    fn the_verdict_judges_each_threshold() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = soaker(dir.path());
        let kill = |r: Option<f64>| Kill {
            agent: 1,
            at_s: 5.0,
            recovered_after_s: r,
        };
        s.kills = vec![kill(Some(0.3)), kill(Some(1.9))];
        assert!(verdict(&s, "killed_agents_flying_within_2s").pass);
        s.kills.push(kill(Some(2.1)));
        let t = verdict(&s, "killed_agents_flying_within_2s");
        assert!(
            !t.pass && t.detail.contains("1 later than 2 s"),
            "{}",
            t.detail
        );
        s.kills = vec![kill(None)];
        assert!(!verdict(&s, "killed_agents_flying_within_2s").pass);
        // The world's private heap: a 1 MB step on 8 MB passes, 3 MB does not.
        let private = "world_private_rss_growth_after_warmup_below_5pct_or_2mb";
        let mut at = |anon: [u64; 4]| {
            s.samples = anon
                .iter()
                .enumerate()
                .map(|(k, &a)| {
                    let mut x = sample(k as f64, 100_000);
                    x.rss_world_anon_kb = a;
                    x
                })
                .collect();
            verdict(&s, private).pass
        };
        assert!(at([8192, 8192, 9216, 9216]));
        assert!(!at([8192, 8192, 11264, 11264]));
        // A large world: 5 % counts, not the slack.
        assert!(at([100_000, 100_000, 104_000, 104_000]));
        assert!(!at([100_000, 100_000, 106_000, 106_000]));
        // Leftovers fail the last threshold.
        let t = judge(&s, &Ok(()), 0.0, None, vec!["/dev/shm/x".into()], vec![]);
        assert!(
            !t.iter()
                .find(|t| t.name == "nothing_left_after_the_end")
                .unwrap()
                .pass
        );
        // An unplanned world death fails the first.
        let t = judge(
            &s,
            &Err("the world process died".into()),
            0.0,
            None,
            vec![],
            vec![],
        );
        assert!(
            !t[0].pass && t[0].detail.contains("died"),
            "{}",
            t[0].detail
        );
    }

    #[test]
    fn own_process_is_measured() {
        let me = std::process::id();
        assert!(rss_kb(me).unwrap() > 100);
        assert!(fd_count(me).unwrap() >= 3);
        assert!(rss_kb(u32::MAX).is_none());
        assert!(!is_zombie(me));
    }

    #[test]
    fn seconds_rejects_what_is_not_a_positive_duration() {
        assert_eq!(seconds("2.5"), Ok(2.5));
        for bad in ["0", "-1", "nan", "inf", "ten", ""] {
            assert!(seconds(bad)
                .unwrap_err()
                .contains("positive number of seconds"));
        }
    }
}
