//! `swarm-python`: the extension module `swarm._swarm` of the Python package `swarm`
//! (tools/python/pyproject.toml, built by maturin). Python's `swarm/__init__.py`
//! re-exports the public API; this crate is thin: each module wraps one concept of the
//! Rust libraries for Python.
//!
//! * `role` ([`role_main`]): the process roles of a run (world, agent, bridge), linked
//!   into the module, so that a process run started from Python re-executes the Python
//!   interpreter (`python -m swarm._role`) and needs no `swarm` executable.
//! * `config` (`swarm.Config`): a configuration built and checked as `swarm run` does.
//! * `run` (`swarm.run`): one run through `swarm-launch`, the GIL released while it
//!   goes, Ctrl-C stopping it cleanly; `progress`: that wait, and the progress callable.
//! * `result`: the run directory's files read back as numpy arrays and dicts.
//! * `sweep` (`swarm.sweep`): `swarm sweep`'s own code, and its tables as columns.
//! * `error` (`swarm.ConfigError`, `swarm.RunError`): the errors, in the CLI's words.
//! * `agent` ([`agent_main`], [`Own`], [`Neighbours`]): the agent helper's native half,
//!   our agent process (both transports) with a Python controller (`swarm.agent`).
//!
//! Not for: anything the Rust libraries do themselves (configs: `swarm-model`; runs:
//! `swarm-launch`; run directories: `swarm-rundir`); this crate only carries them over.

mod agent;
mod config;
mod error;
mod progress;
mod result;
mod role;
mod run;
mod sweep;

use pyo3::prelude::*;

/// The module `swarm._swarm`.
#[pymodule]
fn _swarm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(role::role_main, m)?)?;
    m.add_function(wrap_pyfunction!(agent::agent_main, m)?)?;
    m.add_class::<agent::Own>()?;
    m.add_class::<agent::Neighbours>()?;
    error::register(m)?;
    m.add_class::<config::PyConfig>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::steady_after_warning, m)?)?;
    m.add_function(wrap_pyfunction!(result::read_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(result::read_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(result::read_summary, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::read_sweep_table, m)?)?;
    Ok(())
}
