//! `swarm bench`: the speed figures of docs/PERFORMANCE.md, measured as ratios within
//! one run so that a noisy, shared machine still gives comparable numbers.
//! Not for: pass/fail assertions (tests never time anything).

mod baseline;
mod fixes;

use crate::error::{Result, SwarmError};
use anyhow::Context;
use baseline::{Baseline, Spread};
use clap::Args;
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
    Ok(c)
}

/// A lockstep multi-process run of `n` agents (random phases, no trajectory), repeated
/// [`PROCESS_REPEATS`] times; the row of the median run, with the spread.
fn process_row(
    n: u32,
    sim_s: f64,
    base: Option<&Baseline>,
    agent_cmd: Option<&str>,
) -> Result<ProcessRow> {
    let mut runs = Vec::new();
    for _ in 0..PROCESS_REPEATS {
        runs.push(process_run(n, sim_s, base, agent_cmd)?);
    }
    let spread = Spread::of(runs.iter().map(|r| r.us_per_agent_tick).collect())
        .expect("PROCESS_REPEATS > 0");
    runs.sort_by(|a, b| a.us_per_agent_tick.total_cmp(&b.us_per_agent_tick));
    let mut row = runs.swap_remove(runs.len() / 2);
    row.us_per_agent_tick_spread = spread;
    Ok(row)
}

/// One lockstep multi-process run of `n` agents.
fn process_run(
    n: u32,
    sim_s: f64,
    base: Option<&Baseline>,
    agent_cmd: Option<&str>,
) -> Result<ProcessRow> {
    let dir = bench_dir("processes", n);
    let status = scaled_run(n, sim_s, &dir, "lockstep", agent_cmd)?
        .status()
        .context("cannot start a multi-process run")?;
    if !status.success() {
        return Err(
            anyhow::anyhow!("the multi-process run of {n} agents failed ({status})").into(),
        );
    }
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
    let mut child = scaled_run(n, sim_s, &dir, "free", agent_cmd)?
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
    if !args.free.is_empty() {
        if ext.is_none() {
            report.fix_transport = fix_table(&args.free)?;
        }
        report.free = free_table(&args.free, args.free_duration, ext)?;
    } else if let Some(cmd) = ext {
        measure_baseline(&mut report, args.quick);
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
        }
        measure_baseline(&mut report, args.quick);
        let plan: &[(u32, f64)] = if args.quick {
            &[(10, 30.0), (100, 10.0)]
        } else {
            &[(10, 120.0), (100, 60.0), (1000, 20.0)]
        };
        report.processes = process_table(plan, report.baseline.as_ref(), None)?;
        if !args.quick {
            report.fix_transport = fix_table(&[100, 1000])?;
            report.free = free_table(&[100, 1000], args.free_duration, None)?;
        }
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

/// The round-trip baseline of the lockstep tables, into `report` (and printed).
fn measure_baseline(report: &mut Report, quick: bool) {
    report.baseline = baseline::measure(if quick { 3000 } else { 20_000 });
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
        let r = process_row(n, s, base, agent_cmd)?;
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
