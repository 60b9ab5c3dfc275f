//! Hostile input on the services: while a lockstep run flies, with one agent sending
//! malformed commands, a separate process (`swarm-intruder`) opens the run's services
//! with wrong types and as a second publisher or notifier, and floods the answered
//! event. Every attempt must be refused or harmless, the rejections counted, and the
//! run's files equal to those of the same run in-process, with nothing left behind.

use std::process::{Command, Stdio};
use std::time::Duration;
use swarm_e2e::process::leftovers_of;
use swarm_e2e::run::{read, scratch, summary, swarm_cmd, wait_until_joined};
use swarm_e2e::serial::serial;

const ARGS: &[&str] = &[
    "--agents",
    "10",
    "--duration",
    "900",
    "--seed",
    "11",
    "--set",
    "radio.delay=0.5",
    // The byte-equality with the clean run must not depend on the machine's load.
    "--set",
    "clock.agent_timeout=600",
    "-q",
];

/// Once the run in `run_dir` has joined, runs `swarm-intruder` against it (a run of
/// `agents` agents) and returns what the intruder printed; the run must still be
/// flying afterwards, or the test proves nothing.
fn attack(run: &mut std::process::Child, run_dir: &std::path::Path, agents: u32) -> String {
    wait_until_joined(run_dir);
    let events = String::from_utf8(read(run_dir, "events.log")).unwrap();
    let run_id = events
        .split_whitespace()
        .find_map(|w| w.strip_prefix("run_id="))
        .expect("events.log names the run id")
        .to_string();
    let o = Command::new(env!("CARGO_BIN_EXE_swarm-intruder"))
        .args([run_id.as_str(), &agents.to_string()])
        .output()
        .expect("spawn the intruder");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "intruder: {out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        run.try_wait().unwrap().is_none(),
        "the run ended before the intruder finished: make it longer"
    );
    out
}

#[test]
fn an_intruder_is_refused_at_every_door_and_changes_nothing() {
    let _g = serial();
    let tmp = scratch();
    let run_dir = tmp.path().join("attacked");
    let mut args = vec!["run", "--hostile", "4", "--out", "attacked"];
    args.extend_from_slice(ARGS);
    let mut run = swarm_cmd(tmp.path(), &args)
        .stdout(Stdio::null())
        .spawn()
        .expect("spawn swarm run");
    let supervisor = run.id();
    let out = attack(&mut run, &run_dir, 10);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .collect();
    let attacks: Vec<&serde_json::Value> =
        lines.iter().filter(|l| l.get("attack").is_some()).collect();
    assert_eq!(attacks.len(), 9, "{out}");
    for a in &attacks {
        if a["attack"] == "flood of the answered event" {
            // Spurious ids are delivered (the world reads and finds nothing new);
            // ids beyond the run's agents are refused.
            assert_eq!(a["refused"], false, "{a}");
        } else {
            assert_eq!(a["refused"], true, "accepted: {a}");
            // Refused for the right reason, not because the run was not found.
            let attack = a["attack"].as_str().unwrap();
            let why = a["detail"].as_str().unwrap();
            let expected = if attack.contains(" opened ") {
                if attack.contains("publish-subscribe") {
                    "DoesNotExist"
                } else {
                    "IncompatibleTypes"
                }
            } else if attack.contains("notifier") {
                "ExceedsMaxSupportedNotifiers"
            } else {
                "ExceedsMaxSupportedPublishers"
            };
            assert!(why.contains(expected), "{attack}: {why}");
        }
    }
    let flood = lines
        .iter()
        .find(|l| l.get("flood_sent").is_some())
        .expect("flood counts");
    assert!(flood["flood_sent"].as_u64().unwrap() > 10_000, "{flood}");
    assert!(
        flood["flood_out_of_range_refused"].as_u64().unwrap() > 1_000,
        "{flood}"
    );

    let status = run.wait().unwrap();
    assert!(status.success(), "the attacked run failed: {status:?}");
    let s = summary(&run_dir);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["restarts"], 0, "no agent was lost");
    // The hostile agent's 8 malformed commands per tick are counted.
    let ticks = (900.0 / 0.2) as u64;
    let rejected = s["rejected_commands"].as_u64().unwrap();
    assert!(
        (8 * (ticks - 1)..=8 * ticks).contains(&rejected),
        "rejected {rejected}"
    );

    let mut args = vec!["run", "--in-process", "--out", "clean"];
    args.extend_from_slice(ARGS);
    let o = swarm_cmd(tmp.path(), &args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let clean = tmp.path().join("clean");
    for f in ["trajectory.csv", "metrics.csv"] {
        assert!(
            read(&run_dir, f) == read(&clean, f),
            "{f}: the attacks changed the run"
        );
    }
    // The supervisor removed its files before it exited; poll only to ride out a slow
    // file system, with a cap that catches a leak.
    swarm_e2e::run::poll(
        Duration::from_secs(30),
        || format!("{:?}", leftovers_of(supervisor)),
        || leftovers_of(supervisor).is_empty().then_some(()),
    );
}

#[test]
fn in_free_mode_no_intruder_can_write_a_fix_and_the_run_flies_on() {
    let _g = serial();
    let tmp = scratch();
    let run_dir = tmp.path().join("free");
    let mut run = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "--mode",
            "free",
            "--agents",
            "4",
            "--duration",
            "20",
            "--out",
            "free",
            "-q",
        ],
    )
    .stdout(Stdio::null())
    .spawn()
    .expect("spawn swarm run");
    let supervisor = run.id();
    let out = attack(&mut run, &run_dir, 4);
    let attacks: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("JSON line"))
        .filter(|l| l.get("attack").is_some())
        .collect();
    // The nine doors of every mode, and the blackboard's three.
    assert_eq!(attacks.len(), 12, "{out}");
    let why = |name: &str| {
        let a = attacks
            .iter()
            .find(|a| a["attack"] == name)
            .unwrap_or_else(|| panic!("no attack {name}: {out}"));
        assert_eq!(a["refused"], true, "accepted: {a}");
        a["detail"].as_str().unwrap().to_string()
    };
    assert!(why("second writer on the fixes blackboard").contains("ExceedsMaxSupportedWriters"));
    assert!(why("fixes blackboard opened with key type u64").contains("IncompatibleKeys"));
    assert!(why("fixes blackboard entry read as u64").contains("EntryDoesNotExist"));
    assert!(why("second publisher on an agent's sense service")
        .contains("ExceedsMaxSupportedPublishers"));
    let status = run.wait().unwrap();
    assert!(status.success(), "the attacked run failed: {status:?}");
    let s = summary(&run_dir);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["engine"], "free");
    assert_eq!(s["restarts"], 0, "no agent was lost");
    assert_eq!(s["rejected_commands"], 0);
    swarm_e2e::run::poll(
        Duration::from_secs(30),
        || format!("{:?}", leftovers_of(supervisor)),
        || leftovers_of(supervisor).is_empty().then_some(()),
    );
}
