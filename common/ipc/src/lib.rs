//! `swarm-ipc`: what the world, the agents, the supervisor and the viewers must agree on
//! to find each other over iceoryx2, and the process plumbing they share.
//!
//! * [`RunId`] names a run; [`iceoryx_config`] is the iceoryx2 configuration of its
//!   processes (own prefix and root in `/dev/shm`, no dead-node scans);
//! * the services of a run ([`sense_service`], [`command_service`], [`wake_service`],
//!   [`answered_service`], [`telemetry_service`], and in free mode [`fixes_service`])
//!   with every limit spelled out once in [`limits`] and used on both sides, since iceoryx2 refuses to open a service whose
//!   requested limits exceed the created ones;
//! * stale-run cleanup ([`find_runs`], [`remove_run_files`], [`active_runs`]);
//! * [`timer`], the run's shared monotonic clock with absolute-deadline sleeps, and
//!   [`wait_and_take`], a listener's wait in one poll(2);
//! * [`log`], one log level for every process of a run and iceoryx2 (`SWARM_LOG`, `swarm -v`);
//! * the command lines of the world and agent roles ([`RoleArgs`], [`WorldArgs`],
//!   [`AgentArgs`]), built by the supervisor and parsed by the roles, one type each, and
//!   those of agents on other machines ([`BridgeArgs`], the zenoh [`Endpoint`]);
//! * [`signals`] (SIGINT/SIGTERM as a polled flag) and process helpers
//!   ([`raise_fd_limit`], [`die_with_parent`], [`process_alive`]);
//! * [`sys`], every libc call of the workspace behind a safe function that says why the
//!   standard library is not enough.
//!
//! The wire messages themselves are model types (`swarm_model::protocol`); this crate
//! turns on their `ZeroCopySend` derive.
//!
//! Every fallible operation returns [`IpcError`], whose kind tells bad input from failure
//! and which keeps iceoryx2's own error as its source; [`chain`] is the one line every
//! swarm process prints an error as (`…: caused by <iceoryx2's words>`).
//!
//! Not for: the loops that use the services (see `swarm_world::process` and
//! `swarm_agent::process`), or the model (see `swarm-model`).

mod cleanup;
mod endpoint;
mod error;
pub mod limits;
pub mod log;
mod process;
#[cfg(test)]
mod protocol_doc;
mod remote_args;
mod role_args;
mod run;
mod services;
pub mod signals;
pub mod sys;
pub mod timer;
mod wait;
#[cfg(test)]
mod wire_names;

pub use cleanup::{active_runs, files_of, find_runs, remove_run_files, StaleRun};
pub use endpoint::{Endpoint, EndpointError, DEFAULT_LISTEN};
pub use error::{chain, Cause, IpcError};
pub use process::{die_with_parent, process_alive, raise_fd_limit};
pub use remote_args::{BridgeArgs, BridgeReport};
pub use role_args::{AgentArgs, RoleArgs, RoleArgsError, WorldArgs};
pub use run::{iceoryx_config, iceoryx_config_at, namespace, RunId, DEFAULT_NAMESPACE, SHM_DIR};
pub use services::{
    answered_service, command_name, command_service, fixes_service, sense_name, sense_service,
    telemetry_service, wake_name, wake_service, CommandService, EventService, FixesService,
    SenseService, Side, TelemetryService, ANSWERED_NAME, FIXES_NAME, TELEMETRY_NAME,
    VIEWER_NODE_NAME,
};
pub use wait::wait_and_take;
