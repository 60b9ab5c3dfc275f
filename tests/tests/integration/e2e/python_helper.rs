//! End-to-end tests of the agent helper (`swarm.agent`, the Python package installed from
//! the checkout into the tests' venv) and its example, `examples/python/flocking_agent.py`:
//! mixed with our Rust agents, lockstep runs (flocking, and target tracking in 3D) are
//! byte-identical to the in-process engine, also with a remote helper agent over zenoh;
//! realtime and free runs complete with the helper's robots flying; a controller that
//! raises, or answers something other than three finite floats, ends its agent with exit
//! 1 and says why (the traceback, the shape or the non-finite value), and the run goes on
//! as with any agent that dies; SIGTERM, SIGINT and the world's death end a helper agent
//! as ours.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command as Process, Stdio};
use std::time::{Duration, Instant};
use swarm_e2e::process::{
    agent_pid, assert_no_process_of, leftovers_of, signal, wait_or_kill, SIGINT, SIGKILL, SIGTERM,
};
use swarm_e2e::python::{package_python, workspace};
use swarm_e2e::remote::{free_endpoint, RemoteRun};
use swarm_e2e::run::{
    read, run_ok, scratch, summary, swarm_cmd, wait_for_event, wait_for_metrics_rows, EVERYTHING_ON,
};
use swarm_e2e::serial::serial;

/// The helper-based example agent.
fn example() -> PathBuf {
    workspace().join("examples/python/flocking_agent.py")
}

/// `--agent-cmd` running `script` on the helper for agents `ids`.
fn agent_cmd(ids: &str, script: &Path) -> String {
    format!("{ids}={} {}", package_python().display(), script.display())
}

/// Runs the lockstep flock `extra` with helper agents `ids` and in-process; asserts that
/// trajectory.csv and metrics.csv are byte-identical (the raw example's check).
fn assert_matches_in_process(tmp: &Path, name: &str, ids: &str, extra: &[&str]) {
    super::python::assert_matches_in_process(tmp, name, &[agent_cmd(ids, &example())], extra);
}

#[test]
fn helper_agents_mixed_with_ours_in_lockstep_reproduce_in_process_bit_for_bit() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    assert_matches_in_process(
        t,
        "flocking",
        "0,2-3",
        &["--agents", "6", "--duration", "12"],
    );
    // The paper's tracking controller (scenario target), in 3D.
    assert_matches_in_process(
        t,
        "target3d",
        "1,4",
        &[
            "--agents",
            "5",
            "--duration",
            "8",
            "--set",
            "scenario=target",
            "--set",
            "space.dims=3",
        ],
    );
}

/// The speed of robot `id` in the last trajectory row that has it (columns t, agent,
/// x, y, z, vx, vy, vz).
fn final_speed(dir: &Path, id: u32) -> f64 {
    let traj = String::from_utf8(read(dir, "trajectory.csv")).unwrap();
    let row = traj
        .lines()
        .rev()
        .find(|l| l.split(',').nth(1) == Some(&id.to_string()))
        .unwrap_or_else(|| panic!("agent {id} is not in the trajectory"));
    let v: Vec<f64> = row.split(',').skip(5).map(|x| x.parse().unwrap()).collect();
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// A realtime or free run of 4 agents, 0 and 2 on the helper: it completes and they fly.
fn completes_in(mode: &str) {
    let tmp = scratch();
    let cmd = agent_cmd("0,2", &example());
    let child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            mode,
            "--agents",
            "4",
            "--duration",
            "6",
            "--set",
            "clock.speed=2",
            "--set",
            "clock.agent_timeout=30",
            "--agent-cmd",
            &cmd,
            "--out",
            "r",
        ],
    )
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let pid = child.id();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{mode}: {:?}: {err}", out.status);
    let dir = tmp.path().join("r");
    let s = summary(&dir);
    assert_eq!(s["status"], "completed", "{mode}: {s}");
    assert_eq!(s["engine"], mode, "{s}");
    assert_eq!(s["restarts"], 0, "{mode}: {s}");
    assert_eq!(s["rejected_commands"], 0, "{mode}: {s}");
    // 6 s at t_s = 0.2 s: 30 ticks an agent, less a late start.
    let ticks = s["agent_ticks"].as_u64().unwrap();
    assert!(
        (4 * 25..=4 * 32).contains(&ticks),
        "{mode}: {ticks} ticks: {s}"
    );
    for id in [0, 2] {
        let v = final_speed(&dir, id);
        assert!(v > 0.5, "{mode}: helper agent {id} does not fly: {v} m/s");
    }
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(events.contains("all 4 agents joined"), "{events}");
    assert_no_process_of(
        &dir.display().to_string(),
        Instant::now() + Duration::from_secs(30),
    );
    assert_eq!(leftovers_of(pid), Vec::<String>::new());
}

