//! End-to-end tests of external agent programs (`--agent-cmd`): a good one (our own agent
//! started as an external command, which must change nothing, bit for bit), a mixed
//! flock, and the programs that break the protocol — one that never says hello, one that
//! exits at once, one that opens its service with the wrong type, one that says hello in
//! the wrong version, one that speaks random bytes and one that falls silent
//! (`swarm-rogue`). Each gets a clear message naming the agent and the reason, and no run
//! leaves a process or a file behind. In `run`, `sweep --processes` and `soak`, in
//! lockstep, realtime and free mode.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};
use swarm_e2e::process::{
    assert_no_process_of, leftovers_of, pids_with, signal, wait_or_kill, SIGINT,
};
use swarm_e2e::run::{
    read, run_ok, scratch, summary, swarm_bin, swarm_cmd, wait_until_joined, EVERYTHING_ON,
};
use swarm_e2e::serial::serial;

/// Our own agent, started as an external program.
fn ours() -> String {
    format!("{} agent", swarm_bin().display())
}

/// The rogue agent program in `mode`.
fn rogue(mode: &str) -> String {
    format!("{} {mode}", env!("CARGO_BIN_EXE_swarm-rogue"))
}

/// Runs `swarm ARGS` in `tmp` with a hang guard of `guard`; returns its output. The
/// supervisor's pid must leave no iceoryx2 file behind.
fn swarm_guarded(tmp: &Path, args: &[&str], guard: Duration) -> Output {
    let (so, se) = (tmp.join("stdout"), tmp.join("stderr"));
    let mut child = swarm_cmd(tmp, args)
        .stdout(std::fs::File::create(&so).unwrap())
        .stderr(std::fs::File::create(&se).unwrap())
        .spawn()
        .expect("spawn swarm");
    let pid = child.id();
    let status = wait_or_kill(&mut child, guard);
    assert_eq!(
        leftovers_of(pid),
        Vec::<String>::new(),
        "swarm {args:?} left files"
    );
    Output {
        status,
        stdout: std::fs::read(so).unwrap(),
        stderr: std::fs::read(se).unwrap(),
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn our_agent_as_an_external_program_reproduces_the_in_process_engine_alone_and_mixed() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let base = ["--agents", "10", "--duration", "20"];
    let run = |out: &str, extra: &[&str]| {
        let mut a = vec!["run", "-q", "--out", out];
        a.extend_from_slice(&base);
        a.extend_from_slice(EVERYTHING_ON);
        a.extend_from_slice(extra);
        run_ok(t, &a);
        t.join(out)
    };
    let reference = run("in-process", &["--in-process"]);
    let all = ours();
    let mixed = format!("0-2,7={}", ours());
    for (name, spec) in [("all", all.as_str()), ("mixed", mixed.as_str())] {
        let dir = run(name, &["--agent-cmd", spec]);
        for f in ["trajectory.csv", "metrics.csv"] {
            assert!(
                read(&dir, f) == read(&reference, f),
                "{name}: {f} differs from the in-process engine's"
            );
        }
        assert_eq!(summary(&dir)["rejected_commands"], 0);
        let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
        let external = events.matches(" cmd=").count();
        assert_eq!(external, if name == "all" { 10 } else { 4 }, "{events}");
        let start_of = |id: u32| {
            events
                .lines()
                .find(|l| l.contains(&format!("process start agent {id} pid=")))
                .unwrap_or_default()
                .to_string()
        };
        assert!(start_of(7).contains(" cmd="), "{events}");
        assert_eq!(start_of(3).contains(" cmd="), name == "all", "{events}");
    }
}

#[test]
fn leading_variable_assignments_are_the_programs_environment_and_the_program_must_exist() {
    // `--agent-cmd 'FOO=1 prog'` (§2a): prog runs with FOO=1, exec'd (its pid is the
    // agent's), and changes nothing; `FOO=1 no-such-prog` is bad input found up front.
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let script = t.join("with-foo.sh");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\nprintf '%s pid=%s\\n' \"$SWARM_TEST_FOO\" \"$$\" > {}/seen-$SWARM_AGENT_ID\nexec {} \"$@\"\n",
            t.display(),
            ours()
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let base = ["-q", "--agents", "4", "--duration", "5"];
    let mut a = vec!["run", "--out", "in-process", "--in-process"];
    a.extend_from_slice(&base);
    run_ok(t, &a);
    let spec = format!("1-2=SWARM_TEST_FOO='a b' {}", script.display());
    let mut a = vec!["run", "--out", "foo", "--agent-cmd", &spec];
    a.extend_from_slice(&base);
    run_ok(t, &a);
    let dir = t.join("foo");
    assert!(read(&dir, "trajectory.csv") == read(&t.join("in-process"), "trajectory.csv"));
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    for id in [1, 2] {
        let seen = std::fs::read_to_string(t.join(format!("seen-{id}"))).unwrap();
        let pid = seen
            .trim()
            .strip_prefix("a b pid=")
            .unwrap_or_else(|| panic!("{seen}"));
        assert!(
            events.contains(&format!("process start agent {id} pid={pid} cmd=")),
            "agent {id} is the program's own pid {pid}: {events}"
        );
    }
    assert!(!t.join("seen-0").exists() && !t.join("seen-3").exists());
    let o = swarm_guarded(
        t,
        &["run", "--out", "none", "--agent-cmd", "FOO=1 no-such-prog"],
        Duration::from_secs(30),
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("the program no-such-prog is not in PATH"),
        "{}",
        text(&o.stderr)
    );
    assert!(!t.join("none").exists(), "no run directory for bad input");
}

#[test]
fn external_programs_fly_in_realtime_and_free_mode_and_stop_on_ctrl_c() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    for mode in ["realtime", "free"] {
        let out = format!("{mode}-run");
        // A shell line: the program runs under a shell that stays its parent.
        let shell_line = format!("1-2=true && {}", ours());
        let o = swarm_guarded(
            t,
            &[
                "run",
                "-q",
                "--mode",
                mode,
                "--agents",
                "6",
                "--duration",
                "3",
                "--out",
                &out,
                "--agent-cmd",
                &ours(),
                "--agent-cmd",
                &shell_line,
            ],
            Duration::from_secs(120),
        );
        assert!(o.status.success(), "{mode}: {}", text(&o.stderr));
        let s = summary(&t.join(&out));
        assert_eq!(s["status"], "completed");
        assert_eq!(s["engine"], mode);
        assert_eq!(s["rejected_commands"], 0);
        assert!(s["agent_ticks"].as_u64().unwrap() >= 6 * 10, "{s}");
        let dir_s = t.join(&out).display().to_string();
        assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(30));
    }
    // Ctrl-C in the middle of a realtime run of shell-wrapped programs: every process of
    // every agent (the shells and what they started) goes, and so do the files.
    let line = format!("true && {}", ours());
    let mut child = swarm_cmd(
        t,
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--agents",
            "4",
            "--duration",
            "120",
            "--out",
            "ctrl-c",
            "--agent-cmd",
            &line,
        ],
    )
    .spawn()
    .unwrap();
    let dir = t.join("ctrl-c");
    wait_until_joined(&dir);
    let dir_s = dir.display().to_string();
    let before = pids_with(&["--run-dir", &dir_s]).len();
    assert!(before >= 8, "4 shells and 4 agents and the world: {before}");
    signal(child.id(), SIGINT);
    let status = wait_or_kill(&mut child, Duration::from_secs(60));
    assert_eq!(status.code(), Some(130));
    assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(30));
    assert_eq!(leftovers_of(child.id()), Vec::<String>::new());
}

