//! Tests of `swarm export` (`swarm_tools::cmd::export`): real run directories of the
//! in-process engine, 3D and 2D, read back from Parquet give the CSVs' values bit for bit
//! (f64 bit patterns), a 2D run has no z columns, the configuration and the summary ride
//! in the file metadata; a real sweep gives one row per run with the varied keys as typed
//! columns and every run's metrics rows; existing files are kept without `--force`.

use std::fs;
use std::path::Path;
use swarm_model::config::Config;
use swarm_rundir::columnar::{
    self, Values, CONFIG_KEY, PROVENANCE_KEY, RUN_ID, SUMMARY_KEY, SWEEP_KEY,
};
use swarm_rundir::sweep::SweepRuns;
use swarm_rundir::{metrics, trajectory, MetricsRow, Summary, TrajectoryRow, METRICS};
use swarm_tools::cmd::export::{self, ExportArgs};
use swarm_tools::cmd::sweep::{self, SweepArgs};
use swarm_tools::{ConfigArgs, SwarmError};

fn bad_input(e: SwarmError) -> String {
    assert!(e.is_bad_input(), "expected bad input, got {e:?}");
    e.message()
}

fn args(dir: &Path) -> ExportArgs {
    ExportArgs {
        dir: dir.to_path_buf(),
        out: None,
        force: false,
        quiet: true,
    }
}

/// A run directory of `cfg` made by the in-process engine.
fn make_run(cfg: &Config) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("config.toml"), cfg.to_toml()).unwrap();
    swarm_launch::run_in_process(cfg, dir.path()).expect("run completes");
    dir
}

fn short(dims: u32) -> Config {
    let mut cfg = Config::default();
    cfg.agents = 6;
    cfg.duration = 30.0;
    cfg.space.dims = dims;
    cfg.record.steady_after = 0.0;
    cfg
}

fn traj_bits(r: &TrajectoryRow) -> (u64, u32, [u64; 6]) {
    let b = |x: f64| x.to_bits();
    (
        b(r.t),
        r.agent,
        [
            b(r.pos[0]),
            b(r.pos[1]),
            b(r.pos[2]),
            b(r.vel[0]),
            b(r.vel[1]),
            b(r.vel[2]),
        ],
    )
}

type MetricsBits = (u64, u64, u64, Option<u64>, Option<u64>, u64);

fn metrics_bits(r: &MetricsRow) -> MetricsBits {
    (
        r.t.to_bits(),
        r.psi_scal.to_bits(),
        r.psi_vel.to_bits(),
        r.min_dist.map(f64::to_bits),
        r.mean_nn_dist.map(f64::to_bits),
        r.collisions,
    )
}

/// Exports the run in `dir` and checks both files against its CSVs, bit for bit, and
/// their metadata; returns the trajectory's column names.
fn export_and_compare(dir: &Path) -> Vec<String> {
    export::run(&args(dir)).expect("export");
    let csv_traj = trajectory::read(&dir.join("trajectory.csv")).unwrap();
    let (pq_traj, meta) = columnar::read_trajectory(&dir.join("trajectory.parquet")).unwrap();
    assert!(csv_traj.len() > 1000, "{} rows", csv_traj.len());
    assert_eq!(pq_traj.len(), csv_traj.len());
    for (i, (a, b)) in pq_traj.iter().zip(&csv_traj).enumerate() {
        assert_eq!(traj_bits(a), traj_bits(b), "trajectory row {i}");
    }
    let config = fs::read_to_string(dir.join("config.toml")).unwrap();
    let summary = fs::read_to_string(dir.join("summary.json")).unwrap();
    let get = |m: &[(String, String)], k: &str| {
        m.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone())
    };
    assert_eq!(get(&meta, CONFIG_KEY).as_deref(), Some(config.as_str()));
    assert_eq!(get(&meta, SUMMARY_KEY).as_deref(), Some(summary.as_str()));
    // The provenance is the summary's own object, when it has one.
    let json: serde_json::Value = serde_json::from_str(&summary).unwrap();
    match json.get("provenance") {
        Some(p) => {
            let back: serde_json::Value =
                serde_json::from_str(&get(&meta, PROVENANCE_KEY).expect("provenance")).unwrap();
            assert_eq!(&back, p);
        }
        None => assert_eq!(get(&meta, PROVENANCE_KEY), None),
    }

    let csv_m = metrics::read(&dir.join("metrics.csv")).unwrap();
    let (pq_m, meta_m) = columnar::read_metrics(&dir.join("metrics.parquet")).unwrap();
    assert_eq!(pq_m.len(), csv_m.len());
    for (i, (a, b)) in pq_m.iter().zip(&csv_m).enumerate() {
        assert_eq!(metrics_bits(a), metrics_bits(b), "metrics row {i}");
    }
    assert_eq!(meta_m, meta);
    columnar::read_table(&dir.join("trajectory.parquet"))
        .unwrap()
        .columns
        .into_iter()
        .map(|c| c.name)
        .collect()
}

