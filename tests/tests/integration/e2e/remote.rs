//! End-to-end tests of agents on other machines over zenoh (`swarm run --remote`, `swarm
//! agent --connect`), on loopback with a port picked free: a lockstep run with some agents
//! local and some remote is byte-identical to the in-process engine; hellos with a wrong
//! token, run id or agent id are refused, counted, and the run names the missing agent;
//! bad input at both ends is exit 2 naming what was wrong and what is valid. Realtime and
//! free runs with remote agents (free: mixed with local ones) complete with the remote
//! robots flying and their links' figures in summary.json; a remote agent killed and
//! started again rejoins under its id, one stopped past its timeout goes on failsafe and
//! flies again when let go. No run leaves a process or a shared-memory file behind.

use super::free::final_speed;
use serde_json::Value;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};
use swarm_e2e::process::{
    assert_no_process_of, leftovers_of, signal, wait_or_kill, SIGCONT, SIGKILL, SIGSTOP,
};
use swarm_e2e::remote::{free_endpoint, RemoteRun};
use swarm_e2e::run::{
    read, run_ok, scratch, summary, swarm_bin, swarm_cmd, wait_for_event, wait_for_metrics_rows,
    EVERYTHING_ON,
};
use swarm_e2e::serial::serial;

fn stderr_of(child: std::process::Child) -> (Option<i32>, String) {
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn lockstep_with_remote_agents_over_zenoh_is_byte_identical_to_in_process() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let mut common: Vec<&str> = vec!["--agents", "6", "--duration", "15", "--seed", "7"];
    common.extend_from_slice(EVERYTHING_ON);
    let mut ip = vec!["run", "-q", "--in-process", "--out", "ip"];
    ip.extend_from_slice(&common);
    run_ok(t, &ip);

    // The user's own token file, as a board would be given.
    let token = t.join("my.token");
    std::fs::write(&token, "0123456789abcdef0123456789abcdef\n").unwrap();
    let endpoint = free_endpoint();
    let token_s = token.display().to_string();
    let mut args = vec![
        "run",
        "-q",
        "--out",
        "zr",
        "--remote",
        "1,4-5",
        "--listen",
        &endpoint,
        "--token-file",
        &token_s,
    ];
    args.extend_from_slice(&common);
    let mut run = RemoteRun::start(t, &args, &[]);
    let line = run.agent_line(4).join(" ");
    assert!(
        line.starts_with(&format!("agent --connect {endpoint} --run etoe"))
            && line.ends_with(&format!("--id 4 --token-file {token_s}")),
        "{line}"
    );
    assert!(
        !t.join("zr/remote.token").exists(),
        "the user's token is used"
    );
    let agents: Vec<_> = [1, 4, 5]
        .iter()
        .map(|&id| run.start_agent(id, None))
        .collect();
    let status = wait_or_kill(&mut run.child, Duration::from_secs(120));
    assert!(status.success(), "{status:?}: {}", run.stderr());
    for (id, a) in [1, 4, 5].iter().zip(agents) {
        let (code, err) = stderr_of(a);
        assert_eq!(code, Some(0), "remote agent {id}: {err}");
    }
    for f in ["trajectory.csv", "metrics.csv"] {
        assert!(
            read(&t.join("ip"), f) == read(&t.join("zr"), f),
            "{f}: the run with remote agents differs from in-process"
        );
    }
    let events = events_with(
        &t.join("zr"),
        &[
            "process start bridge",
            "bridge admitted the hello of agent 1",
            "bridge admitted the hello of agent 5",
            "all 6 agents joined",
            "run completed",
        ],
    );
    assert!(!events.contains("process start agent 4"), "{events}");
    assert_nothing_left(&t.join("zr"), run.child.id());
}

