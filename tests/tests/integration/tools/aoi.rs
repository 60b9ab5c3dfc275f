//! Age of information and the flocking-state means of whole in-process runs, read back
//! from `summary.json` and `aoi.csv` as a user would.

use swarm_launch::run_in_process;
use swarm_model::config::{Config, Phase, Scenario};

fn run(cfg: &Config) -> (serde_json::Value, String) {
    let dir = tempfile::tempdir().unwrap();
    run_in_process(cfg, dir.path()).expect("run completes");
    let s = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    let aoi = std::fs::read_to_string(dir.path().join("aoi.csv")).unwrap();
    (serde_json::from_str(&s).unwrap(), aoi)
}

fn quiet(phase: Phase) -> Config {
    let mut cfg = Config::default();
    cfg.robot.gps_sigma = 0.0;
    cfg.robot.outer_noise = 0.0;
    cfg.radio.range = 1000.0;
    cfg.duration = 20.0;
    cfg.clock.phase = phase;
    cfg
}

/// Sync clocks, t_del = 1 s = 5 ticks: a message arrives exactly at a tick and the
/// command takes effect at once, so every age is 1 s; 10 agents hear 9 others at every
/// tick from t = 1 s on.
#[test]
fn sync_ages_equal_the_delay() {
    let (s, csv) = run(&quiet(Phase::Sync));
    let a = &s["age_of_information_s"];
    for k in ["mean", "p50", "p90", "p99", "max"] {
        assert_eq!(a[k].as_f64(), Some(1.0), "{k}: {a}");
    }
    // Ticks at 1.0, 1.2, ..., 19.8 s: 95 ticks, 10 agents, 9 senders each.
    assert_eq!(a["count"].as_u64(), Some(95 * 10 * 9));
    assert_eq!(csv, "age_s,count\n1,8550\n");
}

/// Random phases: a message waits for the recipient's next tick, uniformly up to one
/// sensor period: ages lie in [t_del, t_del + t_s) with a mean near t_del + t_s / 2.
#[test]
fn random_phase_adds_up_to_one_sensor_period() {
    let (s, _) = run(&quiet(Phase::Random));
    let a = &s["age_of_information_s"];
    let f = |k: &str| a[k].as_f64().unwrap();
    assert!(f("p50") >= 1.0 && f("max") < 1.2 + 1e-9, "{a}");
    assert!((f("mean") - 1.1).abs() < 0.03, "{a}");
    assert!(f("p99") > 1.15, "{a}");
}

/// Target tracking: the flocking-state mean stops at target_reached_s, so it differs
/// from the mean over the whole steady state that includes the hovering.
#[test]
fn flocking_state_mean_covers_the_approach_only() {
    let mut cfg = quiet(Phase::Sync);
    cfg.scenario = Scenario::Target;
    cfg.radio.range = 100.0;
    cfg.duration = 150.0;
    cfg.record.steady_after = 0.0;
    let (s, _) = run(&cfg);
    let reached = s["target_reached_s"].as_f64().expect("target reached");
    assert!(reached < 120.0, "reached at {reached} s");
    let fl = s["psi_vel_flocking_mean"].as_f64().unwrap();
    let all = s["psi_vel_mean"].as_f64().unwrap();
    // Flying at up to v0 = 2 m/s before, nearly at rest after: the approach is faster.
    assert!(fl > all + 0.2, "flocking {fl} vs whole run {all}");
    assert!(s["psi_scal_flocking_mean"].as_f64().is_some());
    // The hover scenario starts at the target: no flocking state.
    cfg.scenario = Scenario::Hover;
    cfg.duration = 10.0;
    let (h, _) = run(&cfg);
    assert!(h["psi_scal_flocking_mean"].is_null());
}
