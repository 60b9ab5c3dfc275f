//! `swarm sweep`: one experiment per point of a parameter grid and per seed, run in
//! parallel in-process (or with `--processes`, as multi-process `swarm run` children),
//! into one sweep directory that can be resumed and read later:
//!
//! * `sweep.toml`: the base resolved configuration, the grid (`--vary`) and `--seeds`;
//!   a rerun with the same `--out` must describe the same sweep;
//! * `<point>/seed=<seed>/`: one ordinary run directory per run (DESIGN §7), where
//!   `<point>` is `key=value,key=value` in `--vary` order (characters other than
//!   letters, digits and `.+-_` become `_`; `base` when nothing is varied);
//! * `sweep.csv`: one row per finished run, `sweep-summary.csv`: one row per grid
//!   point, both in grid order (the first `--vary` varies slowest), then seed, whatever
//!   `--jobs` is.
//!
//! Run `s` (0-based) of every point uses seed `base seed + s`. A run whose directory
//! holds a `summary.json` with status `completed` (and the run's own `config.toml`) is
//! not run again. Not for: running one experiment (see `engine` and `supervisor`) or
//! plotting the results.

use crate::config_args::ConfigArgs;
use crate::error::{Result, SwarmError};
use crate::launch::engine;
use crate::rundir;
use anyhow::{anyhow, Context};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use swarm_common::config::KEYS;
use swarm_common::signals;
use swarm_common::Config;

/// `swarm sweep`: run a grid of experiments over several seeds.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Vary one key over values, e.g. --vary flocking.friction=10,20,50 (repeatable; the
    /// grid is the product, the first --vary varies slowest). Arrays keep their commas:
    /// --vary target.position=[100,0,0],[200,0,0].
    #[arg(long = "vary", value_name = "KEY=V1,V2,...")]
    pub vary: Vec<String>,
    /// Runs per grid point; run s (0-based) uses seed = base seed + s.
    #[arg(long)]
    pub seeds: u32,
    /// Runs at a time (default: the number of cores in-process, 1 with --processes).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run each experiment as a multi-process `swarm run` instead of in-process.
    #[arg(long)]
    pub processes: bool,
    /// Sweep directory (default runs/<timestamp>-sweep); rerun with the same one to resume.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The metrics of `sweep.csv` that are averaged in `sweep-summary.csv` (new ones are
/// appended, so that readers of the older columns keep working).
const METRICS: [&str; 10] = [
    "psi_scal_mean",
    "psi_vel_mean",
    "mean_nn_dist_mean",
    "min_dist_min",
    "collisions",
    "target_reached_s",
    "psi_scal_flocking_mean",
    "psi_vel_flocking_mean",
    "aoi_mean_s",
    "aoi_p99_s",
];

/// A run directory name longer than this is replaced by `point-<index>`.
const MAX_NAME: usize = 200;

/// Splits one `--vary key=v1,v2,...` into its key and values. Commas inside `[...]`,
/// `{...}` or quotes do not split.
fn parse_vary(spec: &str) -> std::result::Result<(String, Vec<String>), String> {
    let usage = "expected key=v1,v2,..., e.g. --vary flocking.friction=10,20,50";
    let Some((key, list)) = spec.split_once('=') else {
        return Err(format!("bad --vary `{spec}`: no `=`; {usage}"));
    };
    let key = key.trim();
    if key.is_empty() {
        return Err(format!("bad --vary `{spec}`: no key before `=`; {usage}"));
    }
    if key == "seed" {
        return Err(format!(
            "bad --vary `{spec}`: the seed is not a grid key; use --seeds K (run s of every point uses seed = base seed + s, the base seed set with --seed)"
        ));
    }
    if !KEYS.iter().any(|s| s.key == key) {
        let valid: Vec<&str> = KEYS
            .iter()
            .map(|s| s.key)
            .filter(|k| *k != "seed")
            .collect();
        return Err(format!(
            "bad --vary `{spec}`: unknown key `{key}`; valid keys: {}",
            valid.join(", ")
        ));
    }
    let mut values = Vec::new();
    let mut depth = 0i64;
    let mut quote: Option<char> = None;
    let mut cur = String::new();
    for c in list.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                values.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        if depth < 0 {
            return Err(format!(
                "bad --vary `{spec}`: unbalanced `]` or `}}` in the values of `{key}`"
            ));
        }
        cur.push(c);
    }
    if quote.is_some() || depth != 0 {
        return Err(format!(
            "bad --vary `{spec}`: unclosed quote or bracket in the values of `{key}`"
        ));
    }
    values.push(cur);
    let values: Vec<String> = values.into_iter().map(|v| v.trim().to_string()).collect();
    if let Some(i) = values.iter().position(String::is_empty) {
        return Err(format!(
            "bad --vary `{spec}`: value {} of `{key}` is empty; {usage}",
            i + 1
        ));
    }
    for (i, v) in values.iter().enumerate() {
        if values[..i].contains(v) {
            return Err(format!(
                "bad --vary `{spec}`: value `{v}` of `{key}` is given twice"
            ));
        }
    }
    Ok((key.to_string(), values))
}

