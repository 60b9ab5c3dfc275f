//! End-to-end tests of the Python agent over zenoh (`examples/python/raw/flocking_agent.py
//! --connect …`, the arguments of the `swarm agent --connect …` line that `swarm run
//! --remote` prints), on loopback with a port picked free: a lockstep flock of local Rust
//! agents, remote Rust agents and remote Python agents is byte-identical to the in-process
//! engine; a Python agent with a wrong token is refused and exits 2 as ours does; its bad
//! input (a zenoh configuration file zenoh cannot read too) is worded as ours. No run leaves a process or a shared-memory file behind.

use std::path::Path;
use std::process::{Child, Command as Process, Stdio};
use std::time::{Duration, Instant};
use swarm_e2e::process::{assert_no_process_of, leftovers_of, wait_or_kill};
use swarm_e2e::python::{venv_python, workspace, AGENT};
use swarm_e2e::remote::{free_endpoint, RemoteRun};
use swarm_e2e::run::{read, run_ok, scratch, summary, EVERYTHING_ON};
use swarm_e2e::serial::serial;

/// `flocking_agent.py ARGS` with its stderr piped.
fn python_agent(args: &[String]) -> Child {
    Process::new(venv_python())
        .arg(workspace().join(AGENT))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn the Python agent")
}

/// Remote agent `id` of `run` in Python: the printed line's arguments after `swarm
/// agent`, with `token_file` instead of the one it names if given.
fn start_python(run: &RemoteRun, id: u32, token_file: Option<&Path>) -> Child {
    let mut args = run.agent_line(id);
    assert_eq!(args[0], "agent", "{args:?}");
    args.remove(0);
    if let Some(f) = token_file {
        let at = args.iter().position(|a| a == "--token-file").unwrap();
        args[at + 1] = f.display().to_string();
    }
    python_agent(&args)
}

fn exit_of(child: Child) -> (Option<i32>, String) {
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// No process of the run in `dir` is left within 10 s (the remote agents' command lines
/// name its token file), and no shared memory of the supervisor `pid`.
fn assert_nothing_left(dir: &Path, pid: u32) {
    assert_no_process_of(
        &dir.display().to_string(),
        Instant::now() + Duration::from_secs(10),
    );
    assert_eq!(leftovers_of(pid), Vec::<String>::new());
}

#[test]
fn local_remote_rust_and_remote_python_agents_in_lockstep_match_in_process_and_a_wrong_token_is_refused(
) {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let mut common: Vec<&str> = vec!["--agents", "6", "--duration", "15", "--seed", "7"];
    common.extend_from_slice(EVERYTHING_ON);
    common.extend_from_slice(&["--set", "flocking.arena_size=40"]);
    let mut ip = vec!["run", "-q", "--in-process", "--out", "ip"];
    ip.extend_from_slice(&common);
    run_ok(t, &ip);

    let endpoint = free_endpoint();
    let mut args = vec![
        "run", "-q", "--out", "zp", "--remote", "1,3-4", "--listen", &endpoint,
    ];
    args.extend_from_slice(&common);
    let mut run = RemoteRun::start(t, &args, &[]);
    // A wrong token first: refused, and the run goes on waiting for agent 3.
    let wrong = t.join("wrong.token");
    std::fs::write(&wrong, "0123456789abcdef0123456789abcdef\n").unwrap();
    let (code, err) = exit_of(start_python(&run, 3, Some(&wrong)));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "flocking_agent.py 3: the world at {endpoint} refused my hello: wrong token"
        )),
        "{err}"
    );
    // Agent 1 is ours on the far side, 3 and 4 Python; 0, 2 and 5 local.
    let rust = run.start_agent(1, None);
    let python: Vec<_> = [3, 4]
        .iter()
        .map(|&id| start_python(&run, id, None))
        .collect();
    let status = wait_or_kill(&mut run.child, Duration::from_secs(180));
    assert!(status.success(), "{status:?}: {}", run.stderr());
    let (code, err) = exit_of(rust);
    assert_eq!(code, Some(0), "remote agent 1: {err}");
    for (id, p) in [3, 4].iter().zip(python) {
        let (code, err) = exit_of(p);
        assert_eq!(code, Some(0), "remote Python agent {id}: {err}");
    }
    let dir = t.join("zp");
    for f in ["trajectory.csv", "metrics.csv"] {
        let (x, y) = (read(&dir, f), read(&t.join("ip"), f));
        assert!(x.len() > 1000, "{f} holds a run");
        assert!(
            x == y,
            "{f}: the run with remote Rust and Python agents differs from in-process"
        );
    }
    let s = summary(&dir);
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["rejected_commands"], 0, "{s}");
    assert_eq!(
        s["agent_ticks"],
        summary(&t.join("ip"))["agent_ticks"],
        "{s}"
    );
    // The refusal is counted for agent 3, and every remote agent measured the world's
    // clock (which a lockstep run never uses).
    let agents = s["remote"]["agents"]
        .as_array()
        .unwrap_or_else(|| panic!("{s}"));
    assert_eq!(agents.len(), 3, "{s}");
    for (a, id) in agents.iter().zip([1, 3, 4]) {
        assert_eq!(a["agent"], id, "{s}");
        assert_eq!(a["refused_hellos"], u64::from(id == 3), "{a}");
        assert!(a["exchanges"].as_u64().unwrap() >= 4, "{a}");
    }
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    for needle in [
        "bridge refused a hello for agent 3: wrong token",
        "bridge admitted the hello of agent 1",
        "bridge admitted the hello of agent 3",
        "bridge admitted the hello of agent 4",
        "all 6 agents joined",
        "run completed",
    ] {
        assert!(events.contains(needle), "{needle:?} not in:\n{events}");
    }
    assert_nothing_left(&dir, run.child.id());
}