#[test]
fn a_silent_program_and_one_saying_hello_in_the_wrong_version_fail_the_join_by_name() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let silent = "1=sh -c 'sleep 7301'";
    let bad = format!("2={}", rogue("bad-hello"));
    let started = Instant::now();
    let o = swarm_guarded(
        t,
        &[
            "run",
            "-q",
            "--agents",
            "4",
            "--out",
            "r",
            "--agent-cmd",
            silent,
            "--agent-cmd",
            &bad,
        ],
        Duration::from_secs(200),
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    // The join timeout (30 s for 4 agents) is what ended it, not a hang guard.
    assert!(started.elapsed() >= Duration::from_secs(30), "{err}");
    assert!(
        err.contains("2 of 4 agents did not join within 30 s: agents 1, 2"),
        "{err}"
    );
    assert!(
        err.contains(
            "agent 1 (`sh -c 'sleep 7301'`): its process is running but never said hello (no command arrived)"
        ),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "agent 2 (`{}`): its process is running; the world rejected",
            rogue("bad-hello")
        )) && err.contains("protocol version 7, expected 2"),
        "{err}"
    );
    assert!(
        pids_with(&["sleep 7301"]).is_empty(),
        "the silent program was stopped"
    );
    assert_no_process_of(
        &t.join("r").display().to_string(),
        Instant::now() + Duration::from_secs(30),
    );
}

