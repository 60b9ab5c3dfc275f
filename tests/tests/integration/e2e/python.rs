//! End-to-end tests of the Python agent (`examples/python/raw/flocking_agent.py`, the
//! iceoryx2 0.10 Python bindings of a virtual environment made by
//! `swarm_e2e::python::venv_python`): its random streams, clock and controller against
//! the Rust crates without a world (`--self-test`), its refusals, and real runs started by
//! `swarm run --agent-cmd`: all-Python and mixed lockstep flocks byte-identical to the
//! reference engine, a free-mode flock that completes and leaves nothing behind, and
//! Python agents supervised like ours (killed and restarted, stalled past their timeout
//! in lockstep and free mode, stopped by Ctrl-C).

use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command as Process, Output, Stdio};
use std::time::{Duration, Instant};
use swarm_agent::clock::SensorClock;
use swarm_agent::Agent;
use swarm_e2e::process::{
    agent_pid, assert_no_process_of, leftovers_of, pids_with, signal, wait_or_kill, SIGCONT,
    SIGINT, SIGKILL, SIGSTOP,
};
use swarm_e2e::python::{venv_python, workspace, AGENT};
use swarm_e2e::run::{
    read, run_ok, scratch, summary, swarm_cmd, wait_for_event, wait_for_metrics_rows, EVERYTHING_ON,
};
use swarm_e2e::serial::serial;
use swarm_model::config::Phase;
use swarm_model::protocol::{RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_model::rng::{stream, Stream};
use swarm_model::Config;

/// The agent program's absolute path.
fn agent_py() -> PathBuf {
    workspace().join(AGENT)
}

/// `flocking_agent.py ARGS` with `stdin` on its standard input.
fn python(args: &[&str], stdin: &str) -> Output {
    let mut child = Process::new(venv_python())
        .arg(agent_py())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn the Python agent");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// The stdout of a `--self-test` that must succeed.
fn self_test(args: &[&str], stdin: &str) -> String {
    let mut a = vec!["--self-test"];
    a.extend_from_slice(args);
    let out = python(&a, stdin);
    assert!(
        out.status.success(),
        "flocking_agent.py {a:?} failed ({:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A small generator of the test inputs (xorshift64*), independent of what is tested.
struct Inputs(u64);

impl Inputs {
    fn u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    fn f(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.u64() % n
    }
}

fn bits3(v: [f64; 3]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn python_seeds_the_random_streams_as_swarm_model() {
    // The state after seed_from_u64 (SplitMix64 of the stream's mix) for assorted seeds,
    // streams and agent ids; the draws themselves are compared through the clock below.
    for (seed, which, id) in [
        (1u64, Stream::Clock, 0u64),
        (1, Stream::Clock, 7),
        (42, Stream::Clock, 999),
        (i64::MAX as u64, Stream::Clock, 3),
        (0, Stream::Gps, 0),
        (123_456_789, Stream::Faults, 12),
    ] {
        let rust = format!("{:?}", stream(seed, which, id));
        let py = self_test(
            &[
                "state",
                &seed.to_string(),
                &(which as u64).to_string(),
                &id.to_string(),
            ],
            "",
        );
        let words: Vec<String> = py.split_whitespace().map(String::from).collect();
        assert_eq!(words.len(), 4, "{py}");
        assert_eq!(
            rust,
            format!("Xoshiro256PlusPlus {{ s: [{}] }}", words.join(", ")),
            "seed {seed}, stream {which:?}, id {id}"
        );
    }
}

#[test]
fn python_wire_types_have_the_protocol_names_and_sizes() {
    let out = self_test(&["sizes"], "");
    let expect = [
        ("swarm::RadioMsg::v1", std::mem::size_of::<RadioMsg>()),
        ("swarm::SenseHeader::v1", std::mem::size_of::<SenseHeader>()),
        (
            "swarm::Broadcast::v1",
            std::mem::size_of::<swarm_model::protocol::Broadcast>(),
        ),
        (
            "swarm::Command::v2",
            std::mem::size_of::<swarm_model::protocol::Command>(),
        ),
        (
            "swarm::Fix::v2",
            std::mem::size_of::<swarm_model::protocol::Fix>(),
        ),
    ];
    let got: Vec<String> = out.lines().map(String::from).collect();
    let want: Vec<String> = expect.iter().map(|(n, s)| format!("{n} {s} 8")).collect();
    assert_eq!(got, want);
}

#[test]
fn python_sensor_clock_matches_the_rust_clock_bit_for_bit() {
    // Random phase, drift and Gaussian jitter (the Ziggurat: 20 000 draws reach its base
    // strip and tail), ticks served on time, late (skipping) and clamped.
    let mut cfg = Config::default();
    cfg.clock.drift_ppm = 800.0;
    cfg.clock.jitter = 0.15;
    for (seed, id) in [(1u64, 0u32), (7, 5), (2024, 77)] {
        cfg.seed = seed;
        let tmp = scratch();
        std::fs::write(tmp.path().join("config.toml"), cfg.to_toml()).unwrap();
        let mut clock = SensorClock::new(&cfg, id);
        let mut inputs = Inputs(seed.wrapping_mul(0x9E37_79B9) | 1);
        let mut ticks = Vec::new();
        let mut want = vec![json!({"hello": clock.first_tick().to_bits()})];
        let mut now = 0.0f64;
        for k in 0..20_000u64 {
            // Mostly on time at the tick's step, a tenth up to 0.6 s late.
            let late = if inputs.below(10) == 0 {
                inputs.f(0.0, 0.6)
            } else {
                0.0
            };
            now = cfg.time_of(cfg.step_at_or_after(now + late));
            let next = clock.next_tick(now);
            ticks.push(json!({"seq": k + 1, "step": 0, "t": now.to_bits(),
                "pos": [0, 0, 0], "vel": [0, 0, 0], "target": [0, 0, 0], "msgs": []}));
            want.push(json!(next.to_bits()));
            now = next;
        }
        let path = tmp.path().join("config.toml");
        let req = json!({"config": path, "id": id, "ticks": ticks}).to_string();
        let out = self_test(&["script"], &req);
        let got: Vec<Value> = out
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let v: Value = serde_json::from_str(l).unwrap();
                if i == 0 {
                    v
                } else {
                    v["next_tick"].clone()
                }
            })
            .collect();
        assert_eq!(got.len(), want.len());
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_eq!(g, w, "seed {seed}, agent {id}: tick {i} differs");
        }
    }
}

/// A scripted agent life: `ticks` sense samples with neighbours heard at random (own id,
/// non-finite, duplicate and coincident messages among them), a few refused samples and
/// rejoins; returns the request for `--self-test script` and the Rust agent's answers.
fn script(cfg: &Config, config_path: &Path, id: u32, ticks: usize) -> (String, Vec<Value>) {
    let dims = cfg.dims();
    let mut inputs = Inputs(0x5EED ^ (id as u64) << 20 ^ cfg.seed);
    let mut agent = Agent::new(id, cfg);
    let mut want = vec![json!({"hello": agent.hello().next_tick.to_bits()})];
    let mut req = Vec::new();
    let mut t = 0.0f64;
    let z = |v: f64| if dims == 3 { v } else { 0.0 };
    for k in 0..ticks as u64 {
        if k % 700 == 699 {
            agent = Agent::new(id, cfg);
            want.push(json!({"hello": agent.hello().next_tick.to_bits()}));
            req.push(json!({"rejoin": true}));
            continue;
        }
        t += cfg.clock.dt * (1 + inputs.below(40)) as f64;
        let half = cfg.flocking.arena_size / 2.0 + 3.0;
        let pos = [
            inputs.f(-half, half),
            inputs.f(-half, half),
            z(inputs.f(-half, half)),
        ];
        let vel = [
            inputs.f(-3.0, 3.0),
            inputs.f(-3.0, 3.0),
            z(inputs.f(-3.0, 3.0)),
        ];
        let mut msgs = Vec::new();
        for _ in 0..inputs.below(12) {
            let sender = inputs.below(cfg.agents as u64) as u32;
            let r = inputs.f(0.0, 12.0);
            let mut m = RadioMsg {
                sender,
                sent_at: t - inputs.f(0.0, 1.5),
                arrived_at: t - inputs.f(0.0, 1.2),
                pos: [pos[0] + r, pos[1] - r / 2.0, z(pos[2] + r / 3.0)],
                vel: [
                    inputs.f(-3.0, 3.0),
                    inputs.f(-3.0, 3.0),
                    z(inputs.f(-1.0, 1.0)),
                ],
                ..Default::default()
            };
            match inputs.below(40) {
                0 => m.pos[1] = f64::NAN,
                1 => m.pos = pos, // coincident: no repulsion direction
                2 => m.sent_at = -0.0,
                _ => {}
            }
            msgs.push(m);
        }
        let mut h = SenseHeader {
            version: PROTOCOL_VERSION,
            agent: id,
            seq: k + 1,
            step: k,
            t,
            pos,
            vel,
            target: [1.0, 2.0, 0.0],
            n_msgs: msgs.len() as u32,
            flags: 0,
        };
        if inputs.below(100) == 0 {
            h.version = 1;
        }
        let m_json: Vec<Value> = msgs
            .iter()
            .map(|m| {
                let mut a = vec![
                    json!(m.sender),
                    json!(m.sent_at.to_bits()),
                    json!(m.arrived_at.to_bits()),
                ];
                a.extend(m.pos.iter().chain(&m.vel).map(|x| json!(x.to_bits())));
                Value::Array(a)
            })
            .collect();
        req.push(
            json!({"version": h.version, "seq": h.seq, "step": h.step, "t": t.to_bits(),
            "pos": bits3(pos), "vel": bits3(vel), "target": bits3(h.target), "msgs": m_json}),
        );
        match agent.on_sense(&h, &msgs) {
            Ok(c) => want.push(json!({
                "seq": c.seq,
                "desired_vel": bits3(c.desired_vel),
                "next_tick": c.next_tick.to_bits(),
                "pos": bits3(c.broadcast.pos),
                "vel": bits3(c.broadcast.vel),
                "stamp": c.broadcast.stamp.to_bits(),
                "enabled": c.broadcast.enabled,
                "tick_at": c.tick_at.to_bits(),
                "neighbours": agent.neighbours().iter().map(|n| n.id).collect::<Vec<_>>(),
            })),
            Err(_) => want.push(json!("refused")),
        }
    }
    let req = json!({"config": config_path, "id": id, "ticks": req}).to_string();
    (req, want)
}

#[test]
fn python_controller_answers_as_the_rust_agent_bit_for_bit() {
    // 2D in a small arena (the shill walls act, 3 m wide: no division in Eq. 6 is
    // exact) and 3D; drift, jitter, a random phase.
    let mut flat = Config::default();
    flat.flocking.arena_size = 20.0;
    flat.flocking.wall_width = 3.0;
    flat.flocking.friction = 23.0;
    flat.clock.drift_ppm = 300.0;
    flat.clock.jitter = 0.02;
    let mut deep = flat.clone();
    deep.space.dims = 3;
    deep.seed = 99;
    let mut sync = flat.clone();
    sync.clock.phase = Phase::Sync;
    sync.clock.jitter = 0.0;
    sync.scenario = swarm_model::config::Scenario::Target;
    sync.agent.controller = "flocking".into();
    for (name, cfg) in [("2d", &flat), ("3d", &deep), ("sync-named", &sync)] {
        let tmp = scratch();
        let path = tmp.path().join("config.toml");
        std::fs::write(&path, cfg.to_toml()).unwrap();
        let (req, want) = script(cfg, &path, 3, 3000);
        let out = self_test(&["script"], &req);
        let got: Vec<Value> = out
            .lines()
            .map(|l| {
                let v: Value = serde_json::from_str(l).unwrap();
                if v.get("refused").is_some() {
                    json!("refused")
                } else {
                    v
                }
            })
            .collect();
        assert_eq!(got.len(), want.len(), "{name}");
        let refused = want.iter().filter(|w| **w == json!("refused")).count();
        assert!(refused > 0, "{name}: the script refuses some samples");
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_eq!(g, w, "{name}: answer {i} differs");
        }
    }
}

/// Runs the Python agent on a run directory whose config.toml sets `set` (no world):
/// its exit code and what it printed on stderr.
fn refusal(set: &[&str]) -> (Option<i32>, String) {
    let overrides: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let cfg = Config::from_toml_with_overrides("", &overrides).unwrap();
    refusal_of(&cfg, "0")
}

/// Runs the Python agent with id `id` on a run directory holding `cfg` (no world).
fn refusal_of(cfg: &Config, id: &str) -> (Option<i32>, String) {
    let tmp = scratch();
    std::fs::write(tmp.path().join("config.toml"), cfg.to_toml()).unwrap();
    let dir = tmp.path().display().to_string();
    let args = [
        "--run-dir",
        &dir,
        "--run-id",
        "pyx1x1",
        "--id",
        id,
        "--world-pid",
        "1",
    ];
    let out = python(&args, "");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn python_refuses_what_it_cannot_run_with_exit_2() {
    for (set, needle) in [
        (
            &["agent.controller=tracking"][..],
            "agent.controller = 'tracking'",
        ),
        (
            &["agent.controller=boids"][..],
            "agent.controller = 'boids'",
        ),
        (&["scenario=target"][..], "target-tracking controller"),
        (
            &["scenario=hover", "agent.controller=paper"][..],
            "target-tracking controller",
        ),
    ] {
        let (code, stderr) = refusal(set);
        assert_eq!(code, Some(2), "{set:?}: {stderr}");
        assert!(stderr.contains(needle), "{set:?}: {stderr}");
    }
    // Bad arguments: exit 2 naming what is wrong.
    for (args, needle) in [
        (&["--run-dir"][..], "--run-dir needs a value"),
        (&["--hostile"][..], "unknown argument '--hostile'"),
        (
            &[
                "--run-dir",
                "/nonexistent",
                "--run-id",
                "pyx1x1",
                "--id",
                "0",
            ][..],
            "missing --world-pid",
        ),
        (
            &[
                "--run-dir",
                "/nonexistent",
                "--run-id",
                "PY",
                "--id",
                "0",
                "--world-pid",
                "1",
            ][..],
            "bad run id",
        ),
        (
            &[
                "--run-dir",
                "/nonexistent",
                "--run-id",
                "pyx1x1",
                "--id",
                "x",
                "--world-pid",
                "1",
            ][..],
            "--id: 'x'",
        ),
        (
            &[
                "--run-dir",
                "/nonexistent",
                "--run-id",
                "pyx1x1",
                "--id",
                "0",
                "--world-pid",
                "1",
            ][..],
            "cannot read /nonexistent/config.toml",
        ),
    ] {
        let mut cmd = Process::new(venv_python());
        cmd.arg(agent_py()).args(args);
        for v in [
            "SWARM_RUN_DIR",
            "SWARM_RUN_ID",
            "SWARM_AGENT_ID",
            "SWARM_WORLD_PID",
        ] {
            cmd.env_remove(v);
        }
        let out = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    // An agent id beyond the run's agents.
    let (code, stderr) = refusal_of(&Config::default(), "10");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("agent id 10 is out of range"), "{stderr}");
}

/// `--agent-cmd` for the Python agent, for the agents `ids` (`None`: all of them).
fn agent_cmd(ids: Option<&str>) -> String {
    // A simple command line (no quotes: the supervisor checks that its program exists,
    // then `exec`s it).
    let cmd = format!("{} {}", venv_python().display(), agent_py().display());
    match ids {
        Some(ids) => format!("{ids}={cmd}"),
        None => cmd,
    }
}

/// The byte-equality runs: everything on (`swarm_e2e::run::EVERYTHING_ON`) and an arena
/// small enough that its walls act.
pub(super) const WALLS_ACT: &[&str] = &["--set", "flocking.arena_size=40"];

/// Runs the same lockstep flock with `agent_cmd` and in-process; asserts that
/// trajectory.csv and metrics.csv are byte-identical and returns the multi-process
/// run's summary.
pub(super) fn assert_matches_in_process(
    tmp: &Path,
    name: &str,
    agent_cmds: &[String],
    extra: &[&str],
) -> Value {
    let mp = format!("{name}-agent-cmd");
    let ip = format!("{name}-in-process");
    let mut a: Vec<&str> = vec!["run", "-q", "--out", &mp];
    for c in agent_cmds {
        a.extend_from_slice(&["--agent-cmd", c]);
    }
    a.extend_from_slice(EVERYTHING_ON);
    a.extend_from_slice(WALLS_ACT);
    a.extend_from_slice(extra);
    run_ok(tmp, &a);
    let mut b: Vec<&str> = vec!["run", "-q", "--in-process", "--out", &ip];
    b.extend_from_slice(EVERYTHING_ON);
    b.extend_from_slice(WALLS_ACT);
    b.extend_from_slice(extra);
    run_ok(tmp, &b);
    let (mp, ip) = (tmp.join(mp), tmp.join(ip));
    for f in ["trajectory.csv", "metrics.csv"] {
        let (x, y) = (read(&mp, f), read(&ip, f));
        assert!(x.len() > 1000, "{name}: {f} holds a run");
        assert!(
            x == y,
            "{name}: {f} of the run with {agent_cmds:?} differs from in-process"
        );
    }
    let s = summary(&mp);
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["engine"], "lockstep", "{s}");
    assert_eq!(s["rejected_commands"], 0, "{s}");
    assert_eq!(s["restarts"], 0, "{s}");
    assert!(
        s["messages"]["lost"].as_u64().unwrap() > 0,
        "loss was on: {s}"
    );
    assert_eq!(s["agent_ticks"], summary(&ip)["agent_ticks"], "{s}");
    s
}

#[test]
fn a_lockstep_flock_of_python_agents_reproduces_in_process_bit_for_bit() {
    let _g = serial();
    let py = venv_python();
    assert!(py.exists());
    let tmp = scratch();
    let t = tmp.path();
    assert_matches_in_process(
        t,
        "python10",
        &[agent_cmd(None)],
        &["--agents", "10", "--duration", "30"],
    );
    let events = String::from_utf8(read(&t.join("python10-agent-cmd"), "events.log")).unwrap();
    assert!(events.contains("all 10 agents joined"), "{events}");
}

#[test]
fn a_mixed_lockstep_flock_reproduces_in_process_bit_for_bit() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    // Agents 0-2 in Python, 3-9 ours; then a 3D flock with Python agents scattered.
    assert_matches_in_process(
        t,
        "mixed10",
        &[agent_cmd(Some("0-2"))],
        &["--agents", "10", "--duration", "30"],
    );
    assert_matches_in_process(
        t,
        "mixed3d",
        &[agent_cmd(Some("1,4,6-7"))],
        &["--agents", "8", "--duration", "15", "--set", "space.dims=3"],
    );
}

