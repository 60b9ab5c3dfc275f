//! Property tests of Eq. (1) as the world integrates it: the controller acceleration is
//! finite and capped at a_max, a whole World + Agent run never changes a true velocity
//! faster than a_max, and a lone noiseless agent relaxes to v_flock with time constant
//! τ_CTRL.

use proptest::prelude::*;
use swarm_agent::Agent;
use swarm_e2e::strategies::{finite, log_uniform, positive, proptest_config, vec3};
use swarm_model::config::{Config, Phase, Scenario};
use swarm_model::protocol::RadioMsg;
use swarm_model::Vec3;
use swarm_world::World;
use swarm_world::{controller_acceleration, integrate, IntegrationParameters};

/// One world step driven exactly as the engines drive it: sense every due agent, let its
/// `Agent` answer, submit, advance.
fn step(w: &mut World, agents: &mut [Agent], due: &mut Vec<u32>, msgs: &mut Vec<RadioMsg>) {
    w.due_agents(due);
    for &id in due.iter() {
        let h = w.sense(id, msgs);
        let c = agents[id as usize]
            .on_sense(&h, msgs)
            .expect("the agent answers the world's sample");
        w.submit(id, &c)
            .unwrap_or_else(|r| panic!("the world refused agent {id}'s command {c:?}: {r}"));
    }
    w.advance();
}

proptest! {
    #![proptest_config(proptest_config())]

    // Guards Eq. (1)'s controller: finite, never above a_max, (v_d − v)/τ below the cap.
    #[test]
    fn controller_acceleration_is_finite_and_capped(
        v_d in vec3(1e3),
        v in vec3(50.0),
        noise in prop_oneof![Just(Vec3::zeros()), vec3(1.0)],
        same in any::<bool>(),
        tau in positive(1e3),
        a_max in positive(1e3),
        dims in prop_oneof![Just(2usize), Just(3usize)],
    ) {
        let v_m = v + noise;
        let v_d = if same { v_m } else { v_d };
        let a = controller_acceleration(&v_d, &v_m, tau, a_max);
        prop_assert!(finite(&a), "a({v_d:?}, {v_m:?}, {tau}, {a_max}) = {a:?}");
        // (Scaled by a_max first: for a tiny a_max the squares in |a| would underflow.)
        prop_assert!((a / a_max).norm() <= 1.0 + 1e-12, "|a| = {} > a_max = {a_max}", a.norm());
        let e = v_d - v_m;
        if same {
            prop_assert_eq!(a, Vec3::zeros());
        } else if e.norm() / tau < a_max && e.norm() > 0.0 {
            let expect = e / tau;
            prop_assert!(
                (a - expect).amax() <= 1e-12 * expect.amax(),
                "a = {a:?}, (v_d − v)/τ = {expect:?}"
            );
        }
        // The same bound holds for the velocity change of one noiseless Euler step.
        let p = IntegrationParameters { dt: 0.01, tau_ctrl: tau, a_max, outer_noise: 0.0, dims };
        let (mut x, mut vv) = (Vec3::zeros(), v);
        integrate(&mut x, &mut vv, &v_d, &noise, &[1.0, -1.0, 1.0], &p);
        prop_assert!(
            (vv - v).norm() <= a_max * p.dt * (1.0 + 1e-12) + 1e-12,
            "|Δv| = {} > a_max dt = {}", (vv - v).norm(), a_max * p.dt
        );
    }
}

/// A noisy-GPS, noiseless-outer world case.
#[derive(Debug, Clone)]
struct WorldCase {
    scenario: Scenario,
    dims: u32,
    agents: u32,
    seed: u64,
    a_max: f64,
    tau_ctrl: f64,
    v_max: f64,
    gps_sigma: f64,
    phase: Phase,
    delay: f64,
    /// Per agent: a velocity to start with, or `None` to keep the initial condition's.
    initial: Vec<Option<Vec3>>,
}

fn world_case() -> impl Strategy<Value = WorldCase> {
    (
        prop_oneof![
            Just(Scenario::Flocking),
            Just(Scenario::Target),
            Just(Scenario::Hover)
        ],
        prop_oneof![Just(2u32), Just(3u32)],
        1u32..=6,
        0..=i64::MAX as u64,
        log_uniform(1e-2, 1e3),
        log_uniform(1e-2, 1e2),
        log_uniform(1e-1, 1e3),
        prop_oneof![Just(0.0), log_uniform(1e-4, 1.0)],
        prop_oneof![Just(Phase::Sync), Just(Phase::Random)],
        prop_oneof![Just(0.0), 0.0..=1.0f64],
        prop::collection::vec(prop::option::of(vec3(50.0)), 6),
    )
        .prop_map(
            |(
                scenario,
                dims,
                agents,
                seed,
                a_max,
                tau_ctrl,
                v_max,
                gps_sigma,
                phase,
                delay,
                init,
            )| {
                WorldCase {
                    scenario,
                    dims,
                    agents,
                    seed,
                    a_max,
                    tau_ctrl,
                    v_max,
                    gps_sigma,
                    phase,
                    delay,
                    initial: init,
                }
            },
        )
}

