//! Scenario tests of the in-process engine: the paper's qualitative results that the
//! model must reproduce (Section 5), each over several seeds.

use swarm_launch::run_in_process;
use swarm_model::config::{Config, Scenario};

fn run(cfg: &Config) -> swarm_launch::Summary {
    let dir = tempfile::tempdir().unwrap();
    run_in_process(cfg, dir.path()).expect("run completes")
}

fn no_noise(mut cfg: Config) -> Config {
    cfg.robot.gps_sigma = 0.0;
    cfg.robot.outer_noise = 0.0;
    cfg
}

/// Strong viscous friction without noise or delay gives an ordered, collision-free flock.
#[test]
fn strong_friction_flocks_without_collisions() {
    for seed in 1..=3 {
        let mut cfg = no_noise(Config::default());
        cfg.seed = seed;
        cfg.radio.delay = 0.0;
        cfg.flocking.friction = 100.0;
        let s = run(&cfg);
        let psi = s.order.psi_scal_mean.unwrap();
        assert!(psi > 0.9, "seed {seed}: <psi_scal> = {psi}");
        assert_eq!(s.collisions, 0, "seed {seed}");
    }
}

/// Without friction, 1 s of delay and the paper's noise leave the flock disordered (Fig. 1).
#[test]
fn no_friction_with_delay_and_noise_stays_disordered() {
    for seed in 1..=3 {
        let mut cfg = Config::default();
        cfg.seed = seed;
        cfg.flocking.friction = 0.0;
        assert_eq!(cfg.radio.delay, 1.0);
        let s = run(&cfg);
        let psi = s.order.psi_scal_mean.unwrap();
        assert!(psi < 0.2, "seed {seed}: <psi_scal> = {psi}");
    }
}

/// Started around the target at rest, without noise or delay, the flock settles there.
#[test]
fn hover_settles_around_the_target() {
    for seed in 1..=3 {
        let mut cfg = no_noise(Config::default());
        cfg.seed = seed;
        cfg.scenario = Scenario::Hover;
        cfg.radio.delay = 0.0;
        cfg.duration = 300.0;
        cfg.record.steady_after = 120.0;
        let s = run(&cfg);
        let v = s.order.psi_vel_mean.unwrap();
        assert!(v < 0.2, "seed {seed}: <psi_vel> after 120 s = {v} m/s");
        assert_eq!(s.collisions, 0, "seed {seed}");
        // The hover start (a disc of radius r_trg = 6.5 m) is within 2 r_CoM = 24.6 m.
        assert_eq!(s.more.target_reached_s, Some(0.0), "seed {seed}");
    }
}

/// From 100 m away, target tracking brings every agent within 2 r_CoM of the target in 300 s.
#[test]
fn target_tracking_reaches_the_target() {
    for seed in 1..=3 {
        let mut cfg = Config::default();
        cfg.seed = seed;
        cfg.scenario = Scenario::Target;
        cfg.duration = 300.0;
        let s = run(&cfg);
        let t = s.more.target_reached_s.expect("target reached");
        // The farthest start is ~117 m from the target, 92 m outside 2 r_CoM: at most
        // v_max = 4 m/s that takes 23 s; the paper's Fig. 4 (right) has ~50 s at
        // C_frict = 20 m², t_del = 1 s, so 120 s catches a flock that barely moves.
        assert!(t > 20.0 && t < 120.0, "seed {seed}: reached at {t} s");
    }
}

/// A moving target is followed: after it starts, the flock keeps up with it.
#[test]
fn a_moving_target_is_followed() {
    let mut cfg = no_noise(Config::default());
    cfg.scenario = Scenario::Hover;
    cfg.radio.delay = 0.0;
    cfg.target.velocity = [0.5, 0.0, 0.0];
    cfg.duration = 200.0;
    let dir = tempfile::tempdir().unwrap();
    run_in_process(&cfg, dir.path()).unwrap();
    let traj = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let last: Vec<Vec<f64>> = traj
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("200.00,"))
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(last.len(), 10);
    let mean_x = last.iter().map(|r| r[2]).sum::<f64>() / 10.0;
    // The target is at 100 + 0.5 * 200 = 200 m.
    assert!(
        (mean_x - 200.0).abs() < 2.0 * cfg.target.r_com,
        "flock centre at x = {mean_x}"
    );
}

/// 3D runs work end to end and leave the third axis in play.
#[test]
fn three_dimensional_flocking_runs() {
    let mut cfg = Config::default();
    cfg.space.dims = 3;
    cfg.duration = 60.0;
    let dir = tempfile::tempdir().unwrap();
    let s = run_in_process(&cfg, dir.path()).unwrap();
    assert!(s.order.psi_scal_mean.is_some_and(f64::is_finite));
    let traj = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    // The start draws z too, so z being non-zero proves nothing: every agent's z must
    // have changed between t = 0 and t = 60 s.
    let z_at = |t: &str| -> Vec<f64> {
        traj.lines()
            .skip(1)
            .filter(|l| l.starts_with(&format!("{t},")))
            .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
            .collect()
    };
    let (z0, z1) = (z_at("0.00"), z_at("60.00"));
    assert_eq!((z0.len(), z1.len()), (10, 10));
    assert!(
        z0.iter().zip(&z1).all(|(a, b)| (a - b).abs() > 1e-6),
        "{z0:?} -> {z1:?}"
    );
}