/// Parses every `--vary`, refusing a key varied twice.
fn parse_all(vary: &[String]) -> std::result::Result<Vec<(String, Vec<String>)>, String> {
    let mut axes: Vec<(String, Vec<String>)> = Vec::new();
    for spec in vary {
        let (key, values) = parse_vary(spec)?;
        if axes.iter().any(|(k, _)| *k == key) {
            return Err(format!(
                "bad --vary `{spec}`: `{key}` is varied twice; give all its values in one --vary"
            ));
        }
        axes.push((key, values));
    }
    Ok(axes)
}

/// The grid of `--vary` specs: every combination of values, as `(key, value)` pairs in
/// the order the keys were given. The first key varies slowest; no `--vary` at all gives
/// one empty point. Errors name the bad spec and key.
pub fn expand_grid(vary: &[String]) -> std::result::Result<Vec<Vec<(String, String)>>, String> {
    Ok(product(&parse_all(vary)?))
}

fn product(axes: &[(String, Vec<String>)]) -> Vec<Vec<(String, String)>> {
    let mut points: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for (key, values) in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    points
}

/// A value as a piece of a directory name.
fn sanitise(v: &str) -> String {
    v.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The directory names of the grid points: `key=value,...`, `base` for the empty point,
/// `point-<index>` when too long, with `~<index>` added where sanitising made two equal.
fn point_names(points: &[Vec<(String, String)>]) -> Vec<String> {
    let mut names: Vec<String> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if p.is_empty() {
                return "base".to_string();
            }
            let n = p
                .iter()
                .map(|(k, v)| format!("{k}={}", sanitise(v)))
                .collect::<Vec<_>>()
                .join(",");
            if n.len() > MAX_NAME {
                format!("point-{i}")
            } else {
                n
            }
        })
        .collect();
    let mut count: HashMap<String, usize> = HashMap::new();
    for n in &names {
        *count.entry(n.clone()).or_default() += 1;
    }
    for (i, n) in names.iter_mut().enumerate() {
        if count.get(n.as_str()).is_some_and(|&c| c > 1) {
            n.push_str(&format!("~{i}"));
        }
    }
    names
}

/// `sweep.toml`: what the sweep is, so that it can be understood and resumed later.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SweepFile {
    seeds: u32,
    vary: Vec<Axis>,
    base: Config,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Axis {
    key: String,
    values: Vec<String>,
}

const SWEEP_TOML_HEADER: &str = "\
# A `swarm sweep`: the base resolved configuration, the grid (every combination of the
# `vary` values, the first key varying slowest) and the number of seeds per point; run s
# (0-based) of a point uses seed = base.seed + s. Results: sweep.csv, sweep-summary.csv.
";

/// The figures of one finished run, as read back from its `summary.json`.
#[derive(Debug, Clone, PartialEq)]
struct Figures {
    status: String,
    psi_scal_mean: Option<f64>,
    psi_vel_mean: Option<f64>,
    mean_nn_dist_mean: Option<f64>,
    min_dist_min: Option<f64>,
    collisions: u64,
    target_reached_s: Option<f64>,
    psi_scal_flocking_mean: Option<f64>,
    psi_vel_flocking_mean: Option<f64>,
    /// `age_of_information_s.mean` and `.p99`.
    aoi_mean_s: Option<f64>,
    aoi_p99_s: Option<f64>,
    sim_s: f64,
    wall_s: f64,
}

