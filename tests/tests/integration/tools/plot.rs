//! Tests of `swarm plot`: real run directories made by the in-process engine and
//! hand-written sweep directories give PNG and SVG files of the promised pixel size and
//! labels; a directory that is neither is refused. Not for: judging how the figures look
//! (that was done by eye) or the numbers in them (they are the run's own).

use std::fs;
use std::path::{Path, PathBuf};
use swarm_model::config::{Config, Scenario};
use swarm_plot::{self as plot, PlotError, SWEEP_SIZE, TIMESERIES_SIZE, TRAJECTORIES_SIZE};
use swarm_tools::cmd::plot::{run as plot_command, PlotArgs};

/// The message of a bad-input error (exit 2); any other error fails the test.
fn bad_input(e: PlotError) -> String {
    assert!(e.is_bad_input(), "expected bad input, got {e:?}");
    e.to_string()
}

/// A run directory of `cfg` made by the in-process engine.
fn make_run(cfg: &Config) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("config.toml"), cfg.to_toml()).unwrap();
    swarm_launch::run_in_process(cfg, dir.path()).expect("run completes");
    dir
}

fn short(scenario: Scenario) -> Config {
    let mut cfg = Config::default();
    cfg.scenario = scenario;
    cfg.agents = 5;
    cfg.duration = 20.0;
    cfg
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = fs::read(path).unwrap();
    assert!(b.len() > 24, "{}: too short for a PNG", path.display());
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR", "{}: no IHDR first", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

fn svg_text(path: &Path) -> String {
    let t = fs::read_to_string(path).unwrap();
    assert!(t.starts_with("<svg"), "{}: not an SVG", path.display());
    assert!(
        t.trim_end().ends_with("</svg>"),
        "{}: unfinished SVG",
        path.display()
    );
    t
}

/// Checks `dir/<stem>.png` and `.svg` are among `files`, non-empty, of `size`, and that the
/// SVG holds every one of `labels`. Returns the SVG text.
fn check_figure(
    files: &[PathBuf],
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    labels: &[&str],
) -> String {
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    for f in [&png, &svg] {
        assert!(
            files.contains(f),
            "{} not reported in {files:?}",
            f.display()
        );
        let len = fs::metadata(f)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()))
            .len();
        assert!(len > 1000, "{}: only {len} bytes", f.display());
    }
    assert_eq!(png_size(&png), size, "{}", png.display());
    let text = svg_text(&svg);
    assert!(text.contains(&format!("width=\"{}\" height=\"{}\"", size.0, size.1)));
    for l in labels {
        assert!(text.contains(l), "{}: no label {l:?}", svg.display());
    }
    text
}

#[test]
fn flocking_run_gives_trajectories_and_timeseries() {
    let run = make_run(&short(Scenario::Flocking));
    let dir = run.path();
    let files = plot::plot_run(dir).unwrap();
    assert_eq!(files.len(), 4, "{files:?}");
    check_figure(
        &files,
        dir,
        "trajectories",
        TRAJECTORIES_SIZE,
        &[
            "x (m)",
            "y (m)",
            "arena (R = 100 m)",
            "final velocity",
            "flocking",
        ],
    );
    check_figure(
        &files,
        dir,
        "timeseries",
        TIMESERIES_SIZE,
        &[
            "ψ_scal",
            "ψ_vel (m/s)",
            "minimum distance (m)",
            "collisions (count)",
            "t (s)",
        ],
    );
}

#[test]
fn target_run_draws_target_and_its_circles() {
    let run = make_run(&short(Scenario::Target));
    let dir = run.path();
    let files = plot::plot_run(dir).unwrap();
    check_figure(
        &files,
        dir,
        "trajectories",
        TRAJECTORIES_SIZE,
        &["target", "r_trg = 6.5 m", "2·r_CoM = 24.6 m", "start area"],
    );
    let hover = make_run(&short(Scenario::Hover));
    let files = plot::plot_run(hover.path()).unwrap();
    check_figure(
        &files,
        hover.path(),
        "trajectories",
        TRAJECTORIES_SIZE,
        &["hover", "r_trg"],
    );
}