#[test]
fn programs_that_exit_at_once_or_open_the_wrong_type_fail_the_run_by_name_in_every_mode() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    for mode in ["lockstep", "realtime", "free"] {
        let o = swarm_guarded(
            t,
            &[
                "run",
                "-q",
                "--mode",
                mode,
                "--agents",
                "4",
                "--out",
                mode,
                "--agent-cmd",
                "3=false",
            ],
            Duration::from_secs(120),
        );
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{mode}: {err}");
        assert!(
            err.contains("agent 3 (`false`): exited (exit code 1)"),
            "{mode}: {err}"
        );
        assert!(
            err.contains(
                "agent 3 (`false`) died 6 times (5 restarts) before the run started (the last: exit code 1)"
            ),
            "{mode}: {err}"
        );
        // The numbers are events.log's: 6 starts, 6 exits, 5 restarts.
        let ev = String::from_utf8(read(&t.join(mode), "events.log")).unwrap();
        let count = |what: &str| ev.lines().filter(|l| l.contains(what)).count();
        assert_eq!(count("process start agent 3 "), 6, "{mode}: {ev}");
        assert_eq!(count("process exit agent 3 "), 6, "{mode}: {ev}");
        assert_eq!(count("restart agent 3"), 5, "{mode}: {ev}");
        assert_eq!(
            count("agent 3 died 6 times (5 restarts) before the run started"),
            1,
            "{mode}: {ev}"
        );
    }
    let wrong = format!("0={}", rogue("wrong-type"));
    let o = swarm_guarded(
        t,
        &[
            "run",
            "-q",
            "--agents",
            "3",
            "--out",
            "wrong",
            "--agent-cmd",
            &wrong,
        ],
        Duration::from_secs(120),
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("IncompatibleTypes"),
        "the program's own error shows: {err}"
    );
    assert!(
        err.contains("died 6 times (5 restarts) before the run started"),
        "{err}"
    );
    // A program that is not there is bad input, found before anything starts.
    let o = swarm_guarded(
        t,
        &[
            "run",
            "--out",
            "none",
            "--agent-cmd",
            "1=./no/such/agent.py --fast",
        ],
        Duration::from_secs(30),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr)
            .contains("the program ./no/such/agent.py does not exist or is not executable"),
        "{}",
        text(&o.stderr)
    );
    assert!(!t.join("none").exists(), "no run directory for bad input");
    for (args, says) in [
        (vec!["run", "--agent-cmd", "12=true"], "no agent 12"),
        (
            vec!["run", "--agent-cmd", "0-2=true", "--agent-cmd", "2=true"],
            "agent 2 already has a command",
        ),
        (
            vec!["run", "--in-process", "--agent-cmd", "true"],
            "drop --in-process",
        ),
        (
            vec!["run", "--hostile", "1", "--agent-cmd", "1=true"],
            "only our own agents can be made hostile",
        ),
        (
            vec!["sweep", "--seeds", "1", "--agent-cmd", "true"],
            "--processes",
        ),
        (
            vec!["soak", "--agent-cmd", "3-1=true"],
            "range 3-1 is empty",
        ),
    ] {
        let o = swarm_guarded(t, &args, Duration::from_secs(30));
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            text(&o.stderr).contains(says),
            "{args:?}: {}",
            text(&o.stderr)
        );
    }
}

