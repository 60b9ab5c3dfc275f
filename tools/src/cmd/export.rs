//! `swarm export DIR`: a run's or a sweep's results as Parquet, for polars, pandas,
//! DuckDB or Spark. A run directory gets `trajectory.parquet` and `metrics.parquet` (the
//! CSVs' columns and values; a 2D run without `z` and `vz`), each carrying the run's
//! `config.toml`, `summary.json` and the provenance in it as file metadata. A sweep
//! directory gets `runs.parquet` (one row per run of `sweep.csv`: its id, the varied keys
//! typed as the keys are, seed, status, error, agents and every summary metric) and
//! `metrics.parquet` (every run's metrics rows, led by run id, varied keys and seed), each
//! carrying `sweep.toml`. The CSVs are read through their owners in `swarm_rundir`, the
//! Parquet files are written by `swarm_rundir::columnar`. The files go beside the CSVs,
//! or into `--out`; an existing one is replaced only with `--force`. Every problem with
//! the input (not a run or sweep directory, a missing or malformed file) is bad input
//! (exit 2), found before anything is written where it can be.
//! Not for: recording (runs write CSV; this reads what they wrote) or the file formats
//! (see `swarm_rundir::columnar`).

use crate::error::{Result, SwarmError};
use std::path::{Path, PathBuf};
use swarm_model::config::{Kind as KeyKind, DEFAULTS_NOT_WRITTEN, KEYS};
use swarm_model::Config;
use swarm_rundir::columnar::{
    self, Cell, Kind, SweepMetricsWriter, SweepRun, CONFIG_KEY, PROVENANCE_KEY, SUMMARY_KEY,
    SWEEP_KEY,
};
use swarm_rundir::sweep::SweepRuns;
use swarm_rundir::{files, metrics, trajectory, RunDirError, Summary, METRICS};

/// `swarm export DIR`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// A run directory (config.toml, metrics.csv, trajectory.csv) or a sweep directory
    /// (sweep.toml, sweep.csv and its run directories).
    pub dir: PathBuf,
    /// Write the Parquet files into this directory (created if missing) instead of DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace Parquet files that are already there.
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors (otherwise every file written).
    #[arg(long, short)]
    pub quiet: bool,
}

/// An error reading the input: bad input (exit 2), with its cause.
fn input(e: RunDirError) -> SwarmError {
    SwarmError::bad_input(e)
}

/// An error writing the output: a failure (exit 1).
fn output(e: RunDirError) -> SwarmError {
    SwarmError::Failed(anyhow::anyhow!("cannot write {e}"))
}

const EXPECTED: &str = "expected a run directory (config.toml with metrics.csv) or a sweep \
                        directory (sweep.toml with sweep.csv)";

/// Exports `args.dir` and prints every file written.
pub fn run(args: &ExportArgs) -> Result<()> {
    let dir = &args.dir;
    if !dir.is_dir() {
        let why = if dir.exists() {
            "not a directory"
        } else {
            "no such directory"
        };
        return Err(SwarmError::bad(format!(
            "{}: {why}; {EXPECTED}",
            dir.display()
        )));
    }
    let out = args.out.clone().unwrap_or_else(|| dir.clone());
    let written = if dir.join(files::SWEEP_TOML).is_file() {
        export_sweep(dir, &out, args.force)?
    } else if dir.join(files::CONFIG).is_file() {
        export_run(dir, &out, args.force)?
    } else {
        return Err(SwarmError::bad(format!(
            "{}: neither a run nor a sweep directory (no config.toml, no sweep.toml); {EXPECTED}",
            dir.display()
        )));
    };
    if !args.quiet {
        for (path, rows) in &written {
            println!("{} ({rows} rows)", path.display());
        }
    }
    Ok(())
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| SwarmError::bad(format!("{}: {e}", path.display())))
}

/// The targets in `out`, refused if one exists without `--force`; `out` is created.
fn targets(out: &Path, names: &[&str], force: bool) -> Result<Vec<PathBuf>> {
    let paths: Vec<PathBuf> = names.iter().map(|n| out.join(n)).collect();
    if !force {
        if let Some(p) = paths.iter().find(|p| p.exists()) {
            return Err(SwarmError::bad(format!(
                "{} exists; add --force to replace it, or choose another --out",
                p.display()
            )));
        }
    }
    std::fs::create_dir_all(out)
        .map_err(|e| SwarmError::Failed(anyhow::anyhow!("cannot create {}: {e}", out.display())))?;
    Ok(paths)
}