#[test]
fn hellos_with_a_wrong_token_run_or_id_are_refused_and_the_run_names_the_missing_agent() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let endpoint = free_endpoint();
    let args = [
        "run",
        "-q",
        "--agents",
        "3",
        "--duration",
        "5",
        "--out",
        "wt",
        "--remote",
        "2",
        "--listen",
        &endpoint,
    ];
    let mut run = RemoteRun::start(t, &args, &[("SWARM_JOIN_TIMEOUT_S", "4")]);
    let line = run.agent_line(2);
    // The run's own token: only its owner may read it.
    let token = t.join("wt/remote.token");
    let mode = std::fs::metadata(&token).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    let wrong = t.join("wrong.token");
    std::fs::write(&wrong, "not-the-token\n").unwrap();
    let (code, err) = stderr_of(run.start_agent(2, Some(&wrong)));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("refused my hello: wrong token"), "{err}");
    // The right token, but another run, and an agent that is not remote.
    let at = line.iter().position(|a| a == "--run").unwrap();
    let mut other_run = line.clone();
    other_run[at + 1] = "etoe1x1".into();
    let mut local_id = line.clone();
    let at_id = line.iter().position(|a| a == "--id").unwrap();
    local_id[at_id + 1] = "1".into();
    for (args, says) in [
        (other_run, "wrong run id \"etoe1x1\""),
        (
            local_id,
            "agent 1 is not a remote agent of this run (remote: 2)",
        ),
    ] {
        let out = std::process::Command::new(swarm_bin())
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    let status = wait_or_kill(&mut run.child, Duration::from_secs(60));
    let err = run.stderr();
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(
        err.contains("1 of 3 agents did not join within 4 s: agents 2")
            && err.contains(&format!(
                "agent 2 (remote): the bridge on {endpoint} refused its hellos (1 refused), the first: wrong token"
            )),
        "{err}"
    );
    // Logged once on stderr, every one in events.log.
    assert_eq!(
        err.matches("the bridge refused a hello for agent 2")
            .count(),
        1,
        "{err}"
    );
    let events = events_with(
        &t.join("wt"),
        &[
            "bridge refused a hello for agent 2: wrong token",
            "bridge refused a hello of no agent of this run: wrong run id",
            "bridge refused a hello for agent 1: agent 1 is not a remote agent",
            "join timeout after",
        ],
    );
    assert!(!events.contains("admitted"), "{events}");
    assert_nothing_left(&t.join("wt"), run.child.id());
}

/// Bad `--connect …` lines (after `swarm agent`, or a Python agent's arguments) and what
/// the refusal says: every far end words them alike.
pub(super) const CONNECT_BAD_INPUT: &[(&str, &str)] = &[
    (
        "--connect tcp/127.0.0.1 --run etoe1x1 --id 0 --token-file t",
        "--connect \"tcp/127.0.0.1\": no HOST:PORT",
    ),
    (
        "--connect tcp/127.0.0.1:7447 --run x --id 0 --token-file t",
        "--run: run id \"x\"",
    ),
    (
        "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id -1 --token-file t",
        "--id \"-1\": not an agent id",
    ),
    (
        "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id 0",
        "missing --token-file FILE",
    ),
    (
        "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file /no/such/token",
        "cannot read the token file /no/such/token",
    ),
];

