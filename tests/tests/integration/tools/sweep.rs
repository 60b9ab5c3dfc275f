//! Tests of `swarm sweep` (`swarm_tools::cmd::sweep`): grid expansion and its errors, the
//! sweep directory and CSV schemas, independence of `--jobs`, resuming, refusing another
//! sweep's directory, and failed runs. Runs are short in-process experiments.

use std::path::{Path, PathBuf};
use swarm_e2e::process::{signal, SIGINT};
use swarm_e2e::run::swarm_bin;
use swarm_e2e::serial::serial;
use swarm_tools::cmd::sweep::{self, expand_grid, SweepArgs};
use swarm_tools::ConfigArgs;
use swarm_tools::SwarmError;

pub(super) fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// A short sweep into `out`: 10 s simulated, means over the whole run.
pub(super) fn args(out: &Path, vary: &[&str], seeds: u32, jobs: usize) -> SweepArgs {
    SweepArgs {
        cfg: ConfigArgs {
            set: strings(&["record.steady_after=0", "record.interval=1"]),
            duration: Some("10".into()),
            ..ConfigArgs::default()
        },
        vary: strings(vary),
        seeds,
        jobs: Some(jobs),
        processes: false,
        agent_cmd: Vec::new(),
        shard: None,
        list: false,
        out: Some(out.to_path_buf()),
        quiet: true,
    }
}

pub(super) fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The CSV's records, with the columns named in `drop` removed.
pub(super) fn records(path: &Path, drop: &[&str]) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).expect("csv");
    let header: Vec<String> = r
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let keep: Vec<bool> = header.iter().map(|h| !drop.contains(&h.as_str())).collect();
    let mut out = vec![header
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(h, _)| h.clone())
        .collect()];
    for rec in r.records() {
        let rec = rec.expect("record");
        out.push(
            rec.iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(f, _)| f.to_string())
                .collect(),
        );
    }
    out
}

fn column(rows: &[Vec<String>], name: &str) -> Vec<String> {
    let i = rows[0].iter().position(|h| h == name).expect("column");
    rows[1..].iter().map(|r| r[i].clone()).collect()
}

pub(super) fn bad_input(e: SwarmError) -> String {
    assert!(e.is_bad_input(), "expected bad input, got {e:?}");
    e.message()
}

#[test]
fn grid_is_the_product_in_the_given_key_order() {
    let g = expand_grid(&strings(&["flocking.friction=10,20,50", "radio.delay=0,1"])).unwrap();
    assert_eq!(g.len(), 6);
    let pairs = |f: &str, d: &str| {
        vec![
            ("flocking.friction".to_string(), f.to_string()),
            ("radio.delay".to_string(), d.to_string()),
        ]
    };
    assert_eq!(g[0], pairs("10", "0"));
    assert_eq!(g[1], pairs("10", "1"));
    assert_eq!(g[2], pairs("20", "0"));
    assert_eq!(g[5], pairs("50", "1"));

    let g = expand_grid(&strings(&["radio.delay=0,1", "flocking.friction=10,20,50"])).unwrap();
    assert_eq!(g.len(), 6);
    assert_eq!(g[1][0], ("radio.delay".to_string(), "0".to_string()));
    assert_eq!(g[1][1], ("flocking.friction".to_string(), "20".to_string()));

    // No --vary: one point, the base configuration.
    assert_eq!(expand_grid(&[]).unwrap(), vec![Vec::new()]);
    // Spaces are trimmed; arrays keep their commas.
    let g = expand_grid(&strings(&[
        "target.position = [100,0,0], [200, 0, 0]",
        "clock.phase=sync",
    ]))
    .unwrap();
    assert_eq!(g.len(), 2);
    assert_eq!(g[0][0].1, "[100,0,0]");
    assert_eq!(g[1][0].1, "[200, 0, 0]");
    assert_eq!(g[1][1], ("clock.phase".to_string(), "sync".to_string()));
}