/// A run's `config.toml` as a TOML table (read leniently: any version's keys).
fn config_table(path: &Path, text: &str) -> Result<toml::Table> {
    text.parse().map_err(|e: toml::de::Error| {
        SwarmError::bad(format!(
            "{}: not valid TOML: {}",
            path.display(),
            e.to_string().trim()
        ))
    })
}

/// The value of a dotted key in a TOML table; a key that `config.toml` leaves out at
/// its default (`DEFAULTS_NOT_WRITTEN`) reads as that default, so that a sweep varying it
/// has a value in every run.
fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let written = || {
        let mut parts = key.split('.');
        let mut v = table.get(parts.next()?)?;
        for p in parts {
            v = v.get(p)?;
        }
        Some(v)
    };
    written().or_else(|| {
        let at = DEFAULTS_NOT_WRITTEN.iter().position(|(k, _)| *k == key)?;
        Some(&unwritten_defaults()[at])
    })
}

/// [`DEFAULTS_NOT_WRITTEN`]'s values, parsed once.
fn unwritten_defaults() -> &'static [toml::Value] {
    static PARSED: std::sync::OnceLock<Vec<toml::Value>> = std::sync::OnceLock::new();
    PARSED.get_or_init(|| {
        DEFAULTS_NOT_WRITTEN
            .iter()
            .map(|(_, v)| {
                toml::from_str::<toml::Table>(&format!("v = {v}")).expect("a TOML value")["v"]
                    .clone()
            })
            .collect()
    })
}

/// The file metadata of a run's Parquet files: its `config.toml`, and, when it has a
/// `summary.json`, the whole of it and the `provenance` object in it.
fn run_metadata(dir: &Path, config: &str) -> Result<Vec<(String, String)>> {
    let mut meta = vec![(CONFIG_KEY.to_string(), config.to_string())];
    let path = dir.join(files::SUMMARY);
    if !path.is_file() {
        eprintln!(
            "swarm export: {}: no summary.json (the run did not end normally): the files carry its config.toml only",
            dir.display()
        );
        return Ok(meta);
    }
    let text = read_text(&path)?;
    let json: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| SwarmError::bad(format!("{}: not valid JSON: {e}", path.display())))?;
    if let Some(p) = json.get("provenance") {
        meta.push((PROVENANCE_KEY.to_string(), p.to_string()));
    }
    meta.push((SUMMARY_KEY.to_string(), text));
    Ok(meta)
}

/// A run directory: `trajectory.parquet` (when the run recorded a trajectory) and
/// `metrics.parquet`.
fn export_run(dir: &Path, out: &Path, force: bool) -> Result<Vec<(PathBuf, u64)>> {
    let config_path = dir.join(files::CONFIG);
    let config = read_text(&config_path)?;
    let table = config_table(&config_path, &config)?;
    let dims = match lookup(&table, "space.dims") {
        None => 2,
        Some(toml::Value::Integer(d @ (2 | 3))) => *d as usize,
        Some(v) => {
            return Err(SwarmError::bad(format!(
                "{}: space.dims = {v}, expected 2 or 3",
                config_path.display()
            )))
        }
    };
    let interval = match lookup(&table, "record.interval") {
        Some(toml::Value::Float(x)) => *x,
        Some(toml::Value::Integer(i)) => *i as f64,
        _ => Config::default().record.interval,
    };
    let metrics_csv = dir.join(files::METRICS);
    if !metrics_csv.is_file() {
        return Err(SwarmError::bad(format!(
            "{}: no metrics.csv; {EXPECTED}",
            dir.display()
        )));
    }
    let traj_csv = dir.join(files::TRAJECTORY);
    let has_traj = traj_csv.is_file();
    if !has_traj && interval > 0.0 {
        return Err(SwarmError::bad(format!(
            "{}: no trajectory.csv, though config.toml records one every {interval} s (record.interval)",
            dir.display()
        )));
    }
    let meta = run_metadata(dir, &config)?;
    // Everything read before anything is written: the metrics whole, the trajectory's
    // header now and its rows as they are written.
    let rows = metrics::read(&metrics_csv).map_err(input)?;
    let traj_rows = if has_traj {
        Some(trajectory::rows(&traj_csv).map_err(input)?)
    } else {
        None
    };
    let mut names = vec![files::METRICS_PARQUET];
    if has_traj {
        names.insert(0, files::TRAJECTORY_PARQUET);
    }
    let paths = targets(out, &names, force)?;
    let mut written = Vec::new();
    if let Some(traj_rows) = traj_rows {
        // A malformed row of the CSV is found while writing (and nothing is left
        // written): bad input all the same, as is a 2D run with z off the plane.
        let n = columnar::write_trajectory(&paths[0], &traj_csv, traj_rows, dims, &meta).map_err(
            |e| {
                if e.path() == traj_csv {
                    input(e)
                } else {
                    output(e)
                }
            },
        )?;
        written.push((paths[0].clone(), n));
    }
    let metrics_path = paths.last().expect("metrics.parquet is a target");
    let n = columnar::write_metrics(metrics_path, &rows, &meta).map_err(output)?;
    written.push((metrics_path.clone(), n));
    Ok(written)
}

