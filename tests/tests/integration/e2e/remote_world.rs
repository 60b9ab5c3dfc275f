//! End-to-end tests of the world's side of realtime and free mode over zenoh (`swarm run
//! --remote` in `--mode realtime|free`), on loopback with a port picked free: runs with
//! remote agents complete and their `summary.json` has the `"remote"` object with every
//! remote agent's round-trip times and clock offsets; the bridge's clock queryable
//! answers only a query that carries the agent's session key; a flooding agent's
//! commands are dropped and counted and the run goes on. The flooder and the clock
//! prober are a minimal zenoh client written here, speaking the protocol's keys and
//! bytes (docs/AGENT_PROTOCOL.md) without our far end. A `--zenoh-config` file is taken;
//! a bad one is exit 2.

use super::remote::{assert_measured, link};
use serde_json::Value;
use std::time::{Duration, Instant};
use swarm_e2e::process::wait_or_kill;
use swarm_e2e::remote::{free_endpoint, RemoteRun};
use swarm_e2e::run::{read, run_ok, scratch, summary};
use swarm_e2e::serial::serial;
use swarm_model::protocol::{Command, PROTOCOL_VERSION};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid out-pointer to a timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// A remote agent that is only a zenoh client: it says hello, then does what a test
/// asks, with the protocol's keys and bytes written out here.
struct Client {
    session: zenoh::Session,
    run: String,
    id: u32,
    key: String,
}

impl Client {
    /// Connects to `endpoint` and is admitted as agent `id` of `run` with `token` (its
    /// hello retried until the bridge answers, hang guard 60 s), then says hello to the
    /// world with a hello command.
    fn join(endpoint: &str, run: &str, id: u32, token: &str) -> Client {
        let mut c = zenoh::Config::default();
        for (k, v) in [
            ("mode", "\"client\"".to_string()),
            ("scouting/multicast/enabled", "false".into()),
            ("scouting/gossip/enabled", "false".into()),
            ("connect/endpoints", format!("[\"{endpoint}\"]")),
        ] {
            c.insert_json5(k, &v).unwrap();
        }
        let until = Instant::now() + Duration::from_secs(60);
        let session = loop {
            match zenoh::open(c.clone()).wait() {
                Ok(s) => break s,
                Err(_) if Instant::now() < until => std::thread::sleep(Duration::from_millis(200)),
                Err(e) => panic!("cannot connect to {endpoint}: {e}"),
            }
        };
        let hello = serde_json::json!({
            "protocol": PROTOCOL_VERSION, "run": run, "agent": id, "token": token,
        })
        .to_string();
        let welcome: Value = loop {
            let replies = session
                .get(format!("swarm/{run}/agent/{id}/hello"))
                .payload(hello.clone())
                .timeout(Duration::from_secs(5))
                .wait()
                .unwrap();
            if let Ok(r) = replies.recv() {
                let sample = r.result().expect("the hello is admitted");
                break serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            }
            assert!(Instant::now() < until, "no answer to the hello");
            std::thread::sleep(Duration::from_millis(200));
        };
        let client = Client {
            session,
            run: run.to_string(),
            id,
            key: welcome["session"].as_str().unwrap().to_string(),
        };
        let cfg = swarm_model::Config::from_toml(welcome["config"].as_str().unwrap()).unwrap();
        client.command(
            &swarm_agent::Agent::new(id, &cfg).hello(),
            Some(&client.key),
        );
        client
    }

    fn key_of(&self, what: &str) -> String {
        format!("swarm/{}/agent/{}/{what}", self.run, self.id)
    }

    /// Puts a command's bytes (its `#[repr(C)]` memory) with `key` as the attachment.
    fn command(&self, c: &Command, key: Option<&str>) {
        // SAFETY: Command is `#[repr(C)]` plain data without padding (swarm-model's
        // layout test), so every byte is initialised.
        let bytes = unsafe {
            std::slice::from_raw_parts(c as *const Command as *const u8, size_of::<Command>())
        }
        .to_vec();
        let put = self
            .session
            .put(self.key_of("command"), bytes)
            .congestion_control(CongestionControl::Block);
        match key {
            Some(k) => put.attachment(k.to_string()).wait().unwrap(),
            None => put.wait().unwrap(),
        }
    }

