//! Bad input at every user-facing door gets exit code 2 and a message that names what
//! was wrong, never a panic, and starts nothing: configuration files (a table of cases,
//! at least one per key, and one per kind of mistake), every one of them through
//! `run --in-process`, `run`, `soak` and `sweep`, command-line arguments, and the
//! directories `swarm export` is given.

use swarm_e2e::run::{scratch, swarm_cmd};
use swarm_e2e::serial::serial;
use swarm_model::config::KEYS;

/// (file contents, what the message must name).
const BAD_CONFIGS: &[(&str, &str)] = &[
    ("agents = 0", "agents"),
    ("agents = -3", "agents"),
    ("agents = 1.5", "agents"),
    ("duration = 0", "duration"),
    ("duration = nan", "duration"),
    ("seed = \"abc\"", "seed"),
    ("scenario = \"swim\"", "scenario"),
    ("[robot]\ntau_ctrl = 0", "robot.tau_ctrl"),
    ("[robot]\na_max = -1", "robot.a_max"),
    ("[robot]\nv_max = inf", "robot.v_max"),
    ("[robot]\nsensor_period = 0", "robot.sensor_period"),
    ("[robot]\ngps_sigma = -0.1", "robot.gps_sigma"),
    ("[robot]\nouter_noise = -1", "robot.outer_noise"),
    ("[radio]\nrange = -5", "radio.range"),
    ("[radio]\ndelay = -1", "radio.delay"),
    ("[radio]\njitter = -0.5", "radio.jitter"),
    ("[radio]\nloss = 2", "radio.loss"),
    ("[radio]\nneighbour_timeout = 0", "radio.neighbour_timeout"),
    ("[radio]\nbroadcast_at = \"later\"", "radio.broadcast_at"),
    ("[radio]\nmessage_error = \"shared\"", "radio.message_error"),
    ("[radio]\nrange_test = \"later\"", "radio.range_test"),
    ("[robot]\ngps_update = \"never\"", "robot.gps_update"),
    ("[robot]\ngps_start = 0", "robot.gps_start"),
    ("[init]\nvelocity = \"fast\"", "init.velocity"),
    ("[flocking]\nv_flock = -1", "flocking.v_flock"),
    ("[flocking]\nrepulsion = -1", "flocking.repulsion"),
    ("[flocking]\nr0 = 1e5", "flocking.r0"),
    ("[flocking]\nfriction = -5", "flocking.friction"),
    ("[flocking]\nr_min = 0", "flocking.r_min"),
    ("[flocking]\narena_size = 0", "flocking.arena_size"),
    ("[flocking]\nshill = nan", "flocking.shill"),
    ("[flocking]\nwall_width = 0", "flocking.wall_width"),
    ("[vasarhelyi]\nv_flock = -1", "vasarhelyi.v_flock"),
    ("[vasarhelyi]\nr0_rep = -1", "vasarhelyi.r0_rep"),
    ("[vasarhelyi]\np_rep = nan", "vasarhelyi.p_rep"),
    ("[vasarhelyi]\nr0_frict = -2e4", "vasarhelyi.r0_frict"),
    ("[vasarhelyi]\nc_frict = -0.05", "vasarhelyi.c_frict"),
    ("[vasarhelyi]\nv_frict = inf", "vasarhelyi.v_frict"),
    ("[vasarhelyi]\np_frict = -3.2", "vasarhelyi.p_frict"),
    ("[vasarhelyi]\na_frict = 1e4", "vasarhelyi.a_frict"),
    ("[vasarhelyi]\nr0_shill = 2e4", "vasarhelyi.r0_shill"),
    ("[vasarhelyi]\nv_shill = -13.6", "vasarhelyi.v_shill"),
    ("[vasarhelyi]\np_shill = \"steep\"", "vasarhelyi.p_shill"),
    ("[vasarhelyi]\na_shill = -1", "vasarhelyi.a_shill"),
    (
        "[vasarhelyi]\nmagnitude = \"clamp\"",
        "vasarhelyi.magnitude",
    ),
    ("[vasarhelyi]\nv_rep = -1", "vasarhelyi.v_rep"),
    ("[target]\nposition = [1, 2, 3, 4]", "target.position"),
    ("[target]\nposition = \"here\"", "target.position"),
    ("[target]\nr_com = -1", "target.r_com"),
    ("[target]\nv0 = -2", "target.v0"),
    ("[target]\nr_trg = -6.5", "target.r_trg"),
    ("[target]\ntransition = 0", "target.transition"),
    ("[target]\nvelocity = [0, 0, 1e4]", "target.velocity"),
    ("[target]\nmoves_after = -1", "target.moves_after"),
    ("[agent]\ncontroller = \"vicsek\"", "agent.controller"),
    ("[agent]\ncontroller = 1", "agent.controller"),
    ("[clock]\nmode = \"fast\"", "clock.mode"),
    ("[clock]\ndt = 0", "clock.dt"),
    ("[clock]\nspeed = 0", "clock.speed"),
    ("[clock]\nphase = \"random-ish\"", "clock.phase"),
    ("[clock]\ndrift_ppm = 1e9", "clock.drift_ppm"),
    ("[clock]\njitter = -0.1", "clock.jitter"),
    ("[clock]\nagent_timeout = 0", "clock.agent_timeout"),
    ("[clock]\ndt = 0.03", "clock.dt"),
    ("[record]\ninterval = -1", "record.interval"),
    ("[record]\nsteady_after = -1", "record.steady_after"),
    ("[space]\ndims = 4", "space.dims"),
    ("[init]\nsize = -10", "init.size"),
    (
        "[metrics]\ncollision_distance = -1",
        "metrics.collision_distance",
    ),
    ("[robot]\ntau = 1", "robot.tau"),
    ("[robott]\ntau_ctrl = 1", "robott"),
    ("robot = 5", "robot"),
    ("agents = 3\nagents = 4", "duplicate key"),
    ("[radio]\ndelay = \"\"", "radio.delay"),
    ("[robot\ntau_ctrl = 1", "cannot parse"),
    ("agents = ", "cannot parse"),
    (
        "[robot]\ngps_sigma = 50\ngps_update = \"tick\"",
        "grows without bound",
    ),
];

