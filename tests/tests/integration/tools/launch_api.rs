//! Tests of `swarm-launch`'s API used as a front end other than `swarm run` would use
//! it: an in-process and a lockstep run of the same configuration give the same summary
//! bit for bit, the progress is told as a typed value, and an interrupt through the API
//! ends a run as interrupted with no shared memory left.

use std::time::{Duration, Instant};
use swarm_e2e::process::leftovers_of;
use swarm_e2e::run::{scratch, swarm_bin, NAMESPACE};
use swarm_e2e::serial::serial;
use swarm_launch::{Finished, Launch, Mode, Progress};
use swarm_model::Config;

fn config(agents: u32, duration: f64) -> Config {
    let mut cfg = Config::default();
    cfg.agents = agents;
    cfg.duration = duration;
    cfg.record.steady_after = 1.0;
    cfg
}

/// A multi-process run started by this test process: the roles are the real `swarm`,
/// the run in the tests' namespace.
fn processes(cfg: Config, mode: Mode) -> Launch {
    Launch::new(cfg, mode)
        .program(swarm_bin())
        .namespace(NAMESPACE)
}

/// The summary's figures, without what must differ between two runs (wall time, engine,
/// provenance).
fn figures(f: &Finished) -> serde_json::Value {
    let mut v = serde_json::to_value(&f.summary).unwrap();
    for k in [
        "engine",
        "wall_s",
        "speedup",
        "provenance",
        "latency_us",
        "late_ticks",
    ] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

#[test]
fn in_process_and_lockstep_runs_through_the_api_agree_bit_for_bit() {
    let _g = serial();
    let tmp = scratch();
    let cfg = config(4, 6.0);
    let mut seen: Vec<Progress> = Vec::new();
    let a = Launch::new(cfg.clone(), Mode::InProcess)
        .out(tmp.path().join("in-process"))
        .run(&mut |p: Progress| seen.push(p))
        .expect("the in-process run completes");
    // Told at every step, in order, up to the end.
    assert!(seen.len() > 10, "{}", seen.len());
    assert!(seen.windows(2).all(|w| w[0].t <= w[1].t));
    assert!(seen
        .iter()
        .all(|p| p.duration == 6.0 && p.fraction() <= 1.0));
    let b = processes(cfg, Mode::Lockstep)
        .out(tmp.path().join("lockstep"))
        .run(&mut ())
        .expect("the lockstep run completes");
    for f in [&a, &b] {
        assert!(!f.interrupted);
        assert_eq!(f.summary.status, "completed");
        assert!(f.dir.join("summary.json").exists(), "{}", f.dir.display());
    }
    assert_eq!(a.summary.engine, "in-process");
    assert_eq!(b.summary.engine, "lockstep");
    assert!(a.summary.order.psi_scal_mean.is_some());
    assert_eq!(figures(&a), figures(&b));
    assert_eq!(
        std::fs::read(a.dir.join("trajectory.csv")).unwrap(),
        std::fs::read(b.dir.join("trajectory.csv")).unwrap()
    );
    // The summary returned is the one written.
    let written = swarm_rundir::Summary::read(&b.dir).unwrap();
    assert_eq!(
        serde_json::to_value(&written).unwrap(),
        serde_json::to_value(&b.summary).unwrap()
    );
}

#[test]
fn an_interrupt_through_the_api_ends_a_run_as_interrupted_and_leaves_no_shared_memory() {
    let _g = serial();
    let tmp = scratch();
    let running = processes(config(4, 600.0), Mode::Realtime)
        .out(tmp.path().join("r"))
        .start()
        .expect("the run starts");
    // Under way: the world reports its time (hang guard only).
    let until = Instant::now() + Duration::from_secs(60);
    while running.progress().t < 1.0 {
        assert!(Instant::now() < until, "no progress");
        assert!(!running.is_finished(), "the run ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    running.interrupt();
    let f = running.wait().expect("an interrupted run has its summary");
    assert!(f.interrupted);
    assert_eq!(f.summary.status, "interrupted");
    assert!(
        f.summary.sim_s >= 1.0 && f.summary.sim_s < 600.0,
        "{}",
        f.summary.sim_s
    );
    let leftovers = leftovers_of(std::process::id());
    assert!(leftovers.is_empty(), "shared memory left: {leftovers:?}");
    let events = std::fs::read_to_string(f.dir.join("events.log")).unwrap();
    assert!(events.contains("interrupted: stopping the run"), "{events}");
}

#[test]
fn what_cannot_run_in_process_is_bad_input_before_anything_is_written() {
    let tmp = scratch();
    let mut cfg = config(2, 1.0);
    cfg.clock.mode = swarm_model::config::ClockMode::Realtime;
    let out = tmp.path().join("never");
    let e = Launch::new(cfg, Mode::InProcess)
        .out(&out)
        .run(&mut ())
        .unwrap_err();
    assert!(e.is_bad_input(), "{e}");
    assert!(
        e.to_string().contains("needs the multi-process emulator"),
        "{e}"
    );
    assert!(!out.exists());
}