    /// A clock query (`t1`, and the previous result `last` = (rtt ns, offset ns) if
    /// given) with `key` as the attachment: the replies' `(t1, t2, t3)` and `t4`.
    fn clock(&self, key: Option<&str>, last: Option<(u64, i64)>) -> Vec<([u64; 3], u64)> {
        let t1 = monotonic_ns();
        let mut q = t1.to_le_bytes().to_vec();
        if let Some((rtt, offset)) = last {
            q.extend_from_slice(&rtt.to_le_bytes());
            q.extend_from_slice(&offset.to_le_bytes());
        }
        let get = self
            .session
            .get(self.key_of("clock"))
            .payload(q)
            .timeout(Duration::from_secs(3));
        let replies = match key {
            Some(k) => get.attachment(k.to_string()).wait().unwrap(),
            None => get.wait().unwrap(),
        };
        let mut out = Vec::new();
        while let Ok(r) = replies.recv() {
            let t4 = monotonic_ns();
            let b = r
                .result()
                .expect("a clock reply")
                .payload()
                .to_bytes()
                .to_vec();
            assert_eq!(b.len(), 24, "a clock reply is t1, t2, t3");
            let t = |k: usize| u64::from_le_bytes(b[8 * k..8 * k + 8].try_into().unwrap());
            out.push(([t(0), t(1), t(2)], t4));
        }
        out
    }
}

/// The value of `--opt` in a printed agent line.
fn opt<'a>(line: &'a [String], opt: &str) -> &'a str {
    let at = line.iter().position(|a| a == opt).unwrap();
    &line[at + 1]
}

#[test]
fn realtime_over_zenoh_reports_every_link_answers_only_session_keys_and_cuts_a_flooder() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let endpoint = free_endpoint();
    // Agent 0 local, 1 our far end, 2 the client of this test.
    let args = [
        "run",
        "-q",
        "--mode",
        "realtime",
        "--agents",
        "3",
        "--duration",
        "5",
        "--out",
        "rt",
        "--remote",
        "1-2",
        "--listen",
        &endpoint,
    ];
    let mut run = RemoteRun::start(t, &args, &[]);
    let far = run.start_agent(1, None);
    let line = run.agent_line(2);
    let token = std::fs::read_to_string(opt(&line, "--token-file")).unwrap();
    let c = Client::join(&endpoint, opt(&line, "--run"), 2, token.trim());

    // No key, a wrong key: no answer at all. The session key: t1 back, and t1 ≤ t2 ≤
    // t3 ≤ t4 on this one machine's clock.
    assert!(c.clock(None, None).is_empty(), "answered without a key");
    assert!(
        c.clock(Some("0123"), None).is_empty(),
        "answered a wrong key"
    );
    let ms: u64 = 1_000_000;
    let ms_i = ms as i64;
    for last in [(2 * ms, -ms_i), (6 * ms, 3 * ms_i), (4 * ms, 2 * ms_i)] {
        let replies = c.clock(Some(&c.key), Some(last));
        assert_eq!(replies.len(), 1, "{replies:?}");
        let ([t1, t2, t3], t4) = replies[0];
        assert!(t1 <= t2 && t2 <= t3 && t3 <= t4, "{:?}", replies[0]);
    }

    // A flood: 3000 commands in well under a second, far beyond 16 + 4 × its samples.
    let flood = Command {
        version: PROTOCOL_VERSION,
        agent: 2,
        ..Command::default()
    };
    let start = Instant::now();
    for seq in 1..=3000 {
        c.command(&Command { seq, ..flood }, Some(&c.key));
    }
    let flood_s = start.elapsed().as_secs_f64();
    let status = wait_or_kill(&mut run.child, Duration::from_secs(120));
    let err = run.stderr();
    assert!(status.success(), "{status:?}: {err}");
    let out = far.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    drop(c);

    let s = summary(&t.join("rt"));
    assert_eq!(s["status"], "completed", "{s:#}");
    // Our far end measured its link; the client's three reported results are exact.
    assert_measured(&s, 1);
    let l = link(&s, 2);
    assert_eq!(l["exchanges"], 3, "{l:#}");
    assert_eq!(
        l["rtt_ms"],
        serde_json::json!({"p50": 4.0, "p99": 6.0, "max": 6.0})
    );
    assert_eq!(
        l["offset_ms"],
        serde_json::json!({"last": 2.0, "min": -1.0, "max": 3.0})
    );
    let dropped = l["dropped_commands"].as_u64().unwrap();
    if flood_s < 0.5 {
        // Within one second at most 16 + 4 × (5 samples a second at t_s = 0.2, with
        // room for a window boundary) pass.
        assert!(
            dropped >= 3000 - 2 * (16 + 4 * 10),
            "{dropped} dropped: {l:#}"
        );
    } else {
        assert!(dropped > 0, "{dropped} dropped in {flood_s} s: {l:#}");
    }
    assert!(dropped < 3000, "the flooder's first commands pass: {l:#}");
    assert_eq!(link(&s, 1)["dropped_commands"], 0, "{s:#}");
    assert_eq!(s["remote"]["total"]["dropped_commands"], dropped);
    assert_eq!(
        s["remote"]["total"]["exchanges"].as_u64().unwrap(),
        3 + link(&s, 1)["exchanges"].as_u64().unwrap()
    );
    assert!(s["remote"]["warnings"].is_array(), "{s:#}");
    assert!(
        err.contains("(agent 2 sent more commands in a second than 16 + 4 × its sense samples); further drops are counted"),
        "{err}"
    );
}