/// The raw text of each member of the top-level object of `text`, which must already
/// be known to be valid JSON. `None` if it is not an object.
fn json_members(text: &str) -> Option<HashMap<String, &str>> {
    let b = text.as_bytes();
    let ws = |mut i: usize| {
        while b.get(i).is_some_and(|c| c.is_ascii_whitespace()) {
            i += 1;
        }
        i
    };
    // Index just past the string starting at `i` (a quote).
    let string_end = |mut i: usize| -> Option<usize> {
        i += 1;
        loop {
            match b.get(i)? {
                b'\\' => i += 2,
                b'"' => return Some(i + 1),
                _ => i += 1,
            }
        }
    };
    let mut members = HashMap::new();
    let mut i = ws(0);
    if b.get(i) != Some(&b'{') {
        return None;
    }
    i = ws(i + 1);
    while b.get(i) == Some(&b'"') {
        let key_end = string_end(i)?;
        let key = text.get(i + 1..key_end - 1)?.to_string();
        i = ws(key_end);
        if b.get(i) != Some(&b':') {
            return None;
        }
        let start = ws(i + 1);
        i = start;
        let mut depth = 0usize;
        loop {
            match *b.get(i)? {
                b'"' => i = string_end(i)?,
                b'{' | b'[' => {
                    depth += 1;
                    i += 1;
                }
                b'}' | b']' if depth > 0 => {
                    depth -= 1;
                    i += 1;
                }
                b',' | b'}' | b']' if depth == 0 => break,
                _ => i += 1,
            }
        }
        members.insert(key, text.get(start..i)?.trim());
        i = ws(i);
        if b.get(i) == Some(&b',') {
            i = ws(i + 1);
        }
    }
    Some(members)
}

impl Figures {
    /// Reads `summary.json`. Numbers are parsed from their text by Rust's exact parser
    /// (serde_json's default float parsing can be one ulp off), so the CSVs carry the
    /// very values of the file.
    fn from_json(text: &str) -> std::result::Result<Figures, String> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let m = json_members(text).ok_or("not a JSON object")?;
        let raw = |k: &str| m.get(k).copied().ok_or(format!("no `{k}`"));
        let num = |k: &str| -> std::result::Result<Option<f64>, String> {
            match raw(k)? {
                "null" => Ok(None),
                t => t
                    .parse::<f64>()
                    .map(Some)
                    .map_err(|_| format!("`{k}` is not a number")),
            }
        };
        let req = |k: &str| num(k)?.ok_or(format!("`{k}` is null"));
        // Keys added later: absent in the summaries of older runs.
        let newer = |k: &str| if m.contains_key(k) { num(k) } else { Ok(None) };
        let aoi = |k: &str| -> std::result::Result<Option<f64>, String> {
            match m.get("age_of_information_s").copied() {
                None | Some("null") => Ok(None),
                Some(t) => json_members(t)
                    .and_then(|a| a.get(k).and_then(|x| x.parse::<f64>().ok()))
                    .map(Some)
                    .ok_or(format!("`age_of_information_s.{k}` is not a number")),
            }
        };
        Ok(Figures {
            status: v["status"].as_str().ok_or("no `status`")?.to_string(),
            psi_scal_mean: num("psi_scal_mean")?,
            psi_vel_mean: num("psi_vel_mean")?,
            mean_nn_dist_mean: num("mean_nn_dist_mean")?,
            min_dist_min: num("min_dist_min")?,
            collisions: raw("collisions")?
                .parse()
                .map_err(|_| "`collisions` is not a count".to_string())?,
            target_reached_s: num("target_reached_s")?,
            psi_scal_flocking_mean: newer("psi_scal_flocking_mean")?,
            psi_vel_flocking_mean: newer("psi_vel_flocking_mean")?,
            aoi_mean_s: aoi("mean")?,
            aoi_p99_s: aoi("p99")?,
            sim_s: req("sim_s")?,
            wall_s: req("wall_s")?,
        })
    }

    fn metric(&self, i: usize) -> Option<f64> {
        match i {
            0 => self.psi_scal_mean,
            1 => self.psi_vel_mean,
            2 => self.mean_nn_dist_mean,
            3 => self.min_dist_min,
            4 => Some(self.collisions as f64),
            5 => self.target_reached_s,
            6 => self.psi_scal_flocking_mean,
            7 => self.psi_vel_flocking_mean,
            8 => self.aoi_mean_s,
            _ => self.aoi_p99_s,
        }
    }
}

