//! What a run left in its directory, read for Python through `swarm-rundir` (the one
//! reader of each file, so the arrays are the numbers `trajectory.csv` and `metrics.csv`
//! hold, bit for bit): the trajectory as numpy arrays `t` (T,), `x`, `v` (T, N, 3), the
//! metrics as one float64 array per column, `summary.json` as a dict. `swarm.Result`
//! (Python) reads them on first use.
//! Not for: the files' formats (see `swarm_rundir::trajectory`, `metrics`, `summary`).

use crate::error::run_error_text;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use swarm_rundir::files;

/// A run directory's file could not be read: a failure, not bad input.
fn unreadable(py: Python<'_>, e: &swarm_rundir::RunDirError) -> PyErr {
    run_error_text(py, swarm_ipc::chain(e), false)
}

/// The trajectory of the run in `dir`: `(t, x, v)`, `t` of shape (T,), `x` and `v` of
/// shape (T, N, 3), agents in id order; empty (T = 0) without a `trajectory.csv` row.
#[pyfunction]
pub fn read_trajectory<'py>(
    py: Python<'py>,
    dir: PathBuf,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let path = dir.join(files::TRAJECTORY);
    let read = py.detach(|| -> Result<_, String> {
        let rows = swarm_rundir::trajectory::rows(&path).map_err(|e| swarm_ipc::chain(&e))?;
        let (mut t, mut x, mut v) = (Vec::new(), Vec::new(), Vec::new());
        let mut n: Option<usize> = None;
        let mut k = 0usize;
        for r in rows {
            let r = r.map_err(|e| swarm_ipc::chain(&e))?;
            // Agents come in id order within an instant: agent 0 starts the next one.
            if r.agent == 0 && k > 0 && n.is_none() {
                n = Some(k);
            }
            let i = n.map_or(k, |n| k % n);
            if r.agent as usize != i {
                return Err(format!(
                    "{}: row {} is agent {} where agent {i} was expected (agents in id order at each instant)",
                    path.display(),
                    k + 2,
                    r.agent
                ));
            }
            if i == 0 {
                t.push(r.t);
            }
            x.extend_from_slice(&r.pos);
            v.extend_from_slice(&r.vel);
            k += 1;
        }
        let n = n.unwrap_or(k);
        if n > 0 && !k.is_multiple_of(n) {
            return Err(format!(
                "{}: {k} rows are not whole instants of {n} agents",
                path.display()
            ));
        }
        Ok((t, x, v, n))
    });
    let (t, x, v, n) = read.map_err(|e| run_error_text(py, e, false))?;
    let steps = t.len();
    let t = PyArray1::from_vec(py, t);
    let x = PyArray1::from_vec(py, x).reshape([steps, n, 3])?;
    let v = PyArray1::from_vec(py, v).reshape([steps, n, 3])?;
    Ok((t.into_any(), x.into_any(), v.into_any()))
}

/// The metrics of the run in `dir`: a dict of float64 arrays, one per column of
/// `metrics.csv` in its order (`t`, `psi_scal`, ..., `collisions`); an empty distance
/// (fewer than two agents) is NaN.
#[pyfunction]
pub fn read_metrics<'py>(py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let path = dir.join(files::METRICS);
    let rows = py
        .detach(|| swarm_rundir::metrics::read(&path))
        .map_err(|e| unreadable(py, &e))?;
    let nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
    let cols: [Vec<f64>; 6] = [
        rows.iter().map(|r| r.t).collect(),
        rows.iter().map(|r| r.psi_scal).collect(),
        rows.iter().map(|r| r.psi_vel).collect(),
        rows.iter().map(|r| nan(r.min_dist)).collect(),
        rows.iter().map(|r| nan(r.mean_nn_dist)).collect(),
        rows.iter().map(|r| r.collisions as f64).collect(),
    ];
    let d = PyDict::new(py);
    for (name, col) in swarm_rundir::metrics::HEADER.split(',').zip(cols) {
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

/// The `summary.json` of the run in `dir`, as a dict (read and written by
/// `swarm_rundir::Summary`).
#[pyfunction]
pub fn read_summary<'py>(py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let s = swarm_rundir::Summary::read(&dir).map_err(|e| unreadable(py, &e))?;
    let v = serde_json::to_value(&s)
        .map_err(|e| run_error_text(py, format!("cannot convert the summary: {e}"), false))?;
    json_to_py(py, &v)
}

/// A JSON value as a Python value.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let items: Vec<_> = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}
