//! End-to-end tests of the multi-process emulator: real world and agent processes over
//! iceoryx2, started by the real `swarm` executable.

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use swarm_e2e::process::{
    agent_pid, assert_no_process_of, leftovers_of, pids_with, signal, start_realtime_run,
    wait_or_kill, SIGCONT, SIGINT, SIGKILL, SIGSTOP,
};
use swarm_e2e::run::{
    read, run_ok, scratch, summary, swarm_cmd, wait_for_event, wait_for_metrics_rows, EVERYTHING_ON,
};
use swarm_e2e::serial::serial;

/// robotsim's whole set-up as a preset (scenarios/vasarhelyi2018-robotsim.toml).
const ROBOTSIM_PRESET: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../scenarios/vasarhelyi2018-robotsim.toml"
);

fn assert_processes_match_in_process(tmp: &Path, name: &str, extra: &[&str]) {
    let mp = format!("{name}-processes");
    let ip = format!("{name}-in-process");
    // Time averages from t = 5 s, so that summary.json has every figure to compare.
    let steady = ["--set", "record.steady_after=5"];
    let mut a: Vec<&str> = vec!["run", "-q", "--out", &mp];
    a.extend_from_slice(EVERYTHING_ON);
    a.extend_from_slice(&steady);
    a.extend_from_slice(extra);
    run_ok(tmp, &a);
    let mut b: Vec<&str> = vec!["run", "-q", "--in-process", "--out", &ip];
    b.extend_from_slice(EVERYTHING_ON);
    b.extend_from_slice(&steady);
    b.extend_from_slice(extra);
    run_ok(tmp, &b);
    let (mp, ip) = (tmp.join(mp), tmp.join(ip));
    for f in ["trajectory.csv", "metrics.csv"] {
        assert!(
            read(&mp, f) == read(&ip, f),
            "{name}: {f} of the multi-process run differs from in-process"
        );
    }
    let s = summary(&mp);
    assert_eq!(s["engine"], "lockstep");
    assert!(s["messages"]["lost"].as_u64().unwrap() > 0, "loss was on");
    assert!(s["latency_us"]["p50"].as_f64().unwrap() > 0.0);
    assert_eq!(s["agent_ticks"], summary(&ip)["agent_ticks"]);
    // Every figure of summary.json (the order parameters, Vásárhelyi et al. 2018's
    // among them, and the counters) is the same number in both engines.
    let si = summary(&ip);
    let mut figures = 0;
    for (k, v) in si.as_object().unwrap() {
        let figure = ["_mean", "_frac", "_max", "_min", "_s"]
            .iter()
            .any(|e| k.ends_with(e))
            || ["collisions", "records", "messages", "rejected_commands"].contains(&k.as_str());
        if figure && !["wall_s", "sim_s"].contains(&k.as_str()) {
            assert_eq!(
                &s[k], v,
                "{name}: summary.json `{k}` differs from in-process"
            );
            figures += 1;
        }
    }
    assert!(figures >= 21, "{name}: only {figures} figures compared");
    for k in [
        "vel_corr_cluster_mean",
        "largest_cluster_frac_mean",
        "outside_frac_mean",
        "min_dist_mean",
        "collision_ratio_mean",
    ] {
        assert!(si[k].is_number(), "{name}: `{k}` = {} in-process", si[k]);
    }
}

