//! `swarm.run`: one experiment, the way `swarm run` runs it (the same checks, the same
//! `swarm_launch::Launch`, the same run directory), started on a thread of its own
//! ([`Launch::start`]) and waited for with the GIL released ([`progress::wait`]). Ctrl-C
//! in Python stops it as Ctrl-C stops `swarm run`: everything recorded so far is kept,
//! no process and no shared-memory file of the run is left, then the
//! `KeyboardInterrupt` goes on. A process run re-executes this Python interpreter in its
//! roles (`python -m swarm._role`), or the `swarm` executable given as `program`.
//! Not for: reading the run back (see `result`), the checks (see
//! `swarm_tools::cmd::run::check`).

use crate::config::PyConfig;
use crate::error::{run_error, run_error_text};
use crate::progress;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use swarm_launch::{Launch, Mode, Program};
use swarm_model::config::ClockMode;
use swarm_tools::SwarmError;

/// The launch mode of `mode`: `in-process`, `lockstep`, `realtime` or `free`.
fn mode_of(py: Python<'_>, mode: &str) -> PyResult<Mode> {
    Ok(match mode {
        "in-process" | "in_process" | "inprocess" => Mode::InProcess,
        "lockstep" => Mode::processes(ClockMode::Lockstep),
        "realtime" => Mode::processes(ClockMode::Realtime),
        "free" => Mode::processes(ClockMode::Free),
        other => {
            let hint = swarm_model::config::did_you_mean(
                other,
                ["in-process", "lockstep", "realtime", "free"],
            )
            .map(|c| format!("did you mean {c:?}? "))
            .unwrap_or_default();
            return Err(run_error_text(
                py,
                format!("mode {other:?} is not a mode; {hint}the modes are \"in-process\", \"lockstep\", \"realtime\" and \"free\""),
                true,
            ));
        }
    })
}

/// The program of a process run: `swarm` at `program`, else this interpreter running
/// the role runner.
fn program_of(py: Python<'_>, program: Option<PathBuf>) -> PyResult<Program> {
    if let Some(p) = program {
        return Ok(Program::swarm(p));
    }
    let exe: PathBuf = py.import("sys")?.getattr("executable")?.extract()?;
    Ok(Program {
        exe,
        args: vec!["-m".into(), "swarm._role".into()],
    })
}

/// Runs `config` in `mode` into `out` (a fresh `runs/<timestamp>-<scenario>` under the
/// working directory when None, as `swarm run`) and gives a dict: `run_dir`, `interrupted`
/// and `summary_text` (the lines `swarm run` prints at the end). `progress(t, duration)`
/// is called about five times a second while it runs. Raises `RunError` when it cannot
/// start or fails, `KeyboardInterrupt` (after the run has ended cleanly, its `run_dir`
/// attribute naming the run directory) on Ctrl-C.
#[pyfunction]
#[pyo3(signature = (config, mode, out=None, agent_cmd=Vec::new(), program=None, restart=true, world_restart=false, namespace=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn run<'py>(
    py: Python<'py>,
    config: PyRef<'_, PyConfig>,
    mode: &str,
    out: Option<PathBuf>,
    agent_cmd: Vec<String>,
    program: Option<PathBuf>,
    restart: bool,
    world_restart: bool,
    namespace: Option<String>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mode = mode_of(py, mode)?;
    let mut cfg = config.config().clone();
    // As `--mode`: a processes mode is the configuration's clock.mode.
    if let Mode::Lockstep | Mode::Realtime | Mode::Free = mode {
        cfg.clock.mode = match mode {
            Mode::Lockstep => ClockMode::Lockstep,
            Mode::Realtime => ClockMode::Realtime,
            _ => ClockMode::Free,
        };
    }
    let in_process = mode == Mode::InProcess;
    let cmds = swarm_tools::cmd::run::check(&cfg, &agent_cmd, &[], in_process, world_restart)
        .map_err(|e| run_error(py, &e))?;
    let mut l = Launch::new(cfg, mode)
        .restart(restart)
        .world_restart(world_restart)
        .agent_cmds(cmds);
    if !in_process {
        l = l.program_with_args(program_of(py, program)?);
    }
    if let Some(o) = out {
        l = l.out(o);
    }
    if let Some(ns) = &namespace {
        l = l.namespace(ns);
    }
    let running = py
        .detach(|| l.start())
        .map_err(|e| run_error(py, &SwarmError::from(e)))?;
    let waited = progress::wait(
        py,
        &|| running.is_finished(),
        &|| {
            let p = running.progress();
            (p.t, p.duration)
        },
        progress.as_ref(),
    );
    if waited.is_err() {
        running.interrupt();
    }
    let dir = running.dir().to_path_buf();
    let ended = py.detach(|| running.wait());
    // After Ctrl-C the run has ended and cleaned up: what it recorded is kept, in the
    // directory the exception names (`run_dir`).
    if let Err(raised) = waited {
        let _ = raised.value(py).setattr("run_dir", dir);
        return Err(raised);
    }
    let finished = ended.map_err(|e| run_error(py, &SwarmError::from(e)))?;
    let d = PyDict::new(py);
    d.set_item("run_dir", &finished.dir)?;
    d.set_item("interrupted", finished.interrupted)?;
    d.set_item(
        "summary_text",
        swarm_launch::summary_text(&finished.summary, &finished.dir),
    )?;
    Ok(d)
}

/// The warning `swarm run` gives for `config` before it runs (steady-state means that
/// will be empty), if any.
#[pyfunction]
pub fn steady_after_warning(config: PyRef<'_, PyConfig>) -> Option<String> {
    swarm_launch::steady_after_warning(config.config())
}