/// Runs `swarm args` in `cwd` and asserts exit 2, a message naming `needle`, no panic
/// and no run directory; returns the message.
fn assert_refused(args: &[&str], cwd: &std::path::Path, needle: &str) -> String {
    let o = swarm_cmd(cwd, args).output().expect("spawn swarm");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{args:?}: exit {:?}: {err}",
        o.status
    );
    assert!(
        err.contains(needle),
        "{args:?}: the message does not name {needle:?}: {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(
        !cwd.join("runs").exists(),
        "{args:?} created a run directory"
    );
    err.into_owned()
}

#[test]
fn every_key_has_a_bad_config_case() {
    for spec in KEYS {
        assert!(
            BAD_CONFIGS.iter().any(|(_, needle)| *needle == spec.key),
            "no bad configuration file names `{}`",
            spec.key
        );
    }
}

#[test]
fn every_bad_config_file_exits_2_and_names_the_key() {
    let _g = serial();
    let tmp = scratch();
    for (i, (text, key)) in BAD_CONFIGS.iter().enumerate() {
        let name = format!("bad{i}.toml");
        std::fs::write(tmp.path().join(&name), format!("{text}\n")).unwrap();
        let err = assert_refused(&["run", "--in-process", &name], tmp.path(), key);
        // The message says what is valid, not only what is wrong.
        assert!(
            ["valid", "expected", "must", "duplicate"]
                .iter()
                .any(|w| err.contains(w)),
            "{text:?}: {err}"
        );
        assert!(
            err.contains(&name),
            "{text:?}: the message names no file: {err}"
        );
    }
}

#[test]
fn the_same_bad_files_are_refused_by_soak_sweep_and_multi_process_runs() {
    let _g = serial();
    let tmp = scratch();
    for (i, (text, key)) in BAD_CONFIGS.iter().enumerate() {
        let name = format!("bad{i}.toml");
        std::fs::write(tmp.path().join(&name), format!("{text}\n")).unwrap();
        assert_refused(&["run", &name], tmp.path(), key);
        assert_refused(&["soak", &name, "--duration", "5"], tmp.path(), key);
        let out = tmp.path().join(format!("sweep{i}"));
        assert_refused(
            &[
                "sweep",
                &name,
                "--vary",
                "seed=1,2",
                "--seeds",
                "1",
                "--out",
                out.to_str().unwrap(),
            ],
            tmp.path(),
            key,
        );
        assert!(!out.exists(), "sweep of {text:?} created {}", out.display());
    }
}

#[test]
fn unreadable_and_non_utf8_config_files_are_named() {
    let _g = serial();
    let tmp = scratch();
    std::fs::write(tmp.path().join("binary.toml"), [0xffu8, 0xfe, 0x00, 0x41]).unwrap();
    assert_refused(
        &["run", "--in-process", "binary.toml"],
        tmp.path(),
        "binary.toml",
    );
    std::fs::create_dir(tmp.path().join("dir.toml")).unwrap();
    assert_refused(&["run", "--in-process", "dir.toml"], tmp.path(), "dir.toml");
    assert_refused(
        &["run", "--in-process", "absent.toml"],
        tmp.path(),
        "absent.toml",
    );
}

