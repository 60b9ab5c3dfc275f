//! `swarm bench`'s rows with remote agents in their smallest form (`--remote 2 --quick
//! --smoke`: every row once, short runs): the round trip over zenoh beside iceoryx2's,
//! the lockstep tick over zenoh beside the local one, realtime and free with remote
//! agents beside local ones, all reported in the JSON, and nothing of theirs left
//! running. Nothing is timed or judged here (the figures are the bench's, on a quiet
//! machine).

use std::time::Duration;
use swarm_e2e::process::pids_with;
use swarm_e2e::run::{poll, scratch, swarm_cmd};
use swarm_e2e::serial::serial;

#[test]
fn the_rows_with_remote_agents_run_in_their_smallest_form() {
    let _g = serial();
    let tmp = scratch();
    let json = tmp.path().join("bench.json");
    let json_s = json.display().to_string();
    let bench = swarm_cmd(
        tmp.path(),
        &[
            "bench",
            "--remote",
            "2",
            "--quick",
            "--smoke",
            "--free-duration",
            "1",
            "--json",
            &json_s,
        ],
    )
    .stdout(std::process::Stdio::piped())
    .stderr(std::process::Stdio::piped())
    .spawn()
    .expect("spawn swarm bench");
    let pid = bench.id();
    let out = bench.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{:?}: {text}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    for printed in [
        "zenoh round trip",
        "lockstep with every agent remote",
        "realtime and free",
    ] {
        assert!(text.contains(printed), "no {printed:?} in:\n{text}");
    }
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let base = &r["baseline"];
    for way in ["cold_us", "warm_us", "zenoh_cold_us", "zenoh_warm_us"] {
        assert!(base[way]["median"].as_f64().unwrap() > 0.0, "{way}: {base}");
    }
    let lockstep = r["remote_lockstep"].as_array().unwrap();
    assert_eq!(lockstep.len(), 1, "{r}");
    let row = &lockstep[0];
    assert_eq!(row["agents"], 2);
    // The same lockstep run over zenoh: the same ticks as with local agents.
    let ticks = row["remote"]["agent_ticks"].as_u64().unwrap();
    assert!(ticks > 0, "{row}");
    assert!(row["ratio_to_local"].as_f64().unwrap() > 0.0, "{row}");
    assert!(row["ratio_to_zenoh_warm"].as_f64().unwrap() > 0.0, "{row}");
    let timed = r["remote_timed"].as_array().unwrap();
    let modes: Vec<&str> = timed.iter().map(|t| t["mode"].as_str().unwrap()).collect();
    assert_eq!(modes, ["realtime", "free"], "{r}");
    for t in timed {
        assert_eq!(t["agents"], 2);
        for side in ["local", "remote"] {
            assert!(t[side]["agent_ticks"].as_u64().unwrap() > 0, "{t}");
        }
        assert!(
            t["local"]["rtt_ms"].is_null(),
            "no remote agent, no RTT: {t}"
        );
        assert!(t["remote"]["rtt_ms"]["p99"].as_f64().unwrap() > 0.0, "{t}");
    }
    assert!(timed[1]["remote"]["timer_late_p99_ms"].is_number(), "{r}");
    // The runs' directories, on the command lines of their worlds, bridges and agents.
    let dirs = format!("swarm-bench-{pid}-");
    poll(
        Duration::from_secs(10),
        || format!("left running: {:?}", pids_with(&[&dirs])),
        || pids_with(&[&dirs]).is_empty().then_some(()),
    );
}