#[test]
fn free_mode_over_zenoh_completes_with_the_remote_agents_flying_and_measured() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let endpoint = free_endpoint();
    // The bridge's session from a zenoh configuration file of the user's.
    let zc = t.join("zenoh.json5");
    std::fs::write(
        &zc,
        "{ // the user's\n  transport: { unicast: { max_links: 1 } } }\n",
    )
    .unwrap();
    let zc = zc.display().to_string();
    let args = [
        "run",
        "-q",
        "--mode",
        "free",
        "--agents",
        "3",
        "--duration",
        "6",
        "--out",
        "fr",
        "--remote",
        "0,2",
        "--listen",
        &endpoint,
        "--zenoh-config",
        &zc,
    ];
    let mut run = RemoteRun::start(t, &args, &[]);
    let agents: Vec<_> = [0, 2].iter().map(|&id| run.start_agent(id, None)).collect();
    let status = wait_or_kill(&mut run.child, Duration::from_secs(120));
    assert!(status.success(), "{status:?}: {}", run.stderr());
    for (id, a) in [0, 2].iter().zip(agents) {
        let out = a.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "remote agent {id}: {err}");
    }
    let dir = t.join("fr");
    let s = summary(&dir);
    assert_eq!(
        (&s["status"], &s["engine"]),
        (&"completed".into(), &"free".into()),
        "{s:#}"
    );
    // 6 s at t_s = 0.2: about 30 ticks an agent; the local one alone sends a third.
    let commands = s["free"]["commands"].as_u64().unwrap();
    assert!(commands > 2 * 30, "the remote agents did not fly: {s:#}");
    assert_eq!(s["rejected_commands"], 0, "{s:#}");
    for id in [0, 2] {
        assert_measured(&s, id);
        assert_eq!(link(&s, id)["dropped_commands"], 0, "{s:#}");
    }
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(events.contains("all 3 agents joined"), "{events}");
}

#[test]
fn a_run_without_remote_agents_has_no_remote_object() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    run_ok(
        t,
        &[
            "run",
            "-q",
            "--agents",
            "2",
            "--duration",
            "1",
            "--out",
            "l",
        ],
    );
    let text = String::from_utf8(read(&t.join("l"), "summary.json")).unwrap();
    assert!(!text.contains("\"remote\""), "{text}");
}

