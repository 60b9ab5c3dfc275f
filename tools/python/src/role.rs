//! The process roles of a run, run from Python: `python -m swarm._role world …` is
//! `swarm world …`. A process run launched from Python names this runner as its program
//! (`swarm_launch::Program`), so its world and agents are the same code as the `swarm`
//! executable's, linked into this module.
//! Not for: what a role does (see `swarm_tools::role_main`).

use pyo3::prelude::*;

/// Runs the role `argv[0]` (`world`, `agent`, `bridge`) with the arguments after it and
/// returns the process's exit code (2 for bad arguments, said on stderr). The role owns
/// the process until it ends: its signal handlers replace Python's.
#[pyfunction]
pub fn role_main(py: Python<'_>, argv: Vec<String>) -> i32 {
    let Some((role, args)) = argv.split_first() else {
        swarm_ipc::eline!("swarm: no role given: the roles are world, agent and bridge");
        return 2;
    };
    py.detach(|| swarm_tools::role_main(role, args))
}
