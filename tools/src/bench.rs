//! `swarm bench`: the speed figures of docs/PERFORMANCE.md, measured as ratios within
//! one run so that a noisy, shared machine still gives comparable numbers.
//! Not for: pass/fail assertions (tests never time anything).

use crate::cli::BenchArgs;
use crate::engine::{self, Engine};
use crate::error::Result;
use anyhow::Context;
use serde::Serialize;
use std::time::Instant;
use swarm_common::Config;
use swarm_world::World;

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

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub machine: String,
    pub scale: Vec<ScaleRow>,
    pub reference: Vec<ReferenceRow>,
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
    let summary = engine::run(cfg, &dir)?;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(ReferenceRow {
        label: label.to_string(),
        wall_s: summary.wall_s,
        speedup: summary.speedup,
    })
}

pub fn run(args: &BenchArgs) -> Result<()> {
    let mut report = Report {
        machine: machine(),
        scale: Vec::new(),
        reference: Vec::new(),
    };
    println!("machine: {}", report.machine);
    println!("in-process engine, flocking at the paper's density (start square and arena scaled with sqrt(N/10)):");
    println!(
        "{:>7} {:>8} {:>9} {:>12} {:>16} {:>14} {:>8}",
        "N", "sim s", "wall s", "us/step", "ns/agent-step", "physics us", "ratio"
    );
    let plan: &[(u32, f64)] = if args.quick {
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
        report.scale.push(r);
    }
    if !args.quick {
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
        report.reference.push(full);
        cfg.record.interval = 0.0;
        let light = reference_row("metrics only", &cfg)?;
        println!(
            "  {:<28} {:>7.2} s wall  {:>6.0}x real time",
            light.label, light.wall_s, light.speedup
        );
        report.reference.push(light);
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
