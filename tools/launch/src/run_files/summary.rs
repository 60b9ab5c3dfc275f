//! The short summary printed at the end of a run. `summary.json` itself is
//! `swarm_rundir::Summary`, which writes and reads it.
//! Not for: computing the figures (the world and the recorder do).

use std::path::Path;
pub use swarm_rundir::Summary;

/// Why the steady-state means of a run are empty, if they are.
pub fn why_no_means(s: &Summary) -> Option<String> {
    if s.order.psi_scal_mean.is_some() || s.order.psi_vel_mean.is_some() {
        return None;
    }
    Some(if s.records == 0 {
        "no means: nothing was recorded (record.interval = 0)".to_string()
    } else if s.steady_after >= s.sim_s {
        format!(
            "no means: record.steady_after = {} s is not before the end of the run at {} s; set it lower, e.g. --set record.steady_after=0",
            s.steady_after, s.sim_s
        )
    } else {
        format!(
            "no means: no recorded sample at or after record.steady_after = {} s",
            s.steady_after
        )
    })
}

/// The warning for a configuration whose steady-state means will be empty, if so.
pub fn steady_after_warning(cfg: &swarm_model::Config) -> Option<String> {
    (cfg.record.steady_after >= cfg.duration).then(|| {
        format!(
            "warning: record.steady_after = {} s is not before the end of the run (duration = {} s), so the steady-state means (psi_scal, psi_vel, …) will be empty; set it lower, e.g. --set record.steady_after=0",
            cfg.record.steady_after, cfg.duration
        )
    })
}

/// The few lines printed at the end of a run.
pub fn print(s: &Summary, dir: &Path) {
    print!("{}", text(s, dir));
}

/// The few lines printed at the end of a run, as text (each line ends with a newline),
/// for a front end that prints them its own way (the Python package).
pub fn text(s: &Summary, dir: &Path) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let f = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
    writeln!(
        o,
        "{} {} run of {} agents, {:.1} s simulated in {:.2} s wall ({:.0}x real time)",
        s.status, s.engine, s.agents, s.sim_s, s.wall_s, s.speedup
    )
    .unwrap();
    writeln!(
        o,
        "  psi_scal {}  psi_vel {} m/s  (means over t >= {} s)  min distance {} m  collisions {}",
        f(s.order.psi_scal_mean),
        f(s.order.psi_vel_mean),
        s.steady_after,
        f(s.order.min_dist_min),
        s.collisions
    )
    .unwrap();
    if let Some(why) = why_no_means(s) {
        writeln!(o, "  ({why})").unwrap();
    }
    if let Some(a) = s.more.age_of_information_s {
        writeln!(
            o,
            "  age of information p50 {} s  p99 {} s  max {} s",
            a.p50, a.p99, a.max
        )
        .unwrap();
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
        writeln!(o, "  agents' timer lateness {}", ms(fr.timer_late_us, 1e-3)).unwrap();
        writeln!(o, "  agents' compute time   {}", ms(fr.compute_us, 1e-3)).unwrap();
        writeln!(
            o,
            "  command age at effect  {} (simulated)",
            ms(fr.command_age_s, 1e3)
        )
        .unwrap();
        writeln!(
            o,
            "  late ticks {} of {} ({} superseded, {} skipped)",
            s.late_ticks, s.agent_ticks, fr.superseded, fr.skipped_ticks
        )
        .unwrap();
    } else if let Some(l) = s.latency_us {
        writeln!(
            o,
            "  sense-to-command latency p50 {:.1} us  p99 {:.1} us  max {:.1} us  late ticks {}",
            l.p50, l.p99, l.max, s.late_ticks
        )
        .unwrap();
    }
    if let Some(p) = s.pacing {
        writeln!(
            o,
            "  pacing: {} step(s) began more than a step late, worst lag {:.1} ms",
            p.behind_steps,
            p.max_lag_s * 1e3
        )
        .unwrap();
    }
    writeln!(o, "  run directory {}", dir.display()).unwrap();
    o
}

#[cfg(test)]
mod tests {
    use super::{steady_after_warning, why_no_means, Summary};

    fn summary(records: u64, steady_after: f64, sim_s: f64, psi: Option<f64>) -> Summary {
        let mut s: Summary = serde_json::from_str(
            r#"{"status":"completed","engine":"in-process","scenario":"flocking","agents":2,"seed":1,
               "psi_scal_mean":null,"psi_vel_mean":null,"mean_nn_dist_mean":null,"min_dist_min":null,
               "collisions":0,"agent_ticks":0,"late_ticks":0,"latency_us":null,
               "messages":{"sent":0,"delivered":0,"lost":0},"rejected_commands":0,"restarts":0,
               "target_reached_s":null,"sim_s":0,"wall_s":0,"speedup":0}"#,
        )
        .unwrap();
        (s.records, s.steady_after, s.sim_s, s.order.psi_scal_mean) =
            (records, steady_after, sim_s, psi);
        s
    }

    #[test]
    fn empty_means_come_with_their_reason() {
        assert_eq!(why_no_means(&summary(10, 0.0, 30.0, Some(0.5))), None);
        let why = why_no_means(&summary(301, 60.0, 30.0, None)).unwrap();
        assert!(
            why.contains("record.steady_after = 60 s") && why.contains("end of the run at 30 s"),
            "{why}"
        );
        let why = why_no_means(&summary(0, 0.0, 30.0, None)).unwrap();
        assert!(why.contains("record.interval = 0"), "{why}");
    }

    #[test]
    fn a_steady_state_after_the_end_is_warned_of() {
        let mut cfg = swarm_model::Config::default();
        cfg.duration = 30.0;
        cfg.record.steady_after = 60.0;
        let w = steady_after_warning(&cfg).unwrap();
        assert!(
            w.contains("record.steady_after = 60 s") && w.contains("duration = 30 s"),
            "{w}"
        );
        cfg.record.steady_after = 29.0;
        assert_eq!(steady_after_warning(&cfg), None);
    }
}