#[test]
fn bad_remote_input_is_exit_2_naming_what_was_wrong_and_what_is_valid() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--remote", "3"],
            "--remote \"3\": no agent 3 (agents are 0..3",
        ),
        (&["--remote", "0-x"], "is not an agent id"),
        (&["--remote", "1", "--in-process"], "drop --in-process"),
        (
            &["--remote", "1", "--listen", "udp/127.0.0.1:7447"],
            "only tcp and tls endpoints are built in; give tcp/HOST:PORT",
        ),
        (
            &["--remote", "1", "--listen", "tcp/127.0.0.1:0"],
            "the port must be a number from 1 to 65535",
        ),
        (
            &["--remote", "1", "--listen", "tcp/127.0.0.1"],
            "no HOST:PORT after the transport",
        ),
        (
            &["--listen", "tcp/127.0.0.1:7000"],
            "--listen and --token-file are for remote agents: add --remote IDS",
        ),
        (
            &["--remote", "1", "--agent-cmd", "1=true"],
            "1: that agent runs an --agent-cmd program",
        ),
        (
            &["--remote", "1", "--hostile", "1"],
            "only local agents can be made hostile",
        ),
        (
            &["--remote", "1", "--token-file", "/no/such/token"],
            "--token-file /no/such/token",
        ),
        (&["--remote", "1", "--world-restart"], "--world-restart"),
    ];
    each_run_is_bad_input(t, "b", cases);
    let agent_cases = CONNECT_BAD_INPUT;
    // A zenoh configuration file that zenoh refuses is named (the token is fine).
    std::fs::write(t.join("ok.token"), "0123456789abcdef\n").unwrap();
    std::fs::write(t.join("bad.json5"), "{ mode: ").unwrap();
    let zenoh_bad = format!(
        "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file {} --zenoh-config {}",
        t.join("ok.token").display(),
        t.join("bad.json5").display()
    );
    let zenoh_says = format!(
        "the zenoh configuration file {}",
        t.join("bad.json5").display()
    );
    let agent_cases: Vec<(&str, &str)> = agent_cases
        .iter()
        .copied()
        .chain([(zenoh_bad.as_str(), zenoh_says.as_str())])
        .collect();
    for (line, says) in agent_cases {
        let mut args = vec!["agent"];
        args.extend(line.split_whitespace());
        let out = swarm_cmd(t, &args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{line}: {err}");
        assert!(err.contains(says), "{line}: {err}");
        assert!(
            err.contains("usage: swarm agent --connect tcp/HOST:PORT")
                || says.contains("token file")
                || says.contains("zenoh configuration file"),
            "{line}: {err}"
        );
    }
}

#[test]
fn a_bridge_that_dies_fails_the_run_as_a_dead_world_does_and_its_agents_exit() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let endpoint = free_endpoint();
    let args = [
        "run",
        "-q",
        "--agents",
        "3",
        "--duration",
        "600",
        "--out",
        "bd",
        "--remote",
        "0",
        "--listen",
        &endpoint,
    ];
    let mut run = RemoteRun::start(t, &args, &[]);
    let agent = run.start_agent(0, None);
    let dir = t.join("bd");
    swarm_e2e::run::wait_until_joined(&dir);
    let dir_s = dir.display().to_string();
    let bridge = swarm_e2e::process::pids_with(&["bridge", "--run-dir", &dir_s]);
    assert_eq!(bridge.len(), 1, "{bridge:?}");
    swarm_e2e::process::signal(bridge[0], swarm_e2e::process::SIGKILL);
    let status = wait_or_kill(&mut run.child, Duration::from_secs(60));
    let err = run.stderr();
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(
        err.contains(
            "the bridge of the remote agents died (signal 9); what the world recorded so far is in"
        ),
        "{err}"
    );
    // The remote agent sees the world's token go and exits as a local agent would.
    let (code, err) = stderr_of(agent);
    assert_eq!(code, Some(3), "{err}");
    assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(10));
    assert_eq!(leftovers_of(run.child.id()), Vec::<String>::new());
}

#[test]
fn ctrl_c_stops_the_run_and_its_remote_agents_and_leaves_nothing() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let endpoint = free_endpoint();
    let args = [
        "run",
        "-q",
        "--agents",
        "3",
        "--duration",
        "600",
        "--out",
        "cc",
        "--remote",
        "2",
        "--listen",
        &endpoint,
    ];
    let mut run = RemoteRun::start(t, &args, &[]);
    let agent = run.start_agent(2, None);
    let dir = t.join("cc");
    swarm_e2e::run::wait_until_joined(&dir);
    swarm_e2e::process::signal(run.child.id(), swarm_e2e::process::SIGINT);
    let status = wait_or_kill(&mut run.child, Duration::from_secs(60));
    assert_eq!(status.code(), Some(130), "{}", run.stderr());
    // The world's shutdown reached the remote agent over zenoh.
    let (code, err) = stderr_of(agent);
    assert_eq!(code, Some(0), "{err}");
    events_with(&dir, &["run interrupted"]);
    assert_nothing_left(&dir, run.child.id());
}