#[test]
fn bad_grid_specs_are_refused_naming_them() {
    let err = |spec: &[&str]| bad_input(expand_grid(&strings(spec)).unwrap_err());
    let e = err(&["flocking.friction="]);
    assert!(
        e.contains("flocking.friction") && e.contains("empty"),
        "{e}"
    );
    let e = err(&["flocking.friction"]);
    assert!(
        e.contains("`flocking.friction`") && e.contains("no `=`"),
        "{e}"
    );
    let e = err(&["=1"]);
    assert!(e.contains("`=1`") && e.contains("no key"), "{e}");
    let e = err(&["flocking.frction=1,2"]);
    assert!(
        e.contains("unknown key `flocking.frction`") && e.contains("flocking.friction"),
        "{e}"
    );
    let e = err(&["flocking.friction=1,,2"]);
    assert!(e.contains("value 2 of `flocking.friction` is empty"), "{e}");
    let e = err(&["flocking.friction=1,2,1"]);
    assert!(e.contains("value `1`") && e.contains("twice"), "{e}");
    let e = err(&["radio.delay=0", "flocking.friction=1", "radio.delay=1"]);
    assert!(e.contains("`radio.delay` is varied twice"), "{e}");
    let e = err(&["target.position=[1,0,0"]);
    assert!(
        e.contains("target.position") && e.contains("unclosed"),
        "{e}"
    );
    let e = err(&["seed=1,2"]);
    assert!(e.contains("--seeds"), "{e}");
}

#[test]
fn bad_values_and_arguments_are_refused_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let e = bad_input(sweep::run(&args(&out, &["flocking.friction=10,-1"], 1, 1)).unwrap_err());
    assert!(e.contains("flocking.friction") && e.contains("-1"), "{e}");
    assert!(!out.exists(), "nothing is written for a bad grid");
    // A combination that is inconsistent although each value is valid on its own.
    let e = bad_input(
        sweep::run(&args(
            &out,
            &["clock.dt=0.01,0.5", "robot.sensor_period=0.2"],
            1,
            1,
        ))
        .unwrap_err(),
    );
    assert!(
        e.contains("clock.dt=0.5") && e.contains("sensor_period"),
        "{e}"
    );
    assert!(!out.exists());
    let e = bad_input(sweep::run(&args(&out, &["seed=1,2"], 1, 1)).unwrap_err());
    assert!(e.contains("--seeds"), "{e}");
    let e = bad_input(sweep::run(&args(&out, &["radio.delay=0"], 0, 1)).unwrap_err());
    assert!(e.contains("--seeds 0"), "{e}");
    let e = bad_input(sweep::run(&args(&out, &["radio.delay=0"], 1, 0)).unwrap_err());
    assert!(e.contains("--jobs 0"), "{e}");
    assert!(!out.exists());
}