#[test]
fn a_free_flock_of_python_agents_completes_and_leaves_nothing_behind() {
    let _g = serial();
    let tmp = scratch();
    let cmd = agent_cmd(None);
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "free",
            "--agents",
            "4",
            "--duration",
            "10",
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
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let status = wait_or_kill(&mut child, Duration::from_secs(120));
    assert!(status.success(), "the free run failed: {status:?}");
    let s = summary(&dir);
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["engine"], "free", "{s}");
    assert_eq!(s["restarts"], 0, "{s}");
    assert_eq!(s["rejected_commands"], 0, "{s}");
    let dir_s = dir.display().to_string();
    assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(60));
    let left = leftovers_of(child.id());
    assert!(left.is_empty(), "shared memory left: {left:?}");
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(events.contains("all 4 agents joined"), "{events}");
    assert!(!events.contains("timed out"), "{events}");
    // Their own clocks drove them: 10 s / 0.2 s ticks each, less a late start or end.
    let ticks = s["agent_ticks"].as_u64().unwrap();
    assert!(
        (160..=4 * 52 + 8).contains(&ticks),
        "agent ticks {ticks}: {s}"
    );
    let fr = &s["free"];
    assert_eq!(
        ticks,
        fr["commands"].as_u64().unwrap() + fr["skipped_ticks"].as_u64().unwrap(),
        "{s}"
    );
    assert!(s["messages"]["delivered"].as_u64().unwrap() > 0, "{s}");
    // They flew: every robot moves at the end.
    for id in 0..4 {
        let speed = final_speed(&dir, id);
        assert!(speed > 0.5, "agent {id} does not fly: {speed} m/s");
    }
}