#[test]
fn helper_agents_complete_realtime_and_free_runs_mixed_with_ours() {
    let _g = serial();
    completes_in("realtime");
    completes_in("free");
}

/// A controller that goes wrong at t >= 1 s as `SWARM_TEST_BAD` says: `raise`, `short`
/// (two values), `nan`, `matrix` (a (3, 1) array); anything else flies still.
const BAD: &str = r#"
import os
import numpy as np
import swarm.agent

class Bad:
    def __init__(self, config):
        self.how = os.environ.get("SWARM_TEST_BAD", "")

    def desired_velocity(self, own, neighbours):
        if own.t < 1.0:
            return np.zeros(3)
        if self.how == "raise":
            return helper_of_the_traceback(own.t)
        if self.how == "short":
            return (1.0, 2.0)
        if self.how == "nan":
            return [0.0, float("nan"), 0.0]
        if self.how == "matrix":
            return np.zeros((3, 1))
        return (0.0, 0.0, 0.0)

def helper_of_the_traceback(t):
    return 1 / 0

swarm.agent.run(Bad)
"#;

#[test]
fn a_failing_controller_ends_its_agent_with_exit_1_and_says_why() {
    let _g = serial();
    let tmp = scratch();
    let script = tmp.path().join("bad_agent.py");
    std::fs::write(&script, BAD).unwrap();
    let cmd = agent_cmd("1", &script);
    for (how, says) in [
        (
            "raise",
            "desired_velocity raised ZeroDivisionError: division by zero (at t = 1",
        ),
        (
            "short",
            "desired_velocity returned 2 values ((1.0, 2.0)), not three",
        ),
        (
            "nan",
            "desired_velocity returned a non-finite value ([0.0, nan, 0.0])",
        ),
        (
            "matrix",
            "desired_velocity returned a ndarray of shape (3, 1)",
        ),
    ] {
        let out_dir = format!("r-{how}");
        let out = swarm_cmd(
            tmp.path(),
            &[
                "run",
                "--agents",
                "3",
                "--duration",
                "3",
                "--restart",
                "off",
                "--agent-cmd",
                &cmd,
                "--out",
                &out_dir,
            ],
        )
        .env("SWARM_TEST_BAD", how)
        .output()
        .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        // The run goes on without it, as without any agent that dies.
        assert!(out.status.success(), "{how}: {:?}: {err}", out.status);
        let dir = tmp.path().join(&out_dir);
        let s = summary(&dir);
        assert_eq!(s["status"], "completed", "{how}: {s}");
        let events = String::from_utf8(read(&dir, "events.log")).unwrap();
        assert!(
            events.contains("process exit agent 1 exit code 1"),
            "{how}:\n{events}"
        );
        assert!(
            events.contains("world put agent 1 down"),
            "{how}:\n{events}"
        );
        assert!(
            err.contains(&format!("swarm agent 1: the controller failed: {says}")),
            "{how}: {err}"
        );
        if how == "raise" {
            for line in [
                "Traceback (most recent call last):",
                "in helper_of_the_traceback",
                "ZeroDivisionError",
            ] {
                assert!(err.contains(line), "{how}: no {line:?} in {err}");
            }
        }
        assert!(!err.contains("panicked"), "{how}: {err}");
        assert_no_process_of(
            &dir.display().to_string(),
            Instant::now() + Duration::from_secs(30),
        );
    }
}