#[test]
fn sweep_directory_and_csv_schemas() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let mut a = args(&out, &["flocking.friction=20,50", "clock.phase=sync"], 2, 2);
    a.cfg.seed = Some("7".into());
    sweep::run(&a).expect("sweep runs");

    let csv = read(&out.join("sweep.csv"));
    assert_eq!(
        csv.lines().next().unwrap(),
        "flocking.friction,clock.phase,seed,status,error,psi_scal_mean,psi_vel_mean,\
         mean_nn_dist_mean,min_dist_min,collisions,target_reached_s,sim_s,wall_s,\
         psi_scal_flocking_mean,psi_vel_flocking_mean,aoi_mean_s,aoi_p99_s,\
         vel_corr_cluster_mean,largest_cluster_frac_mean,isolated_frac_mean,\
         outside_frac_mean,outside_ever_frac,outside_dist_mean,outside_dist_max,\
         collision_ratio_mean,min_dist_mean"
    );
    let summary = read(&out.join("sweep-summary.csv"));
    assert_eq!(
        summary.lines().next().unwrap(),
        "flocking.friction,clock.phase,runs,failed,psi_scal_mean_mean,psi_scal_mean_std,\
         psi_vel_mean_mean,psi_vel_mean_std,mean_nn_dist_mean_mean,mean_nn_dist_mean_std,\
         min_dist_min_mean,min_dist_min_std,collisions_mean,collisions_std,\
         target_reached_s_mean,target_reached_s_std,psi_scal_flocking_mean_mean,\
         psi_scal_flocking_mean_std,psi_vel_flocking_mean_mean,psi_vel_flocking_mean_std,\
         aoi_mean_s_mean,aoi_mean_s_std,aoi_p99_s_mean,aoi_p99_s_std,\
         vel_corr_cluster_mean_mean,vel_corr_cluster_mean_std,\
         largest_cluster_frac_mean_mean,largest_cluster_frac_mean_std,\
         isolated_frac_mean_mean,isolated_frac_mean_std,outside_frac_mean_mean,\
         outside_frac_mean_std,outside_ever_frac_mean,outside_ever_frac_std,\
         outside_dist_mean_mean,outside_dist_mean_std,outside_dist_max_mean,\
         outside_dist_max_std,collision_ratio_mean_mean,collision_ratio_mean_std,\
         min_dist_mean_mean,min_dist_mean_std"
    );

    // Rows in grid order, then seed; seeds are base + s.
    let rows = records(&out.join("sweep.csv"), &[]);
    assert_eq!(rows.len(), 1 + 4);
    assert_eq!(
        column(&rows, "flocking.friction"),
        strings(&["20", "20", "50", "50"])
    );
    assert_eq!(column(&rows, "seed"), strings(&["7", "8", "7", "8"]));
    assert_eq!(column(&rows, "status"), vec!["completed"; 4]);
    assert_eq!(column(&rows, "error"), vec![""; 4]);
    assert_eq!(column(&rows, "target_reached_s"), vec![""; 4]);
    assert_eq!(column(&rows, "sim_s"), vec!["10"; 4]);
    for v in column(&rows, "psi_scal_mean") {
        let x: f64 = v.parse().expect("a number");
        assert!((-1.0..=1.0).contains(&x), "{x}");
    }

    // One run directory per run, each an ordinary run of its own configuration.
    for (f, seed) in [("20", 7), ("20", 8), ("50", 7), ("50", 8)] {
        let run = out
            .join(format!("flocking.friction={f},clock.phase=sync"))
            .join(format!("seed={seed}"));
        let s: serde_json::Value = serde_json::from_str(&read(&run.join("summary.json"))).unwrap();
        assert_eq!(s["status"], "completed");
        assert_eq!(s["seed"], seed);
        // The CSV holds the very numbers of summary.json, not ones a parse rounded.
        let text = read(&run.join("summary.json"));
        let row = rows
            .iter()
            .position(|r| r[0] == f && r[2] == seed.to_string())
            .unwrap();
        for (i, key) in rows[0].iter().enumerate().skip(5) {
            // aoi_<stat>_s is <stat> of the age_of_information_s object.
            let (from, name) = match key.strip_prefix("aoi_").and_then(|k| k.strip_suffix("_s")) {
                Some(stat) => (text.find("\"age_of_information_s\"").unwrap(), stat),
                None => (0, key.as_str()),
            };
            let at = from + text[from..].find(&format!("\"{name}\": ")).unwrap() + name.len() + 4;
            let raw = text[at..].split([',', '\n']).next().unwrap();
            let csv = &rows[row][i];
            if raw == "null" {
                assert_eq!(csv, "", "{key}");
            } else {
                assert_eq!(csv.parse::<f64>(), raw.parse::<f64>(), "{key}");
            }
        }
        let cfg = swarm_model::Config::from_toml(&read(&run.join("config.toml"))).unwrap();
        assert_eq!(cfg.flocking.friction, f.parse::<f64>().unwrap());
        assert_eq!(cfg.seed, seed);
        assert_eq!(cfg.duration, 10.0);
    }

    // The summary: means over the seeds, sample standard deviation.
    let sum = records(&out.join("sweep-summary.csv"), &[]);
    assert_eq!(sum.len(), 1 + 2);
    assert_eq!(column(&sum, "runs"), strings(&["2", "2"]));
    assert_eq!(column(&sum, "failed"), strings(&["0", "0"]));
    assert_eq!(column(&sum, "target_reached_s_mean"), strings(&["", ""]));
    let psi: Vec<f64> = column(&rows, "psi_scal_mean")
        .iter()
        .map(|v| v.parse().unwrap())
        .collect();
    let mean: f64 = column(&sum, "psi_scal_mean_mean")[0].parse().unwrap();
    let std: f64 = column(&sum, "psi_scal_mean_std")[0].parse().unwrap();
    let m = (psi[0] + psi[1]) / 2.0;
    assert!((mean - m).abs() < 1e-12);
    let s = (((psi[0] - m).powi(2) + (psi[1] - m).powi(2)) / 1.0).sqrt();
    assert!((std - s).abs() < 1e-12, "{std} vs {s}");

    // sweep.toml tells what the sweep was.
    let toml = read(&out.join("sweep.toml"));
    assert!(toml.contains("seeds = 2"), "{toml}");
    assert!(toml.contains("flocking.friction"), "{toml}");
    assert!(toml.contains("[base]"), "{toml}");
}

