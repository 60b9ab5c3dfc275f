//! The short summary printed at the end of a run. `summary.json` itself is
//! `swarm_rundir::Summary`, which writes and reads it.
//! Not for: computing the figures (the world and the recorder do).

use std::path::Path;
pub use swarm_rundir::Summary;

/// The few lines printed at the end of a run.
pub fn print(s: &Summary, dir: &Path) {
    let f = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
    println!(
        "{} {} run of {} agents, {:.1} s simulated in {:.2} s wall ({:.0}x real time)",
        s.status, s.engine, s.agents, s.sim_s, s.wall_s, s.speedup
    );
    println!(
        "  psi_scal {}  psi_vel {} m/s  (means over t >= {} s)  min distance {} m  collisions {}",
        f(s.psi_scal_mean),
        f(s.psi_vel_mean),
        s.steady_after,
        f(s.min_dist_min),
        s.collisions
    );
    if let Some(a) = s.age_of_information_s {
        println!(
            "  age of information p50 {} s  p99 {} s  max {} s",
            a.p50, a.p99, a.max
        );
    }
    if let Some(fr) = &s.free {
        let ms = |l: Option<swarm_rundir::Latency>, scale: f64| {
            l.map(|l| {
                format!(
                    "p50 {:.3}  p99 {:.3}  max {:.3} ms",
                    l.p50 * scale,
                    l.p99 * scale,
                    l.max * scale
                )
            })
            .unwrap_or_else(|| "-".into())
        };
        println!("  agents' timer lateness {}", ms(fr.timer_late_us, 1e-3));
        println!("  agents' compute time   {}", ms(fr.compute_us, 1e-3));
        println!(
            "  command age at effect  {} (simulated)",
            ms(fr.command_age_s, 1e3)
        );
        println!(
            "  late ticks {} of {} ({} superseded, {} skipped)",
            s.late_ticks, s.agent_ticks, fr.superseded, fr.skipped_ticks
        );
    } else if let Some(l) = s.latency_us {
        println!(
            "  sense-to-command latency p50 {:.1} us  p99 {:.1} us  max {:.1} us  late ticks {}",
            l.p50, l.p99, l.max, s.late_ticks
        );
    }
    if let Some(p) = s.pacing {
        println!(
            "  pacing: {} step(s) began more than a step late, worst lag {:.1} ms",
            p.behind_steps,
            p.max_lag_s * 1e3
        );
    }
    println!("  run directory {}", dir.display());
}
