//! `swarm bench`: the speed figures of docs/PERFORMANCE.md, measured as ratios within
//! one run so that a noisy, shared machine still gives comparable numbers. The rows with
//! remote agents run them over zenoh on this machine (module `remote_run`) and judge
//! them against the same rows with local agents and the zenoh round trip of the same
//! bench (module `remote_figures`). The Python agent row (module `python_agents`) puts
//! the helper-based agent against the raw-bindings one and ours.
//! Not for: pass/fail assertions (tests never time anything).

mod baseline;
mod fixes;
mod python;
mod python_agents;
mod remote_figures;
mod remote_run;

use crate::error::{Result, SwarmError};
use anyhow::Context;
use baseline::{Baseline, Spread};
use clap::Args;
use remote_figures::{TimedFigures, TimedRow};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;
use swarm_launch::{AgentCmds, Engine};
use swarm_model::Config;
use swarm_rundir::files;
use swarm_world::World;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Only the quick in-process figures (skip the 600 s reference run).
    #[arg(long)]
    pub quick: bool,
    /// Write the report as JSON to this file as well.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Only free-mode runs (`clock.mode = free`, speed 1) at these agent counts,
    /// e.g. `--free 100,500,1000`: timer lateness, command age, late ticks, pacing, PSS.
    #[arg(long, value_delimiter = ',')]
    pub free: Vec<u32>,
    /// Simulated (= wall) seconds of each free-mode run.
    #[arg(long, default_value_t = 60.0)]
    pub free_duration: f64,
    /// Measure the multi-process runs with CMD as every robot's agent program (see
    /// `swarm run --agent-cmd`), e.g. a Python agent: the lockstep table at 10, 50 and
    /// 100 agents against the same table with ours, and with --free the free-mode table.
    #[arg(long = "agent-cmd", value_name = "CMD")]
    pub agent_cmd: Option<String>,
    /// Only the rows with remote agents (over zenoh, on this machine), at these agent
    /// counts, e.g. `--remote 10,100`: the round trip over zenoh against iceoryx2's, the
    /// lockstep agent tick over zenoh against the local one at each N, and realtime and
    /// free with remote against local agents at the largest N (--free-duration s each).
    #[arg(long, value_delimiter = ',', value_name = "N")]
    pub remote: Vec<u32>,
    /// Only the Python agent row: the lockstep tick of a Python agent on the helper
    /// (examples/python/flocking_agent.py) against the raw-bindings one
    /// (examples/python/raw/flocking_agent.py) and ours, every robot the program, at 10
    /// agents (also at the end of the default bench; left out with a note when --python
    /// cannot run them).
    #[arg(long)]
    pub python_agents: bool,
    /// The Python of the Python rows (--python-run, --python-agents), with the package
    /// (`pip install ./tools/python`) and examples/python/requirements.txt installed;
    /// default $SWARM_PYTHON, else .venv/bin/python, else the tests' target/py-venv-0.10.0.
    #[arg(long, value_name = "PY")]
    pub python: Option<PathBuf>,
    /// (testing) With --remote: every row once, the round trips over 200 iterations:
    /// checks that the rows run, measures nothing.
    #[arg(long, hide = true, requires = "remote")]
    pub smoke: bool,
    /// Only the Python run row: `swarm.run` of the reference run against `swarm run
    /// --in-process` (60 s instead of 600 s with --quick), with the Python of --python.
    #[arg(long)]
    pub python_run: bool,
}

/// A free-mode run at one N, speed 1: what the agents' timers and the world's pacing did.
#[derive(Debug, Clone, Serialize)]
pub struct FreeRow {
    pub agents: u32,
    pub sim_s: f64,
    pub timer_late_p99_ms: Option<f64>,
    pub timer_late_max_ms: Option<f64>,
    pub command_age_p99_ms: Option<f64>,
    pub agent_ticks: u64,
    pub late_ticks: u64,
    pub late_pct: f64,
    pub behind_steps: Option<u64>,
    pub max_lag_ms: Option<f64>,
    /// Proportional set size of the world and of agent 0, halfway through (MB).
    pub world_pss_mb: Option<f64>,
    pub agent_pss_mb: Option<f64>,
    /// p99 timer lateness <= 2 ms and late ticks <= 0.1 %.
    pub meets_target: bool,
    /// No world step began more than one step late (`behind_steps` = 0); unknown
    /// without the run's pacing.
    pub paced: Option<bool>,
}

/// Whether a free-mode run's timers met their target: p99 lateness <= 2 ms and late
/// ticks <= 0.1 %.
fn timers_on_target(p99_ms: Option<f64>, late_pct: f64) -> bool {
    p99_ms.is_some_and(|p| p <= 2.0) && late_pct <= 0.1
}

/// Whether the world kept pace: no step began more than one step late.
fn kept_pace(behind_steps: Option<u64>) -> Option<bool> {
    behind_steps.map(|b| b == 0)
}