proptest! {
    #![proptest_config(proptest_config())]

    // Guards Eq. (1) end to end: without outer noise no true |Δv| per step exceeds a_max dt.
    #[test]
    fn world_velocity_changes_at_most_a_max_dt_per_step(case in world_case()) {
        let mut cfg = Config::default();
        cfg.scenario = case.scenario;
        cfg.space.dims = case.dims;
        cfg.agents = case.agents;
        cfg.seed = case.seed;
        cfg.robot.outer_noise = 0.0;
        cfg.robot.a_max = case.a_max;
        cfg.robot.tau_ctrl = case.tau_ctrl;
        cfg.robot.v_max = case.v_max;
        cfg.robot.gps_sigma = case.gps_sigma;
        cfg.clock.phase = case.phase;
        cfg.radio.delay = case.delay;
        cfg.duration = 10.0;
        prop_assert_eq!(cfg.validate(), Ok(()));
        let dt = cfg.clock.dt;
        let bound = case.a_max * dt + 1e-12;
        let mut w = World::new(&cfg).expect("a few agents fit in the initial square");
        let mut agents: Vec<Agent> = (0..case.agents).map(|i| Agent::new(i, &cfg)).collect();
        for (i, a) in agents.iter_mut().enumerate() {
            if let Some(v) = case.initial[i] {
                let v = if case.dims == 2 { Vec3::new(v.x, v.y, 0.0) } else { v };
                w.set_state(i as u32, w.positions()[i], v);
            }
            w.join(i as u32, a.first_tick());
        }
        let (mut due, mut msgs) = (Vec::new(), Vec::new());
        for k in 0..300 {
            let before = w.velocities().to_vec();
            step(&mut w, &mut agents, &mut due, &mut msgs);
            for (i, (v0, v1)) in before.iter().zip(w.velocities()).enumerate() {
                let dv = (v1 - v0).norm();
                prop_assert!(finite(v1), "agent {i} at step {k}: v = {v1:?}");
                prop_assert!(
                    dv <= bound,
                    "agent {i} at step {k}: |Δv| = {dv} > a_max dt = {} (v {v0:?} -> {v1:?})",
                    case.a_max * dt
                );
                if case.dims == 2 {
                    prop_assert_eq!(v1.z, 0.0);
                }
            }
        }
        prop_assert_eq!(w.stats().rejected_commands, 0);
        prop_assert!(w.stats().commands > 0);
    }
}

/// A lone, noiseless flocking agent far from the walls, started at the origin with
/// velocity (v0, 0, 0); returns its speed after each of `steps` world steps.
fn lone_agent_speeds(tau: f64, v_flock: f64, v0: f64, dims: u32, steps: usize) -> Vec<Vec3> {
    let mut cfg = Config::default();
    cfg.scenario = Scenario::Flocking;
    cfg.agents = 1;
    cfg.space.dims = dims;
    cfg.robot.tau_ctrl = tau;
    cfg.robot.gps_sigma = 0.0;
    cfg.robot.outer_noise = 0.0;
    cfg.clock.phase = Phase::Sync;
    cfg.flocking.v_flock = v_flock;
    cfg.flocking.arena_size = 1e4;
    cfg.validate().expect("a valid configuration");
    assert!(v_flock <= cfg.robot.v_max);
    assert!(
        (v_flock - v0) / tau < cfg.robot.a_max,
        "stay below the a_max cap"
    );
    let mut w = World::new(&cfg).unwrap();
    let mut agents = vec![Agent::new(0, &cfg)];
    w.set_state(0, Vec3::zeros(), Vec3::new(v0, 0.0, 0.0));
    assert_eq!(agents[0].first_tick(), 0.0);
    w.join(0, 0.0);
    let (mut due, mut msgs) = (Vec::new(), Vec::new());
    (0..steps)
        .map(|_| {
            step(&mut w, &mut agents, &mut due, &mut msgs);
            w.velocities()[0]
        })
        .collect()
}

/// Checks |v(t)| against v_flock − (v_flock − v0) e^(−t/τ), within 1 %, at t = τ/2, τ, 2τ, 3τ.
fn check_relaxation(tau: f64, v_flock: f64, v0: f64, dims: u32) -> Result<(), String> {
    let dt = Config::default().clock.dt;
    let checks: Vec<usize> = [0.5, 1.0, 2.0, 3.0]
        .iter()
        .map(|m| (m * tau / dt).round() as usize)
        .collect();
    let speeds = lone_agent_speeds(tau, v_flock, v0, dims, *checks.last().unwrap());
    for &k in &checks {
        let v = speeds[k - 1];
        let t = k as f64 * dt;
        let expect = v_flock - (v_flock - v0) * (-t / tau).exp();
        let got = v.norm();
        if (got - expect).abs() > 0.01 * expect {
            return Err(format!(
                "τ = {tau}, v_flock = {v_flock}, v0 = {v0}: |v({t})| = {got}, expected {expect}"
            ));
        }
        if v.y != 0.0 || v.z != 0.0 {
            return Err(format!("velocity left the x axis: {v:?}"));
        }
    }
    Ok(())
}

// Guards Eq. (1)'s time constant end to end: |v| → v_flock as 1 − e^(−t/τ) for τ = 0.5, 1, 2.
#[test]
fn lone_agent_reaches_v_flock_with_time_constant_tau() {
    for tau in [0.5, 1.0, 2.0] {
        for dims in [2, 3] {
            check_relaxation(tau, 2.0, 0.5, dims).unwrap();
        }
    }
}

proptest! {
    #![proptest_config(proptest_config())]

    // Guards the same relaxation law for random τ_CTRL, v_flock and starting speed.
    #[test]
    fn lone_agent_relaxation_holds_for_random_parameters(
        tau in 0.5..=2.0f64,
        v_flock in 0.5..=2.5f64,
        frac in 0.05..=0.95f64,
        dims in prop_oneof![Just(2u32), Just(3u32)],
    ) {
        let r = check_relaxation(tau, v_flock, frac * v_flock, dims);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}