/// A run `swarm run -q --mode MODE --out OUT --remote IDS --listen … extra…` in `t`
/// and its remote agents, each started as its printed line says.
fn start_with_remote(
    t: &Path,
    mode: &str,
    out: &str,
    remote: &[u32],
    extra: &[&str],
) -> (RemoteRun, Vec<Child>) {
    let endpoint = free_endpoint();
    let ids = remote
        .iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let mut args = vec![
        "run", "-q", "--mode", mode, "--out", out, "--remote", &ids, "--listen", &endpoint,
    ];
    args.extend_from_slice(extra);
    let run = RemoteRun::start(t, &args, &[]);
    let agents = remote.iter().map(|&id| run.start_agent(id, None)).collect();
    (run, agents)
}

/// The run completes (hang guard 120 s), every remote agent exits 0, nothing is left;
/// returns the summary.
fn completes_with(run: &mut RemoteRun, agents: Vec<Child>, dir: &Path) -> Value {
    let status = wait_or_kill(&mut run.child, Duration::from_secs(120));
    assert!(status.success(), "{status:?}: {}", run.stderr());
    for a in agents {
        let (code, err) = stderr_of(a);
        assert_eq!(code, Some(0), "a remote agent: {err}");
    }
    let s = summary(dir);
    assert_eq!(s["status"], "completed", "{s}");
    assert_nothing_left(dir, run.child.id());
    s
}

/// `summary["remote"]["agents"]`'s entry of agent `id`.
pub(super) fn link(s: &Value, id: u32) -> &Value {
    s["remote"]["agents"]
        .as_array()
        .unwrap_or_else(|| panic!("no remote agents in {s:#}"))
        .iter()
        .find(|a| a["agent"] == id)
        .unwrap_or_else(|| panic!("no remote agent {id} in {s:#}"))
}

/// An agent's rtt figures are ordered and its offsets within half the slowest round
/// trip of the truth, 0 (one machine, one CLOCK_MONOTONIC).
pub(super) fn assert_measured(s: &Value, id: u32) {
    let l = link(s, id);
    assert!(l["exchanges"].as_u64().unwrap() >= 1, "agent {id}: {l:#}");
    let (p50, p99, max) = (
        l["rtt_ms"]["p50"].as_f64().unwrap(),
        l["rtt_ms"]["p99"].as_f64().unwrap(),
        l["rtt_ms"]["max"].as_f64().unwrap(),
    );
    assert!(0.0 <= p50 && p50 <= p99 && p99 <= max, "agent {id}: {l:#}");
    for k in ["last", "min", "max"] {
        let off = l["offset_ms"][k].as_f64().unwrap();
        assert!(
            off.abs() <= max / 2.0 + 1e-3,
            "agent {id} offset {k}: {l:#}"
        );
    }
}

/// Each of `remote` measured its link ([`assert_measured`]), the admission's
/// exchanges and more, and had no command dropped.
fn check_links(s: &Value, remote: &[u32]) {
    let r = &s["remote"];
    let agents = r["agents"].as_array().unwrap_or_else(|| panic!("{s}"));
    let ids: Vec<u64> = agents
        .iter()
        .map(|a| a["agent"].as_u64().unwrap())
        .collect();
    assert_eq!(
        ids,
        remote.iter().map(|&i| i as u64).collect::<Vec<_>>(),
        "{r}"
    );
    for &id in remote {
        assert_measured(s, id);
        let a = link(s, id);
        assert!(a["exchanges"].as_u64().unwrap() >= 8, "{a}");
        assert_eq!(a["dropped_commands"], 0, "{a}");
    }
}