#[test]
fn lockstep_processes_reproduce_in_process_bit_for_bit() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    assert_processes_match_in_process(t, "flock10", &["--agents", "10", "--duration", "40"]);
    assert_processes_match_in_process(
        t,
        "flock50",
        &[
            "--agents",
            "50",
            "--duration",
            "30",
            "--set",
            "init.size=80",
        ],
    );
    assert_processes_match_in_process(
        t,
        "target10",
        &[
            "--agents",
            "10",
            "--duration",
            "40",
            "--set",
            "scenario=target",
        ],
    );
    // Both broadcast semantics, with zero delay where they differ most.
    for at in ["sense", "command"] {
        assert_processes_match_in_process(
            t,
            &format!("flock10-{at}-zero-delay"),
            &[
                "--agents",
                "10",
                "--duration",
                "20",
                "--set",
                "radio.delay=0",
                "--set",
                &format!("radio.broadcast_at={at}"),
            ],
        );
    }
    // The 2018 model (Vásárhelyi et al.), in an arena small enough that its shill walls
    // act from the start, in 2D and 3D.
    for dims in ["2", "3"] {
        assert_processes_match_in_process(
            t,
            &format!("vasarhelyi10-{dims}d"),
            &[
                "--agents",
                "10",
                "--duration",
                "40",
                "--set",
                "agent.controller=vasarhelyi2018",
                "--set",
                "robot.v_max=6",
                "--set",
                "flocking.v_flock=4",
                "--set",
                "flocking.arena_size=120",
                "--set",
                &format!("space.dims={dims}"),
            ],
        );
    }
    // robotsim's whole set-up (the preset: sync ticks, start at rest, the 2018 sum
    // rescaled to v_flock, the V_Rep cap, its GPS and range models) in a 200 m arena
    // where the agents meet, with loss on.
    assert_processes_match_in_process(
        t,
        "robotsim10",
        &[
            ROBOTSIM_PRESET,
            "--agents",
            "10",
            "--duration",
            "30",
            "--set",
            "flocking.arena_size=200",
            "--set",
            "init.size=200",
            "--set",
            "vasarhelyi.c_frict=1",
            "--set",
            "clock.phase=sync",
            "--set",
            "clock.jitter=0",
            "--set",
            "clock.drift_ppm=0",
            "--set",
            "radio.delay=1",
        ],
    );
    // Every world-side model choice at its non-default setting together (at rest, the
    // messages' own GPS error process, the error moved at ticks from zero, the range
    // tested on arrival), with noise on, a delay, jitter and loss, for both broadcast
    // semantics.
    for at in ["sense", "command"] {
        assert_processes_match_in_process(
            t,
            &format!("flock20-choices-{at}"),
            &[
                "--agents",
                "20",
                "--duration",
                "30",
                "--set",
                "init.velocity=rest",
                "--set",
                "radio.message_error=independent",
                "--set",
                "robot.gps_update=tick",
                "--set",
                "robot.gps_start=zero",
                "--set",
                "radio.range_test=current",
                "--set",
                "robot.gps_sigma=0.2",
                "--set",
                "radio.delay=0.5",
                "--set",
                "radio.jitter=0.05",
                "--set",
                "radio.loss=0.1",
                "--set",
                &format!("radio.broadcast_at={at}"),
            ],
        );
    }
    assert_processes_match_in_process(
        t,
        "target50",
        &[
            "--agents",
            "50",
            "--duration",
            "30",
            "--set",
            "scenario=target",
            "--set",
            "init.size=80",
        ],
    );
}

#[test]
fn a_realtime_run_takes_robotsims_whole_set_up() {
    // The robotsim preset (every model choice at robotsim's setting: sync ticks, start at
    // rest, the 2018 sum rescaled to v_flock, the V_Rep cap, the messages' own GPS error
    // process moved at ticks from zero, the range tested on arrival) in realtime at 4x:
    // the run completes, nothing is rejected, the agents hear each other and cruise at
    // v_flock (the rescale), having started at rest.
    let _g = serial();
    let tmp = scratch();
    run_ok(
        tmp.path(),
        &[
            "run",
            ROBOTSIM_PRESET,
            "-q",
            "--out",
            "rt",
            "--agents",
            "6",
            "--duration",
            "12",
            "--set",
            "clock.mode=realtime",
            "--set",
            "clock.speed=4",
            "--set",
            "clock.agent_timeout=30",
            "--set",
            "flocking.arena_size=120",
            "--set",
            "init.size=60",
            "--set",
            "record.steady_after=6",
        ],
    );
    let dir = tmp.path().join("rt");
    let s = summary(&dir);
    assert_eq!(s["engine"], "realtime", "{s}");
    assert_eq!(s["rejected_commands"], 0, "{s}");
    assert!(s["messages"]["delivered"].as_u64().unwrap() > 0, "{s}");
    let speed = s["psi_vel_mean"].as_f64().unwrap();
    assert!((speed - 4.0).abs() < 0.5, "mean speed {speed}, v_flock 4");
    let traj = String::from_utf8(read(&dir, "trajectory.csv")).unwrap();
    for row in traj.lines().skip(1).take(6) {
        let f: Vec<&str> = row.split(',').collect();
        assert_eq!((f[0], f[5], f[6]), ("0.00", "0", "0"), "not at rest: {row}");
    }
}