#[test]
fn results_do_not_depend_on_jobs() {
    let tmp = tempfile::tempdir().unwrap();
    let (one, two) = (tmp.path().join("j1"), tmp.path().join("j2"));
    let vary = ["flocking.friction=0,100", "radio.delay=0,1"];
    sweep::run(&args(&one, &vary, 2, 1)).expect("jobs 1");
    sweep::run(&args(&two, &vary, 2, 2)).expect("jobs 2");
    let a = records(&one.join("sweep.csv"), &["wall_s"]);
    assert_eq!(a.len(), 1 + 8);
    assert_eq!(a, records(&two.join("sweep.csv"), &["wall_s"]));
    assert_eq!(
        read(&one.join("sweep-summary.csv")),
        read(&two.join("sweep-summary.csv"))
    );
}

#[test]
fn the_controller_is_a_grid_key() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let e =
        bad_input(sweep::run(&args(&out, &["agent.controller=paper,vicsek"], 1, 1)).unwrap_err());
    assert!(
        e.contains("agent.controller") && e.contains("vicsek") && e.contains("boids"),
        "{e}"
    );
    assert!(!out.exists());
    sweep::run(&args(
        &out,
        &["agent.controller=paper,flocking,boids"],
        1,
        1,
    ))
    .expect("sweep");
    let rows = records(&out.join("sweep.csv"), &["wall_s", "speedup"]);
    assert_eq!(
        column(&rows, "agent.controller"),
        ["paper", "flocking", "boids"]
    );
    // In scenario flocking `paper` is `flocking`: the same results; `boids` is another
    // controller.
    assert_eq!(rows[1][1..], rows[2][1..]);
    assert_ne!(rows[1][1..], rows[3][1..]);
}

fn run_dirs(out: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for p in std::fs::read_dir(out).unwrap() {
        let p = p.unwrap().path();
        if p.is_dir() {
            for r in std::fs::read_dir(&p).unwrap() {
                v.push(r.unwrap().path());
            }
        }
    }
    v.sort();
    v
}

