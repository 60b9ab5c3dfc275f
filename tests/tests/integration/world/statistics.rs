//! Statistical tests of the noise and clock models as the world serves them: the GPS
//! error every agent senses at t = 0 (Appendix B's stationary law), the served tick
//! intervals of a jittered sensor clock, and the step slips of drifting clocks. Each
//! compares with figures worked out by hand from the model, with tolerances several
//! standard errors wide and far narrower than the effect of a wrong formula.
//! Not for: the noise processes in isolation (unit tests of `gps` and `robot`), or
//! properties that must hold for every input (`properties.rs`).

use swarm_agent::clock::SensorClock;
use swarm_agent::Agent;
use swarm_model::config::{Config, Phase, Scenario};
use swarm_model::protocol::RadioMsg;
use swarm_world::World;

/// The steps at which each agent was sensed, over `steps` world steps driven as the
/// engines drive them (sense every due agent, let its `Agent` answer, submit, advance).
/// Also checks that no agent's own schedule asks for a tick at or before the step that
/// is serving it: the world would serve such a tick at the next step anyway, but the
/// clock is to say so itself (`clock.rs`).
fn served_steps(cfg: &Config, steps: u64) -> Vec<Vec<u64>> {
    let mut w = World::new(cfg).expect("the agents fit in the initial square");
    let mut agents: Vec<Agent> = (0..cfg.agents).map(|i| Agent::new(i, cfg)).collect();
    for (i, a) in agents.iter_mut().enumerate() {
        w.join(i as u32, a.first_tick());
    }
    let mut served = vec![Vec::new(); agents.len()];
    let (mut due, mut msgs): (Vec<u32>, Vec<RadioMsg>) = (Vec::new(), Vec::new());
    for _ in 0..steps {
        w.due_agents(&mut due);
        for &id in &due {
            let h = w.sense(id, &mut msgs);
            assert_eq!(w.sensed_step(id), Some(h.step));
            served[id as usize].push(h.step);
            let c = agents[id as usize].on_sense(&h, &msgs).unwrap();
            assert!(
                cfg.step_at_or_after(c.next_tick) > h.step,
                "agent {id} served at step {} (t = {}) asks for its next tick at t = {}",
                h.step,
                h.t,
                c.next_tick
            );
            w.submit(id, &c).unwrap();
        }
        w.advance();
    }
    assert_eq!(w.stats().late_ticks, 0, "lockstep answers are never late");
    served
}

fn intervals(steps: &[u64]) -> Vec<u64> {
    steps.windows(2).map(|p| p[1] - p[0]).collect()
}

#[test]
fn sensed_minus_true_state_at_t0_has_the_stationary_gps_variances() {
    // Appendix B at σ_s = 0.005 m²/s²: D_s = sqrt(2 · 0.1 · 0.005)/3 = 0.0105409 s⁻², so
    // the position error has variance σ_s/D_s = 0.474342 m² per axis and the velocity
    // error σ_s = 0.005 m²/s² (by hand, not from `GpsParams`). D_s twice as large, or
    // without the /3, would give 0.237 or 0.158 m².
    let (want_x, want_v) = (0.005 / (0.001f64.sqrt() / 3.0), 0.005);
    // 5 seeds × 2000 agents × 2 axes = 20 000 independent Gaussian draws: the sample
    // variance has a relative standard error of sqrt(2 / 20 000) = 1 %, so ±5 % is five
    // of them wide.
    let (mut sx, mut sv, mut n) = (0.0, 0.0, 0u64);
    for seed in 1..=5 {
        let mut cfg = Config::default();
        cfg.seed = seed;
        cfg.scenario = Scenario::Flocking;
        cfg.agents = 2000;
        cfg.init.size = 300.0;
        cfg.flocking.arena_size = 400.0;
        cfg.robot.gps_sigma = 0.005;
        cfg.robot.outer_noise = 0.0;
        cfg.validate().expect("a valid configuration");
        let mut w = World::new(&cfg).expect("2000 agents fit in a 300 m square");
        let (pos, vel) = (w.positions().to_vec(), w.velocities().to_vec());
        let mut msgs = Vec::new();
        for id in 0..cfg.agents {
            let h = w.sense(id, &mut msgs);
            assert_eq!(h.step, 0);
            assert_eq!(h.pos[2], 0.0);
            assert_eq!(h.vel[2], 0.0);
            let i = id as usize;
            for k in 0..2 {
                let (ex, ev) = (h.pos[k] - pos[i][k], h.vel[k] - vel[i][k]);
                sx += ex * ex;
                sv += ev * ev;
                n += 1;
            }
        }
    }
    let (var_x, var_v) = (sx / n as f64, sv / n as f64);
    assert!(
        (var_x / want_x - 1.0).abs() < 0.05,
        "sensed − true position: variance {var_x} m², expected σ_s/D_s = {want_x}"
    );
    assert!(
        (var_v / want_v - 1.0).abs() < 0.05,
        "sensed − true velocity: variance {var_v} m²/s², expected σ_s = {want_v}"
    );
}