/// A preset of `scenarios/`, parsed like `swarm run FILE` does.
fn preset(name: &str) -> Config {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    Config::from_toml(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The collision count of `metrics.csv` at simulated time `t` (the row `t,...`).
fn collisions_at(dir: &std::path::Path, t: &str) -> u64 {
    let metrics = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let row = metrics
        .lines()
        .find(|l| l.starts_with(&format!("{t},")))
        .unwrap_or_else(|| panic!("no metrics row at t = {t}"));
    row.rsplit(',').next().unwrap().parse().unwrap()
}

/// Runs a 2018-model preset and returns its summary and the collisions it had after the
/// start (the first 10 s: every agent starts 8 m from the nearest, in a random direction,
/// and hears nobody for the first t_del = 1 s).
fn run_2018(cfg: &Config) -> (swarm_launch::Summary, u64) {
    assert_eq!(cfg.agent.controller, "vasarhelyi2018");
    let dir = tempfile::tempdir().unwrap();
    let s = run_in_process(cfg, dir.path()).expect("run completes");
    let after_start = s.collisions - collisions_at(dir.path(), "10.00");
    (s, after_start)
}

/// The 2018 model with its optimised parameters, in the 250 m arena with 1 s delay and
/// the noise: an ordered flock (the optimisation's order parameter, velocity correlation,
/// was 0.9 there), collision-free once started, at a mean speed below v_flock = 4 m/s
/// but not stalled (the walls' shill term slows agents that fly within ~50 m of a wall).
#[test]
fn the_2018_model_with_its_optimised_parameters_flocks_without_collisions() {
    let base = preset("vasarhelyi2018-optimised.toml");
    assert_eq!((base.agents, base.duration), (100, 600.0));
    for (agents, seed) in [(100, 1), (30, 2), (30, 3)] {
        let mut cfg = base.clone();
        cfg.agents = agents;
        cfg.seed = seed;
        let (s, late) = run_2018(&cfg);
        let psi = s.order.psi_scal_mean.unwrap();
        let speed = s.order.psi_vel_mean.unwrap();
        assert!(psi > 0.85, "N = {agents}, seed {seed}: <psi_scal> = {psi}");
        assert!(
            speed > 2.5 && speed < 4.0,
            "N = {agents}, seed {seed}: <psi_vel> = {speed}"
        );
        assert_eq!(late, 0, "N = {agents}, seed {seed}: collisions after 10 s");
    }
}

/// The ordered preset (four times the optimised alignment) is clearly more ordered than
/// the optimised one at N = 10 and 30, and collision-free.
#[test]
fn the_2018_models_ordered_preset_is_clearly_ordered() {
    let ordered = preset("vasarhelyi2018-ordered.toml");
    let optimised = preset("vasarhelyi2018-optimised.toml");
    assert_eq!(
        ordered.vasarhelyi.c_frict,
        4.0 * optimised.vasarhelyi.c_frict
    );
    for (agents, seed) in [(10, 1), (10, 2), (30, 1)] {
        let mut cfg = ordered.clone();
        cfg.agents = agents;
        cfg.seed = seed;
        let (s, late) = run_2018(&cfg);
        let psi = s.order.psi_scal_mean.unwrap();
        assert!(psi > 0.93, "N = {agents}, seed {seed}: <psi_scal> = {psi}");
        assert_eq!(s.collisions, 0, "N = {agents}, seed {seed}: {late} late");
        let mut weaker = optimised.clone();
        weaker.agents = agents;
        weaker.seed = seed;
        let (w, _) = run_2018(&weaker);
        let w_psi = w.order.psi_scal_mean.unwrap();
        assert!(w_psi < psi, "N = {agents}, seed {seed}: {w_psi} >= {psi}");
    }
}

/// robotsim's shipped parameters run under this controller: 100 agents in its 460 m
/// arena keep close to the cruise speed, collision-free once started. (Their order is
/// the subject of the comparison in docs/EXPERIMENTS.md, not asserted here.)
#[test]
fn the_2018_model_runs_robotsims_shipped_parameters() {
    let cfg = preset("vasarhelyi2018-robotsim.toml");
    assert_eq!((cfg.agents, cfg.flocking.arena_size), (100, 460.0));
    let (s, late) = run_2018(&cfg);
    let speed = s.order.psi_vel_mean.unwrap();
    assert!(speed > 3.5 && speed < 4.2, "<psi_vel> = {speed}");
    assert_eq!(late, 0);
    assert!(s.order.psi_scal_mean.unwrap().is_finite());
}