#[test]
fn bad_command_line_arguments_exit_2_and_say_what_is_valid() {
    let _g = serial();
    let tmp = scratch();
    let cases: &[(&[&str], &str)] = &[
        (&["fly"], "fly"),
        (&["run", "--agnets", "3"], "--agnets"),
        (&["run", "--mode", "fast"], "lockstep"),
        (&["run", "--restart", "maybe"], "on"),
        (&["run", "--set", "agents"], "key=value"),
        (&["run", "--set", "=3"], "key"),
        (&["run", "--agents", "1e3"], "agents"),
        (&["run", "--seed", "1.5"], "seed"),
        (&["run", "--hostile", "99"], "--hostile 99"),
        (&["run", "--mode", "realtime", "--in-process"], "in-process"),
        (
            &["run", "--in-process", "--world-restart"],
            "--world-restart",
        ),
        (&["soak", "--sample", "0"], "--sample"),
        (&["soak", "--kill-every", "often"], "--kill-every"),
        (
            &["sweep", "--vary", "radio.delay", "--seeds", "1"],
            "radio.delay",
        ),
        (
            &["sweep", "--vary", "radio.dealy=1,2", "--seeds", "1"],
            "radio.dealy",
        ),
        (&["sweep", "--vary", "seed=1", "--seeds", "0"], "seeds"),
        (&["plot", "no-such-dir"], "no-such-dir"),
        (&["export", "no-such-dir"], "no-such-dir"),
        (&["export"], "DIR"),
    ];
    for (args, needle) in cases {
        assert_refused(args, tmp.path(), needle);
    }
}

#[test]
fn export_refuses_what_is_not_a_finished_run_or_sweep_and_writes_nothing() {
    let _g = serial();
    let tmp = scratch();
    let d = tmp.path();
    let parquet_files = |dir: &std::path::Path| -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("parquet"))
            .collect()
    };
    // Neither kind of directory, or a file.
    std::fs::create_dir(d.join("empty")).unwrap();
    assert_refused(&["export", "empty"], d, "neither a run nor a sweep");
    std::fs::write(d.join("file"), "x").unwrap();
    assert_refused(&["export", "file"], d, "not a directory");
    // A run directory with a malformed metrics.csv (line 3 of 4), and without one.
    let run = d.join("run");
    std::fs::create_dir(&run).unwrap();
    std::fs::write(run.join("config.toml"), "[record]\ninterval = 0\n").unwrap();
    std::fs::write(
        run.join("metrics.csv"),
        "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions\n0.0,1,1,,,0\n0.2,1,fast,,,0\n0.4,1,1,,,0\n",
    )
    .unwrap();
    let e = assert_refused(&["export", "run"], d, "metrics.csv");
    assert!(
        e.contains("line 3") && e.contains("psi_vel \"fast\""),
        "{e}"
    );
    assert!(parquet_files(&run).is_empty(), "{:?}", parquet_files(&run));
    std::fs::remove_file(run.join("metrics.csv")).unwrap();
    assert_refused(&["export", "run"], d, "no metrics.csv");
    // A trajectory promised by record.interval but missing.
    std::fs::write(run.join("config.toml"), "[record]\ninterval = 0.1\n").unwrap();
    std::fs::write(
        run.join("metrics.csv"),
        "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions\n0.0,1,1,,,0\n",
    )
    .unwrap();
    assert_refused(&["export", "run"], d, "no trajectory.csv");
    // A valid run exports once; a second time needs --force.
    std::fs::write(run.join("config.toml"), "[record]\ninterval = 0\n").unwrap();
    let o = swarm_cmd(d, &["export", "run"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(parquet_files(&run), ["metrics.parquet"]);
    assert_refused(&["export", "run"], d, "--force");
    let o = swarm_cmd(d, &["export", "run", "--force", "-q"])
        .output()
        .unwrap();
    assert!(o.status.success() && o.stdout.is_empty());
    // A sweep directory whose results were never tabulated.
    std::fs::create_dir(d.join("sweep")).unwrap();
    std::fs::write(d.join("sweep/sweep.toml"), "seeds = 1\n").unwrap();
    assert_refused(&["export", "sweep"], d, "without sweep.csv");
    assert!(parquet_files(&d.join("sweep")).is_empty());
}