#[test]
fn jittered_ticks_are_served_at_least_a_step_apart_and_average_t_s() {
    // t_s = 0.2 s = 20 steps, jitter 0.1 s. Tick k+1 is drawn at or before the instant
    // that served tick k when 0.2 + 0.1 (z_{k+1} − z_k) ≤ 0, for 7.9 % of pairs of draws
    // (P(N(0, 1) ≥ 2/√2)), and within the next step for about 1 % more: those are
    // served one step after the one before (9.5 % of the intervals in this run). No
    // tick is skipped in lockstep, so over n intervals the mean is about
    // t_s + 0.1 (z_n − z_0)/n, whose standard deviation at n = 5000 is 0.014 % of t_s:
    // the ±0.2 % band is 14 of them. Skipping the ticks whose nominal instant a served
    // tick's jitter has passed (2.3 % of them, z > 2) made it 20.49 steps.
    let mut cfg = Config::default();
    cfg.agents = 1;
    cfg.clock.phase = Phase::Sync;
    cfg.clock.jitter = 0.1;
    cfg.robot.sensor_period = 0.2;
    cfg.robot.gps_sigma = 0.0;
    cfg.robot.outer_noise = 0.0;
    cfg.flocking.arena_size = 1e4;
    cfg.duration = 1001.0;
    cfg.validate().expect("a valid configuration");
    let served = served_steps(&cfg, 100_100).remove(0);
    let iv = intervals(&served);
    assert!(iv.iter().all(|&d| d >= 1));
    let mean = (served[served.len() - 1] - served[0]) as f64 / iv.len() as f64;
    assert!(
        (mean / 20.0 - 1.0).abs() < 0.002,
        "mean served interval {mean} steps over {} ticks, t_s = 20 steps",
        iv.len()
    );
    assert!(iv.len() >= 5000, "{} intervals", iv.len());
    let one_step = iv.iter().filter(|&&d| d == 1).count() as f64 / iv.len() as f64;
    assert!(
        (0.05..0.12).contains(&one_step),
        "{:.1} % of the intervals are one step: is the jitter applied?",
        100.0 * one_step
    );
}

#[test]
fn drifting_clocks_slip_one_step_every_1_over_20e_ticks() {
    // t_s = 0.2 s = 20 steps of dt = 0.01 s. A clock of period t_s (1 + e) serves tick
    // k at step ceil(phase/dt + 20 k (1 + e)): each interval is 20 steps or one more
    // (e > 0) or less (e < 0), and over n intervals the served steps advance by
    // 20 n (1 + e) ± 1, so the number of slips is 20 n |e| ± 1, a slip every 1/(20|e|)
    // ticks (50 at |e| = 1e-3). A clock that ignored its drift would never slip.
    let mut cfg = Config::default();
    cfg.agents = 12;
    cfg.seed = 3;
    cfg.clock.phase = Phase::Random;
    cfg.clock.drift_ppm = 1000.0;
    cfg.robot.sensor_period = 0.2;
    cfg.robot.gps_sigma = 0.0;
    cfg.robot.outer_noise = 0.0;
    cfg.flocking.arena_size = 1e4;
    cfg.duration = 401.0;
    cfg.validate().expect("a valid configuration");
    let rate_error = |id: u32| SensorClock::new(&cfg, id).period() / 0.2 - 1.0;
    let served = served_steps(&cfg, 40_100);
    let largest = (0..cfg.agents)
        .max_by(|&a, &b| rate_error(a).abs().total_cmp(&rate_error(b).abs()))
        .unwrap();
    assert!(
        rate_error(largest).abs() > 0.8e-3,
        "the test wants a clock near the 1000 ppm bound, got {}",
        rate_error(largest)
    );
    for (id, steps) in served.iter().enumerate() {
        let e = rate_error(id as u32);
        assert!(e.abs() <= 1e-3 * (1.0 + 1e-9), "agent {id}: e = {e}");
        let iv = intervals(steps);
        assert!(iv.len() >= 1990, "agent {id}: {} intervals", iv.len());
        let slip = if e > 0.0 { 21 } else { 19 };
        assert!(
            iv.iter().all(|&d| d == 20 || d == slip),
            "agent {id} (e = {e}): intervals other than 20 and {slip} steps"
        );
        let slips: Vec<usize> = (iv.iter().enumerate())
            .filter(|&(_, &d)| d != 20)
            .map(|(k, _)| k)
            .collect();
        let expect = iv.len() as f64 * 20.0 * e.abs();
        assert!(
            (slips.len() as f64 - expect).abs() <= 1.0 + 1e-6,
            "agent {id} (e = {e:e}): {} slips over {} ticks, expected {expect:.2}",
            slips.len(),
            iv.len()
        );
        if id as u32 == largest {
            let every = 1.0 / (20.0 * e.abs());
            assert!(slips.len() >= 30);
            for g in slips.windows(2).map(|p| (p[1] - p[0]) as f64) {
                assert!(
                    (g - every).abs() < 1.0 + 1e-6,
                    "agent {id} (e = {e:e}): slips {g} ticks apart, expected every {every:.2}"
                );
            }
        }
    }
}