/// No line of `events` says `agent id timed out`.
fn never_timed_out(events: &str, ids: &[u32]) {
    for id in ids {
        assert!(
            !events.contains(&format!("agent {id} timed out")),
            "agent {id} went on failsafe:\n{events}"
        );
    }
}

#[test]
fn a_realtime_run_with_remote_agents_completes_and_they_fly() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let (mut run, agents) = start_with_remote(
        t,
        "realtime",
        "rt",
        &[1, 3],
        &["--agents", "4", "--duration", "6", "--seed", "3"],
    );
    let dir = t.join("rt");
    let s = completes_with(&mut run, agents, &dir);
    assert_eq!(s["engine"], "realtime", "{s}");
    let events = events_with(
        &dir,
        &[
            "bridge admitted the hello of agent 1",
            "bridge admitted the hello of agent 3",
            "all 4 agents joined",
            "run completed",
        ],
    );
    never_timed_out(&events, &[0, 1, 2, 3]);
    for id in [1, 3] {
        let v = final_speed(&dir, id);
        assert!(v > 0.5, "remote agent {id}'s robot does not fly: {v} m/s");
    }
    check_links(&s, &[1, 3]);
}

#[test]
fn a_free_run_of_local_and_remote_agents_completes_and_the_remote_ones_fly() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let (mut run, agents) = start_with_remote(
        t,
        "free",
        "fr",
        &[0, 2],
        &["--agents", "4", "--duration", "6", "--seed", "5"],
    );
    let dir = t.join("fr");
    let s = completes_with(&mut run, agents, &dir);
    assert_eq!(s["engine"], "free", "{s}");
    let events = events_with(
        &dir,
        &[
            "process start agent 1",
            "process start agent 3",
            "bridge admitted the hello of agent 0",
            "bridge admitted the hello of agent 2",
            "run completed",
        ],
    );
    assert!(!events.contains("process start agent 0"), "{events}");
    never_timed_out(&events, &[0, 1, 2, 3]);
    for id in [0, 2] {
        let v = final_speed(&dir, id);
        assert!(v > 0.5, "remote agent {id}'s robot does not fly: {v} m/s");
    }
    // Each agent's clock ticked all through the run: 6 s / 0.2 s = 30 ticks each, 120
    // in all, less a few for a loaded machine.
    let ticks = s["agent_ticks"].as_u64().unwrap();
    assert!(ticks >= 100, "{ticks} ticks: {s}");
    check_links(&s, &[0, 2]);
}

#[test]
fn a_remote_agent_killed_and_started_again_rejoins_under_its_id() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let (mut run, mut agents) = start_with_remote(
        t,
        "realtime",
        "rk",
        &[1],
        &[
            "--agents",
            "3",
            "--duration",
            "8",
            "--set",
            "clock.agent_timeout=0.5",
        ],
    );
    let dir = t.join("rk");
    wait_for_metrics_rows(&dir, 5);
    let mut victim = agents.pop().unwrap();
    signal(victim.id(), SIGKILL);
    let _ = victim.wait();
    wait_for_event(&dir, "agent 1 timed out");
    // The same line again: admitted again, and its hello takes the robot back.
    let again = run.start_agent(1, None);
    wait_for_event(&dir, "agent 1 rejoined");
    let _ = completes_with(&mut run, vec![again], &dir);
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    assert_eq!(
        events
            .matches("bridge admitted the hello of agent 1")
            .count(),
        2,
        "{events}"
    );
    let back = events.find("agent 1 rejoined").unwrap();
    assert!(!events[back..].contains("agent 1 timed out"), "{events}");
    let v = final_speed(&dir, 1);
    assert!(
        v > 0.5,
        "agent 1's robot does not fly after its rejoin: {v} m/s"
    );
}