/// How one run ended.
#[derive(Debug, Clone)]
enum Outcome {
    Completed(Figures),
    /// The error, and the wall time of the attempt.
    Failed(String, f64),
    /// Stopped by Ctrl-C: left out of the CSVs, run again on resume.
    Interrupted,
}

/// One run of the sweep.
struct RunSpec {
    point: usize,
    seed: u64,
    cfg: Config,
    dir: PathBuf,
}

fn read_summary(dir: &Path) -> std::result::Result<Figures, String> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Figures::from_json(&text).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The figures of a run that completed earlier, if its directory says so and holds this
/// run's configuration.
fn already_completed(run: &RunSpec) -> Option<Figures> {
    let f = read_summary(&run.dir).ok()?;
    let cfg = std::fs::read_to_string(run.dir.join("config.toml")).ok()?;
    (f.status == "completed" && cfg == run.cfg.to_toml()).then_some(f)
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

fn describe(status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("killed by signal {s}"),
        _ => format!("{status}"),
    }
}

/// The last line a failed child wrote to its `stderr.log`, without the `swarm: ` prefix.
fn last_error_line(log: &Path) -> Option<String> {
    let text = std::fs::read_to_string(log).ok()?;
    let line = text.lines().rev().find(|l| !l.trim().is_empty())?;
    Some(line.trim().trim_start_matches("swarm: ").to_string())
}

/// Runs one experiment as a multi-process `swarm run` child (its stderr goes to the run
/// directory's `stderr.log`, removed when empty); Ctrl-C is passed on to it.
fn run_child(run: &RunSpec) -> std::result::Result<Outcome, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find my own executable: {e}"))?;
    let log_path = run.dir.join("stderr.log");
    let log = std::fs::File::create(&log_path)
        .map_err(|e| format!("cannot create {}: {e}", log_path.display()))?;
    let mut child = Command::new(exe)
        .arg("run")
        .arg(run.dir.join("config.toml"))
        .arg("--out")
        .arg(&run.dir)
        .arg("-q")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .map_err(|e| format!("cannot start `swarm run`: {e}"))?;
    let mut told = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) => {
                if signals::interrupted() && !told {
                    if let Ok(pid) = libc::pid_t::try_from(child.id()) {
                        // SAFETY: kill() on our own child's pid, which we have not reaped.
                        unsafe { libc::kill(pid, libc::SIGINT) };
                    }
                    told = true;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => return Err(format!("cannot wait for `swarm run`: {e}")),
        }
    };
    if std::fs::metadata(&log_path).is_ok_and(|m| m.len() == 0) {
        let _ = std::fs::remove_file(&log_path);
    }
    if status.success() {
        return read_summary(&run.dir).map(Outcome::Completed);
    }
    if signals::interrupted() {
        return Ok(Outcome::Interrupted);
    }
    let why = last_error_line(&log_path).unwrap_or_else(|| "no message".to_string());
    Err(format!("`swarm run` failed ({}): {why}", describe(status)))
}