#[test]
fn resume_reruns_only_unfinished_runs_and_gives_the_same_csvs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let a = args(&out, &["flocking.friction=20,50"], 2, 2);
    sweep::run(&a).expect("first sweep");
    let before = read(&out.join("sweep.csv"));
    let before_summary = read(&out.join("sweep-summary.csv"));
    let dirs = run_dirs(&out);
    assert_eq!(dirs.len(), 4);
    for d in &dirs {
        std::fs::write(d.join("marker"), "").unwrap();
    }
    // One run gone, one left as if interrupted.
    let gone = out.join("flocking.friction=20/seed=2");
    let partial = out.join("flocking.friction=50/seed=1");
    std::fs::remove_dir_all(&gone).unwrap();
    let s = read(&partial.join("summary.json")).replace("\"completed\"", "\"interrupted\"");
    std::fs::write(partial.join("summary.json"), s).unwrap();

    sweep::run(&a).expect("resumed sweep");
    for d in &dirs {
        let s: serde_json::Value = serde_json::from_str(&read(&d.join("summary.json"))).unwrap();
        assert_eq!(s["status"], "completed", "{}", d.display());
        let rerun = *d == gone || *d == partial;
        assert_eq!(d.join("marker").exists(), !rerun, "{}", d.display());
    }
    let after = read(&out.join("sweep.csv"));
    assert_eq!(
        records(&out.join("sweep.csv"), &["wall_s"]),
        {
            std::fs::write(tmp.path().join("before.csv"), &before).unwrap();
            records(&tmp.path().join("before.csv"), &["wall_s"])
        },
        "{before}\n{after}"
    );
    // Skipped runs keep their own wall times.
    let (b, a2) = (
        records(&tmp.path().join("before.csv"), &[]),
        records(&out.join("sweep.csv"), &[]),
    );
    assert_eq!(b[1], a2[1], "flocking.friction=20 seed=1 was skipped");
    assert_eq!(read(&out.join("sweep-summary.csv")), before_summary);

    // A third run has nothing to do and changes nothing.
    sweep::run(&a).expect("nothing to do");
    assert_eq!(read(&out.join("sweep.csv")), after);
}

#[test]
fn a_directory_of_another_sweep_or_files_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    sweep::run(&args(&out, &["radio.delay=0"], 1, 1)).expect("sweep");
    let toml = read(&out.join("sweep.toml"));

    let e = bad_input(sweep::run(&args(&out, &["radio.delay=0"], 2, 1)).unwrap_err());
    assert!(
        e.contains("different sweep") && e.contains("--seeds"),
        "{e}"
    );
    let e = bad_input(sweep::run(&args(&out, &["radio.delay=0,1"], 1, 1)).unwrap_err());
    assert!(e.contains("different sweep") && e.contains("grid"), "{e}");
    let mut other = args(&out, &["radio.delay=0"], 1, 1);
    other.cfg.agents = Some("5".into());
    let e = bad_input(sweep::run(&other).unwrap_err());
    assert!(
        e.contains("different sweep") && e.contains("base configuration"),
        "{e}"
    );
    assert_eq!(read(&out.join("sweep.toml")), toml, "sweep.toml is kept");

    let full = tmp.path().join("full");
    std::fs::create_dir(&full).unwrap();
    std::fs::write(full.join("notes.txt"), "mine").unwrap();
    let e = bad_input(sweep::run(&args(&full, &["radio.delay=0"], 1, 1)).unwrap_err());
    assert!(e.contains("not empty") && e.contains("sweep.toml"), "{e}");

    std::fs::write(out.join("sweep.toml"), "this is = not [a sweep").unwrap();
    let e = bad_input(sweep::run(&args(&out, &["radio.delay=0"], 1, 1)).unwrap_err());
    assert!(e.contains("sweep.toml"), "{e}");
}