/// The column type of a varied key: the key's own kind (arrays as their TOML text), or
/// for a key this version does not know, the type of its value.
fn key_kind(key: &str, value: Option<&toml::Value>) -> Kind {
    match KEYS.iter().find(|s| s.key == key).map(|s| s.kind) {
        Some(KeyKind::Float { .. }) => Kind::F64,
        Some(KeyKind::Int { .. }) => Kind::I64,
        Some(KeyKind::Choice(_) | KeyKind::Vec3 { .. }) => Kind::Str,
        None => match value {
            Some(toml::Value::Float(_)) => Kind::F64,
            Some(toml::Value::Integer(_)) => Kind::I64,
            Some(toml::Value::Boolean(_)) => Kind::Bool,
            _ => Kind::Str,
        },
    }
}

/// The value of `key` in a run's configuration as a cell of `kind`.
fn key_cell(kind: Kind, value: Option<&toml::Value>) -> Option<Cell> {
    let v = value?;
    Some(match (kind, v) {
        (Kind::F64, toml::Value::Float(x)) => Cell::F64(*x),
        (Kind::F64, toml::Value::Integer(i)) => Cell::F64(*i as f64),
        (Kind::I64, toml::Value::Integer(i)) => Cell::I64(*i),
        (Kind::Bool, toml::Value::Boolean(b)) => Cell::Bool(*b),
        (Kind::Str, toml::Value::String(s)) => Cell::Str(s.clone()),
        (Kind::Str, other) => Cell::Str(other.to_string()),
        _ => return None,
    })
}

/// A run directory of a sweep: where it is, its id, its configuration.
struct RunDir {
    dir: PathBuf,
    id: String,
    config_text: String,
    config: Config,
}

/// Every run directory of a sweep: `<point>/seed=<seed>/` holding a `config.toml`.
fn run_dirs(sweep: &Path) -> Result<Vec<RunDir>> {
    let list = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| SwarmError::bad(format!("{}: cannot list it: {e}", d.display())))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        v.sort();
        Ok(v)
    };
    let mut out = Vec::new();
    for point in list(sweep)? {
        for run in list(&point)? {
            let path = run.join(files::CONFIG);
            if !path.is_file() {
                continue;
            }
            let config_text = read_text(&path)?;
            let config = Config::from_toml(&config_text)
                .map_err(|e| SwarmError::bad(format!("{}: {e}", path.display())))?;
            let id = run
                .strip_prefix(sweep)
                .unwrap_or(&run)
                .to_string_lossy()
                .into_owned();
            out.push(RunDir {
                dir: run,
                id,
                config_text,
                config,
            });
        }
    }
    Ok(out)
}

/// The run directory of a row of `sweep.csv`: the one whose configuration has the row's
/// seed and is unchanged by setting the row's values of the varied keys (so `20` and
/// `20.0` are the same value, as for `--set`).
fn find_run<'a>(
    runs: &'a [RunDir],
    keys: &[String],
    values: &[String],
    seed: u64,
) -> Option<&'a RunDir> {
    let overrides: Vec<String> = keys
        .iter()
        .zip(values)
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    runs.iter().filter(|r| r.config.seed == seed).find(|r| {
        Config::from_toml_with_overrides(&r.config_text, &overrides).is_ok_and(|c| c == r.config)
    })
}

