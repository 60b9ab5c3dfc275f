//! `swarm-python`: the extension module `swarm._swarm` of the Python package `swarm`
//! (tools/python/pyproject.toml, built by maturin). Python's `swarm/__init__.py`
//! re-exports the public API; this crate is thin: each module wraps one concept of the
//! Rust libraries for Python.
//!
//! * `role` ([`role_main`]): the process roles of a run (world, agent, bridge), linked
//!   into the module, so that a process run started from Python re-executes the Python
//!   interpreter (`python -m swarm._role`) and needs no `swarm` executable.
//!
//! * `agent` ([`agent_main`], [`Own`], [`Neighbours`]): the agent helper's native half,
//!   our agent process (both transports) with a Python controller (`swarm.agent`).
//!
//! Not for: anything the Rust libraries do themselves (configs: `swarm-model`; runs:
//! `swarm-launch`; run directories: `swarm-rundir`); this crate only carries them over.

mod agent;
mod role;

use pyo3::prelude::*;

/// The module `swarm._swarm`.
#[pymodule]
fn _swarm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(role::role_main, m)?)?;
    m.add_function(wrap_pyfunction!(agent::agent_main, m)?)?;
    m.add_class::<agent::Own>()?;
    m.add_class::<agent::Neighbours>()?;
    Ok(())
}