#[test]
fn a_3d_run_reads_back_bit_for_bit_with_its_z_columns() {
    let run = make_run(&short(3));
    let cols = export_and_compare(run.path());
    assert_eq!(cols, ["t", "agent", "x", "y", "z", "vx", "vy", "vz"]);
    // Some z really moves, so the comparison covered it.
    let rows = trajectory::read(&run.path().join("trajectory.csv")).unwrap();
    assert!(rows.iter().any(|r| r.pos[2] != 0.0 && r.vel[2] != 0.0));
}

#[test]
fn a_2d_run_reads_back_bit_for_bit_without_z_columns() {
    let run = make_run(&short(2));
    let cols = export_and_compare(run.path());
    assert_eq!(cols, ["t", "agent", "x", "y", "vx", "vy"]);
}

#[test]
fn existing_files_are_kept_without_force_and_out_writes_elsewhere() {
    let mut cfg = short(2);
    cfg.duration = 5.0;
    let run = make_run(&cfg);
    export::run(&args(run.path())).unwrap();
    let before = fs::read(run.path().join("metrics.parquet")).unwrap();
    let e = bad_input(export::run(&args(run.path())).unwrap_err());
    assert!(
        e.contains("trajectory.parquet exists") && e.contains("--force"),
        "{e}"
    );
    let mut a = args(run.path());
    a.force = true;
    export::run(&a).unwrap();
    // The same input gives the same file.
    assert_eq!(
        fs::read(run.path().join("metrics.parquet")).unwrap(),
        before
    );
    let out = tempfile::tempdir().unwrap();
    let mut a = args(run.path());
    a.out = Some(out.path().join("new"));
    export::run(&a).unwrap();
    assert_eq!(
        fs::read(out.path().join("new/metrics.parquet")).unwrap(),
        before
    );
    assert!(out.path().join("new/trajectory.parquet").is_file());
    let leftovers: Vec<_> = fs::read_dir(run.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_malformed_or_missing_csv_is_bad_input_and_writes_nothing() {
    let mut cfg = short(2);
    cfg.duration = 5.0;
    let run = make_run(&cfg);
    let p = run.path().join("trajectory.csv");
    let mut text = fs::read_to_string(&p).unwrap();
    text = text.replacen("\n0.10,3,", "\n0.10,three,", 1);
    fs::write(&p, &text).unwrap();
    let e = bad_input(export::run(&args(run.path())).unwrap_err());
    assert!(
        e.contains("trajectory.csv") && e.contains("agent \"three\""),
        "{e}"
    );
    assert!(!run.path().join("trajectory.parquet").exists());
    assert!(!run.path().join("metrics.parquet").exists());
    fs::remove_file(&p).unwrap();
    let e = bad_input(export::run(&args(run.path())).unwrap_err());
    assert!(
        e.contains("no trajectory.csv") && e.contains("record.interval"),
        "{e}"
    );
    fs::remove_file(run.path().join("metrics.csv")).unwrap();
    let e = bad_input(export::run(&args(run.path())).unwrap_err());
    assert!(e.contains("no metrics.csv"), "{e}");
    let empty = tempfile::tempdir().unwrap();
    let e = bad_input(export::run(&args(empty.path())).unwrap_err());
    assert!(e.contains("neither a run nor a sweep directory"), "{e}");
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn a_sweep_gives_typed_key_columns_and_every_runs_metrics() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("sweep");
    let sweep_args = SweepArgs {
        cfg: ConfigArgs {
            set: strings(&["record.steady_after=0", "record.interval=1"]),
            duration: Some("8".into()),
            agents: Some("3".into()),
            ..ConfigArgs::default()
        },
        vary: strings(&[
            "flocking.friction=0,20",
            "agents=3,4",
            "clock.phase=sync,random",
        ]),
        seeds: 2,
        jobs: Some(2),
        processes: false,
        agent_cmd: Vec::new(),
        shard: None,
        list: false,
        out: Some(dir.clone()),
        quiet: true,
    };
    sweep::run(&sweep_args).expect("sweep");
    export::run(&args(&dir)).expect("export");

    let runs = columnar::read_table(&dir.join("runs.parquet")).unwrap();
    let csv = SweepRuns::read(&dir.join("sweep.csv")).unwrap();
    assert_eq!(runs.rows(), 16);
    assert_eq!(runs.rows(), csv.rows.len());
    let names: Vec<&str> = runs.columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names[..7],
        [
            RUN_ID,
            "flocking.friction",
            "agents",
            "clock.phase",
            "seed",
            "status",
            "error"
        ]
    );
    assert_eq!(names[7..], METRICS.map(|m| m.key));
    let sweep_toml = fs::read_to_string(dir.join("sweep.toml")).unwrap();
    assert_eq!(runs.meta(SWEEP_KEY), Some(sweep_toml.as_str()));
    // Typed as the keys are: a float, an integer and a string column, in grid order.
    let Some(Values::F64(friction)) = runs.column("flocking.friction") else {
        panic!(
            "flocking.friction is not f64: {:?}",
            runs.column("flocking.friction")
        )
    };
    let Some(Values::I64(agents)) = runs.column("agents") else {
        panic!("agents is not i64")
    };
    let Some(Values::Str(phase)) = runs.column("clock.phase") else {
        panic!("clock.phase is not a string")
    };
    let Some(Values::I64(seed)) = runs.column("seed") else {
        panic!("seed is not i64")
    };
    let Some(Values::Str(ids)) = runs.column(RUN_ID) else {
        panic!("run is not a string")
    };
    assert_eq!(friction[..4], [0.0; 4]);
    assert_eq!(friction[8..12], [20.0; 4]);
    assert_eq!(agents[..8], [3, 3, 3, 3, 4, 4, 4, 4]);
    assert_eq!(phase[..4], ["sync", "sync", "random", "random"]);
    assert_eq!(seed[..4], [1, 2, 1, 2]);
    for (i, row) in csv.rows.iter().enumerate() {
        assert_eq!(row.seed as i64, seed[i]);
        assert_eq!(row.values[2], phase[i]);
        let s = Summary::read(&dir.join(&ids[i])).unwrap();
        assert_eq!((s.seed, s.agents as i64), (row.seed, agents[i]));
        for (k, m) in METRICS.iter().enumerate() {
            let Some(Values::OptF64(col)) = runs.column(m.key) else {
                panic!("{} is not a nullable f64", m.key)
            };
            assert_eq!(
                col[i].map(f64::to_bits),
                s.metric(k).map(f64::to_bits),
                "{} of {}",
                m.key,
                ids[i]
            );
        }
    }

    let all = columnar::read_table(&dir.join("metrics.parquet")).unwrap();
    assert_eq!(all.meta(SWEEP_KEY), Some(sweep_toml.as_str()));
    let rows = columnar::metrics_rows(&dir.join("metrics.parquet"), &all).unwrap();
    let Some(Values::Str(run_of)) = all.column(RUN_ID) else {
        panic!("no run column")
    };
    let Some(Values::F64(friction_of)) = all.column("flocking.friction") else {
        panic!("no typed friction column")
    };
    let mut at = 0;
    for (i, id) in ids.iter().enumerate() {
        let csv_rows = metrics::read(&dir.join(id).join("metrics.csv")).unwrap();
        assert_eq!(csv_rows.len(), 9, "{id}");
        for r in &csv_rows {
            assert_eq!(&run_of[at], id);
            assert_eq!(friction_of[at].to_bits(), friction[i].to_bits());
            assert_eq!(metrics_bits(&rows[at]), metrics_bits(r), "{id}");
            at += 1;
        }
    }
    assert_eq!(at, rows.len());

    // A sweep whose sweep.csv names a run that is not there is refused.
    fs::remove_dir_all(dir.join(&ids[5])).unwrap();
    let mut a = args(&dir);
    a.force = true;
    let e = bad_input(export::run(&a).unwrap_err());
    assert!(
        e.contains("sweep.csv line 7") && e.contains("no run directory"),
        "{e}"
    );
}

#[test]
fn the_summarys_provenance_object_rides_as_its_own_metadata_key() {
    let run = make_run(&short(2));
    let p = run.path().join("summary.json");
    let mut json: serde_json::Value = serde_json::from_slice(&fs::read(&p).unwrap()).unwrap();
    let provenance = serde_json::json!({
        "version": "0.1.0",
        "git_commit": "abc123",
        "dirty": false,
        "host": "node-7",
        "started": "2026-12-17T12:00:00Z",
    });
    json["provenance"] = provenance.clone();
    let text = serde_json::to_string_pretty(&json).unwrap() + "\n";
    fs::write(&p, &text).unwrap();
    let cols = export_and_compare(run.path());
    assert_eq!(cols.len(), 6);
    let t = columnar::read_table(&run.path().join("metrics.parquet")).unwrap();
    let back: serde_json::Value =
        serde_json::from_str(t.meta(PROVENANCE_KEY).expect("provenance")).unwrap();
    assert_eq!(back, provenance);
    assert_eq!(t.meta(SUMMARY_KEY), Some(text.as_str()));
}