/// `init.size = 1` is a valid value, but 10 agents cannot start r0/2 = 4 m apart in a
/// 1 m square: `engine::run` fails with the InitError (as bad input) for every seed.
#[test]
fn failed_runs_are_reported_and_kept_out_of_the_means() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let a = args(&out, &["init.size=1,35"], 2, 2);
    let e = sweep::run(&a).unwrap_err();
    assert!(matches!(e, SwarmError::Failed(_)), "{e:?}");
    assert_eq!(e.exit_code(), std::process::ExitCode::from(1));
    assert!(e.to_string().contains("2 of 4 runs failed"), "{e}");

    let rows = records(&out.join("sweep.csv"), &[]);
    assert_eq!(rows.len(), 1 + 4);
    assert_eq!(
        column(&rows, "status"),
        strings(&["failed", "failed", "completed", "completed"])
    );
    let errors = column(&rows, "error");
    assert!(
        errors[0].contains("cannot place 10 agents"),
        "{}",
        errors[0]
    );
    assert_eq!(errors[2], "");
    assert_eq!(column(&rows, "psi_scal_mean")[0], "");
    assert_eq!(column(&rows, "collisions")[1], "");
    assert_ne!(column(&rows, "wall_s")[0], "");

    let sum = records(&out.join("sweep-summary.csv"), &[]);
    assert_eq!(column(&sum, "init.size"), strings(&["1", "35"]));
    assert_eq!(column(&sum, "runs"), strings(&["2", "2"]));
    assert_eq!(column(&sum, "failed"), strings(&["2", "0"]));
    assert_eq!(column(&sum, "psi_scal_mean_mean")[0], "");
    assert_eq!(column(&sum, "psi_scal_mean_std")[0], "");
    assert_eq!(column(&sum, "collisions_mean")[0], "");
    assert_ne!(column(&sum, "psi_scal_mean_mean")[1], "");
    assert_ne!(column(&sum, "collisions_mean")[1], "");

    // Failed runs are tried again on resume; completed ones are not.
    let ok = out.join("init.size=35/seed=1");
    std::fs::write(ok.join("marker"), "").unwrap();
    assert!(sweep::run(&a).is_err());
    assert!(ok.join("marker").exists());
}

#[test]
fn one_value_without_vary_and_odd_values_make_valid_directory_names() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let mut a = args(&out, &[], 1, 1);
    a.cfg.duration = Some("2".into());
    sweep::run(&a).expect("a sweep of seeds only");
    assert!(out.join("base/seed=1/summary.json").exists());
    let rows = records(&out.join("sweep.csv"), &[]);
    assert_eq!(rows[0][0], "seed");

    let out = tmp.path().join("sw2");
    let mut a = args(
        &out,
        &["target.position=[100,0,0],[100.5,0,0]", "scenario=target"],
        1,
        1,
    );
    a.cfg.duration = Some("2".into());
    sweep::run(&a).expect("array values");
    assert!(out
        .join("target.position=_100_0_0_,scenario=target/seed=1/summary.json")
        .exists());
    assert!(out
        .join("target.position=_100.5_0_0_,scenario=target/seed=1/summary.json")
        .exists());
    let rows = records(&out.join("sweep.csv"), &[]);
    assert_eq!(column(&rows, "target.position")[1], "[100.5,0,0]");
}

// The `swarm sweep` command itself: exit codes, `--processes`, Ctrl-C.

pub(super) fn swarm(cwd: &Path, args: &[&str]) -> std::process::Command {
    let mut c = std::process::Command::new(swarm_bin());
    c.args(args)
        .current_dir(cwd)
        .env("SWARM_NAMESPACE", "sweept")
        .stdin(std::process::Stdio::null());
    c
}

pub(super) const SHORT: &[&str] = &["--duration", "10", "--set", "record.steady_after=0", "-q"];

#[test]
fn the_command_exits_2_for_bad_input_and_1_for_failed_runs() {
    let _g = serial();
    let tmp = tempfile::tempdir().unwrap();
    let out = swarm(
        tmp.path(),
        &["sweep", "--vary", "flocking.friction=1,-5", "--seeds", "1"],
    )
    .output()
    .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("flocking.friction") && err.contains("-5"),
        "{err}"
    );
    assert!(!tmp.path().join("runs").exists(), "nothing written");

    let mut a = vec!["sweep", "--vary", "init.size=1,35", "--seeds", "1"];
    a.extend(SHORT);
    let out = swarm(tmp.path(), &a).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("init.size=1/seed=1 failed") && err.contains("cannot place"),
        "{err}"
    );
    let dirs: Vec<_> = std::fs::read_dir(tmp.path().join("runs"))
        .unwrap()
        .collect();
    assert_eq!(
        dirs.len(),
        1,
        "the default directory runs/<timestamp>-sweep"
    );
    let dir = dirs[0].as_ref().unwrap().path();
    assert!(
        dir.to_string_lossy().ends_with("-sweep"),
        "{}",
        dir.display()
    );
    assert!(dir.join("sweep-summary.csv").exists());
}

