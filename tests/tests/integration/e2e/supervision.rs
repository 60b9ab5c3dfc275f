//! End-to-end tests of the supervisor's rules: how often it restarts a dying agent or
//! world, and what `swarm clean` may remove.

use std::process::Stdio;
use std::time::{Duration, Instant};
use swarm_e2e::process::{
    agent_pid, assert_no_process_of, leftovers_of, next_agent_pid, pids_with, signal,
    start_realtime_run, wait_or_kill, SIGINT, SIGKILL,
};
use swarm_e2e::run::{
    poll, scratch, summary, swarm_cmd, wait_for_event, wait_for_metrics_rows, wait_until_joined,
};
use swarm_e2e::serial::serial;

#[test]
fn an_agent_in_a_crash_loop_is_restarted_five_times_then_left_on_failsafe() {
    // The supervisor's cap: 5 restarts within 10 s, then the robot stays on failsafe
    // and the run goes on without it.
    let _g = serial();
    let tmp = scratch();
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--duration",
            "600",
            "--out",
            "r",
        ],
    )
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let mut pid = agent_pid(&dir, 3);
    for _ in 0..5 {
        signal(pid, SIGKILL);
        pid = next_agent_pid(&dir, 3, pid);
    }
    signal(pid, SIGKILL);
    let ev = wait_for_event(&dir, "agent 3 died 6 times (5 restarts within 10 s)");
    assert!(ev.contains("robot stays on failsafe"), "{ev}");
    // The message's numbers are events.log's: 6 exits, 5 restarts.
    assert_eq!(ev.matches("restart agent 3").count(), 5, "{ev}");
    assert_eq!(ev.matches("process exit agent 3 ").count(), 6, "{ev}");
    // No sixth process: nobody runs as agent 3 any more, the others fly on.
    let dir_s = dir.display().to_string();
    assert!(pids_with(&["agent", "--run-dir", &dir_s, "--id 3 "]).is_empty());
    assert_eq!(pids_with(&["agent", "--run-dir", &dir_s]).len(), 9);
    signal(child.id(), SIGINT);
    assert_eq!(
        wait_or_kill(&mut child, Duration::from_secs(120)).code(),
        Some(130)
    );
    assert_eq!(summary(&dir)["restarts"], 5);
}

#[test]
fn a_world_that_keeps_dying_is_restarted_three_times_then_the_run_stops() {
    // The world-restart cap: 3 restarts from the resume point, then the run stops,
    // keeps what was recorded and fails.
    let _g = serial();
    let tmp = scratch();
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--world-restart",
            "--duration",
            "600",
            "--out",
            "r",
        ],
    )
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let dir_s = dir.display().to_string();
    wait_until_joined(&dir);
    let mut killed = Vec::new();
    for round in 0..4 {
        // A resume point exists once the recorder flushed; wait for the world of this
        // round (a new pid) to be flying, then kill it.
        let world = poll(
            Duration::from_secs(120),
            || format!("round {round}: no new world"),
            || match pids_with(&[" world --run-dir", &dir_s])[..] {
                [p] if !killed.contains(&p) && dir.join("resume.json").exists() => Some(p),
                _ => None,
            },
        );
        if round > 0 {
            wait_for_event(&dir, &format!("(restart {round} of at most 3)"));
        }
        wait_for_metrics_rows(&dir, 5 + 10 * round);
        signal(world, SIGKILL);
        killed.push(world);
    }
    let status = wait_or_kill(&mut child, Duration::from_secs(120));
    assert_eq!(
        status.code(),
        Some(1),
        "a world that keeps dying fails the run"
    );
    let ev = std::fs::read_to_string(dir.join("events.log")).unwrap();
    assert!(
        ev.contains("the world died 4 times: not restarted again"),
        "{ev}"
    );
    assert_eq!(ev.matches("restart world pid=").count(), 3, "{ev}");
    assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(60));
    assert!(
        leftovers_of(child.id()).is_empty(),
        "{:?}",
        leftovers_of(child.id())
    );
}

#[test]
fn swarm_clean_leaves_a_live_run_alone() {
    let _g = serial();
    let tmp = scratch();
    let (mut child, pid, dir, dir_s) = start_realtime_run(tmp.path(), Stdio::null());
    wait_for_metrics_rows(&dir, 5);
    let before = leftovers_of(pid);
    assert!(!before.is_empty(), "a live run has its shared memory");
    let out = swarm_cmd(tmp.path(), &["clean"]).output().unwrap();
    assert!(out.status.success());
    // (Stale runs of other tests may be removed; what matters is this one.) Nothing of
    // the live run went: every file is still there, every process runs,
    // and it goes on recording.
    let after = leftovers_of(pid);
    assert!(
        before.iter().all(|f| after.contains(f)),
        "removed: {before:?} -> {after:?}"
    );
    assert_eq!(
        pids_with(&["--run-dir", &dir_s]).len(),
        11,
        "world + 10 agents"
    );
    let rows = std::fs::read_to_string(dir.join("metrics.csv"))
        .unwrap()
        .lines()
        .count();
    wait_for_metrics_rows(&dir, rows + 5);
    signal(pid, SIGINT);
    assert_eq!(
        wait_or_kill(&mut child, Duration::from_secs(120)).code(),
        Some(130)
    );
    assert_eq!(summary(&dir)["status"], "interrupted");
}