#[test]
fn a_killed_python_agent_is_restarted_and_rejoins() {
    let _g = serial();
    let tmp = scratch();
    let cmd = agent_cmd(None);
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
            "--agent-cmd",
            &cmd,
            "--out",
            "r",
        ],
    )
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 3);
    wait_for_metrics_rows(&dir, 10);
    signal(victim, SIGKILL);
    let status = wait_or_kill(&mut child, Duration::from_secs(120));
    assert!(status.success(), "run failed: {status:?}");
    let s = summary(&dir);
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["restarts"], 1, "{s}");
    assert_eq!(s["rejected_commands"], 0, "{s}");
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    for needle in ["agent 3 down", "restart agent 3", "agent 3 rejoined"] {
        assert!(
            events.contains(needle),
            "events.log lacks {needle:?}:\n{events}"
        );
    }
    let restarted = last_agent_pid_in(&events, 3);
    assert_eq!(
        events.matches("process start agent 3 ").count(),
        2,
        "agent 3 started twice:\n{events}"
    );
    assert_ne!(
        restarted, victim,
        "the restarted agent is a new process:\n{events}"
    );
    // 12 s at t_s = 0.2 s: 60 ticks per agent; agent 3 misses those of its restart (a
    // Python start-up, well under the 6 s left after the kill).
    assert!(s["agent_ticks"].as_u64().unwrap() > 10 * 60 - 40, "{s}");
    assert_no_process_of(
        &dir.display().to_string(),
        Instant::now() + Duration::from_secs(60),
    );
    assert!(
        leftovers_of(child.id()).is_empty(),
        "{:?}",
        leftovers_of(child.id())
    );
}