/// The multi-process emulator in lockstep is bit for bit the in-process engine, so a
/// sweep with `--processes` gives the same CSVs but for wall times.
#[test]
fn processes_give_the_same_results_as_in_process() {
    let _g = serial();
    let tmp = tempfile::tempdir().unwrap();
    let common = [
        "sweep",
        "--vary",
        "flocking.friction=20,100",
        "--seeds",
        "2",
    ];
    let mut a: Vec<&str> = common.to_vec();
    a.extend(SHORT);
    a.extend(["--processes", "--out", "p"]);
    let out = swarm(tmp.path(), &a).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut a: Vec<&str> = common.to_vec();
    a.extend(SHORT);
    a.extend(["--out", "i"]);
    let out = swarm(tmp.path(), &a).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The summaries (and hence both CSVs, but for wall time) are identical too: the
    // supervisor reads the world's report with serde_json's exact float parser.
    for (name, drop) in [
        ("sweep.csv", &["wall_s"][..]),
        ("sweep-summary.csv", &[][..]),
    ] {
        let p = records(&tmp.path().join("p").join(name), drop);
        let i = records(&tmp.path().join("i").join(name), drop);
        assert_eq!(p.len(), if name == "sweep.csv" { 1 + 4 } else { 1 + 2 });
        assert_eq!(p, i, "{name}");
    }
    for d in [
        "flocking.friction=20/seed=1",
        "flocking.friction=100/seed=2",
    ] {
        let (p, i) = (tmp.path().join("p").join(d), tmp.path().join("i").join(d));
        assert_eq!(
            read(&p.join("trajectory.csv")),
            read(&i.join("trajectory.csv"))
        );
        assert_eq!(read(&p.join("metrics.csv")), read(&i.join("metrics.csv")));
    }
    let s: serde_json::Value = serde_json::from_str(&read(
        &tmp.path()
            .join("p/flocking.friction=20/seed=1/summary.json"),
    ))
    .unwrap();
    assert_eq!(s["engine"], "lockstep");
}

/// Ctrl-C stops scheduling, writes the CSVs of what finished and exits 130; the same
/// command then resumes with the runs that did not finish.
#[test]
fn ctrl_c_keeps_what_finished_and_the_same_command_resumes() {
    let _g = serial();
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "--seeds",
        "6",
        "--jobs",
        "1",
        "--duration",
        "600",
        "--agents",
        "50",
        "--set",
        "init.size=80",
        "--set",
        "flocking.arena_size=230",
        "--out",
        "c",
        "-q",
    ];
    let child = swarm(tmp.path(), &args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let first = tmp.path().join("c/base/seed=1/summary.json");
    let t0 = std::time::Instant::now();
    while !first.exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert!(first.exists(), "the first run finished");
    signal(child.id(), SIGINT);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
    let rows = records(&tmp.path().join("c/sweep.csv"), &[]);
    let done = rows.len() - 1;
    assert!((1..6).contains(&done), "{done} runs finished");
    assert!(column(&rows, "status").iter().all(|s| s == "completed"));
    std::fs::write(tmp.path().join("c/base/seed=1/marker"), "").unwrap();

    let out = swarm(tmp.path(), &args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = records(&tmp.path().join("c/sweep.csv"), &[]);
    assert_eq!(
        column(&rows, "seed"),
        strings(&["1", "2", "3", "4", "5", "6"])
    );
    assert!(
        tmp.path().join("c/base/seed=1/marker").exists(),
        "not run again"
    );
}