/// Runs one experiment into its (fresh) directory.
fn run_one(run: &RunSpec, processes: bool) -> Outcome {
    let start = Instant::now();
    let failed = |e: String| Outcome::Failed(e, start.elapsed().as_secs_f64());
    if run.dir.exists() {
        if let Err(e) = std::fs::remove_dir_all(&run.dir) {
            return failed(format!(
                "cannot remove the partial run directory {}: {e}",
                run.dir.display()
            ));
        }
    }
    if let Err(e) = rundir::create(Some(&run.dir), &run.cfg) {
        return failed(e.to_string());
    }
    if processes {
        return run_child(run).unwrap_or_else(failed);
    }
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        engine::run(&run.cfg, &run.dir)
    }));
    match result {
        // Read back what was written, so that fresh and resumed runs give equal rows.
        Ok(Ok(_)) => read_summary(&run.dir)
            .map(Outcome::Completed)
            .unwrap_or_else(failed),
        Ok(Err(SwarmError::Interrupted)) => Outcome::Interrupted,
        Ok(Err(e)) => failed(e.to_string()),
        Err(p) => failed(format!(
            "the engine panicked: {}",
            panic_message(p.as_ref())
        )),
    }
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// Mean and sample standard deviation (empty with fewer than two values).
fn mean_std(xs: &[f64]) -> (Option<f64>, Option<f64>) {
    if xs.is_empty() {
        return (None, None);
    }
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let std = (xs.len() >= 2)
        .then(|| (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(mean), std)
}

/// The header of `sweep.csv` for these varied keys.
pub fn runs_header(keys: &[String]) -> Vec<String> {
    let mut h: Vec<String> = keys.to_vec();
    h.extend(
        [
            "seed",
            "status",
            "error",
            "psi_scal_mean",
            "psi_vel_mean",
            "mean_nn_dist_mean",
            "min_dist_min",
            "collisions",
            "target_reached_s",
            "sim_s",
            "wall_s",
            "psi_scal_flocking_mean",
            "psi_vel_flocking_mean",
            "aoi_mean_s",
            "aoi_p99_s",
        ]
        .map(String::from),
    );
    h
}

/// The header of `sweep-summary.csv` for these varied keys.
pub fn summary_header(keys: &[String]) -> Vec<String> {
    let mut h: Vec<String> = keys.to_vec();
    h.push("runs".into());
    h.push("failed".into());
    for m in METRICS {
        h.push(format!("{m}_mean"));
        h.push(format!("{m}_std"));
    }
    h
}

/// Writes a CSV through a temporary file, so that a reader never sees half of it.
fn write_csv(path: &Path, header: &[String], rows: &[Vec<String>]) -> Result<()> {
    let tmp = path.with_extension("csv.tmp");
    let write = || -> anyhow::Result<()> {
        let mut w = csv::Writer::from_path(&tmp)?;
        w.write_record(header)?;
        for r in rows {
            w.write_record(r)?;
        }
        w.flush()?;
        drop(w);
        std::fs::rename(&tmp, path)?;
        Ok(())
    };
    write()
        .with_context(|| format!("cannot write {}", path.display()))
        .map_err(SwarmError::Failed)
}

/// Writes `sweep.csv` and `sweep-summary.csv` from the outcomes (`None`: not run).
fn write_results(
    dir: &Path,
    keys: &[String],
    points: &[Vec<(String, String)>],
    runs: &[RunSpec],
    outcomes: &[Option<Outcome>],
) -> Result<()> {
    let mut rows = Vec::new();
    // Per point: finished runs, failed runs, values of each metric.
    let mut per_point: Vec<(u64, u64, Vec<Vec<f64>>)> = points
        .iter()
        .map(|_| (0, 0, vec![Vec::new(); METRICS.len()]))
        .collect();
    for (run, outcome) in runs.iter().zip(outcomes) {
        let values = points[run.point].iter().map(|(_, v)| v.clone());
        let acc = &mut per_point[run.point];
        let tail: Vec<String> = match outcome {
            Some(Outcome::Completed(f)) => {
                acc.0 += 1;
                for (i, vals) in acc.2.iter_mut().enumerate() {
                    if let Some(x) = f.metric(i) {
                        vals.push(x);
                    }
                }
                vec![
                    "completed".into(),
                    String::new(),
                    opt(f.psi_scal_mean),
                    opt(f.psi_vel_mean),
                    opt(f.mean_nn_dist_mean),
                    opt(f.min_dist_min),
                    f.collisions.to_string(),
                    opt(f.target_reached_s),
                    f.sim_s.to_string(),
                    f.wall_s.to_string(),
                    opt(f.psi_scal_flocking_mean),
                    opt(f.psi_vel_flocking_mean),
                    opt(f.aoi_mean_s),
                    opt(f.aoi_p99_s),
                ]
            }
            Some(Outcome::Failed(e, wall)) => {
                acc.0 += 1;
                acc.1 += 1;
                let mut t = vec!["failed".to_string(), e.clone()];
                t.extend(std::iter::repeat_n(String::new(), 7));
                t.push(wall.to_string());
                t.extend(std::iter::repeat_n(String::new(), 4));
                t
            }
            Some(Outcome::Interrupted) | None => continue,
        };
        let mut row: Vec<String> = values.collect();
        row.push(run.seed.to_string());
        row.extend(tail);
        rows.push(row);
    }
    write_csv(&dir.join("sweep.csv"), &runs_header(keys), &rows)?;
    let summary: Vec<Vec<String>> = points
        .iter()
        .zip(&per_point)
        .map(|(p, (n, failed, vals))| {
            let mut row: Vec<String> = p.iter().map(|(_, v)| v.clone()).collect();
            row.push(n.to_string());
            row.push(failed.to_string());
            for v in vals {
                let (m, s) = mean_std(v);
                row.push(opt(m));
                row.push(opt(s));
            }
            row
        })
        .collect();
    write_csv(
        &dir.join("sweep-summary.csv"),
        &summary_header(keys),
        &summary,
    )
}

/// The sweep directory: `out`, or a fresh `runs/<timestamp>-sweep`.
fn sweep_dir(out: Option<&Path>) -> PathBuf {
    match out {
        Some(p) => p.to_path_buf(),
        None => rundir::fresh(&format!("{}-sweep", rundir::timestamp())),
    }
}

/// Checks that `dir` is new, empty, or holds this same sweep; then writes `sweep.toml`.
fn prepare_dir(dir: &Path, file: &SweepFile) -> Result<()> {
    let bad = |m: String| SwarmError::BadInput(m);
    let toml_path = dir.join("sweep.toml");
    if toml_path.exists() {
        let text = std::fs::read_to_string(&toml_path)
            .map_err(|e| bad(format!("cannot read {}: {e}", toml_path.display())))?;
        let theirs: SweepFile = toml::from_str(&text).map_err(|e| {
            bad(format!(
                "{} is not a sweep.toml this version can read ({}); choose another --out or remove it",
                toml_path.display(),
                e.to_string().trim()
            ))
        })?;
        if theirs != *file {
            let what: Vec<&str> = [
                (theirs.base != file.base, "base configuration"),
                (theirs.vary != file.vary, "grid (--vary)"),
                (theirs.seeds != file.seeds, "--seeds"),
            ]
            .into_iter()
            .filter_map(|(differs, w)| differs.then_some(w))
            .collect();
            return Err(bad(format!(
                "{} holds a different sweep (it differs from this command in: {}); choose another --out, or rerun the command that made it to resume it",
                dir.display(),
                what.join(", ")
            )));
        }
    } else if dir.exists() {
        let mut entries = std::fs::read_dir(dir)
            .map_err(|e| bad(format!("cannot read {}: {e}", dir.display())))?;
        if entries.next().is_some() {
            return Err(bad(format!(
                "{} is not empty and holds no sweep.toml; choose another --out",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        bad(format!(
            "cannot create sweep directory {}: {e}",
            dir.display()
        ))
    })?;
    let text = toml::to_string(file)
        .map_err(|e| anyhow!("cannot serialise sweep.toml: {e}"))
        .map_err(SwarmError::Failed)?;
    std::fs::write(&toml_path, format!("{SWEEP_TOML_HEADER}{text}"))
        .with_context(|| format!("cannot write {}", toml_path.display()))
        .map_err(SwarmError::Failed)?;
    Ok(())
}

fn progress_bar(n: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(n), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta} {msg}",
    )
    .map(|s| s.progress_chars("=> "))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb.enable_steady_tick(Duration::from_millis(500));
    pb
}

/// Runs the sweep (see the module documentation). Exit codes: 2 for a bad grid, bad
/// values or a `--out` holding another sweep (found before anything runs), 1 when any
/// run failed (after all others ran), 130 on Ctrl-C (after writing the CSVs of the runs
/// that finished).
pub fn run(args: &SweepArgs) -> Result<()> {
    let started = Instant::now();
    let bad = |m: String| SwarmError::BadInput(m);
    if args.seeds == 0 {
        return Err(bad("--seeds 0: need at least 1 run per grid point".into()));
    }
    if args.jobs == Some(0) {
        return Err(bad("--jobs 0: need at least 1 job".into()));
    }
    let base = args.cfg.resolve(&[])?;
    let axes = parse_all(&args.vary).map_err(bad)?;
    // Each value on its own first, so that the error names exactly the bad one.
    for (key, values) in &axes {
        for v in values {
            args.cfg
                .resolve(&[format!("{key}={v}")])
                .map_err(|e| bad(format!("--vary {key}={v}: {e}")))?;
        }
    }
    let points = product(&axes);
    let names = point_names(&points);
    let keys: Vec<String> = axes.iter().map(|(k, _)| k.clone()).collect();
    let dir = sweep_dir(args.out.as_deref());
    let mut runs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let overrides: Vec<String> = p.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let cfg = args
            .cfg
            .resolve(&overrides)
            .map_err(|e| bad(format!("grid point {}: {e}", overrides.join(", "))))?;
        if !args.processes {
            engine::check_in_process(&cfg).map_err(|e| {
                bad(format!(
                    "grid point {}: {e}; add --processes",
                    overrides.join(", ")
                ))
            })?;
        }
        for s in 0..args.seeds {
            let mut c = cfg.clone();
            c.seed = base.seed.saturating_add(u64::from(s));
            c.validate().map_err(|e| {
                bad(format!(
                    "--seeds {}: run {s} would use {e}; lower --seed or --seeds",
                    args.seeds
                ))
            })?;
            runs.push(RunSpec {
                point: i,
                seed: c.seed,
                dir: dir.join(&names[i]).join(format!("seed={}", c.seed)),
                cfg: c,
            });
        }
    }
    let file = SweepFile {
        seeds: args.seeds,
        vary: axes
            .iter()
            .map(|(k, v)| Axis {
                key: k.clone(),
                values: v.clone(),
            })
            .collect(),
        base,
    };
    prepare_dir(&dir, &file)?;
    signals::install();

    let mut outcomes: Vec<Option<Outcome>> = runs
        .iter()
        .map(|r| already_completed(r).map(Outcome::Completed))
        .collect();
    let skipped = outcomes.iter().filter(|o| o.is_some()).count();
    let pending: Vec<usize> = (0..runs.len()).filter(|&i| outcomes[i].is_none()).collect();
    let default_jobs = if args.processes {
        1
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    };
    let jobs = args.jobs.unwrap_or(default_jobs).min(pending.len()).max(1);
    let pb = progress_bar(pending.len() as u64, args.quiet);
    let next = AtomicUsize::new(0);
    let mut failed = 0usize;
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
        for _ in 0..jobs {
            let tx = tx.clone();
            let (next, pending, runs) = (&next, &pending, &runs);
            let processes = args.processes;
            scope.spawn(move || loop {
                if signals::interrupted() {
                    break;
                }
                let Some(&i) = pending.get(next.fetch_add(1, Ordering::SeqCst)) else {
                    break;
                };
                let outcome = run_one(&runs[i], processes);
                if tx.send((i, outcome)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for (i, outcome) in rx {
            if let Outcome::Failed(e, _) = &outcome {
                failed += 1;
                let name = runs[i]
                    .dir
                    .strip_prefix(&dir)
                    .unwrap_or(&runs[i].dir)
                    .display()
                    .to_string();
                pb.suspend(|| eprintln!("swarm: run {name} failed: {e}"));
                pb.set_message(format!("({failed} failed)"));
            }
            if !matches!(outcome, Outcome::Interrupted) {
                pb.inc(1);
            }
            outcomes[i] = Some(outcome);
        }
    });
    pb.finish_and_clear();
    write_results(&dir, &keys, &points, &runs, &outcomes)?;
    let ran = outcomes.iter().filter(|o| o.is_some()).count() - skipped;
    let ran = ran
        - outcomes
            .iter()
            .filter(|o| matches!(o, Some(Outcome::Interrupted)))
            .count();
    let not_run = runs.len() - skipped - ran;
    let interrupted = not_run > 0;
    if !args.quiet {
        let stop = if interrupted {
            format!(", interrupted with {not_run} not run (rerun the same command to resume)")
        } else {
            String::new()
        };
        println!(
            "sweep of {} runs: {ran} run, {skipped} skipped (already completed), {failed} failed{stop}, in {:.1} s wall; results in {} and {}",
            runs.len(),
            started.elapsed().as_secs_f64(),
            dir.join("sweep.csv").display(),
            dir.join("sweep-summary.csv").display()
        );
    }
    if interrupted {
        return Err(SwarmError::Interrupted);
    }
    if failed > 0 {
        return Err(SwarmError::Failed(anyhow!(
            "{failed} of {} runs failed (see {})",
            runs.len(),
            dir.join("sweep.csv").display()
        )));
    }
    Ok(())
}