#[test]
fn python_remote_bad_input_is_exit_2_worded_as_swarm_agent_connect() {
    // The cases of e2e::remote's bad input for `swarm agent --connect`, and the same words,
    // and a few more.
    let more: &[(&str, &str)] = &[
        (
            "--connect udp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file t",
            "only tcp and tls endpoints are built in; give tcp/HOST:PORT",
        ),
        (
            "--connect tcp/127.0.0.1:0 --run etoe1x1 --id 0 --token-file t",
            "the port must be a number from 1 to 65535",
        ),
        (
            "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file t --world-pid 1",
            "unknown argument \"--world-pid\"",
        ),
    ];
    // A zenoh configuration file that zenoh cannot read (after the token file is read).
    let tmp = scratch();
    let token = tmp.path().join("t");
    std::fs::write(&token, "0123456789abcdef0123456789abcdef\n").unwrap();
    let bad = tmp.path().join("z.json5");
    std::fs::write(&bad, "{ mode: ").unwrap();
    let with_file = format!(
        "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file {} --zenoh-config {}",
        token.display(),
        bad.display()
    );
    let file_says = format!("the zenoh configuration file {}", bad.display());
    let mut cases = [super::remote::CONNECT_BAD_INPUT, more].concat();
    cases.push((&with_file, &file_says));
    for (line, says) in cases {
        let args: Vec<String> = line.split_whitespace().map(String::from).collect();
        let (code, err) = exit_of(python_agent(&args));
        assert_eq!(code, Some(2), "{line}: {err}");
        assert!(err.contains(says), "{line}: {err}");
        assert!(
            err.contains("usage: flocking_agent.py --connect tcp/HOST:PORT --run RUN --id K")
                || says.contains("token file")
                || says.contains("configuration file"),
            "{line}: {err}"
        );
    }
}

/// The speed of robot `id` in the last row of `dir`'s trajectory.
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

#[test]
fn realtime_and_free_runs_with_remote_python_agents_complete_and_report_their_clocks() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    for mode in ["realtime", "free"] {
        let endpoint = free_endpoint();
        let out = format!("{mode}-zp");
        // No robot may time out on a loaded machine while the Python agents start.
        let args = [
            "run",
            "-q",
            "--mode",
            mode,
            "--agents",
            "4",
            "--duration",
            "6",
            "--set",
            "clock.agent_timeout=30",
            "--out",
            &out,
            "--remote",
            "1-3",
            "--listen",
            &endpoint,
        ];
        let mut run = RemoteRun::start(t, &args, &[]);
        // 1 and 2 in Python, 3 ours; 0 local.
        let python: Vec<_> = [1, 2]
            .iter()
            .map(|&id| start_python(&run, id, None))
            .collect();
        let rust = run.start_agent(3, None);
        let status = wait_or_kill(&mut run.child, Duration::from_secs(120));
        assert!(status.success(), "{mode}: {status:?}: {}", run.stderr());
        for (id, p) in [1, 2].iter().zip(python) {
            let (code, err) = exit_of(p);
            assert_eq!(code, Some(0), "{mode}: remote Python agent {id}: {err}");
        }
        let (code, err) = exit_of(rust);
        assert_eq!(code, Some(0), "{mode}: remote agent 3: {err}");
        let dir = t.join(&out);
        let s = summary(&dir);
        assert_eq!(s["status"], "completed", "{mode}: {s}");
        assert_eq!(s["engine"], mode, "{s}");
        assert_eq!(s["restarts"], 0, "{mode}: {s}");
        assert_eq!(s["rejected_commands"], 0, "{mode}: {s}");
        let events = String::from_utf8(read(&dir, "events.log")).unwrap();
        assert!(events.contains("all 4 agents joined"), "{mode}: {events}");
        assert!(!events.contains("timed out"), "{mode}: {events}");
        // Their own sensor clocks drove them: 6 s / 0.2 s ticks each, less a late start.
        let ticks = s["agent_ticks"].as_u64().unwrap();
        assert!(
            (80..=4 * 31 + 8).contains(&ticks),
            "{mode}: agent ticks {ticks}: {s}"
        );
        for id in 0..4 {
            let speed = final_speed(&dir, id);
            assert!(speed > 0.5, "{mode}: agent {id} does not fly: {speed} m/s");
        }
        // Every remote agent measured the world's clock, and on one machine the offset
        // of an exchange is within half its round trip of 0 (t1 ≤ t2 ≤ t3 ≤ t4).
        let remote = &s["remote"];
        let agents = remote["agents"].as_array().unwrap_or_else(|| panic!("{s}"));
        let ids: Vec<u64> = agents
            .iter()
            .map(|a| a["agent"].as_u64().unwrap())
            .collect();
        assert_eq!(ids, [1, 2, 3], "{mode}: {remote}");
        for a in agents {
            assert!(a["exchanges"].as_u64().unwrap() >= 4, "{mode}: {a}");
            assert_eq!(a["dropped_commands"], 0, "{mode}: {a}");
            let rtt_max = a["rtt_ms"]["max"].as_f64().unwrap();
            let (lo, hi) = (
                a["offset_ms"]["min"].as_f64().unwrap(),
                a["offset_ms"]["max"].as_f64().unwrap(),
            );
            assert!(
                rtt_max > 0.0 && -rtt_max / 2.0 - 1e-6 <= lo && hi <= rtt_max / 2.0 + 1e-6,
                "{mode}: {a}"
            );
        }
        assert_nothing_left(&dir, run.child.id());
    }
}
