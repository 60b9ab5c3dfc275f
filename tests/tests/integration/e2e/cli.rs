//! The `swarm` command's contract for the in-process engine: the run directory, exit
//! codes, errors that name the key, and determinism of the output files.

use std::path::Path;
use swarm_e2e::run::{read, run_ok, scratch, summary, swarm};
use swarm_e2e::serial::serial;

const FILES: &[&str] = &["config.toml", "trajectory.csv", "metrics.csv", "events.log"];

/// summary.json without its wall-clock fields and its provenance (the start time and
/// the command line), which differ from run to run by nature.
fn summary_without_wall_clock(dir: &Path) -> serde_json::Value {
    let mut s = summary(dir);
    let o = s.as_object_mut().unwrap();
    o.remove("wall_s");
    o.remove("speedup");
    assert!(
        o.remove("provenance").is_some(),
        "summary.json has a provenance"
    );
    s
}

#[test]
fn run_writes_the_documented_files_and_columns() {
    let _g = serial();
    let tmp = scratch();
    run_ok(
        tmp.path(),
        &[
            "run",
            "--in-process",
            "--duration",
            "5",
            "--set",
            "clock.phase=sync",
            "--out",
            "r",
            "-q",
        ],
    );
    let dir = tmp.path().join("r");
    let traj = String::from_utf8(read(&dir, "trajectory.csv")).unwrap();
    let metrics = String::from_utf8(read(&dir, "metrics.csv")).unwrap();
    assert_eq!(traj.lines().next(), Some("t,agent,x,y,z,vx,vy,vz"));
    assert_eq!(
        metrics.lines().next(),
        Some("t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions")
    );
    // 5 s every 0.1 s, t = 0 included: 51 rows of metrics, 51 x 10 of trajectory.
    assert_eq!(metrics.lines().count(), 1 + 51);
    assert_eq!(traj.lines().count(), 1 + 510);
    assert!(metrics.lines().last().unwrap().starts_with("5.00,"));
    let s = summary(&dir);
    for key in [
        "psi_scal_mean",
        "psi_vel_mean",
        "mean_nn_dist_mean",
        "min_dist_min",
        "collisions",
        "agent_ticks",
        "late_ticks",
        "latency_us",
        "messages",
        "rejected_commands",
        "restarts",
        "sim_s",
        "wall_s",
        "speedup",
        "vel_corr_cluster_mean",
        "largest_cluster_frac_mean",
        "isolated_frac_mean",
        "outside_frac_mean",
        "outside_ever_frac",
        "outside_dist_mean",
        "outside_dist_max",
        "collision_ratio_mean",
        "min_dist_mean",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(s["sim_s"], 5.0);
    assert!(s["latency_us"].is_null(), "no latency in-process");
    // Sync clocks tick at 0, 0.2, ..., 4.8 s: 25 ticks each in [0, 5), so 10 × 25.
    // (With random phases an agent whose phase is above 0.19 s has its 25th tick at
    // or after 4.99 s, served at step 500, which is the end: 24.)
    assert_eq!(s["agent_ticks"], 250, "10 agents at 5 Hz for 5 s");
    let cfg = String::from_utf8(read(&dir, "config.toml")).unwrap();
    assert!(
        cfg.contains("seed = 1") && cfg.contains("duration = 5.0"),
        "{cfg}"
    );
}

#[test]
fn same_config_gives_byte_identical_files_and_another_seed_does_not() {
    let _g = serial();
    let tmp = scratch();
    let base = [
        "run",
        "--in-process",
        "--duration",
        "30",
        "-q",
        "--set",
        "radio.jitter=0.1",
        "--set",
        "radio.loss=0.1",
        "--set",
        "clock.jitter=0.01",
        "--set",
        "clock.drift_ppm=200",
    ];
    fn with<'a>(base: &[&'a str], out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(&["--out", out]);
        a.extend_from_slice(extra);
        a
    }
    run_ok(tmp.path(), &with(&base, "a", &[]));
    run_ok(tmp.path(), &with(&base, "b", &[]));
    run_ok(tmp.path(), &with(&base, "c", &["--seed", "2"]));
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    for f in FILES {
        assert_eq!(
            read(&a, f),
            read(&b, f),
            "{f} differs between identical runs"
        );
    }
    assert_eq!(
        summary_without_wall_clock(&a),
        summary_without_wall_clock(&b)
    );
    assert_ne!(read(&a, "trajectory.csv"), read(&c, "trajectory.csv"));
    assert_ne!(read(&a, "metrics.csv"), read(&c, "metrics.csv"));
}