/// Sends the run's supervisor `child` (writing into `dir`) a Ctrl-C and checks that it
/// exits 130 and leaves no process of the run and none of its shared memory.
fn interrupt_and_find_nothing_left(child: &mut std::process::Child, dir: &Path) {
    let pid = child.id();
    signal(pid, SIGINT);
    let status = wait_or_kill(child, Duration::from_secs(120));
    assert_eq!(status.code(), Some(130));
    let dir_s = dir.display().to_string();
    assert!(
        pids_with(&["--run-dir", &dir_s]).is_empty(),
        "processes left behind"
    );
    assert!(
        leftovers_of(pid).is_empty(),
        "shared memory left: {:?}",
        leftovers_of(pid)
    );
}

#[test]
fn ctrl_c_stops_every_process_keeps_what_was_recorded_and_exits_130() {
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
            "120",
            "--out",
            "r",
        ],
    )
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    // Wait until the run is under way (metrics rows are being written).
    wait_for_metrics_rows(&dir, 9);
    let dir_s = dir.display().to_string();
    assert_eq!(
        pids_with(&["--run-dir", &dir_s]).len(),
        11,
        "world + 10 agents"
    );
    // How fast it stops is measured in docs/RELIABILITY.md, not asserted here: the wait
    // only guards against a hang.
    interrupt_and_find_nothing_left(&mut child, &dir);
    let s = summary(&dir);
    assert_eq!(s["status"], "interrupted");
    let metrics = String::from_utf8(read(&dir, "metrics.csv")).unwrap();
    assert!(metrics.lines().count() >= 10, "what was recorded is kept");
    assert!(String::from_utf8(read(&dir, "events.log"))
        .unwrap()
        .contains("interrupted"));
}

#[test]
fn ctrl_c_while_the_world_creates_its_services_stops_it_there() {
    // 600 agents: the world needs of the order of a second for their services, and the
    // interrupt comes as soon as the first agent has started (a few services in). The
    // world must stop where it is rather than create the rest first; nothing is left.
    let _g = serial();
    let tmp = scratch();
    let err = std::fs::File::create(tmp.path().join("stderr")).unwrap();
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-v",
            "--agents",
            "600",
            "--duration",
            "30",
            "--set",
            "init.size=271",
            "--set",
            "flocking.arena_size=775",
            "--set",
            "record.interval=0",
            "--set",
            "record.steady_after=0",
            "--out",
            "r",
        ],
    )
    .stdout(Stdio::null())
    .stderr(err)
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    wait_for_event(&dir, "process start agent 0 ");
    interrupt_and_find_nothing_left(&mut child, &dir);
    let log = std::fs::read_to_string(tmp.path().join("stderr")).unwrap();
    assert!(
        log.contains("stopped while creating the services"),
        "the world did not stop while creating: {log}"
    );
    assert!(
        !log.contains("created the services of 600 agents"),
        "the world created every service first"
    );
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    assert!(
        events.contains("process exit world exit code 130"),
        "{events}"
    );
}