/// The pid of agent `id`'s last start in an events.log.
fn last_agent_pid_in(events: &str, id: u32) -> u32 {
    let needle = format!("process start agent {id} pid=");
    let last = events
        .lines()
        .rev()
        .find_map(|l| l.split(&needle).nth(1))
        .unwrap_or_else(|| panic!("agent {id} never started:\n{events}"));
    last.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn a_stalled_python_agent_times_out_rejoins_and_ctrl_c_stops_every_python_agent() {
    // Lockstep: the world times the stopped agent out (0.5 s wall) and flags its next
    // sample REJOIN; let go, it starts over with a hello. Then Ctrl-C: the supervisor
    // stops every agent, which exits at once and cleanly (no process, no shared memory).
    let _g = serial();
    let tmp = scratch();
    let cmd = agent_cmd(None);
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--agents",
            "6",
            "--duration",
            "100000",
            "--set",
            "record.interval=0",
            "--set",
            "clock.agent_timeout=0.5",
            "--agent-cmd",
            &cmd,
            "--out",
            "r",
        ],
    )
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 5);
    signal(victim, SIGSTOP);
    wait_for_event(&dir, "agent 5 timed out");
    signal(victim, SIGCONT);
    let ev = wait_for_event(&dir, "agent 5 rejoined");
    assert!(ev.contains("agent 5 timed out"), "{ev}");
    signal(child.id(), SIGINT);
    let status = wait_or_kill(&mut child, Duration::from_secs(120));
    assert_eq!(status.code(), Some(130));
    let s = summary(&dir);
    assert_eq!(s["restarts"], 0, "stalled, not dead: no restart: {s}");
    // The answer to the sample it owed when stopped comes after the time-out and is
    // refused (NotAwaiting), as our agent's is; nothing else is.
    assert!(s["rejected_commands"].as_u64().unwrap() <= 1, "{s}");
    assert_eq!(s["status"], "interrupted", "{s}");
    assert!(pids_with(&["--run-dir", &dir.display().to_string()]).is_empty());
    assert!(
        leftovers_of(child.id()).is_empty(),
        "{:?}",
        leftovers_of(child.id())
    );
}