#[test]
fn garbage_and_silence_after_hello_put_only_those_robots_on_failsafe_in_every_mode() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let garbage = format!("1={}", rogue("garbage"));
    let mute = format!("2={}", rogue("mute"));
    // In lockstep the world waits clock.agent_timeout for the garbage speaker at each of
    // its ticks, until REJECTED_IN_A_ROW (17) of its commands in a row put it on failsafe
    // at once (after about 1 s here, the test below): half a simulated second stays short
    // of that.
    for (mode, duration) in [("lockstep", "0.5"), ("realtime", "3"), ("free", "3")] {
        let o = swarm_guarded(
            t,
            &[
                "run",
                "-q",
                "--mode",
                mode,
                "--agents",
                "5",
                "--duration",
                duration,
                "--set",
                "clock.agent_timeout=0.3",
                "--out",
                mode,
                "--agent-cmd",
                &garbage,
                "--agent-cmd",
                &mute,
            ],
            Duration::from_secs(300),
        );
        let err = text(&o.stderr);
        assert!(o.status.success(), "{mode}: {err}");
        let dir = t.join(mode);
        let s = summary(&dir);
        assert_eq!(s["status"], "completed", "{mode}");
        assert!(s["rejected_commands"].as_u64().unwrap() > 0, "{mode}: {s}");
        assert!(
            err.contains(&format!(
                "agent 1 (`{}`): the world rejected its command: ",
                rogue("garbage")
            )),
            "{mode}: {err}"
        );
        assert!(
            err.contains(&format!(
                "agent 2 (`{}`): sent no valid command for clock.agent_timeout = 0.3 s: robot on failsafe hover",
                rogue("mute")
            )),
            "{mode}: {err}"
        );
        assert!(
            !err.contains("agent 0") && !err.contains("agent 3"),
            "{mode}: only the rogues are named: {err}"
        );
        assert_eq!(
            err.matches("agent 1 (").count(),
            2,
            "{mode}: one rejection and one timeout said, the rest in events.log: {err}"
        );
        let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
        assert!(events.contains("agent 2 timed out"), "{mode}: {events}");
        // The mute program ignores SIGTERM and the end of the run: SIGKILL ended it.
        let dir_s = dir.display().to_string();
        assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(30));
        assert!(!events.contains("agent 0 timed out"), "{mode}: {events}");
        if mode == "lockstep" {
            // Half of the random commands carry the right version, agent and sequence
            // number: the world's later checks refuse them too.
            let reasons = events
                .lines()
                .filter(|l| l.contains("rejected command from agent 1"))
                .filter(|l| !l.contains("protocol version"))
                .count();
            assert!(reasons > 0, "{events}");
        }
    }
}

#[test]
fn in_lockstep_an_agent_rejected_17_times_in_a_row_is_put_on_failsafe_and_no_longer_waited_for() {
    // docs/AGENT_PROTOCOL.md §7: a rejected command is no answer, so a lockstep world
    // waited clock.agent_timeout for a faulty agent at each of its ticks, again and again
    // (it is called back to rejoin after each timeout). After REJECTED_IN_A_ROW = 17
    // rejections in a row it is put on failsafe and not waited for any more.
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let base = [
        "run",
        "-q",
        "--agents",
        "5",
        "--set",
        "clock.agent_timeout=0.5",
    ];
    // One garbage answer per sample: 16 timeouts (each one rejection, 0.5 s of waiting
    // and a call to rejoin), then the 17th rejection in a row. 200 s of simulated time
    // are 1000 of its ticks: waiting 0.5 s at each would take over 500 s.
    let garbage = format!("1={}", rogue("garbage"));
    let mut a = base.to_vec();
    a.extend([
        "--duration",
        "200",
        "--out",
        "garbage",
        "--agent-cmd",
        &garbage,
    ]);
    let start = Instant::now();
    let o = swarm_guarded(t, &a, Duration::from_secs(120));
    let wall = start.elapsed();
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        wall < Duration::from_secs(50),
        "200 s in lockstep took {wall:?}: the world kept waiting for the faulty agent"
    );
    let dir = t.join("garbage");
    assert_eq!(summary(&dir)["status"], "completed");
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    let count = |what: &str| events.lines().filter(|l| l.contains(what)).count();
    assert_eq!(count("agent 1 timed out"), 16, "{events}");
    assert_eq!(
        count("agent 1: the world rejected 17 of its commands in a row: robot on failsafe hover, no longer waited for, until it says hello again"),
        1,
        "{events}"
    );
    assert!(
        err.contains(&format!(
            "agent 1 (`{}`): the world rejected 17 of its commands in a row",
            rogue("garbage")
        )),
        "{err}"
    );
    assert_eq!(
        count("timed out"),
        16,
        "only agent 1 was waited for: {events}"
    );
    // 40 rejected commands per sample: on failsafe at its first tick, without a wait,
    // which is exactly the run in which it says hello and then never answers (put on
    // failsafe at the same tick by the timeout).
    let mut runs = Vec::new();
    for mode in ["flood", "mute"] {
        let spec = format!("1={}", rogue(mode));
        let mut a = base.to_vec();
        a.extend(["--duration", "20", "--out", mode, "--agent-cmd", &spec]);
        let o = swarm_guarded(t, &a, Duration::from_secs(120));
        assert!(o.status.success(), "{mode}: {}", text(&o.stderr));
        runs.push(t.join(mode));
    }
    for f in ["trajectory.csv", "metrics.csv"] {
        assert!(
            read(&runs[0], f) == read(&runs[1], f),
            "{f}: the flooding agent's run is not the run of an agent on failsafe from its first tick"
        );
    }
    let flood = std::fs::read_to_string(runs[0].join("events.log")).unwrap();
    assert!(!flood.contains("agent 1 timed out"), "{flood}");
    assert!(
        flood.contains("agent 1: the world rejected 17 of its commands in a row"),
        "{flood}"
    );
    let mute = std::fs::read_to_string(runs[1].join("events.log")).unwrap();
    assert_eq!(mute.matches("agent 1 timed out").count(), 1, "{mute}");
    assert_no_process_of(
        &t.display().to_string(),
        Instant::now() + Duration::from_secs(30),
    );
}

