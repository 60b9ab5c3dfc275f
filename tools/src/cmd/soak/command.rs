//! `swarm soak` as a run of named stages: the configuration, the run directory, the
//! hogs, the supervised run with the soak watching it, the stop, the verdict.
//! Not for: the parts themselves (see `soaker`, `probe`, `faults`, `verdict`).

use super::args::SoakArgs;
use super::faults::start_hogs;
use super::probe::is_zombie;
use super::soaker::Soaker;
use super::verdict::{judge, RunEnd, Verdict};
use crate::error::{Result, SwarmError};
use anyhow::{anyhow, Context};
use std::path::{Path, PathBuf};
use std::process::Child;
use swarm_ipc::{self as ipc, signals};
use swarm_launch::{AgentCmds, Launch, Mode, Summary};
use swarm_model::config::ClockMode;
use swarm_model::Config;

/// `swarm soak`: exit 0 when the verdict passes, 1 when it fails, 2 for bad input
/// (found before anything starts), 130 on Ctrl-C (with a verdict all the same).
pub fn run(args: &SoakArgs) -> Result<()> {
    let (cfg, cmds) = config(args)?;
    signals::install();
    let mut launch = launch(args, &cfg, cmds);
    let dir = launch.create_dir()?.to_path_buf();
    let abs = std::fs::canonicalize(&dir)
        .map_err(|e| anyhow!("cannot resolve {}: {e}", dir.display()))?;
    let mut soaker = Soaker::new(args, &cfg, &abs)?;
    let mut hogs = hogs(args, &abs)?;
    let result = launch
        .run_watched(&mut soaker)
        .map_err(SwarmError::from)
        .and_then(|f| match f.interrupted {
            true => Err(SwarmError::Interrupted),
            false => Ok(f.summary),
        });
    stop(&mut soaker, &mut hogs);
    let (verdict, interrupted) = verdict(args, &cfg, &soaker, &hogs, &result, &abs);
    let path = write_verdict(&verdict, &abs)?;
    print_verdict(&verdict, &dir);
    if interrupted {
        return Err(SwarmError::Interrupted);
    }
    if verdict.pass {
        Ok(())
    } else {
        Err(SwarmError::Failed(anyhow!(
            "the soak failed; see {}",
            path.display()
        )))
    }
}

/// The run's configuration, in realtime unless it asks for free mode, and its external
/// agent programs, checked against the options and against an impossible start.
fn config(args: &SoakArgs) -> Result<(Config, AgentCmds)> {
    ipc::limits::sense_slice_override()?;
    let mut cfg = args.cfg.resolve(&[])?;
    // No rule of the configuration depends on the mode, so it is set after the checks.
    if cfg.clock.mode != ClockMode::Free {
        cfg.clock.mode = ClockMode::Realtime;
    }
    let wall = cfg.duration / cfg.clock.speed;
    if let Some(at) = args.world_kill_at {
        if at >= wall {
            return Err(SwarmError::bad(format!(
                "--world-kill-at {at}: the run lasts {wall} s of wall time; choose a time below it"
            )));
        }
    }
    if args.stall_every.is_some() && cfg.agents < 2 && args.kill_every.is_some() {
        eprintln!("swarm soak: with one agent, kills and stalls take turns on it");
    }
    let cmds = AgentCmds::parse(&args.agent_cmd, cfg.agents)?;
    swarm_world::initial_state(&cfg)?;
    Ok((cfg, cmds))
}

/// With `--hog`, the busy processes, logged at the start of `events.log`.
fn hogs(args: &SoakArgs, dir: &Path) -> Result<Vec<Child>> {
    let mut pre = Vec::new();
    let hogs = if args.hog {
        start_hogs(&mut pre)?
    } else {
        Vec::new()
    };
    let mut log = swarm_launch::EventLog::open(dir)?;
    for l in &pre {
        log.log(0.0, l);
    }
    Ok(hogs)
}

/// The multi-process run (in the configuration's clock mode, realtime or free), with
/// agent restarts on, into `--out` or a fresh directory.
fn launch(args: &SoakArgs, cfg: &Config, cmds: AgentCmds) -> Launch {
    let mut l = Launch::new(cfg.clone(), Mode::processes(cfg.clock.mode))
        .restart(true)
        .world_restart(args.world_restart)
        .agent_cmds(cmds);
    if let Some(out) = &args.out {
        l = l.out(out);
    }
    l
}

/// After the run: no agent stays stopped, the hogs go, the progress line ends.
fn stop(soaker: &mut Soaker, hogs: &mut [Child]) {
    soaker.faults.resume_all();
    for h in hogs.iter_mut() {
        let _ = h.kill();
        let _ = h.wait();
    }
    soaker.probe.end_progress();
}

/// The verdict of the soak, and whether it was interrupted.
fn verdict(
    args: &SoakArgs,
    cfg: &Config,
    soaker: &Soaker,
    hogs: &[Child],
    result: &Result<Summary>,
    dir: &Path,
) -> (Verdict, bool) {
    let events = std::fs::read_to_string(dir.join(swarm_rundir::files::EVENTS)).unwrap_or_default();
    let (outcome, status, interrupted) = ending(soaker, result);
    let alone = soaker
        .faults
        .world_killed_at
        .map(|_| events.contains("every agent exited by itself"));
    let (leftover_shm, leftover_procs) = leftovers(soaker, hogs);
    let warmup_s = args.warmup.unwrap_or(cfg.duration / cfg.clock.speed * 0.2);
    let thresholds = judge(
        &soaker.faults,
        &soaker.probe.samples,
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
        message: outcome.message(),
        agents: cfg.agents,
        wall_s: soaker.since_start().as_secs_f64(),
        warmup_s,
        samples: soaker.probe.samples.len(),
        hog: args.hog,
        thresholds,
        kills: soaker.faults.kills.clone(),
        stalls: soaker.faults.stalls.clone(),
        world_killed_at_s: soaker.faults.world_killed_at,
        world_recovered_after_s: soaker.faults.world_recovered_after_s,
        leftover_shm_entries: leftover_shm,
        leftover_processes: leftover_procs,
    };
    (verdict, interrupted)
}

/// How the run ended; the verdict's status; whether it was interrupted.
fn ending(soaker: &Soaker, result: &Result<Summary>) -> (RunEnd, String, bool) {
    match result {
        Ok(_) => (RunEnd::Completed, "completed".to_string(), false),
        Err(SwarmError::Interrupted) => (RunEnd::Interrupted, "interrupted".to_string(), true),
        Err(e) => (
            RunEnd::Failed(e.to_string()),
            if soaker.faults.world_killed_at.is_some() {
                "world killed: stopped".to_string()
            } else {
                "failed".to_string()
            },
            false,
        ),
    }
}

/// What the run left behind: its shared-memory entries, and its processes (and hogs)
/// still alive.
fn leftovers(soaker: &Soaker, hogs: &[Child]) -> (Vec<String>, Vec<u32>) {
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
    (leftover_shm, leftover_procs)
}

/// Writes `soak.json`; returns its path.
fn write_verdict(verdict: &Verdict, dir: &Path) -> Result<PathBuf> {
    let path = dir.join(swarm_rundir::files::SOAK_JSON);
    let text = serde_json::to_string_pretty(verdict).map_err(|e| anyhow!("soak.json: {e}"))?;
    std::fs::write(&path, text + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// The verdict on stdout: PASSED or FAILED, then each threshold.
fn print_verdict(verdict: &Verdict, dir: &Path) {
    println!(
        "soak {}: {} ({} samples, {} kills, {} stalls) in {}",
        if verdict.pass { "PASSED" } else { "FAILED" },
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
}