#[test]
fn the_resolved_config_reproduces_the_run() {
    let _g = serial();
    let tmp = scratch();
    run_ok(
        tmp.path(),
        &[
            "run",
            "--in-process",
            "--duration",
            "20",
            "--seed",
            "9",
            "--set",
            "scenario=target",
            "--out",
            "a",
            "-q",
        ],
    );
    run_ok(
        tmp.path(),
        &["run", "a/config.toml", "--in-process", "--out", "b", "-q"],
    );
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for f in ["config.toml", "trajectory.csv", "metrics.csv"] {
        assert_eq!(
            read(&a, f),
            read(&b, f),
            "{f} differs when rerun from config.toml"
        );
    }
}

#[test]
fn bad_input_exits_2_and_names_what_was_wrong() {
    let _g = serial();
    let tmp = scratch();
    std::fs::write(tmp.path().join("unknown.toml"), "[robot]\ntau = 1\n").unwrap();
    std::fs::write(tmp.path().join("range.toml"), "[radio]\nloss = 1.5\n").unwrap();
    std::fs::write(tmp.path().join("type.toml"), "agents = \"many\"\n").unwrap();
    std::fs::write(tmp.path().join("syntax.toml"), "agents = = 3\n").unwrap();
    std::fs::write(tmp.path().join("dense.toml"), "agents = 2000\n").unwrap();
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["run", "--in-process", "unknown.toml"],
            &["robot.tau", "tau_ctrl"],
        ),
        (
            &["run", "--in-process", "range.toml"],
            &["radio.loss", "1.5", "[0, 1]"],
        ),
        (
            &["run", "--in-process", "type.toml"],
            &["agents", "integer"],
        ),
        (
            &["run", "--in-process", "syntax.toml"],
            &["syntax.toml", "parse"],
        ),
        (&["run", "--in-process", "missing.toml"], &["missing.toml"]),
        (
            &["run", "--in-process", "dense.toml"],
            &["2000 agents", "init.size"],
        ),
        (
            &["run", "--in-process", "--agents", "0"],
            &["agents", "[1, 100000]"],
        ),
        (
            &["run", "--in-process", "--agents", "ten"],
            &["agents", "integer"],
        ),
        (&["run", "--in-process", "--duration", "-5"], &["duration"]),
        (&["run", "--in-process", "--duration", "inf"], &["duration"]),
        (&["run", "--in-process", "--seed", "-1"], &["seed"]),
        (
            &["run", "--in-process", "--set", "radio.delay"],
            &["key=value"],
        ),
        (
            &["run", "--in-process", "--set", "radio.dealy=1"],
            &["radio.dealy"],
        ),
        (
            &["run", "--in-process", "--set", "clock.phase=sometimes"],
            &["clock.phase", "sync, random"],
        ),
        (
            &["run", "--in-process", "--set", "clock.dt=0.5"],
            &["sensor_period"],
        ),
        (
            &["run", "--in-process", "--set", "space.dims=4"],
            &["space.dims"],
        ),
        (
            &["run", "--in-process", "--set", "robot.tau_ctrl=nan"],
            &["robot.tau_ctrl"],
        ),
        (
            &["run", "--in-process", "--set", "target.position=[1,2]"],
            &["target.position"],
        ),
        (&["run", "--in-process", "--mode", "fast"], &["fast"]),
        (
            &["run", "--in-process", "--no-such-flag"],
            &["--no-such-flag"],
        ),
        (&["fly"], &["fly"]),
    ];
    for (args, needles) in cases {
        let out = swarm(tmp.path(), args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(2),
            "swarm {args:?}: exit {:?}, stderr {err}",
            out.status.code()
        );
        for n in *needles {
            assert!(
                err.contains(n),
                "swarm {args:?}: stderr does not name {n:?}: {err}"
            );
        }
        assert!(!err.contains("panicked"), "swarm {args:?} panicked: {err}");
    }
    // No run directory was left behind by any of the refused runs.
    assert!(!tmp.path().join("runs").exists());
}

