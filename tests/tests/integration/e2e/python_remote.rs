//! End-to-end tests of the Python agent over zenoh (`examples/python/flocking_agent.py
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
    // The cases of e2e::remote's bad input for `swarm agent --connect`, and the same words.
    let cases: &[(&str, &str)] = &[
        (
            "--connect tcp/127.0.0.1 --run etoe1x1 --id 0 --token-file t",
            "--connect \"tcp/127.0.0.1\": no HOST:PORT",
        ),
        (
            "--connect udp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file t",
            "only tcp endpoints are built in; give tcp/HOST:PORT",
        ),
        (
            "--connect tcp/127.0.0.1:0 --run etoe1x1 --id 0 --token-file t",
            "the port must be a number from 1 to 65535",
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
            "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file t --world-pid 1",
            "unknown argument \"--world-pid\"",
        ),
        (
            "--connect tcp/127.0.0.1:7447 --run etoe1x1 --id 0 --token-file /no/such/token",
            "cannot read the token file /no/such/token",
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
    let mut cases = cases.to_vec();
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