#[test]
fn run_without_trajectory_plots_the_time_series_only() {
    let mut cfg = short(Scenario::Flocking);
    cfg.record.interval = 0.0;
    let run = make_run(&cfg);
    let dir = run.path();
    assert!(!dir.join("trajectory.csv").exists());
    let files = plot::plot_run(dir).unwrap();
    assert_eq!(files.len(), 2, "{files:?}");
    check_figure(&files, dir, "timeseries", TIMESERIES_SIZE, &["ψ_scal"]);
}

#[test]
fn interrupted_metrics_line_is_tolerated_but_a_bad_line_is_not() {
    let run = make_run(&short(Scenario::Flocking));
    let dir = run.path();
    fs::remove_file(dir.join("trajectory.csv")).unwrap();
    let metrics = dir.join("metrics.csv");
    let mut text = fs::read_to_string(&metrics).unwrap();
    text.push_str("20.1,0.5,1."); // cut off mid-line, no newline
    fs::write(&metrics, &text).unwrap();
    plot::plot_run(dir).unwrap();
    let bad = text.replacen("\n0.10,", "\n0.10,oops,", 1);
    fs::write(&metrics, bad).unwrap();
    let e = bad_input(plot::plot_run(dir).unwrap_err());
    assert!(e.contains("metrics.csv") && e.contains("line 3"), "{e}");
}

const METRICS: [&str; 6] = [
    "psi_scal_mean",
    "psi_vel_mean",
    "mean_nn_dist_mean",
    "min_dist_min",
    "collisions",
    "target_reached_s",
];

/// A sweep-summary.csv over `keys` (name, values), every metric filled except
/// target_reached_s, as a flocking sweep writes it.
fn write_sweep(dir: &Path, keys: &[(&str, &[&str])]) {
    let mut header: Vec<String> = keys.iter().map(|k| k.0.to_string()).collect();
    header.extend(["runs".to_string(), "failed".to_string()]);
    for m in METRICS {
        header.push(format!("{m}_mean"));
        header.push(format!("{m}_std"));
    }
    let mut rows = vec![header.join(",")];
    let mut idx = vec![0usize; keys.len()];
    'grid: loop {
        let mut r: Vec<String> = keys
            .iter()
            .zip(&idx)
            .map(|(k, &i)| k.1[i].to_string())
            .collect();
        let h = idx.iter().sum::<usize>() as f64;
        r.extend(["3".to_string(), "0".to_string()]);
        for (j, _) in METRICS.iter().enumerate().take(5) {
            r.push(format!("{}", 0.1 * h + j as f64));
            r.push(if h == 0.0 {
                String::new()
            } else {
                "0.05".to_string()
            });
        }
        r.extend([String::new(), String::new()]);
        rows.push(r.join(","));
        for k in (0..keys.len()).rev() {
            idx[k] += 1;
            if idx[k] < keys[k].1.len() {
                continue 'grid;
            }
            idx[k] = 0;
        }
        break;
    }
    fs::write(dir.join("sweep-summary.csv"), rows.join("\n") + "\n").unwrap();
}

#[test]
fn sweep_gives_one_figure_per_metric_with_data() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    write_sweep(
        dir,
        &[
            ("flocking.friction", &["0", "10", "20", "50"]),
            ("radio.delay", &["0", "1"]),
        ],
    );
    let files = plot::plot_sweep(dir, None, None).unwrap();
    assert_eq!(files.len(), 10, "{files:?}");
    let svg = check_figure(
        &files,
        dir,
        "psi_scal_mean",
        SWEEP_SIZE,
        &[
            "psi_scal_mean",
            "ψ_scal",
            "C_frict (m²)",
            "flocking.friction",
            "t_del = 0 s",
            "t_del = 1 s",
        ],
    );
    assert!(svg.contains("against C_frict"));
    check_figure(&files, dir, "psi_vel_mean", SWEEP_SIZE, &["m/s"]);
    check_figure(&files, dir, "min_dist_min", SWEEP_SIZE, &["(m)"]);
    check_figure(&files, dir, "collisions", SWEEP_SIZE, &["count"]);
    assert!(
        !dir.join("target_reached_s.png").exists(),
        "a metric without data gets no figure"
    );
}