#[test]
fn a_remote_agent_stopped_past_its_timeout_goes_on_failsafe_and_flies_again() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let (mut run, agents) = start_with_remote(
        t,
        "free",
        "rs",
        &[2],
        &[
            "--agents",
            "3",
            "--duration",
            "8",
            "--set",
            "clock.agent_timeout=0.5",
        ],
    );
    let dir = t.join("rs");
    wait_for_metrics_rows(&dir, 5);
    // Stopped until the world gives up on it; the run goes on without it.
    signal(agents[0].id(), SIGSTOP);
    wait_for_event(&dir, "agent 2 timed out");
    signal(agents[0].id(), SIGCONT);
    // Let go: its fix says it was put on failsafe, it says hello again.
    wait_for_event(&dir, "agent 2 rejoined");
    let _ = completes_with(&mut run, agents, &dir);
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    assert_eq!(
        events
            .matches("bridge admitted the hello of agent 2")
            .count(),
        1,
        "the same process, the same session:\n{events}"
    );
    let last = events.rfind("agent 2 rejoined").unwrap();
    assert!(
        last > events.rfind("agent 2 timed out").unwrap(),
        "{events}"
    );
    never_timed_out(&events, &[0, 1]);
    let v = final_speed(&dir, 2);
    assert!(
        v > 0.5,
        "agent 2's robot does not fly after its rejoin: {v} m/s"
    );
}

/// `dir`'s events.log, which must hold every one of `needles`.
fn events_with(dir: &Path, needles: &[&str]) -> String {
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    for needle in needles {
        assert!(
            events.contains(needle),
            "{needle:?} not in events.log:\n{events}"
        );
    }
    events
}

/// No process of the run in `dir` is left within 10 s, and no shared memory of the
/// supervisor `pid`.
fn assert_nothing_left(dir: &Path, pid: u32) {
    assert_no_process_of(
        &dir.display().to_string(),
        Instant::now() + Duration::from_secs(10),
    );
    assert_eq!(leftovers_of(pid), Vec::<String>::new());
}

/// Ctrl-C on the agent's side: the remote agent ends cleanly (exit 0) at once, its robot
/// goes on failsafe, the run goes on and completes, the other remote agent never times
/// out, and nothing is left on either side.
#[test]
fn ctrl_c_on_a_remote_agent_ends_it_alone_and_the_run_goes_on() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let (mut run, mut agents) = start_with_remote(
        t,
        "realtime",
        "cc",
        &[1, 2],
        &[
            "--agents",
            "3",
            "--duration",
            "6",
            "--set",
            "clock.agent_timeout=0.5",
        ],
    );
    let dir = t.join("cc");
    wait_for_metrics_rows(&dir, 5);
    let mut one = agents.remove(0);
    signal(one.id(), swarm_e2e::process::SIGINT);
    let status = wait_or_kill(&mut one, Duration::from_secs(5));
    assert_eq!(status.code(), Some(0), "Ctrl-C ends a remote agent cleanly");
    wait_for_event(&dir, "agent 1 timed out");
    let _ = completes_with(&mut run, agents, &dir);
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    never_timed_out(&events, &[0, 2]);
}

/// Each `swarm run` with one of `cases`' extra arguments (3 agents, 1 s) exits 2 saying
/// its text, and writes no run directory (`PREFIX<i>`).
pub(super) fn each_run_is_bad_input(t: &Path, prefix: &str, cases: &[(&[&str], &str)]) {
    for (i, (extra, says)) in cases.iter().enumerate() {
        let out_dir = format!("{prefix}{i}");
        let mut args = vec![
            "run",
            "-q",
            "--agents",
            "3",
            "--duration",
            "1",
            "--out",
            &out_dir,
        ];
        args.extend_from_slice(extra);
        let out = swarm_cmd(t, &args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
        assert!(
            !t.join(&out_dir).exists(),
            "{extra:?} wrote its run directory"
        );
    }
}
