//! `swarm.sweep`: a grid of experiments over several seeds, run by `swarm sweep`'s own
//! code (`swarm_tools::cmd::sweep::run_with`, in-process runs `jobs` at a time) into a
//! sweep directory that `swarm sweep` itself can resume and read, and its two tables read
//! back through `swarm_rundir::sweep::SweepTable` (so every value is the one `sweep.csv`
//! holds) as columns: float64 arrays where every field is a number or empty (NaN), lists
//! of str otherwise. The base configuration goes to the sweep as one `--set` per key of
//! the resolved configuration, which resolves to the very same configuration.
//! Not for: planning or running the sweep (see `swarm_tools::cmd::sweep`).

use crate::config::{cli_text, PyConfig};
use crate::error::{run_error, run_error_text};
use crate::progress;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use swarm_launch::Interrupt;
use swarm_tools::cmd::sweep::SweepArgs;
use swarm_tools::{ConfigArgs, SwarmError};

/// One axis of a grid from Python: its keys (one, or several linked) and per point one
/// value per key.
type Axis<'py> = (Vec<String>, Vec<Vec<Bound<'py, PyAny>>>);

/// Every key of `cfg` as a `key=value` override, in the order of its TOML.
fn as_overrides(cfg: &swarm_model::Config) -> Vec<String> {
    let table = toml::Table::try_from(cfg).expect("a validated Config always serialises");
    let mut out = Vec::new();
    for (k, v) in &table {
        match v {
            toml::Value::Table(t) => {
                out.extend(t.iter().map(|(leaf, x)| format!("{k}.{leaf}={x}")));
            }
            x => out.push(format!("{k}={x}")),
        }
    }
    out
}

/// Runs the sweep of `config` over `grid` (a list of `(keys, points)`: one key, or
/// several linked, and per point one value per key; the first axis varies slowest) and
/// `seeds` seeds into `out` (a fresh `runs/<timestamp>-sweep` when None). Gives a dict:
/// `dir`, `failed` (None, or the CLI's message when some runs failed; the tables are
/// written all the same).
#[pyfunction]
#[pyo3(signature = (config, grid, seeds, out=None, jobs=None, quiet=false))]
pub fn sweep<'py>(
    py: Python<'py>,
    config: PyRef<'_, PyConfig>,
    grid: Vec<Axis<'py>>,
    seeds: u32,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    quiet: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut vary = Vec::new();
    for (keys, points) in &grid {
        let mut texts = Vec::new();
        for p in points {
            if p.len() != keys.len() {
                return Err(run_error_text(
                    py,
                    format!(
                        "grid {}: a point has {} values for {} keys",
                        keys.join(","),
                        p.len(),
                        keys.len()
                    ),
                    true,
                ));
            }
            let vals: Vec<String> = p.iter().map(cli_text).collect::<PyResult<_>>()?;
            // Each value checked as `set` would, so that a bad one names its key.
            let sets: Vec<String> = keys
                .iter()
                .zip(&vals)
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            for s in sets {
                config.with(py, vec![s])?;
            }
            texts.push(vals.join(":"));
        }
        vary.push(format!("{}={}", keys.join(","), texts.join(",")));
    }
    // The CLI's default, chosen here so that the directory is known whatever happens.
    let out =
        out.unwrap_or_else(|| swarm_launch::fresh(&format!("{}-sweep", swarm_launch::timestamp())));
    let args = SweepArgs {
        cfg: ConfigArgs {
            set: as_overrides(config.config()),
            ..ConfigArgs::default()
        },
        vary,
        seeds,
        jobs,
        processes: false,
        agent_cmd: Vec::new(),
        out: Some(out.clone()),
        shard: None,
        list: false,
        quiet,
    };
    let stop = Interrupt::new();
    let handle = stop.clone();
    let thread = std::thread::Builder::new()
        .name("swarm-sweep".into())
        .spawn(move || swarm_tools::cmd::sweep::run_with(&args, &handle))
        .map_err(|e| run_error_text(py, format!("cannot start the sweep's thread: {e}"), false))?;
    let waited = progress::wait(py, &|| thread.is_finished(), &|| (0.0, 0.0), None);
    if waited.is_err() {
        stop.interrupt();
    }
    let ended = py.detach(|| thread.join());
    waited?;
    let ended = match ended {
        Ok(r) => r,
        Err(p) => std::panic::resume_unwind(p),
    };
    let d = PyDict::new(py);
    d.set_item("dir", &out)?;
    match ended {
        Ok(_) => d.set_item("failed", py.None())?,
        Err(e @ SwarmError::Failed(_)) => d.set_item("failed", e.message())?,
        Err(e) => return Err(run_error(py, &e)),
    }
    Ok(d)
}

/// A table of a sweep directory (`sweep.csv` or `sweep-summary.csv` at `path`) as
/// `(header, columns)`: per column a float64 array when every field is a number or
/// empty (NaN) and one at least is a number, else a list of str.
#[pyfunction]
pub fn read_sweep_table<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(Vec<String>, Vec<Bound<'py, PyAny>>)> {
    let t = swarm_rundir::sweep::SweepTable::read(Path::new(&path))
        .map_err(|e| run_error_text(py, swarm_ipc::chain(&e), false))?;
    let mut cols = Vec::new();
    for c in 0..t.header.len() {
        let fields: Vec<&str> = t.rows.iter().map(|r| r[c].as_str()).collect();
        let nums: Option<Vec<f64>> = fields
            .iter()
            .map(|f| {
                if f.is_empty() {
                    Some(f64::NAN)
                } else {
                    f.parse::<f64>().ok()
                }
            })
            .collect();
        let numeric = nums.filter(|_| fields.iter().any(|f| !f.is_empty()));
        cols.push(match numeric {
            Some(v) => PyArray1::from_vec(py, v).into_any(),
            None => PyList::new(py, fields)?.into_any(),
        });
    }
    Ok((t.header, cols))
}