#[test]
fn sweep_axes_can_be_chosen_and_extra_keys_split_figures() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    write_sweep(
        dir,
        &[
            ("flocking.friction", &["0", "20"]),
            ("radio.delay", &["0", "0.5", "1"]),
            ("agents", &["10", "20"]),
            ("clock.phase", &["random"]),
        ],
    );
    let files = plot::plot_sweep(dir, None, None).unwrap();
    // 5 metrics with data × 2 values of the remaining key `agents` × (png, svg).
    assert_eq!(files.len(), 20, "{files:?}");
    let svg = check_figure(
        &files,
        dir,
        "psi_scal_mean-agents=20",
        SWEEP_SIZE,
        &["N = 20"],
    );
    assert!(
        svg.contains("clock.phase = random"),
        "fixed keys are named in the subtitle"
    );

    let files = plot::plot_sweep(dir, Some("radio.delay"), Some("agents")).unwrap();
    let svg = check_figure(
        &files,
        dir,
        "psi_vel_mean-flocking.friction=20",
        SWEEP_SIZE,
        &["t_del (s)"],
    );
    assert!(
        svg.contains("against t_del") && svg.contains("N = 10"),
        "x = t_del, lines = N"
    );

    // A non-numeric x key is drawn as categories.
    let files = plot::plot_sweep(dir, Some("clock.phase"), None).unwrap();
    assert!(!files.is_empty());

    let e = bad_input(plot::plot_sweep(dir, Some("radio.range"), None).unwrap_err());
    assert!(
        e.contains("radio.range") && e.contains("flocking.friction, radio.delay"),
        "{e}"
    );
    let e = bad_input(plot::plot_sweep(dir, Some("agents"), Some("agents")).unwrap_err());
    assert!(e.contains("--lines agents"), "{e}");
}

#[test]
fn sweep_values_with_commas_are_read_as_quoted_csv() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let csv = "target.position,runs,failed,psi_scal_mean_mean,psi_scal_mean_std\n\
               \"[100,0,0]\",2,0,0.5,0.1\n\
               \"[200,0,0]\",2,1,0.6,\n";
    fs::write(dir.join("sweep-summary.csv"), csv).unwrap();
    let files = plot::plot_sweep(dir, None, None).unwrap();
    assert_eq!(
        files.len(),
        2,
        "only the metric present gets a figure: {files:?}"
    );
    let svg = check_figure(
        &files,
        dir,
        "psi_scal_mean",
        SWEEP_SIZE,
        &["[100,0,0]", "[200,0,0]"],
    );
    assert!(
        svg.contains("1 of 4 runs failed"),
        "failures are named in the subtitle"
    );
}

#[test]
fn a_directory_that_is_neither_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    for e in [
        bad_input(plot::plot_run(dir).unwrap_err()),
        bad_input(plot::plot_sweep(dir, None, None).unwrap_err()),
    ] {
        assert!(e.contains(&dir.display().to_string()), "{e}");
        assert!(
            e.contains("sweep-summary.csv") && e.contains("config.toml"),
            "{e}"
        );
    }
    let missing = dir.join("no-such-dir");
    let e = bad_input(plot::plot_run(&missing).unwrap_err());
    assert!(e.contains("no-such-dir"), "{e}");

    // Through the command: bad input, exit code 2.
    let args = PlotArgs {
        dir: dir.to_path_buf(),
        x: None,
        lines: None,
    };
    assert!(plot_command(&args).is_err_and(|e| e.is_bad_input()));

    // A run directory is not a sweep directory, and --x is for sweeps.
    fs::write(dir.join("config.toml"), Config::default().to_toml()).unwrap();
    fs::write(
        dir.join("metrics.csv"),
        "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions\n",
    )
    .unwrap();
    assert!(bad_input(plot::plot_sweep(dir, None, None).unwrap_err()).contains("run directory"));
    let args = PlotArgs {
        dir: dir.to_path_buf(),
        x: Some("flocking.friction".into()),
        lines: None,
    };
    assert!(plot_command(&args).is_err_and(|e| e.is_bad_input()));
}