#[test]
fn a_killed_agent_is_restarted_and_rejoins() {
    let _g = serial();
    let tmp = scratch();
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--set",
            "clock.speed=2",
            "--duration",
            "12",
            "--out",
            "r",
        ],
    )
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 3);
    // Kill it once the run is under way (rows are being recorded), not after a fixed time.
    wait_for_metrics_rows(&dir, 10);
    signal(victim, SIGKILL);
    let status = child.wait().unwrap();
    assert!(status.success(), "run failed: {status:?}");
    let s = summary(&dir);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["restarts"], 1);
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    for needle in [
        "process exit agent 3 signal 9",
        "agent 3 down",
        "restart agent 3",
        "agent 3 rejoined",
    ] {
        assert!(
            events.contains(needle),
            "events.log lacks {needle:?}:\n{events}"
        );
    }
    // The new process is a different one, started after the kill, and it flew on: its
    // rejoin comes after its start, and the run ticked all agents to the end.
    let starts: Vec<u32> = events
        .lines()
        .filter_map(|l| l.split("process start agent 3 pid=").nth(1))
        .map(|p| p.trim().parse().unwrap())
        .collect();
    assert_eq!(starts.len(), 2, "agent 3 started twice:\n{events}");
    assert_eq!(starts[0], victim);
    assert_ne!(starts[1], victim, "the restarted agent is a new process");
    let at = |needle: &str| events.find(needle).unwrap();
    assert!(
        at("process exit agent 3 signal 9")
            < at(&format!("process start agent 3 pid={}", starts[1]))
    );
    assert!(at(&format!("process start agent 3 pid={}", starts[1])) < at("agent 3 rejoined"));
    // 12 s at t_s = 0.2 s: 60 ticks per agent; agent 3 misses at most those of its
    // restart, which takes well under the 6 s of simulated time left after the kill.
    assert!(s["agent_ticks"].as_u64().unwrap() > 10 * 60 - 30, "{s}");
    assert!(leftovers_of(child.id()).is_empty());
}

#[test]
fn killed_supervisor_leaves_nothing_after_swarm_clean() {
    let _g = serial();
    let tmp = scratch();
    let (mut child, pid, _, dir_s) = start_realtime_run(tmp.path(), Stdio::null());
    signal(pid, SIGKILL);
    child.wait().unwrap();
    // The world notices its supervisor's death, the agents their parent's.
    assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(60));
    let out = swarm_cmd(tmp.path(), &["clean"]).output().unwrap();
    assert!(out.status.success());
    assert!(
        leftovers_of(pid).is_empty(),
        "left after swarm clean: {:?}",
        leftovers_of(pid)
    );
}

#[test]
fn two_runs_at_once_do_not_see_each_other() {
    let _g = serial();
    let tmp = scratch();
    let args = |out: &'static str, seed: &'static str| -> Vec<&'static str> {
        vec![
            "run",
            "-q",
            "--duration",
            "60",
            "--seed",
            seed,
            "--out",
            out,
        ]
    };
    let a = swarm_cmd(tmp.path(), &args("a", "1")).spawn().unwrap();
    let b = swarm_cmd(tmp.path(), &args("b", "2")).spawn().unwrap();
    for (mut c, name) in [(a, "a"), (b, "b")] {
        assert!(c.wait().unwrap().success(), "run {name} failed");
    }
    run_ok(
        tmp.path(),
        &[
            "run",
            "-q",
            "--in-process",
            "--duration",
            "60",
            "--seed",
            "1",
            "--out",
            "a-alone",
        ],
    );
    run_ok(
        tmp.path(),
        &[
            "run",
            "-q",
            "--in-process",
            "--duration",
            "60",
            "--seed",
            "2",
            "--out",
            "b-alone",
        ],
    );
    for (x, y) in [("a", "a-alone"), ("b", "b-alone")] {
        assert!(
            read(&tmp.path().join(x), "trajectory.csv")
                == read(&tmp.path().join(y), "trajectory.csv"),
            "run {x} differs from the same run alone"
        );
    }
}

#[test]
fn a_hostile_agent_is_refused_and_harms_nothing() {
    let _g = serial();
    let tmp = scratch();
    run_ok(
        tmp.path(),
        &[
            "run",
            "-q",
            "--duration",
            "30",
            "--hostile",
            "2",
            "--out",
            "hostile",
        ],
    );
    run_ok(
        tmp.path(),
        &[
            "run",
            "-q",
            "--duration",
            "30",
            "--in-process",
            "--out",
            "clean",
        ],
    );
    let h = tmp.path().join("hostile");
    let s = summary(&h);
    // 8 malformed commands before each of the hostile agent's 150 valid answers.
    let rejected = s["rejected_commands"].as_u64().unwrap();
    assert!(
        (8 * 149..=8 * 150).contains(&rejected),
        "rejected {rejected}"
    );
    let events = String::from_utf8(read(&h, "events.log")).unwrap();
    for reason in [
        "not finite",
        "exceeds v_max",
        "claims to be from agent 3",
        "expected 1",
        "protocol version",
    ] {
        assert!(
            events.contains(reason),
            "events.log lacks a rejection for {reason:?}"
        );
    }
    assert!(
        read(&h, "trajectory.csv") == read(&tmp.path().join("clean"), "trajectory.csv"),
        "the rejected commands changed the run"
    );
}