/// The pid of the world in an events.log.
fn world_pid_in(events: &str) -> u32 {
    let w = events
        .split("process start world pid=")
        .nth(1)
        .unwrap_or_else(|| panic!("no world:\n{events}"));
    w.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn signals_and_the_world_s_death_end_helper_agents_as_ours() {
    // SIGTERM and SIGINT end a helper agent with exit 0, as ours (Python's own SIGINT
    // handler does not get in the way: no KeyboardInterrupt, no traceback); it is
    // restarted and rejoins. Then the world dies: every agent, helper or ours, notices
    // and exits 3 by itself.
    let _g = serial();
    let tmp = scratch();
    let cmd = agent_cmd("0-1", &example());
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--agents",
            "3",
            "--duration",
            "1000",
            "--agent-cmd",
            &cmd,
            "--out",
            "r",
        ],
    )
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    wait_for_metrics_rows(&dir, 2);
    for (id, sig) in [(1, SIGTERM), (0, SIGINT)] {
        signal(agent_pid(&dir, id), sig);
        wait_for_event(&dir, &format!("process exit agent {id} exit code 0"));
        wait_for_event(&dir, &format!("agent {id} rejoined"));
    }
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    signal(world_pid_in(&events), SIGKILL);
    let status = wait_or_kill(&mut child, Duration::from_secs(60));
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!status.success(), "the world died: {status:?}");
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    for id in 0..3 {
        assert!(
            events.contains(&format!("process exit agent {id} exit code 3: the world")),
            "agent {id}:\n{events}"
        );
    }
    assert!(events.contains("every agent exited by itself"), "{events}");
    assert!(
        !err.contains("KeyboardInterrupt") && !err.contains("Traceback"),
        "{err}"
    );
    assert_no_process_of(
        &dir.display().to_string(),
        Instant::now() + Duration::from_secs(30),
    );
}

/// `examples/python/flocking_agent.py ARGS` on the helper, its stderr piped.
fn python_agent(args: &[String]) -> Child {
    Process::new(package_python())
        .arg(example())
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn the helper agent")
}

#[test]
fn a_remote_helper_agent_in_lockstep_matches_in_process() {
    let _g = serial();
    // The package first: its install must not eat the run's join timeout.
    package_python();
    let tmp = scratch();
    let t = tmp.path();
    let mut common: Vec<&str> = vec!["--agents", "4", "--duration", "10", "--seed", "3"];
    common.extend_from_slice(EVERYTHING_ON);
    common.extend_from_slice(super::python::WALLS_ACT);
    let mut ip = vec!["run", "-q", "--in-process", "--out", "ip"];
    ip.extend_from_slice(&common);
    run_ok(t, &ip);
    let endpoint = free_endpoint();
    let mut args = vec![
        "run", "-q", "--out", "zp", "--remote", "2", "--listen", &endpoint,
    ];
    args.extend_from_slice(&common);
    let mut run = RemoteRun::start(t, &args, &[]);
    let mut line = run.agent_line(2);
    assert_eq!(line.remove(0), "agent", "{line:?}");
    let python = python_agent(&line);
    let status = wait_or_kill(&mut run.child, Duration::from_secs(180));
    assert!(status.success(), "{status:?}: {}", run.stderr());
    let out = python.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["trajectory.csv", "metrics.csv"] {
        let (x, y) = (read(&t.join("zp"), f), read(&t.join("ip"), f));
        assert!(x.len() > 1000, "{f} holds a run");
        assert!(
            x == y,
            "{f}: the run with a remote helper agent differs from in-process"
        );
    }
    let s: Value = summary(&t.join("zp"));
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["rejected_commands"], 0, "{s}");
    assert_no_process_of(
        &t.join("zp").display().to_string(),
        Instant::now() + Duration::from_secs(10),
    );
}
