//! Why an agent process stops before the run ends: by kind, each with its cause, so that
//! its one line on stderr (`swarm agent K: …`, made by `swarm_ipc::chain`) says what it
//! was doing and why.
//! Not for: a sense sample the controller refuses (the agent says so and goes on).

use crate::controller::ControllerError;
use std::path::PathBuf;
use swarm_ipc::IpcError;

/// Why the agent process failed.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The run's `config.toml` could not be read.
    #[error("cannot read {}", path.display())]
    ReadConfig {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The run's `config.toml` is not a valid configuration (bad input).
    #[error("{}", path.display())]
    BadConfig {
        path: PathBuf,
        #[source]
        source: Box<swarm_model::config::ConfigError>,
    },
    /// The agent's id is not one of the run's (bad input).
    #[error("agent id {id} is out of range: the run has {agents} agents (0..{agents})")]
    IdOutOfRange { id: u32, agents: u32 },
    /// Its node, a service or a port failed (iceoryx2 says why).
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The controller could not be built, or failed at a tick (a controller from
    /// outside the registry: a Python one).
    #[error(transparent)]
    Controller(#[from] ControllerError),
    /// The world process went away without saying the run is over.
    #[error("the world (pid {0}) is gone")]
    WorldGone(u32),
}
