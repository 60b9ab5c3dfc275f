//! `summary.json` (DESIGN §7) and the short summary printed at the end of a run.
//! Not for: computing the figures (the world and the recorder do).

use anyhow::Context;
use serde::Serialize;
use std::path::Path;
use swarm_model::aoi::AgeStats;
use swarm_model::Config;
use swarm_world::{Latency, Pacing, WorldReport};

/// Radio message counts: `sent` counts copies addressed to agents in range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Messages {
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
}

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// "completed" or "interrupted".
    pub status: String,
    /// "in-process", "lockstep" or "realtime".
    pub engine: String,
    pub scenario: String,
    pub agents: u32,
    pub seed: u64,
    pub psi_scal_mean: Option<f64>,
    pub psi_vel_mean: Option<f64>,
    pub mean_nn_dist_mean: Option<f64>,
    pub min_dist_min: Option<f64>,
    pub collisions: u64,
    pub agent_ticks: u64,
    pub late_ticks: u64,
    pub latency_us: Option<Latency>,
    /// Realtime only: steps that began after their wall-clock deadline, and the worst lag.
    pub pacing: Option<Pacing>,
    pub messages: Messages,
    pub rejected_commands: u64,
    pub restarts: u64,
    /// World processes restarted from a resume point (`--world-restart`).
    pub world_restarts: u32,
    /// First recorded time at which every agent was within 2 r_CoM of the target.
    pub target_reached_s: Option<f64>,
    /// Means over the flocking state of target tracking: `steady_after <= t <
    /// target_reached_s` (to the end if the target is never reached; null if the flock
    /// starts there, as in the hover scenario).
    pub psi_scal_flocking_mean: Option<f64>,
    pub psi_vel_flocking_mean: Option<f64>,
    /// Age of the radio information the committed commands were computed from: effect
    /// time minus emission time, per sender the newest message of each sense sample
    /// (`aoi.csv` holds the histogram). Null if no message was heard.
    pub age_of_information_s: Option<AgeStats>,
    pub steady_after: f64,
    pub records: u64,
    pub sim_s: f64,
    pub wall_s: f64,
    pub speedup: f64,
}

impl Summary {
    /// The summary of a run of `cfg` by `engine` ("in-process", "lockstep",
    /// "realtime"), from the world's report and the supervisor's restart count.
    pub fn new(cfg: &Config, engine: &str, r: &WorldReport, restarts: u64) -> Summary {
        Summary {
            status: r.status.clone(),
            engine: engine.to_string(),
            scenario: cfg.scenario.name().to_string(),
            agents: cfg.agents,
            seed: cfg.seed,
            psi_scal_mean: r.record.psi_scal_mean,
            psi_vel_mean: r.record.psi_vel_mean,
            mean_nn_dist_mean: r.record.mean_nn_dist_mean,
            min_dist_min: r.record.min_dist_min,
            collisions: r.collisions,
            agent_ticks: r.world.agent_ticks,
            late_ticks: r.world.late_ticks,
            latency_us: r.latency_us,
            pacing: r.pacing,
            messages: Messages {
                sent: r.radio.sent,
                delivered: r.radio.delivered,
                lost: r.radio.lost,
            },
            rejected_commands: r.world.rejected_commands,
            restarts,
            world_restarts: 0,
            target_reached_s: r.record.target_reached_s,
            psi_scal_flocking_mean: r.record.psi_scal_flocking_mean,
            psi_vel_flocking_mean: r.record.psi_vel_flocking_mean,
            age_of_information_s: r.record.age_of_information_s,
            steady_after: cfg.record.steady_after,
            records: r.record.rows,
            sim_s: r.sim_s,
            wall_s: r.wall_s,
            speedup: if r.wall_s > 0.0 {
                r.sim_s / r.wall_s
            } else {
                0.0
            },
        }
    }

    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        let text = serde_json::to_string_pretty(self)?;
        std::fs::write(dir.join("summary.json"), text + "\n")
            .with_context(|| format!("cannot write {}/summary.json", dir.display()))
    }

    /// The few lines printed at the end of a run.
    pub fn print(&self, dir: &Path) {
        let f = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
        println!(
            "{} {} run of {} agents, {:.1} s simulated in {:.2} s wall ({:.0}x real time)",
            self.status, self.engine, self.agents, self.sim_s, self.wall_s, self.speedup
        );
        println!(
            "  psi_scal {}  psi_vel {} m/s  (means over t >= {} s)  min distance {} m  collisions {}",
            f(self.psi_scal_mean),
            f(self.psi_vel_mean),
            self.steady_after,
            f(self.min_dist_min),
            self.collisions
        );
        if let Some(a) = self.age_of_information_s {
            println!(
                "  age of information p50 {} s  p99 {} s  max {} s",
                a.p50, a.p99, a.max
            );
        }
        if let Some(l) = self.latency_us {
            println!(
                "  sense-to-command latency p50 {:.1} us  p99 {:.1} us  max {:.1} us  late ticks {}",
                l.p50, l.p99, l.max, self.late_ticks
            );
        }
        if let Some(p) = self.pacing {
            println!(
                "  realtime pacing: {} step(s) began more than a step late, worst lag {:.1} ms",
                p.behind_steps,
                p.max_lag_s * 1e3
            );
        }
        println!("  run directory {}", dir.display());
    }
}