#[test]
fn a_stopped_free_python_agent_times_out_and_rejoins() {
    // Free mode's failsafe: the agent finds its fix's rejoin count changed, says hello
    // again with a fresh controller and waits for the epoch it carries.
    let _g = serial();
    let tmp = scratch();
    let cmd = agent_cmd(None);
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "free",
            "--agents",
            "4",
            "--duration",
            "10",
            "--set",
            "clock.agent_timeout=0.5",
            "--agent-cmd",
            &cmd,
            "--out",
            "r",
        ],
    )
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 2);
    wait_for_metrics_rows(&dir, 5);
    signal(victim, SIGSTOP);
    wait_for_event(&dir, "agent 2 timed out");
    signal(victim, SIGCONT);
    wait_for_event(&dir, "agent 2 rejoined");
    let status = wait_or_kill(&mut child, Duration::from_secs(120));
    assert!(status.success(), "the free run failed: {status:?}");
    let s = summary(&dir);
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["restarts"], 0, "stopped, not dead: no restart: {s}");
    assert_eq!(s["rejected_commands"], 0, "{s}");
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert_eq!(
        events.matches("process start agent 2 ").count(),
        1,
        "{events}"
    );
    let last = events.rfind("agent 2 rejoined").unwrap();
    assert!(
        last > events.rfind("agent 2 timed out").unwrap(),
        "{events}"
    );
    assert!(
        final_speed(&dir, 2) > 0.5,
        "agent 2 does not fly after its rejoin"
    );
    assert_no_process_of(
        &dir.display().to_string(),
        Instant::now() + Duration::from_secs(60),
    );
    assert!(
        leftovers_of(child.id()).is_empty(),
        "{:?}",
        leftovers_of(child.id())
    );
}

/// Agent `id`'s speed (m/s) in the last row of the run's trajectory.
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
