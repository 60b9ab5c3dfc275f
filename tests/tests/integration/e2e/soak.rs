//! End-to-end tests of `swarm soak`: a short realtime soak with faults ends with a
//! verdict that matches what happened, and a world killed on purpose stops the soak
//! cleanly. Thresholds judged on wall-clock speed (recovery within 2 s) are checked to
//! agree with the recorded figures, not asserted to pass: a loaded machine may be slow.
//! They start real processes and take about 100 s together.

use std::path::{Path, PathBuf};
use std::time::Duration;
use swarm_e2e::process::{leftovers_of, wait_or_kill};
use swarm_e2e::run::{scratch, swarm_cmd, NAMESPACE};
use swarm_e2e::serial::serial;

fn json(dir: &Path, name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(name))
        .unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn threshold<'a>(v: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    v["thresholds"]
        .as_array()
        .expect("thresholds")
        .iter()
        .find(|t| t["name"] == name)
        .unwrap_or_else(|| panic!("threshold {name} missing in {v}"))
}

/// Runs `swarm soak ARGS --out <tmp>/soak` (hang guard 600 s) and returns its standard
/// output, its directory and its verdict. Whatever the verdict, the soak says it
/// right: it passes exactly when every threshold does, exits 0 when it passes and 1
/// when it fails, and prints PASSED or FAILED and each threshold as `soak.json` has it.
fn soak(tmp: &Path, args: &[&str]) -> (String, PathBuf, serde_json::Value) {
    let out = tmp.join("soak");
    let mut all = vec!["soak"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    // Files, not pipes: a soak that hangs is killed, and none waits on a full pipe.
    let (so, se) = (tmp.join("soak.stdout"), tmp.join("soak.stderr"));
    let mut child = swarm_cmd(tmp, &all)
        .stdout(std::fs::File::create(&so).unwrap())
        .stderr(std::fs::File::create(&se).unwrap())
        .spawn()
        .expect("spawn swarm soak");
    let status = wait_or_kill(&mut child, Duration::from_secs(600));
    let stdout = std::fs::read_to_string(&so).unwrap();
    let stderr = std::fs::read_to_string(&se).unwrap();
    let v = json(&out, "soak.json");
    let pass = v["pass"].as_bool().unwrap_or_else(|| panic!("pass in {v}"));
    let thresholds = v["thresholds"].as_array().expect("thresholds");
    assert_eq!(
        pass,
        thresholds.iter().all(|t| t["pass"] == true),
        "the verdict is the thresholds' together: {v}"
    );
    assert_eq!(
        status.code(),
        Some(if pass { 0 } else { 1 }),
        "exit status of a soak with pass = {pass}:\n{stdout}\n{stderr}"
    );
    let (said, not) = if pass {
        ("soak PASSED", "soak FAILED")
    } else {
        ("soak FAILED", "soak PASSED")
    };
    assert!(
        stdout.contains(said) && !stdout.contains(not),
        "pass = {pass}:\n{stdout}"
    );
    for t in thresholds {
        let line = format!(
            "  [{}] {}: {}",
            if t["pass"] == true { "pass" } else { "FAIL" },
            t["name"].as_str().unwrap(),
            t["detail"].as_str().unwrap()
        );
        assert!(stdout.contains(&line), "{line:?} not in:\n{stdout}");
    }
    (stdout, out, v)
}

/// A recovery threshold judged from wall-clock figures: whether the machine was fast
/// enough is not this test's to assert, but the verdict must say what the figures say.
/// Every fault of `faults` recovered (the caller asserted it); the threshold passes
/// exactly when none took longer than the 2 s limit, and its detail counts them.
fn assert_recovery_verdict(v: &serde_json::Value, name: &str, what: &str, faults: &[f64]) {
    let t = threshold(v, name);
    let late = faults.iter().filter(|&&r| r > 2.0).count();
    let slowest = faults.iter().copied().fold(0.0, f64::max);
    assert_eq!(t["pass"], late == 0, "{t} for {faults:?}");
    let n = faults.len();
    assert_eq!(
        t["detail"].as_str().unwrap(),
        format!("{n} of {n} {what} flying again, {late} later than 2 s; slowest {slowest:.3} s"),
        "{t}"
    );
}

#[test]
fn a_short_soak_with_kills_and_stalls_recovers_from_each_and_judges_it_right() {
    let _g = serial();
    let tmp = scratch();
    let (_, out, v) = soak(
        tmp.path(),
        &[
            "--agents",
            "50",
            "--duration",
            "60",
            "--sample",
            "5",
            "--kill-every",
            "5",
            "--stall-every",
            "10",
            "--stall-for",
            "2",
        ],
    );
    assert_eq!(v["status"], "completed");
    let names: Vec<&str> = v["thresholds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "world_never_crashed",
            "killed_agents_flying_within_2s",
            "stalled_agents_flying_within_2s_of_sigcont",
            "rss_growth_after_warmup_below_5pct",
            "world_private_rss_growth_after_warmup_below_5pct_or_2mb",
            "nothing_left_after_the_end",
        ]
    );
    // The thresholds that do not depend on how fast the machine answers must pass.
    for name in [
        "world_never_crashed",
        "rss_growth_after_warmup_below_5pct",
        "world_private_rss_growth_after_warmup_below_5pct_or_2mb",
        "nothing_left_after_the_end",
    ] {
        let t = threshold(&v, name);
        assert_eq!(t["pass"], true, "{t}");
    }
    // A kill every 5 s and a stall every 10 s over 60 s, none in the last 3 s.
    let kills = v["kills"].as_array().unwrap();
    let stalls = v["stalls"].as_array().unwrap();
    assert!((10..=12).contains(&kills.len()), "{} kills", kills.len());
    assert!((4..=6).contains(&stalls.len()), "{} stalls", stalls.len());
    // Every killed agent flew again, after however long the machine took.
    let back: Vec<f64> = kills
        .iter()
        .map(|k| {
            let r = k["recovered_after_s"].as_f64();
            assert!(r.is_some_and(|r| r > 0.0 && r.is_finite()), "{k}");
            r.unwrap()
        })
        .collect();
    // A 2 s stall outlasts the 1 s agent timeout: every stalled agent went on failsafe,
    // and flew again after its SIGCONT.
    let resumed: Vec<f64> = stalls
        .iter()
        .map(|s| {
            assert_eq!(s["timed_out"], true, "{s}");
            let r = s["recovered_after_s"].as_f64();
            assert!(r.is_some_and(|r| r > 0.0 && r.is_finite()), "{s}");
            r.unwrap()
        })
        .collect();
    assert_recovery_verdict(&v, "killed_agents_flying_within_2s", "killed agents", &back);
    assert_recovery_verdict(
        &v,
        "stalled_agents_flying_within_2s_of_sigcont",
        "stalled agents",
        &resumed,
    );

    // events.log has every fault with its recovery beside it.
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    let n = |needle: &str| events.lines().filter(|l| l.contains(needle)).count();
    assert_eq!(n("fault: SIGKILL agent"), kills.len());
    assert_eq!(n("after its SIGKILL"), kills.len());
    assert_eq!(n("fault: SIGSTOP agent"), stalls.len());
    assert_eq!(n("fault end: SIGCONT agent"), stalls.len());
    assert_eq!(n("after its SIGCONT"), stalls.len());

    // soak.csv: one row per sample with the documented columns, sane figures.
    let csv = std::fs::read_to_string(out.join("soak.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "wall_s",
        "rss_world_kb",
        "rss_agents_sum_kb",
        "rss_agents_max_kb",
        "fds",
        "shm_bytes",
        "shm_files",
        "late_tick_rate",
        "latency_p99_us",
        "radio_lost",
        "collisions",
        "restarts",
        "rejected_commands",
    ] {
        assert!(header.contains(&col), "soak.csv lacks {col}: {header:?}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(v["samples"].as_u64().unwrap() as usize, rows.len());
    let num = |r: &Vec<String>, c: &str| r[col(c)].parse::<f64>().unwrap();
    // One sample every 5 s of the soak's wall time, however long a loaded machine made
    // the 60 s run last: sample k was due at 5k s, and none was due after the end.
    let wall_s = v["wall_s"].as_f64().unwrap();
    assert!(rows.len() >= 11, "{} samples in {wall_s} s", rows.len());
    assert!(
        rows.len() <= (wall_s / 5.0).floor() as usize + 1,
        "{} samples in {wall_s} s",
        rows.len()
    );
    for (k, r) in rows.iter().enumerate() {
        let at = num(r, "wall_s");
        assert!(at >= 5.0 * k as f64 && at <= wall_s, "sample {k} at {at} s");
    }
    let last = &rows[rows.len() - 2];
    assert!(num(last, "rss_world_kb") > 1000.0);
    assert!(num(last, "rss_agents_max_kb") > 1000.0);
    assert!(num(last, "rss_agents_sum_kb") > 40.0 * num(last, "rss_agents_max_kb") * 0.5);
    assert!(num(last, "fds") > 50.0 * 3.0);
    assert!(num(last, "shm_files") > 50.0 && num(last, "shm_bytes") > 0.0);
    assert!(num(last, "latency_p99_us") > 0.0);
    assert!(num(last, "restarts") >= 8.0);

    // The summary agrees, and nothing of the run is left.
    let summary = json(&out, "summary.json");
    assert_eq!(summary["engine"], "realtime");
    assert_eq!(summary["restarts"].as_u64().unwrap() as usize, kills.len());
    assert_eq!(summary["world_restarts"], 0);
    assert!(v["leftover_shm_entries"].as_array().unwrap().is_empty());
    assert!(v["leftover_processes"].as_array().unwrap().is_empty());
    // The supervisor was this test's child: its pid prefixes the run's files.
    let run_id = events_run_id(&events);
    let pid: u32 = run_id
        .trim_start_matches(NAMESPACE)
        .split('x')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(leftovers_of(pid).is_empty(), "{:?}", leftovers_of(pid));
}

/// The run id the supervisor logged at the world's start.
fn events_run_id(events: &str) -> String {
    events
        .split_whitespace()
        .find_map(|w| w.strip_prefix("run_id="))
        .expect("events.log names the run id")
        .to_string()
}

#[test]
fn a_soak_whose_world_is_killed_stops_cleanly_and_says_so() {
    let _g = serial();
    let tmp = scratch();
    let (_, out, v) = soak(
        tmp.path(),
        &[
            "--agents",
            "20",
            "--duration",
            "20",
            "--sample",
            "1",
            "--world-kill-at",
            "3",
            "-q",
        ],
    );
    assert_eq!(v["status"], "world killed: stopped");
    // No threshold of this soak depends on how fast the machine is: it passes.
    assert_eq!(v["pass"], true, "{v}");
    let w = threshold(&v, "world_never_crashed");
    assert_eq!(w["pass"], true, "{w}");
    assert!(w["detail"]
        .as_str()
        .unwrap()
        .contains("every agent exited by itself"));
    // Killed when planned (not before 3 s; a loaded machine may be late), and the run
    // stopped then: what was recorded until the kill is kept, and nothing after it (a
    // realtime run's simulated time does not outrun its wall time, and the 20 s run
    // did not run on to its end). The soak's wall time is only a hang guard.
    let killed_at = v["world_killed_at_s"].as_f64().unwrap();
    assert!((3.0..20.0).contains(&killed_at), "{v}");
    assert!(v["wall_s"].as_f64().unwrap() < killed_at + 60.0, "{v}");
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(metrics.lines().count() > 10, "{metrics}");
    // (The newest row may be cut short by the kill.)
    let last_t: f64 = metrics
        .lines()
        .rev()
        .find_map(|l| l.split(',').next()?.parse().ok())
        .unwrap_or_else(|| panic!("{metrics}"));
    assert!(
        last_t <= killed_at + 1.0 && last_t < 20.0,
        "recorded until {last_t} s, killed at {killed_at} s"
    );
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    assert!(events.contains("fault: SIGKILL world"), "{events}");
    assert!(events.contains("every agent exited by itself"), "{events}");
    assert!(v["leftover_processes"].as_array().unwrap().is_empty());
}

#[test]
fn soak_refuses_bad_fault_options_with_exit_2() {
    let _g = serial();
    let tmp = scratch();
    for (args, needle) in [
        (vec!["soak", "--kill-every", "0"], "--kill-every"),
        (vec!["soak", "--stall-every", "-3"], "--stall-every"),
        (vec!["soak", "--sample", "nan"], "--sample"),
        (vec!["soak", "--stall-for", "soon"], "--stall-for"),
        (
            vec!["soak", "--duration", "10", "--world-kill-at", "30"],
            "--world-kill-at",
        ),
        (vec!["soak", "--set", "agents=0"], "agents"),
    ] {
        let o = swarm_cmd(tmp.path(), &args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        // Nothing was started: no run directory was created.
        assert!(!tmp.path().join("runs").exists(), "{args:?}");
    }
}

#[test]
fn a_killed_world_is_restarted_from_its_resume_point_and_the_files_go_on() {
    let _g = serial();
    let tmp = scratch();
    let (_, out, v) = soak(
        tmp.path(),
        &[
            "--agents",
            "20",
            "--duration",
            "12",
            "--sample",
            "1",
            "--world-kill-at",
            "4",
            "--world-restart",
            "-q",
        ],
    );
    assert_eq!(v["status"], "completed", "{v}");
    // No threshold of this soak depends on how fast the machine is: it passes.
    assert_eq!(v["pass"], true, "{v}");
    let w = threshold(&v, "world_never_crashed");
    assert_eq!(w["pass"], true, "{w}");
    // Flying again after however long the machine took, as events.log says too.
    let back = v["world_recovered_after_s"].as_f64().expect("recovered");
    assert!(back > 0.0 && back.is_finite(), "{back}");
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    assert!(
        events.contains(&format!(
            "a restarted world and all 20 agents flying again {back:.3} s after the world's SIGKILL"
        )),
        "{events}"
    );
    assert!(events.contains("restart world pid="), "{events}");
    assert_eq!(
        events.matches("all 20 agents joined").count(),
        2,
        "{events}"
    );
    // metrics.csv goes on from the resume point: one row per 0.1 s, none twice, none
    // missing, and the summary counts each once.
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let ts: Vec<f64> = metrics
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(ts.len(), 121, "{} rows", ts.len());
    for (k, t) in ts.iter().enumerate() {
        assert!((t - k as f64 * 0.1).abs() < 1e-9, "row {k} at t = {t}");
    }
    let summary = json(&out, "summary.json");
    assert_eq!(summary["records"], 121);
    assert_eq!(summary["world_restarts"], 1);
    assert_eq!(summary["status"], "completed");
    assert!(v["leftover_shm_entries"].as_array().unwrap().is_empty());
    assert!(v["leftover_processes"].as_array().unwrap().is_empty());
}

#[test]
fn hog_processes_compete_for_every_core_and_are_gone_after_the_soak() {
    let _g = serial();
    let tmp = scratch();
    let (_, out, v) = soak(
        tmp.path(),
        &[
            "--agents",
            "10",
            "--duration",
            "8",
            "--sample",
            "1",
            "--hog",
            "-q",
        ],
    );
    assert_eq!(v["hog"], true);
    // No threshold of this soak depends on how fast the machine is: it passes.
    assert_eq!(v["pass"], true, "{v}");
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    let cores = std::thread::available_parallelism().unwrap().get();
    let hogs: Vec<u32> = events
        .lines()
        .filter_map(|l| l.split("fault: hog process pid=").nth(1))
        .map(|p| p.split_whitespace().next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(hogs.len(), cores, "{events}");
    for pid in hogs {
        assert!(
            !std::path::Path::new(&format!("/proc/{pid}")).exists(),
            "hog {pid} outlived the soak"
        );
    }
    assert!(v["leftover_processes"].as_array().unwrap().is_empty());
}

#[test]
fn ctrl_c_during_a_soak_gives_the_verdict_interrupted_and_stops_the_hogs() {
    use std::time::Duration;
    use swarm_e2e::run::poll;
    let _g = serial();
    let tmp = scratch();
    let out = tmp.path().join("soak");
    let mut child = swarm_cmd(
        tmp.path(),
        &[
            "soak",
            "--agents",
            "10",
            "--duration",
            "600",
            "--sample",
            "1",
            "--hog",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ],
    )
    .stderr(std::process::Stdio::null())
    .spawn()
    .unwrap();
    // Under way: two samples taken and every hog started.
    let cores = std::thread::available_parallelism().unwrap().get();
    let hogs: Vec<u32> = poll(
        Duration::from_secs(120),
        || "the soak did not get under way".to_string(),
        || {
            let ev = std::fs::read_to_string(out.join("events.log")).unwrap_or_default();
            let rows =
                std::fs::read_to_string(out.join("soak.csv")).map_or(0, |s| s.lines().count());
            let hogs: Vec<u32> = ev
                .lines()
                .filter_map(|l| l.split("fault: hog process pid=").nth(1))
                .map(|p| p.split_whitespace().next().unwrap().parse().unwrap())
                .collect();
            (hogs.len() == cores && rows >= 3).then_some(hogs)
        },
    );
    for &h in &hogs {
        assert!(Path::new(&format!("/proc/{h}")).exists(), "hog {h} running");
    }
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = poll(
        Duration::from_secs(120),
        || "the soak did not stop: a hang".to_string(),
        || child.try_wait().unwrap(),
    );
    assert_eq!(status.code(), Some(130));
    let v = json(&out, "soak.json");
    assert_eq!(v["status"], "interrupted", "{v}");
    assert_eq!(v["pass"], false, "an interrupted soak does not pass");
    for h in hogs {
        assert!(
            !Path::new(&format!("/proc/{h}")).exists(),
            "hog {h} outlived the interrupted soak"
        );
    }
    assert!(
        v["leftover_processes"].as_array().unwrap().is_empty(),
        "{v}"
    );
    assert!(leftovers_of(child.id()).is_empty());
}
