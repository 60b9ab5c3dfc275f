//! The two exceptions of the package and how Rust errors become them:
//! [`ConfigError`] (a `ValueError`: a configuration key or value is wrong, with the key
//! in its `key` attribute when one is named) and [`RunError`] (a `RuntimeError`: a run or
//! sweep could not be started or failed, with `bad_input` saying whether the input was
//! wrong, `swarm`'s exit 2). Their messages are the CLI's, every cause kept
//! (`swarm_ipc::chain`), without the `swarm: ` prefix.
//! Not for: the errors themselves (each library has its own).

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use swarm_model::config::ConfigError as ModelConfigError;
use swarm_tools::SwarmError;

pyo3::create_exception!(
    _swarm,
    ConfigError,
    PyValueError,
    "A configuration is wrong: an unknown key (with a did-you-mean), a value of the wrong \
type or out of range, inconsistent keys, an unreadable file or an unknown preset. The \
message is the one `swarm run` prints; ``key`` is the key named (``None`` when none is)."
);

pyo3::create_exception!(
    _swarm,
    RunError,
    PyRuntimeError,
    "A run or sweep could not be started, or failed. The message is the line `swarm run` \
prints (without ``swarm: ``), every cause kept; ``bad_input`` is True when the input was \
wrong (`swarm`'s exit 2: found before anything ran), False when the run failed (exit 1)."
);

/// A [`ConfigError`] with `message`, naming `key`.
pub fn config_error(py: Python<'_>, message: String, key: Option<String>) -> PyErr {
    let e = ConfigError::new_err(message);
    // Setting an attribute of a fresh exception instance cannot fail.
    let _ = e.value(py).setattr("key", key);
    e
}

/// The key a configuration error names, if it names one.
pub fn key_of(e: &ModelConfigError) -> Option<String> {
    match e {
        ModelConfigError::UnknownKey { key, .. }
        | ModelConfigError::WrongType { key, .. }
        | ModelConfigError::OutOfRange { key, .. }
        | ModelConfigError::UnknownChoice { key, .. } => Some(key.clone()),
        ModelConfigError::BadOverride { arg, .. } => {
            arg.split_once('=').map(|(k, _)| k.trim().to_string())
        }
        ModelConfigError::Parse(_) | ModelConfigError::Inconsistent(_) => None,
    }
}

/// A configuration error of the model, `origin` (a file's `path: `, or nothing) before
/// its message as the CLI says it.
pub fn from_model(py: Python<'_>, e: &ModelConfigError, origin: &str) -> PyErr {
    config_error(py, format!("{origin}{}", swarm_ipc::chain(e)), key_of(e))
}

/// A [`RunError`] of a front end's error, with its kind.
pub fn run_error(py: Python<'_>, e: &SwarmError) -> PyErr {
    run_error_text(py, e.message(), e.is_bad_input())
}

/// A [`RunError`] with `message`.
pub fn run_error_text(py: Python<'_>, message: String, bad_input: bool) -> PyErr {
    let err = RunError::new_err(message);
    let _ = err.value(py).setattr("bad_input", bad_input);
    err
}

/// Registers the exceptions in the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    // Class-level defaults, so that an instance made in Python has them too.
    py.get_type::<ConfigError>().setattr("key", py.None())?;
    py.get_type::<RunError>().setattr("bad_input", false)?;
    Ok(())
}