#[test]
fn a_stalled_agent_times_out_and_the_lockstep_run_goes_on() {
    let _g = serial();
    let tmp = scratch();
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--duration",
            "100000",
            "--set",
            "record.interval=0",
            "--set",
            "clock.agent_timeout=0.5",
            "--out",
            "r",
        ],
    )
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 5);
    signal(victim, SIGSTOP);
    // Stalled until the world gives up on it (clock.agent_timeout, 0.5 s wall).
    wait_for_event(&dir, "agent 5 timed out");
    signal(victim, SIGCONT);
    let ev = wait_for_event(&dir, "agent 5 rejoined");
    assert!(ev.contains("agent 5 timed out"), "{ev}");
    signal(child.id(), SIGINT);
    assert_eq!(child.wait().unwrap().code(), Some(130));
    assert_eq!(
        summary(&dir)["restarts"],
        0,
        "stalled, not dead: no restart"
    );
}

#[test]
fn a_thousand_agent_processes_run_60_simulated_seconds() {
    let _g = serial();
    let tmp = scratch();
    run_ok(
        tmp.path(),
        &[
            "run",
            "-q",
            "--agents",
            "1000",
            "--duration",
            "60",
            "--set",
            "init.size=350",
            "--set",
            "flocking.arena_size=1000",
            "--set",
            "record.interval=1",
            // 1 000 processes on 2 cores: the exact tick count below must not depend on
            // the load (no agent may time out).
            "--set",
            "clock.agent_timeout=600",
            "--out",
            "r",
        ],
    );
    let dir = tmp.path().join("r");
    let s = summary(&dir);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["restarts"], 0);
    assert_eq!(s["rejected_commands"], 0);
    // Every agent ticks 300 times in 60 s at 5 Hz (its first tick is in [0, 0.2)).
    let ticks = s["agent_ticks"].as_u64().unwrap();
    assert!(
        (1000 * 299..=1000 * 300).contains(&ticks),
        "agent ticks {ticks}"
    );
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(events.contains("all 1000 agents joined"), "{events}");
    assert_eq!(events.matches("process start agent").count(), 1000);
    assert!(!events.contains("timed out"), "no agent may time out");
}

#[test]
fn a_realtime_run_reports_latency_and_counts_the_lateness_it_was_given() {
    let _g = serial();
    let tmp = scratch();
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--set",
            "clock.speed=4",
            "--set",
            "clock.agent_timeout=30",
            "--duration",
            "20",
            "--out",
            "r",
        ],
    )
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let agent = agent_pid(&dir, 2);
    wait_for_metrics_rows(&dir, 10);
    // Faults of known size (the sleeps are their durations, not waits for a condition):
    // agent 2 stopped for 0.4 s wall (1.6 s simulated, 8 of its ticks: its answer comes
    // after its next tick was due, a late tick, long before the 30 s timeout), then the
    // world stopped for 0.3 s (it falls behind its clock by about that).
    signal(agent, SIGSTOP);
    std::thread::sleep(Duration::from_millis(400));
    signal(agent, SIGCONT);
    let dir_s = dir.display().to_string();
    let world = pids_with(&[" world --run-dir", &dir_s]);
    assert_eq!(world.len(), 1);
    signal(world[0], SIGSTOP);
    std::thread::sleep(Duration::from_millis(300));
    signal(world[0], SIGCONT);
    let status = wait_or_kill(&mut child, Duration::from_secs(300));
    assert!(status.success(), "{status:?}");
    let s = summary(&dir);
    assert!(s["late_ticks"].as_u64().unwrap() >= 1, "{s}");
    assert!(s["pacing"]["behind_steps"].as_u64().unwrap() >= 1, "{s}");
    let lag = s["pacing"]["max_lag_s"].as_f64().unwrap();
    // A 0.3 s stop anywhere in a step leaves the next one at least 0.3 s − 2 steps late.
    assert!(
        lag >= 0.25,
        "max_lag_s {lag} after a 0.3 s stop of the world"
    );
    assert_eq!(s["restarts"], 0);
    assert_eq!(s["engine"], "realtime");
    let l = &s["latency_us"];
    let (p50, p99, max) = (
        l["p50"].as_f64().unwrap(),
        l["p99"].as_f64().unwrap(),
        l["max"].as_f64().unwrap(),
    );
    assert!(0.0 < p50 && p50 <= p99 && p99 <= max, "{l}");
    assert!(s["late_ticks"].is_u64());
    // Paced: 20 simulated seconds at speed 4 take at least 5 wall seconds.
    let wall = s["wall_s"].as_f64().unwrap();
    assert!(
        wall >= 4.9,
        "a realtime run may not outrun its clock: {wall} s"
    );
    assert!(s["messages"]["delivered"].as_u64().unwrap() > 0);
}