/// Per-step cost of the in-process engine at one N.
#[derive(Debug, Clone, Serialize)]
pub struct ScaleRow {
    pub agents: u32,
    pub sim_s: f64,
    pub steps: u64,
    pub wall_s: f64,
    pub us_per_step: f64,
    pub ns_per_agent_step: f64,
    /// Baseline measured in the same run: physics only (no agent ticks, no radio).
    pub physics_us_per_step: f64,
    pub ratio_to_physics: f64,
}

/// The reference run: 100 agents, 600 simulated seconds, default recording.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceRow {
    pub label: String,
    pub wall_s: f64,
    pub speedup: f64,
}

/// A lockstep multi-process run at one N.
#[derive(Debug, Clone, Serialize)]
pub struct ProcessRow {
    pub agents: u32,
    pub sim_s: f64,
    pub agent_ticks: u64,
    /// Wall time of the stepping loop (start-up excluded).
    pub wall_s: f64,
    /// The median run's (of [`PROCESS_REPEATS`]).
    pub us_per_agent_tick: f64,
    /// Min / median / max over the repeated runs.
    pub us_per_agent_tick_spread: Spread,
    pub speedup: f64,
    /// Wall time from the supervisor's start to every agent joined.
    pub join_s: Option<f64>,
    /// Per-agent tick cost over the median cold round trip of the same bench run.
    pub ratio_to_pingpong: Option<f64>,
    /// Per-agent tick cost over the median warm round trip of the same bench run: the
    /// figure the lockstep target is judged by.
    pub ratio_to_warm: Option<f64>,
}

/// The lockstep agent tick with every agent remote over zenoh against local agents.
#[derive(Debug, Clone, Serialize)]
pub struct RemoteLockstepRow {
    pub agents: u32,
    pub sim_s: f64,
    /// The local lockstep tick at the same N and duration in the same bench (median of
    /// [`PROCESS_REPEATS`] runs).
    pub local_us_per_agent_tick: f64,
    /// Every agent remote (median of [`PROCESS_REPEATS`] runs, with the spread).
    pub remote: ProcessRow,
    /// The remote tick over the local one: the figure the target is judged by.
    pub ratio_to_local: f64,
    /// The remote tick over the median cold / warm zenoh round trip of the same bench.
    pub ratio_to_zenoh_cold: Option<f64>,
    pub ratio_to_zenoh_warm: Option<f64>,
    /// `ratio_to_local` within the target (judged at N = 100).
    pub within_target: bool,
}

impl RemoteLockstepRow {
    fn new(local: &ProcessRow, remote: ProcessRow, base: Option<&Baseline>) -> RemoteLockstepRow {
        let us = remote.us_per_agent_tick;
        let ratio = us / local.us_per_agent_tick;
        RemoteLockstepRow {
            agents: remote.agents,
            sim_s: remote.sim_s,
            local_us_per_agent_tick: local.us_per_agent_tick,
            ratio_to_local: ratio,
            ratio_to_zenoh_cold: base.and_then(|b| b.zenoh_cold_us).map(|z| us / z.median),
            ratio_to_zenoh_warm: base.and_then(|b| b.zenoh_warm_us).map(|z| us / z.median),
            within_target: remote_figures::lockstep_on_target(ratio),
            remote,
        }
    }
}

/// Each lockstep multi-process run is repeated this often.
const PROCESS_REPEATS: usize = 3;

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub machine: String,
    pub scale: Vec<ScaleRow>,
    pub reference: Vec<ReferenceRow>,
    /// Raw iceoryx2 event ping-pong, cold round trip p50 (µs), median of the baseline's
    /// runs (`swarm-pingpong`).
    pub pingpong_p50_us: Option<f64>,
    /// The round trip waited for cold, warm and busy, min / median / max.
    pub baseline: Option<Baseline>,
    /// World processes of other swarm runs seen when the bench started (their figures
    /// share the machine with these).
    pub other_runs_at_start: Vec<u32>,
    pub processes: Vec<ProcessRow>,
    /// With `--agent-cmd`: that program as every agent.
    pub agent_cmd: Option<String>,
    /// With `--agent-cmd`: the lockstep table with that program (`processes` is ours at
    /// the same N).
    pub processes_agent_cmd: Vec<ProcessRow>,
    pub free: Vec<FreeRow>,
    /// Free mode's fixes: one blackboard against a pub/sub service per agent.
    pub fix_transport: Vec<fixes::FixCost>,
    /// The lockstep agent tick with every agent remote, over zenoh, against the local
    /// one at the same N.
    pub remote_lockstep: Vec<RemoteLockstepRow>,
    /// Realtime and free at speed 1 with every agent remote against local.
    pub remote_timed: Vec<TimedRow>,
    /// The Python agent on the helper against the raw-bindings one and ours.
    pub python_agents: Option<python_agents::PythonAgentsRow<ProcessRow>>,
    /// Why the Python agent row was left out.
    pub python_agents_note: Option<String>,
    /// `swarm.run` (Python) against `swarm run --in-process`; None when skipped.
    pub python: Option<python::PythonRow>,
}

/// Where a bench run's agents are: processes of the run, or remote over zenoh (started
/// by the bench on this machine with the lines the run prints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Agents {
    Local,
    Remote,
}