/// A sweep directory: `runs.parquet` and `metrics.parquet`.
fn export_sweep(dir: &Path, out: &Path, force: bool) -> Result<Vec<(PathBuf, u64)>> {
    let sweep_toml = read_text(&dir.join(files::SWEEP_TOML))?;
    let csv = dir.join(files::SWEEP_CSV);
    if !csv.is_file() {
        return Err(SwarmError::bad(format!(
            "{}: a sweep directory without sweep.csv (its runs have not all been tabulated); \
             rerun the `swarm sweep` that made it to finish it",
            dir.display()
        )));
    }
    let table = SweepRuns::read(&csv).map_err(input)?;
    let dirs = run_dirs(dir)?;
    // Every run of sweep.csv, its directory, and its figures, before anything is written.
    let mut runs: Vec<(SweepRun, &RunDir)> = Vec::new();
    let mut kinds: Option<Vec<Kind>> = None;
    for row in &table.rows {
        let Some(rd) = find_run(&dirs, &table.keys, &row.values, row.seed) else {
            let point: Vec<String> = table
                .keys
                .iter()
                .zip(&row.values)
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            return Err(SwarmError::bad(format!(
                "{} line {}: no run directory under {} holds the run {} seed={}",
                csv.display(),
                row.line,
                dir.display(),
                point.join(", "),
                row.seed
            )));
        };
        let cfg_table = config_table(&rd.dir.join(files::CONFIG), &rd.config_text)?;
        let kinds = kinds.get_or_insert_with(|| {
            table
                .keys
                .iter()
                .map(|k| key_kind(k, lookup(&cfg_table, k)))
                .collect()
        });
        let mut values = Vec::new();
        for (k, kind) in table.keys.iter().zip(kinds.iter()) {
            let Some(c) = key_cell(*kind, lookup(&cfg_table, k)) else {
                return Err(SwarmError::bad(format!(
                    "{}: {k} is missing or not {kind:?} like the other runs'",
                    rd.dir.join(files::CONFIG).display()
                )));
            };
            values.push(c);
        }
        let summary_path = rd.dir.join(files::SUMMARY);
        let summary = if summary_path.is_file() {
            Some(Summary::read(&rd.dir).map_err(input)?)
        } else if row.status == "completed" {
            return Err(SwarmError::bad(format!(
                "{}: missing, though {} line {} says the run completed",
                summary_path.display(),
                csv.display(),
                row.line
            )));
        } else {
            None
        };
        let metrics = (0..METRICS.len())
            .map(|i| summary.as_ref().and_then(|s| s.metric(i)))
            .collect();
        runs.push((
            SweepRun {
                id: rd.id.clone(),
                values,
                seed: row.seed,
                status: row.status.clone(),
                error: row.error.clone(),
                agents: summary.map_or(rd.config.agents, |s| s.agents),
                metrics,
            },
            rd,
        ));
        if row.status == "completed" && !rd.dir.join(files::METRICS).is_file() {
            return Err(SwarmError::bad(format!(
                "{}: no metrics.csv, though {} line {} says the run completed",
                rd.dir.display(),
                csv.display(),
                row.line
            )));
        }
    }
    let keys: Vec<(String, Kind)> = table
        .keys
        .iter()
        .cloned()
        .zip(kinds.unwrap_or_else(|| table.keys.iter().map(|k| key_kind(k, None)).collect()))
        .collect();
    let meta = vec![(SWEEP_KEY.to_string(), sweep_toml)];
    let paths = targets(out, &[files::RUNS_PARQUET, files::METRICS_PARQUET], force)?;
    let only_runs: Vec<SweepRun> = runs.iter().map(|(r, _)| r.clone()).collect();
    let mut w = SweepMetricsWriter::create(&paths[1], &keys, &meta).map_err(output)?;
    for (run, rd) in &runs {
        let path = rd.dir.join(files::METRICS);
        if !path.is_file() {
            continue; // a failed run that recorded nothing
        }
        let rows = metrics::read(&path).map_err(input)?;
        w.append(run, &rows).map_err(output)?;
    }
    let n_metrics = w.finish().map_err(output)?;
    let n_runs = columnar::write_runs(&paths[0], &keys, &only_runs, &meta).map_err(output)?;
    Ok(vec![
        (paths[0].clone(), n_runs),
        (paths[1].clone(), n_metrics),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_left_out_of_config_toml_reads_as_its_default() {
        let table: toml::Table = "[radio]\nrange_test = \"current\"\n".parse().unwrap();
        let empty = toml::Table::new();
        let s = |v: Option<&toml::Value>| v.and_then(|v| v.as_str()).map(str::to_string);
        assert_eq!(
            s(lookup(&table, "radio.range_test")).as_deref(),
            Some("current")
        );
        assert_eq!(
            s(lookup(&empty, "radio.range_test")).as_deref(),
            Some("send")
        );
        assert_eq!(
            s(lookup(&empty, "init.velocity")).as_deref(),
            Some("scenario")
        );
        assert!(lookup(&empty, "radio.delay").is_none());
        assert!(lookup(&empty, "no.such").is_none());
    }
}