#[test]
fn a_killed_world_stops_the_run_and_keeps_what_was_recorded() {
    let _g = serial();
    let tmp = scratch();
    let (child, pid, dir, dir_s) = start_realtime_run(tmp.path(), Stdio::piped());
    wait_for_metrics_rows(&dir, 6);
    let world = pids_with(&[" world --run-dir", &dir_s]);
    assert_eq!(world.len(), 1);
    signal(world[0], SIGKILL);
    let t0 = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1), "a dead world is a failure");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("world process died"), "{err}");
    // Every agent noticed and is gone (how fast: docs/RELIABILITY.md).
    assert_no_process_of(&dir_s, t0 + Duration::from_secs(60));
    assert!(
        leftovers_of(pid).is_empty(),
        "shared memory left: {:?}",
        leftovers_of(pid)
    );
    let metrics = String::from_utf8(read(&dir, "metrics.csv")).unwrap();
    assert!(
        metrics.lines().count() > 5,
        "what the world recorded before it died is kept"
    );
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(events.contains("process exit world signal 9"), "{events}");
    // They went by themselves: the supervisor did not have to stop any.
    assert!(events.contains("every agent exited by itself"), "{events}");
    // One event, one line: the supervisor says once how many agents noticed the world's
    // death; each agent's exit is in events.log, not on the terminal.
    let agents: usize = String::from_utf8(read(&dir, "config.toml"))
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix("agents = ")?.trim().parse().ok())
        .expect("config.toml names the agents");
    let gone: Vec<&str> = err.lines().filter(|l| l.contains("is gone")).collect();
    assert_eq!(gone.len(), 1, "{err}");
    assert!(
        gone[0].starts_with(&format!(
            "swarm: the world (pid {}) is gone: {agents} of {agents} agents noticed",
            world[0]
        )),
        "{err}"
    );
    let per_agent = events
        .lines()
        .filter(|l| {
            l.contains("process exit agent")
                && l.contains(&format!("the world (pid {}) is gone", world[0]))
        })
        .count();
    assert_eq!(per_agent, agents, "{events}");
}

#[test]
fn agents_exit_by_themselves_when_world_and_supervisor_die_together() {
    let _g = serial();
    let tmp = scratch();
    let (mut child, pid, _, dir_s) = start_realtime_run(tmp.path(), Stdio::null());
    let world = pids_with(&[" world --run-dir", &dir_s]);
    assert_eq!(world.len(), 1);
    signal(world[0], SIGKILL);
    signal(pid, SIGKILL);
    let t0 = Instant::now();
    child.wait().unwrap();
    assert_no_process_of(&dir_s, t0 + Duration::from_secs(60));
    let out = swarm_cmd(tmp.path(), &["clean"]).output().unwrap();
    assert!(out.status.success());
    assert!(leftovers_of(pid).is_empty(), "{:?}", leftovers_of(pid));
}

/// Runs `swarm args` in `t` with room for one radio message per sense sample and debug
/// logs; asserts it succeeded and returns how many publishers were replaced.
fn replacements_with_tiny_room(t: &Path, args: &[&str]) -> usize {
    let out = swarm_cmd(t, args)
        .env("SWARM_SENSE_SLICE", "1")
        .env("SWARM_LOG", "debug")
        .output()
        .expect("spawn swarm");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "swarm {args:?}: {log}");
    log.matches("sense publisher replaced").count()
}