/// A configuration at the paper's density, scaled to `n` agents: the start square and
/// the arena grow with sqrt(N / 10).
pub fn scaled_config(n: u32) -> Config {
    let mut cfg = Config::default();
    let k = (n as f64 / 10.0).sqrt().max(1.0);
    cfg.agents = n;
    cfg.init.size = 35.0 * k;
    cfg.flocking.arena_size = 100.0 * k;
    cfg.record.interval = 0.0;
    cfg
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!("{cpu}, {cores} cores")
}

fn scale_row(n: u32, sim_s: f64) -> Result<ScaleRow> {
    let mut cfg = scaled_config(n);
    cfg.duration = sim_s;
    let steps = cfg.total_steps();
    let mut e = Engine::new(&cfg)?;
    let t0 = Instant::now();
    for _ in 0..steps {
        e.step();
    }
    let wall_s = t0.elapsed().as_secs_f64();
    // Baseline: the same world with no agent joined (physics, GPS, collisions only).
    let mut w = World::new(&cfg)?;
    let base_steps = steps.min(2000);
    let t1 = Instant::now();
    for _ in 0..base_steps {
        w.advance();
    }
    let physics_us_per_step = t1.elapsed().as_secs_f64() * 1e6 / base_steps as f64;
    let us_per_step = wall_s * 1e6 / steps as f64;
    Ok(ScaleRow {
        agents: n,
        sim_s,
        steps,
        wall_s,
        us_per_step,
        ns_per_agent_step: us_per_step * 1e3 / n as f64,
        physics_us_per_step,
        ratio_to_physics: us_per_step / physics_us_per_step,
    })
}