#[test]
fn sweeps_and_soaks_run_external_programs() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let spec = format!("0-1={}", ours());
    let sweep = |out: &str, extra: &[&str]| {
        let mut a = vec![
            "sweep",
            "-q",
            "--processes",
            "--seeds",
            "2",
            "--out",
            out,
            "--set",
            "agents=4",
            "--duration",
            "5",
            "--set",
            "clock.agent_timeout=600",
        ];
        a.extend_from_slice(extra);
        swarm_guarded(t, &a, Duration::from_secs(300))
    };
    for (out, extra) in [("with", &["--agent-cmd", &spec][..]), ("without", &[][..])] {
        let o = sweep(out, extra);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    // A completed run is skipped on resume only if the same programs made it: resuming
    // either sweep with the other's programs is refused before anything runs, and with
    // its own it skips both runs.
    for (out, extra) in [("with", &[][..]), ("without", &["--agent-cmd", &spec][..])] {
        let o = sweep(out, extra);
        let e = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{out}: {e}");
        assert!(
            e.contains("different sweep") && e.contains("--agent-cmd") && e.contains("our agent"),
            "{out}: {e}"
        );
    }
    let o = sweep("with", &["--agent-cmd", &spec, "--jobs", "1"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = sweep("without", &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let toml = std::fs::read_to_string(t.join("with/sweep.toml")).unwrap();
    assert!(
        toml.contains("agent_cmd = [") && toml.contains("0-1="),
        "{toml}"
    );
    for seed in ["seed=1", "seed=2"] {
        let (a, b) = (
            run_dir(&t.join("with"), seed),
            run_dir(&t.join("without"), seed),
        );
        assert!(
            read(&a, "trajectory.csv") == read(&b, "trajectory.csv"),
            "{seed}"
        );
        let events = std::fs::read_to_string(a.join("events.log")).unwrap();
        assert_eq!(events.matches(" cmd=").count(), 2, "{events}");
    }
    // A soak kills agents at random: the killed external programs are started again.
    let o = swarm_guarded(
        t,
        &[
            "soak",
            "-q",
            "--agents",
            "3",
            "--duration",
            "12",
            "--sample",
            "2",
            "--kill-every",
            "3",
            "--out",
            "soak",
            "--agent-cmd",
            &ours(),
        ],
        Duration::from_secs(300),
    );
    let out = text(&o.stdout);
    let events = std::fs::read_to_string(t.join("soak").join("events.log")).unwrap();
    let kills = events.matches("fault: SIGKILL agent").count();
    assert!(kills >= 2, "{events}");
    assert_eq!(
        events.matches(" cmd=").count(),
        3 + events.matches("restart agent").count(),
        "every start, first or restart, is of the external program: {events}"
    );
    let v: serde_json::Value = serde_json::from_slice(&read(&t.join("soak"), "soak.json")).unwrap();
    for name in ["world_never_crashed", "nothing_left_after_the_end"] {
        let th = v["thresholds"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == name)
            .unwrap();
        assert_eq!(th["pass"], true, "{name}: {out}");
    }
}

/// The run directory `seed` of the one grid point of the sweep in `sweep`.
fn run_dir(sweep: &Path, seed: &str) -> std::path::PathBuf {
    let found: Vec<_> = std::fs::read_dir(sweep)
        .unwrap()
        .flatten()
        .map(|e| e.path().join(seed))
        .filter(|p| p.join("summary.json").exists())
        .collect();
    assert_eq!(found.len(), 1, "{seed} in {}: {found:?}", sweep.display());
    found[0].clone()
}