#[test]
fn a_bad_zenoh_config_is_exit_2_naming_the_file() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let bad = t.join("bad.json5");
    std::fs::write(&bad, "{ mode: \"peer\", listen: { endpoints: 7 } ").unwrap();
    let bad_s = bad.display().to_string();
    let missing = t.join("no-such.json5").display().to_string();
    let cases: [(&[&str], &str); 3] = [
        (&["--remote", "1", "--zenoh-config", &missing], &missing),
        (&["--remote", "1", "--zenoh-config", &bad_s], &bad_s),
        (
            &["--zenoh-config", &bad_s],
            "--zenoh-config is for remote agents: add --remote IDS",
        ),
    ];
    super::remote::each_run_is_bad_input(t, "z", &cases);
}

/// TLS: the bridge listens on `tls/…` with the test certificates of `tests/fixtures/tls`
/// given in a `--zenoh-config` file, the far end trusts their authority through its own
/// file, and the lockstep run is byte-identical to the in-process engine; a far end
/// that does not trust the authority is never admitted.
#[test]
fn lockstep_over_tls_is_byte_identical_and_an_untrusting_agent_is_not_admitted() {
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let certs = swarm_e2e::python::workspace().join("tests/fixtures/tls");
    let world_cfg = t.join("world.json5");
    std::fs::write(
        &world_cfg,
        format!(
            "{{ transport: {{ link: {{ tls: {{ listen_private_key: {:?}, listen_certificate: {:?} }} }} }} }}\n",
            certs.join("server.key"),
            certs.join("server.crt")
        ),
    )
    .unwrap();
    let agent_cfg = t.join("agent.json5");
    std::fs::write(
        &agent_cfg,
        format!(
            "{{ transport: {{ link: {{ tls: {{ root_ca_certificate: {:?} }} }} }} }}\n",
            certs.join("ca.crt")
        ),
    )
    .unwrap();
    let endpoint = free_endpoint().replacen("tcp/", "tls/", 1);
    let common = ["--agents", "3", "--duration", "4", "-q"];
    let mut local = vec!["run", "--in-process", "--out", "ip"];
    local.extend(common);
    run_ok(t, &local);
    let (wc, ac) = (
        world_cfg.display().to_string(),
        agent_cfg.display().to_string(),
    );
    let mut args = vec![
        "run",
        "--out",
        "tls",
        "--remote",
        "1",
        "--listen",
        &endpoint,
        "--zenoh-config",
        &wc,
    ];
    args.extend(common);
    let mut run = RemoteRun::start(t, &args, &[]);
    let line = run.agent_line(1);
    assert!(line.iter().any(|a| a.starts_with("tls/")), "{line:?}");
    // Without the authority the TLS handshake fails: never admitted (killed after 3 s).
    let mut untrusting = std::process::Command::new(swarm_e2e::run::swarm_bin())
        .args(&line)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(3));
    // Admitted, it would have answered the whole 4 s lockstep run in well under 3 s.
    assert!(
        run.child.try_wait().unwrap().is_none(),
        "the run ended with only an agent that does not trust the authority: {}",
        run.stderr()
    );
    assert!(
        !matches!(untrusting.try_wait().unwrap(), Some(s) if s.success()),
        "an agent without the authority flew the run"
    );
    let _ = untrusting.kill();
    let _ = untrusting.wait();
    let far = std::process::Command::new(swarm_e2e::run::swarm_bin())
        .args(&line)
        .args(["--zenoh-config", &ac])
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_or_kill(&mut run.child, Duration::from_secs(120));
    assert!(status.success(), "{status:?}: {}", run.stderr());
    let out = far.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["trajectory.csv", "metrics.csv"] {
        assert!(
            read(&t.join("ip"), f) == read(&t.join("tls"), f),
            "{f} differs over TLS"
        );
    }
    assert_measured(&summary(&t.join("tls")), 1);
}