fn reference_row(label: &str, cfg: &Config) -> Result<ReferenceRow> {
    let dir = std::env::temp_dir().join(format!(
        "swarm-bench-{}-{}",
        std::process::id(),
        label.replace(' ', "-")
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).context("cannot create a temporary run directory")?;
    let summary = swarm_launch::run_in_process(cfg, &dir)?;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(ReferenceRow {
        label: label.to_string(),
        wall_s: summary.wall_s,
        speedup: summary.speedup,
    })
}

/// A fresh scratch directory for one run of the bench.
fn bench_dir(what: &str, n: u32) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-bench-{}-{what}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The `swarm run` of `n` agents at the paper's density ([`scaled_config`]) in `mode`,
/// random phases, no trajectory, into `dir`.
fn scaled_run(
    n: u32,
    sim_s: f64,
    dir: &Path,
    mode: &str,
    agent_cmd: Option<&str>,
    agents: Agents,
) -> Result<std::process::Command> {
    let cfg = scaled_config(n);
    let exe = std::env::current_exe().context("cannot find my own executable")?;
    let mut c = std::process::Command::new(exe);
    c.args(["run", "-q", "--mode", mode, "--out"])
        .arg(dir)
        .args(["--agents", &n.to_string(), "--duration", &sim_s.to_string()])
        .args(["--set", &format!("init.size={}", cfg.init.size)])
        .args([
            "--set",
            &format!("flocking.arena_size={}", cfg.flocking.arena_size),
        ])
        .args(["--set", "record.interval=0", "--set", "clock.phase=random"]);
    if let Some(cmd) = agent_cmd {
        c.args(["--agent-cmd", cmd]);
    }
    if agents == Agents::Remote {
        let endpoint = remote_run::free_endpoint().context("a run with remote agents")?;
        c.args(["--remote", "all", "--listen", &endpoint]);
    }
    Ok(c)
}

/// Runs `c` (a [`scaled_run`] of `n` agents, in `mode`), its agents remote or not, to
/// its end; a failure is an error naming `what`.
fn run_to_end(
    c: std::process::Command,
    n: u32,
    sim_s: f64,
    agents: Agents,
    what: &str,
) -> Result<()> {
    match agents {
        Agents::Local => {
            let mut c = c;
            let status = c
                .status()
                .with_context(|| format!("cannot start a {what} run"))?;
            if !status.success() {
                return Err(
                    anyhow::anyhow!("the {what} run of {n} agents failed ({status})").into(),
                );
            }
        }
        Agents::Remote => {
            let exe = std::env::current_exe().context("cannot find my own executable")?;
            // Joining, then the run at no less than a tenth of real time.
            let deadline = std::time::Duration::from_secs_f64(120.0 + sim_s * 10.0);
            remote_run::run(c, n, &exe, deadline).map_err(|e| {
                anyhow::Error::new(e).context(format!("the {what} run with remote agents"))
            })?;
        }
    }
    Ok(())
}

/// A lockstep multi-process run of `n` agents (random phases, no trajectory), repeated
/// `repeats` times ([`PROCESS_REPEATS`] but in a smoke test); the row of the median run,
/// with the spread.
fn process_row(
    n: u32,
    sim_s: f64,
    base: Option<&Baseline>,
    agent_cmd: Option<&str>,
    agents: Agents,
    repeats: usize,
) -> Result<ProcessRow> {
    let mut runs = Vec::new();
    for _ in 0..repeats.max(1) {
        runs.push(process_run(n, sim_s, base, agent_cmd, agents)?);
    }
    Ok(median_row(runs))
}

/// The median of `runs` (at least one) by agent tick, with their spread.
fn median_row(mut runs: Vec<ProcessRow>) -> ProcessRow {
    let spread =
        Spread::of(runs.iter().map(|r| r.us_per_agent_tick).collect()).expect("at least one run");
    runs.sort_by(|a, b| a.us_per_agent_tick.total_cmp(&b.us_per_agent_tick));
    let mut row = runs.swap_remove(runs.len() / 2);
    row.us_per_agent_tick_spread = spread;
    row
}

impl python_agents::TickCost for ProcessRow {
    fn us_per_agent_tick(&self) -> f64 {
        self.us_per_agent_tick
    }

    fn line(&self) -> String {
        let s = &self.us_per_agent_tick_spread;
        format!(
            "{:>10.1} us  ({:.1}-{:.1})  {:>8} ticks  join {}",
            self.us_per_agent_tick,
            s.min,
            s.max,
            self.agent_ticks,
            self.join_s
                .map(|j| format!("{j:.2} s"))
                .unwrap_or_else(|| "-".into())
        )
    }
}

/// One lockstep multi-process run of `n` agents.
fn process_run(
    n: u32,
    sim_s: f64,
    base: Option<&Baseline>,
    agent_cmd: Option<&str>,
    agents: Agents,
) -> Result<ProcessRow> {
    let dir = bench_dir("processes", n);
    let c = scaled_run(n, sim_s, &dir, "lockstep", agent_cmd, agents)?;
    run_to_end(c, n, sim_s, agents, "multi-process")?;
    let s = swarm_rundir::Summary::read(&dir)?;
    let events = std::fs::read_to_string(dir.join(files::EVENTS)).unwrap_or_default();
    let join_s = events
        .lines()
        .find(|l| l.contains("agents joined"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|w| w.strip_prefix("wall="))
        .and_then(|w| w.parse().ok());
    let _ = std::fs::remove_dir_all(&dir);
    let (wall_s, ticks) = (s.wall_s, s.agent_ticks);
    let us = wall_s * 1e6 / ticks.max(1) as f64;
    Ok(ProcessRow {
        agents: n,
        sim_s,
        agent_ticks: ticks,
        wall_s,
        us_per_agent_tick: us,
        us_per_agent_tick_spread: Spread {
            min: us,
            median: us,
            max: us,
        },
        speedup: s.speedup,
        join_s,
        ratio_to_pingpong: base.map(|b| us / b.cold_us.median),
        ratio_to_warm: base.map(|b| us / b.warm_us.median),
    })
}

fn pss_kb(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/smaps_rollup")).ok()?;
    let line = s.lines().find(|l| l.starts_with("Pss:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The pid of the process whose command line holds every one of `words`.
fn pid_with(words: &[&str]) -> Option<u32> {
    baseline::processes()
        .find(|(_, args)| words.iter().all(|w| args.iter().any(|a| a == w)))
        .map(|(pid, _)| pid)
}

/// A free-mode run of `n` agents at speed 1 for `sim_s` seconds (random phases, no
/// trajectory), with the world's and agent 0's PSS taken halfway through.
fn free_row(n: u32, sim_s: f64, agent_cmd: Option<&str>) -> Result<FreeRow> {
    let dir = bench_dir("free", n);
    let mut child = scaled_run(n, sim_s, &dir, "free", agent_cmd, Agents::Local)?
        .spawn()
        .context("cannot start a free-mode run")?;
    // Halfway through the stepping (joining takes up to a few seconds).
    let started = Instant::now();
    let events = dir.join(files::EVENTS);
    let mut joined_at = None;
    let mut pss = (None, None);
    let run_dir = dir.to_string_lossy().into_owned();
    while child
        .try_wait()
        .context("cannot wait for the run")?
        .is_none()
    {
        std::thread::sleep(std::time::Duration::from_millis(100));
        if joined_at.is_none()
            && std::fs::read_to_string(&events).is_ok_and(|e| e.contains("agents joined"))
        {
            joined_at = Some(Instant::now());
        }
        if let Some(j) = joined_at {
            if pss.0.is_none() && j.elapsed().as_secs_f64() >= sim_s / 2.0 {
                let world = pid_with(&["world", &run_dir]);
                let agent = pid_with(&["--run-dir", &run_dir, "--id", "0"]);
                pss = (world.and_then(pss_kb), agent.and_then(pss_kb));
            }
        }
        if started.elapsed().as_secs_f64() > sim_s * 3.0 + 120.0 {
            let _ = child.kill();
        }
    }
    let status = child.wait().context("cannot wait for the run")?;
    if !status.success() {
        return Err(anyhow::anyhow!("the free-mode run of {n} agents failed ({status})").into());
    }
    let s = swarm_rundir::Summary::read(&dir)?;
    let _ = std::fs::remove_dir_all(&dir);
    let free = s.free.context("a free-mode run without its free figures")?;
    let ms = |x: Option<f64>| x.map(|v| v * 1e-3);
    let late_pct = 100.0 * s.late_ticks as f64 / s.agent_ticks.max(1) as f64;
    let p99 = ms(free.timer_late_us.map(|l| l.p99));
    Ok(FreeRow {
        agents: n,
        sim_s,
        timer_late_p99_ms: p99,
        timer_late_max_ms: ms(free.timer_late_us.map(|l| l.max)),
        command_age_p99_ms: free.command_age_s.map(|l| l.p99 * 1e3),
        agent_ticks: s.agent_ticks,
        late_ticks: s.late_ticks,
        late_pct,
        behind_steps: s.pacing.map(|p| p.behind_steps),
        max_lag_ms: s.pacing.map(|p| p.max_lag_s * 1e3),
        world_pss_mb: pss.0.map(|k| k as f64 / 1024.0),
        agent_pss_mb: pss.1.map(|k| k as f64 / 1024.0),
        meets_target: timers_on_target(p99, late_pct),
        paced: kept_pace(s.pacing.map(|p| p.behind_steps)),
    })
}

/// The cost of the fixes' transport at each N, printed as a table. Its iceoryx2
/// resources are gone before any run is spawned.
fn fix_table(plan: &[u32]) -> Result<Vec<fixes::FixCost>> {
    println!(
        "free mode's fixes, ns per agent and step: one blackboard vs a pub/sub service per agent:"
    );
    println!(
        "{:>6} {:>14} {:>14} {:>14} {:>14}",
        "N", "bb write", "bb read", "pubsub send", "pubsub recv"
    );
    let mut rows = Vec::new();
    for &n in plan {
        let r =
            fixes::measure(n, 200).map_err(|e| anyhow::Error::new(e).context("fix transport"))?;
        println!(
            "{:>6} {:>14.1} {:>14.1} {:>14.1} {:>14.1}",
            r.agents,
            r.blackboard_write_ns,
            r.blackboard_read_ns,
            r.pubsub_send_ns,
            r.pubsub_receive_ns
        );
        rows.push(r);
    }
    Ok(rows)
}

/// Free-mode runs at each N, printed as a table.
fn free_table(plan: &[u32], sim_s: f64, agent_cmd: Option<&str>) -> Result<Vec<FreeRow>> {
    let mut rows = Vec::new();
    println!("free mode, speed 1, random phases, {sim_s} s each (ok: timer lateness p99 <= 2 ms and late ticks <= 0.1 %; paced: no world step began more than one step late):");
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>10} {:>8} {:>7} {:>9} {:>9} {:>9} {:>5} {:>6}",
        "N",
        "late p99",
        "late max",
        "age p99",
        "ticks",
        "late %",
        "behind",
        "lag ms",
        "world MB",
        "agent MB",
        "ok",
        "paced"
    );
    for &n in plan {
        let r = free_row(n, sim_s, agent_cmd)?;
        let f =
            |x: Option<f64>, p: usize| x.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "-".into());
        println!(
            "{:>6} {:>10} {:>10} {:>10} {:>10} {:>8.3} {:>7} {:>9} {:>9} {:>9} {:>5} {:>6}",
            r.agents,
            f(r.timer_late_p99_ms, 3),
            f(r.timer_late_max_ms, 3),
            f(r.command_age_p99_ms, 2),
            r.agent_ticks,
            r.late_pct,
            r.behind_steps.map_or("-".into(), |b| b.to_string()),
            f(r.max_lag_ms, 1),
            f(r.world_pss_mb, 1),
            f(r.agent_pss_mb, 2),
            if r.meets_target { "yes" } else { "no" },
            match r.paced {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            }
        );
        rows.push(r);
    }
    Ok(rows)
}

/// `swarm bench`: prints the figures as they are measured, and writes them as JSON
/// with `--json`.
pub fn run(args: &BenchArgs) -> Result<()> {
    let mut report = Report {
        machine: machine(),
        scale: Vec::new(),
        reference: Vec::new(),
        pingpong_p50_us: None,
        baseline: None,
        other_runs_at_start: baseline::other_runs(std::process::id()),
        processes: Vec::new(),
        agent_cmd: args.agent_cmd.clone(),
        processes_agent_cmd: Vec::new(),
        free: Vec::new(),
        fix_transport: Vec::new(),
        remote_lockstep: Vec::new(),
        remote_timed: Vec::new(),
        python_agents: None,
        python_agents_note: None,
        python: None,
    };
    if let Some(cmd) = &args.agent_cmd {
        AgentCmds::parse(std::slice::from_ref(cmd), 1)?;
    }
    let ext = args.agent_cmd.as_deref();
    if args.free.contains(&0) {
        return Err(SwarmError::bad(
            "--free: every agent count must be at least 1, e.g. --free 100,1000",
        ));
    }
    if !(args.free_duration.is_finite() && args.free_duration > 0.0) {
        return Err(SwarmError::bad(format!(
            "--free-duration {}: must be a positive number of seconds",
            args.free_duration
        )));
    }
    println!("machine: {}", report.machine);
    if !report.other_runs_at_start.is_empty() {
        println!(
            "WARNING: {} other swarm run(s) are active on this machine (world pids {:?}): these figures share it with them and are not comparable",
            report.other_runs_at_start.len(),
            report.other_runs_at_start
        );
    }
    if args.remote.contains(&0) {
        return Err(SwarmError::bad(
            "--remote: every agent count must be at least 1, e.g. --remote 10,100",
        ));
    }
    if !args.remote.is_empty() && (!args.free.is_empty() || ext.is_some()) {
        return Err(SwarmError::bad(
            "--remote measures only the rows with remote agents: drop --free and --agent-cmd (or run them apart)",
        ));
    }
    if !args.remote.is_empty() && !cfg!(feature = "remote") {
        return Err(SwarmError::bad(
            "--remote: this swarm was built without remote agents (the `remote` feature of swarm-tools, on by default); rebuild without --no-default-features",
        ));
    }
    if (args.python_agents || args.python_run)
        && (!args.remote.is_empty() || !args.free.is_empty() || ext.is_some())
    {
        return Err(SwarmError::bad(
            "--python-agents and --python-run measure only the Python rows: drop --remote, --free and --agent-cmd (or run them apart)",
        ));
    }
    let py = python::python(args.python.as_deref());
    let python_row = |report: &mut Report| -> Result<()> {
        let sim_s = if args.quick { 10.0 } else { 60.0 };
        let base = report.baseline.clone();
        let measure = |cmd: Option<&str>| process_run(10, sim_s, base.as_ref(), cmd, Agents::Local);
        match python_agents::row(&py, (10, sim_s, PROCESS_REPEATS), measure, median_row)? {
            Ok(r) => report.python_agents = Some(r),
            Err(note) => report.python_agents_note = Some(note),
        }
        Ok(())
    };
    if args.python_agents || args.python_run {
        if args.python_run {
            report.python = python::python_row(&py, args.quick)?;
        }
        if args.python_agents {
            python_row(&mut report)?;
        }
    } else if !args.remote.is_empty() {
        if args.smoke {
            report.baseline = baseline::measure(200, true, 1);
        } else {
            measure_baseline(&mut report, args.quick, true);
        }
        let repeats = if args.smoke { 1 } else { PROCESS_REPEATS };
        let plan: Vec<(u32, f64)> = args
            .remote
            .iter()
            .map(|&n| (n, lockstep_sim_s(n, args.quick)))
            .collect();
        report.remote_lockstep =
            remote_lockstep_table(&plan, report.baseline.as_ref(), &[], repeats)?;
        let largest = *args.remote.iter().max().expect("not empty");
        report.remote_timed = timed_table(largest, args.free_duration)?;
    } else if !args.free.is_empty() {
        if ext.is_none() {
            report.fix_transport = fix_table(&args.free)?;
        }
        report.free = free_table(&args.free, args.free_duration, ext)?;
    } else if let Some(cmd) = ext {
        measure_baseline(&mut report, args.quick, false);
        let plan: &[(u32, f64)] = if args.quick {
            &[(10, 20.0), (50, 10.0)]
        } else {
            &[(10, 60.0), (50, 30.0), (100, 20.0)]
        };
        println!("our agent:");
        report.processes = process_table(plan, report.baseline.as_ref(), None)?;
        println!("agent program `{cmd}`:");
        report.processes_agent_cmd = process_table(plan, report.baseline.as_ref(), ext)?;
        for (o, e) in report.processes.iter().zip(&report.processes_agent_cmd) {
            println!(
                "N = {}: the program's agent tick costs {:.1}x ours ({:.1} against {:.1} us)",
                o.agents,
                e.us_per_agent_tick / o.us_per_agent_tick,
                e.us_per_agent_tick,
                o.us_per_agent_tick
            );
        }
    } else {
        report.scale = scale_table(args.quick)?;
        if !args.quick {
            report.reference = reference_table()?;
            report.python = python::python_row(&py, false)?;
        }
        measure_baseline(&mut report, args.quick, true);
        let plan: &[(u32, f64)] = if args.quick {
            &[(10, 30.0), (100, 10.0)]
        } else {
            &[(10, 120.0), (100, 60.0), (1000, 20.0)]
        };
        report.processes = process_table(plan, report.baseline.as_ref(), None)?;
        if cfg!(feature = "remote") {
            let remote_plan: Vec<(u32, f64)> =
                plan.iter().copied().filter(|&(n, _)| n <= 100).collect();
            report.remote_lockstep = remote_lockstep_table(
                &remote_plan,
                report.baseline.as_ref(),
                &report.processes,
                PROCESS_REPEATS,
            )?;
        } else {
            println!("rows with remote agents: left out (a build without the `remote` feature)");
        }
        if !args.quick {
            report.fix_transport = fix_table(&[100, 1000])?;
            report.free = free_table(&[100, 1000], args.free_duration, None)?;
            if cfg!(feature = "remote") {
                report.remote_timed = timed_table(100, args.free_duration)?;
            }
        }
        python_row(&mut report)?;
    }
    if let Some(path) = &args.json {
        std::fs::write(
            path,
            serde_json::to_string_pretty(&report).context("cannot encode the report")?,
        )
        .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// The simulated seconds of a lockstep run of `n` agents in the rows with remote agents:
/// those of the lockstep table at the same N.
fn lockstep_sim_s(n: u32, quick: bool) -> f64 {
    match (quick, n) {
        (true, ..=10) => 30.0,
        (true, _) => 10.0,
        (false, ..=10) => 120.0,
        (false, ..=100) => 60.0,
        (false, _) => 20.0,
    }
}

/// The round-trip baseline of the lockstep tables, into `report` (and printed); with
/// `zenoh`, over zenoh too when this build has remote agents.
fn measure_baseline(report: &mut Report, quick: bool, zenoh: bool) {
    report.baseline = baseline::measure(
        if quick { 3000 } else { 20_000 },
        zenoh && cfg!(feature = "remote"),
        baseline::REPEATS,
    );
    if report.baseline.is_none() {
        println!("raw iceoryx2 round trip: swarm-pingpong not found next to this executable, or it failed");
    }
    report.pingpong_p50_us = report.baseline.as_ref().map(|b| b.cold_us.median);
}

/// The in-process engine's per-step cost at growing N, printed as a table.
fn scale_table(quick: bool) -> Result<Vec<ScaleRow>> {
    let mut rows = Vec::new();
    println!("in-process engine, flocking at the paper's density (start square and arena scaled with sqrt(N/10)):");
    println!(
        "{:>7} {:>8} {:>9} {:>12} {:>16} {:>14} {:>8}",
        "N", "sim s", "wall s", "us/step", "ns/agent-step", "physics us", "ratio"
    );
    let plan: &[(u32, f64)] = if quick {
        &[(10, 60.0), (100, 20.0), (1000, 2.0)]
    } else {
        &[(10, 600.0), (100, 120.0), (1000, 20.0), (10_000, 2.0)]
    };
    for &(n, s) in plan {
        let r = scale_row(n, s)?;
        println!(
            "{:>7} {:>8} {:>9.3} {:>12.2} {:>16.1} {:>14.2} {:>8.2}",
            r.agents,
            r.sim_s,
            r.wall_s,
            r.us_per_step,
            r.ns_per_agent_step,
            r.physics_us_per_step,
            r.ratio_to_physics
        );
        rows.push(r);
    }
    Ok(rows)
}

/// The reference run (100 agents, 600 s), with and without the trajectory, printed.
fn reference_table() -> Result<Vec<ReferenceRow>> {
    let mut rows = Vec::new();
    let mut cfg = Config::default();
    cfg.agents = 100;
    cfg.init.size = 35.0 * 10f64.sqrt();
    cfg.flocking.arena_size = 100.0 * 10f64.sqrt();
    println!("reference: 100 agents, 600 simulated seconds, in-process:");
    let full = reference_row("metrics and trajectory", &cfg)?;
    println!(
        "  {:<28} {:>7.2} s wall  {:>6.0}x real time",
        full.label, full.wall_s, full.speedup
    );
    rows.push(full);
    cfg.record.interval = 0.0;
    let light = reference_row("metrics only", &cfg)?;
    println!(
        "  {:<28} {:>7.2} s wall  {:>6.0}x real time",
        light.label, light.wall_s, light.speedup
    );
    rows.push(light);
    Ok(rows)
}

/// Lockstep multi-process runs at growing N, printed as a table.
fn process_table(
    plan: &[(u32, f64)],
    base: Option<&Baseline>,
    agent_cmd: Option<&str>,
) -> Result<Vec<ProcessRow>> {
    let mut rows = Vec::new();
    println!(
        "multi-process lockstep, random phases (wall time of the stepping loop / agent ticks; median of {PROCESS_REPEATS} runs, min-max):"
    );
    println!(
        "{:>7} {:>8} {:>12} {:>9} {:>14} {:>15} {:>10} {:>9} {:>7} {:>7}",
        "N",
        "sim s",
        "agent ticks",
        "wall s",
        "us/agent-tick",
        "min-max",
        "speed-up",
        "join s",
        "/cold",
        "/warm"
    );
    for &(n, s) in plan {
        let r = process_row(n, s, base, agent_cmd, Agents::Local, PROCESS_REPEATS)?;
        let f =
            |x: Option<f64>, p: usize| x.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "-".into());
        println!(
            "{:>7} {:>8} {:>12} {:>9.2} {:>14.1} {:>15} {:>10.1} {:>9} {:>7} {:>7}",
            r.agents,
            r.sim_s,
            r.agent_ticks,
            r.wall_s,
            r.us_per_agent_tick,
            format!(
                "{:.1}-{:.1}",
                r.us_per_agent_tick_spread.min, r.us_per_agent_tick_spread.max
            ),
            r.speedup,
            f(r.join_s, 2),
            f(r.ratio_to_pingpong, 2),
            f(r.ratio_to_warm, 2)
        );
        rows.push(r);
    }
    Ok(rows)
}

/// The lockstep agent tick with every agent remote over zenoh at each N of `plan`
/// against the local one (the row of `local` at the same N and duration if there is one,
/// measured here otherwise), printed as a table.
fn remote_lockstep_table(
    plan: &[(u32, f64)],
    base: Option<&Baseline>,
    local: &[ProcessRow],
    repeats: usize,
) -> Result<Vec<RemoteLockstepRow>> {
    println!(
        "lockstep with every agent remote over zenoh (loopback tcp, started here), against local agents (us/agent-tick, median of {repeats} runs; target: within {}x of local at N = 100):",
        remote_figures::LOCKSTEP_TARGET
    );
    println!(
        "{:>7} {:>8} {:>10} {:>11} {:>15} {:>9} {:>9} {:>11} {:>6}",
        "N",
        "sim s",
        "local us",
        "remote us",
        "remote min-max",
        "/local",
        "join s",
        "/zenoh warm",
        "<=3x"
    );
    let mut rows = Vec::new();
    for &(n, sim_s) in plan {
        let l = match local.iter().find(|r| r.agents == n && r.sim_s == sim_s) {
            Some(r) => r.clone(),
            None => process_row(n, sim_s, base, None, Agents::Local, repeats)?,
        };
        let r = process_row(n, sim_s, base, None, Agents::Remote, repeats)?;
        let row = RemoteLockstepRow::new(&l, r, base);
        let f =
            |x: Option<f64>, p: usize| x.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "-".into());
        println!(
            "{:>7} {:>8} {:>10.1} {:>11.1} {:>15} {:>9.2} {:>9} {:>11} {:>6}",
            row.agents,
            row.sim_s,
            row.local_us_per_agent_tick,
            row.remote.us_per_agent_tick,
            format!(
                "{:.1}-{:.1}",
                row.remote.us_per_agent_tick_spread.min, row.remote.us_per_agent_tick_spread.max
            ),
            row.ratio_to_local,
            f(row.remote.join_s, 2),
            f(row.ratio_to_zenoh_warm, 2),
            if row.within_target { "yes" } else { "no" }
        );
        rows.push(row);
    }
    Ok(rows)
}

/// One run of `n` agents in `mode` (realtime or free) at speed 1 for `sim_s` seconds,
/// its agents local or remote: what its clocks did.
fn timed_run(n: u32, sim_s: f64, mode: &str, agents: Agents) -> Result<TimedFigures> {
    let dir = bench_dir(mode, n);
    let c = scaled_run(n, sim_s, &dir, mode, None, agents)?;
    run_to_end(c, n, sim_s, agents, mode)?;
    let s = swarm_rundir::Summary::read(&dir)?;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(TimedFigures::of(&s))
}

/// Realtime and free at speed 1 with `n` agents, local and then remote, `sim_s` seconds
/// each, printed as a table.
fn timed_table(n: u32, sim_s: f64) -> Result<Vec<TimedRow>> {
    println!(
        "realtime and free, speed 1, {n} agents, {sim_s} s each, local against remote over zenoh (latency: sense to command, realtime; timer: timer lateness, free; RTT: the clock exchanges' round trips, remote only; free target: timer p99 <= {} ms and no late tick):",
        remote_figures::FREE_TIMER_P99_MS
    );
    println!(
        "{:>9} {:>7} {:>11} {:>10} {:>10} {:>9} {:>7} {:>8} {:>8} {:>8} {:>5}",
        "mode",
        "agents",
        "latency p99",
        "timer p99",
        "ticks",
        "late",
        "behind",
        "rtt p50",
        "rtt p99",
        "rtt max",
        "ok"
    );
    let mut rows = Vec::new();
    for mode in ["realtime", "free"] {
        let local = timed_run(n, sim_s, mode, Agents::Local)?;
        let remote = timed_run(n, sim_s, mode, Agents::Remote)?;
        let row = TimedRow::new(mode, n, sim_s, local, remote);
        for (who, t) in [("local", &row.local), ("remote", &row.remote)] {
            let f = |x: Option<f64>, p: usize| {
                x.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "-".into())
            };
            println!(
                "{:>9} {:>7} {:>11} {:>10} {:>10} {:>9} {:>7} {:>8} {:>8} {:>8} {:>5}",
                mode,
                who,
                f(t.latency_p99_ms, 3),
                f(t.timer_late_p99_ms, 3),
                t.agent_ticks,
                t.late_ticks,
                t.behind_steps.map_or("-".into(), |b| b.to_string()),
                f(t.rtt_ms.map(|r| r.p50), 3),
                f(t.rtt_ms.map(|r| r.p99), 3),
                f(t.rtt_ms.map(|r| r.max), 3),
                match t.meets_target {
                    Some(true) => "yes",
                    Some(false) => "no",
                    None => "-",
                }
            );
        }
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_free_rows_judge_timers_and_pacing_apart() {
        assert!(timers_on_target(Some(2.0), 0.1));
        assert!(!timers_on_target(Some(2.01), 0.0));
        assert!(!timers_on_target(Some(0.5), 0.11));
        assert!(
            !timers_on_target(None, 0.0),
            "no lateness figure is no pass"
        );
        assert_eq!(kept_pace(Some(0)), Some(true));
        assert_eq!(kept_pace(Some(1)), Some(false));
        assert_eq!(kept_pace(None), None);
    }
}