#[test]
fn refuses_to_overwrite_a_run() {
    let _g = serial();
    let tmp = scratch();
    run_ok(
        tmp.path(),
        &["run", "--in-process", "--duration", "1", "--out", "r", "-q"],
    );
    let out = swarm(
        tmp.path(),
        &["run", "--in-process", "--duration", "1", "--out", "r", "-q"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already holds a run"));
}

#[test]
fn an_out_directory_without_a_run_is_reused_with_only_the_new_runs_files() {
    // A run that failed before it recorded anything (here an agent that keeps dying)
    // leaves config.toml and events.log; a run into the same --out starts a fresh
    // events.log and removes what the earlier run, soak or remote run left and it would
    // not write itself. Files of other names stay; recorded results are never removed.
    let _g = serial();
    let tmp = scratch();
    let t = tmp.path();
    let out = swarm(
        t,
        &[
            "run",
            "-q",
            "--agents",
            "3",
            "--out",
            "r",
            "--agent-cmd",
            "1=false",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let r = t.join("r");
    let old = String::from_utf8(read(&r, "events.log")).unwrap();
    assert!(old.contains("died 6 times"), "{old}");
    for f in [
        "soak.csv",
        "soak.json",
        "remote.token",
        "resume.json",
        "aoi.csv",
        "notes.txt",
    ] {
        std::fs::write(r.join(f), "from before\n").unwrap();
    }
    let args = |dir: &'static str| ["run", "--in-process", "--duration", "1", "--out", dir, "-q"];
    run_ok(t, &args("r"));
    run_ok(t, &args("fresh"));
    let fresh = t.join("fresh");
    let events = String::from_utf8(read(&r, "events.log")).unwrap();
    assert!(
        !events.contains("agent 1"),
        "the old run's lines stayed: {events}"
    );
    assert_eq!(
        events.lines().count(),
        String::from_utf8(read(&fresh, "events.log"))
            .unwrap()
            .lines()
            .count(),
        "{events}"
    );
    for f in ["trajectory.csv", "metrics.csv", "aoi.csv", "config.toml"] {
        assert!(read(&r, f) == read(&fresh, f), "{f}");
    }
    for f in ["soak.csv", "soak.json", "remote.token", "resume.json"] {
        assert!(!r.join(f).exists(), "{f} of the earlier run is still there");
    }
    assert_eq!(read(&r, "notes.txt"), b"from before\n");
    // metrics.csv alone (a world that died with record.interval = 0) is a recorded run.
    std::fs::create_dir(t.join("m")).unwrap();
    std::fs::write(t.join("m/metrics.csv"), "t\n").unwrap();
    let out = swarm(t, &args("m"));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already holds a run"));
    assert_eq!(read(&t.join("m"), "metrics.csv"), b"t\n");
}

#[test]
fn default_run_directory_is_under_runs() {
    let _g = serial();
    let tmp = scratch();
    run_ok(
        tmp.path(),
        &["run", "--in-process", "--duration", "1", "-q"],
    );
    let entries: Vec<_> = std::fs::read_dir(tmp.path().join("runs"))
        .unwrap()
        .collect();
    assert_eq!(entries.len(), 1);
    let name = entries[0]
        .as_ref()
        .unwrap()
        .file_name()
        .into_string()
        .unwrap();
    assert!(
        name.ends_with("-flocking") && name.len() == "YYYYMMDD-HHMMSS-flocking".len(),
        "{name}"
    );
}

#[test]
fn every_scenario_preset_is_a_valid_configuration() {
    let _g = serial();
    let presets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut n = 0;
    for e in std::fs::read_dir(&presets).expect("scenarios/ exists") {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            let tmp = scratch();
            let p = path.display().to_string();
            run_ok(
                tmp.path(),
                &[
                    "run",
                    &p,
                    "--in-process",
                    "--duration",
                    "2",
                    "--out",
                    "r",
                    "-q",
                ],
            );
            n += 1;
        }
    }
    assert!(n >= 9, "expected a preset per figure, found {n}");
}