/// A sense sample larger than the room of its static segment makes the world replace
/// the publisher by a larger one; the agent reads on from the new one and nothing
/// changes: forced from the first sample (`SWARM_SENSE_SLICE=1`), the lockstep run is
/// still bit-identical to in-process, and a free-mode run, whose inboxes hold several
/// unread samples when the publisher goes, completes with every tick answered.
#[test]
fn a_sample_larger_than_its_segment_replaces_the_publisher_and_changes_nothing() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let common = ["--agents", "10", "--duration", "20"];
    let mut a: Vec<&str> = vec!["run", "-q", "--out", "small"];
    a.extend_from_slice(EVERYTHING_ON);
    a.extend_from_slice(&common);
    let replaced = replacements_with_tiny_room(t, &a);
    assert!(
        replaced >= 10,
        "every agent's publisher should have been replaced at least once: {replaced}"
    );
    let mut b: Vec<&str> = vec!["run", "-q", "--in-process", "--out", "ref"];
    b.extend_from_slice(EVERYTHING_ON);
    b.extend_from_slice(&common);
    run_ok(t, &b);
    for f in ["trajectory.csv", "metrics.csv"] {
        assert!(
            read(&t.join("small"), f) == read(&t.join("ref"), f),
            "{f}: the run whose publishers were replaced differs from in-process"
        );
    }

    let free = [
        "run",
        "-q",
        "--mode",
        "free",
        "--agents",
        "10",
        "--duration",
        "10",
        "--out",
        "free",
    ];
    assert!(replacements_with_tiny_room(t, &free) > 0);
    let s = summary(&t.join("free"));
    assert_eq!(s["status"], "completed");
    assert!(s["messages"]["delivered"].as_u64().unwrap() > 0);
    assert_eq!(s["rejected_commands"], 0);

    // A bad override is bad input wherever agent processes would be started.
    for cmd in [
        &["run", "-q", "--agents", "3", "--out", "bad"][..],
        &[
            "soak",
            "-q",
            "--agents",
            "3",
            "--duration",
            "5",
            "--out",
            "bad",
        ],
        &[
            "sweep",
            "-q",
            "--processes",
            "--vary",
            "agents=2,3",
            "--seeds",
            "1",
            "--out",
            "bad",
        ],
    ] {
        let out = swarm_cmd(t, cmd)
            .env("SWARM_SENSE_SLICE", "lots")
            .output()
            .expect("spawn swarm");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd:?}: {err}");
        assert!(err.contains("SWARM_SENSE_SLICE must be"), "{cmd:?}: {err}");
        assert!(!t.join("bad").exists(), "{cmd:?}: bad input writes nothing");
    }
}

/// An agent whose run has no world fails in iceoryx2's open of its first service, and its
/// one line on stderr carries the whole chain: which agent, what it was doing, and
/// iceoryx2's own words after `caused by`.
#[test]
fn an_agent_without_a_world_says_why_in_iceoryx2s_words() {
    let _g = serial();
    let tmp = scratch();
    std::fs::write(tmp.path().join("config.toml"), "agents = 2\n").unwrap();
    // A run of this test process, which no world ever created.
    let run = swarm_ipc::RunId::new(swarm_e2e::run::NAMESPACE);
    let me = std::process::id().to_string();
    let dir = tmp.path().display().to_string();
    let out = swarm_cmd(
        tmp.path(),
        &[
            "agent",
            "--run-dir",
            &dir,
            "--run-id",
            &run.0,
            "--id",
            "1",
            "--world-pid",
            &me,
        ],
    )
    .output()
    .expect("spawn swarm agent");
    let err = String::from_utf8_lossy(&out.stderr);
    // The agent's node made the run's root; nothing else of the run exists.
    swarm_ipc::remove_run_files(&swarm_ipc::files_of(&run)).unwrap();
    assert!(leftovers_of(std::process::id()).is_empty());
    assert_eq!(out.status.code(), Some(1), "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("swarm agent 1: "))
        .unwrap_or_else(|| panic!("no line of agent 1: {err}"));
    assert_eq!(
        line,
        "swarm agent 1: cannot open the sense service of agent 1 (is the world running?): \
         caused by PublishSubscribeOpenError::DoesNotExist"
    );
}
