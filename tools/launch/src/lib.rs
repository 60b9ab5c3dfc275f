//! `swarm-launch`: starting a run of swarm, the way every front end does (the `swarm`
//! command today; a Python package or a bridge to other hosts next), without shelling
//! out to `swarm`.
//!
//! A run is built from a resolved, validated `swarm_model::Config` and what it needs
//! beyond it, as a [`Launch`]: its [`Mode`] (in-process, or processes in lockstep,
//! realtime or free mode), its run directory, the agents that run an external program
//! ([`AgentCmds`]), the restart options, and for a front end that is not `swarm` itself,
//! the `swarm` executable its processes re-execute ([`Launch::program`]). Then:
//!
//! * [`Launch::check`] refuses what cannot run (bad input), [`Launch::create_dir`]
//!   writes the run directory and its `config.toml`;
//! * [`Launch::run`] runs it in this thread, telling an [`Observer`] its [`Progress`];
//!   [`Launch::start`] runs it on a thread of its own and gives a [`Running`] handle;
//! * an [`Interrupt`] ([`Launch::interrupt`], [`Running::interrupt`]) stops it as
//!   SIGINT does, with everything recorded so far;
//! * it ends as a [`Finished`] run: its `Summary` (what `summary.json` says), its run
//!   directory, whether it was interrupted; or as a [`LaunchError`], which says whether
//!   the input was bad ([`LaunchError::is_bad_input`]) or the run interrupted before
//!   it had a summary ([`LaunchError::is_interrupted`]).
//!
//! Inside, each layer uses only those below it: `launch` (the API above), `engine` (the
//! in-process reference engine, also [`Engine`] stepped by hand) and `supervisor` (the
//! processes of a run: set up, watch, restart, tear down, with the [`Watch`] hook `swarm
//! soak` acts through), `role` (this executable, or [`Launch::program`], re-executed in
//! a role, every child isolated), `agent_cmd` (external agent programs), `remote` (the
//! agents on other machines, [`RemoteAgents`], whose bridge is `swarm-remote`'s, and
//! `remote_figures`, the `"remote"` object of their runs' `summary.json`), `progress`
//! (the terminal line, [`ProgressLine`]), `observe` and `interrupt`, and `run_files`
//! (the run-directory files the tools write: `config.toml`, `events.log`, the printed
//! summary, `soak.csv`).
//!
//! Not for: the command line (see `swarm-tools`), the model (see `swarm-world`,
//! `swarm-agent`), or reading run directories back (see `swarm-rundir`).

mod agent_cmd;
mod engine;
mod error;
mod interrupt;
mod launch;
mod observe;
mod progress;
mod remote;
mod remote_figures;
mod role;
mod run_files;
mod supervisor;

pub use agent_cmd::{AgentCmdError, AgentCmds, Problem as AgentCmdProblem};
pub use engine::{check_in_process, run as run_in_process, Engine, InProcess};
pub use error::{LaunchError, Result};
pub use interrupt::Interrupt;
pub use launch::{Finished, Launch, Mode, Running};
pub use observe::{Observer, Progress};
pub use progress::ProgressLine;
pub use remote::{RemoteAgents, TOKEN_FILE};
pub use role::{role, role_args, Program};
pub use run_files::provenance::{host_name, now as provenance_now};
pub use run_files::summary::{
    print as print_summary, steady_after_warning, text as summary_text, why_no_means,
};
pub use run_files::{create as create_run_dir, fresh, timestamp, EventLog, Sample, SOAK_HEADER};
pub use supervisor::{clean_stale, Run, Watch};
pub use swarm_rundir::Summary;
