//! Why the world process stops before the run ends, by kind, each with its cause: the
//! exchange with the agents ([`ExchangeError`]) and the process as a whole
//! ([`WorldError`]). The process prints the chain of causes as one line
//! (`swarm world: …`, made by `swarm_ipc::chain`) and sends it to the supervisor.
//! Not for: the recorder's errors (see `record`) or the model's.

use iceoryx2::port::listener::ListenerWaitError;
use std::path::PathBuf;
use swarm_ipc::IpcError;

/// Why the world's exchange of sense samples and commands with the agents failed.
#[derive(Debug, thiserror::Error)]
pub enum ExchangeError {
    /// A port failed (iceoryx2 says why).
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// Waiting for the agents' notifications failed, and not because of a signal.
    #[error("cannot take the agents' notifications from the answered event")]
    Wait(#[source] ListenerWaitError),
    /// An agent's sense publisher could not be replaced by a larger one (that failure was
    /// reported): nothing can be sent to the agent.
    #[error("agent {0}'s sense publisher is gone")]
    NoSensePublisher(u32),
}

impl ExchangeError {
    /// The error of a wait that did not end by a signal; `None` for a signal (the loop
    /// goes round to its checks).
    pub(super) fn of_wait(e: ListenerWaitError) -> Option<ExchangeError> {
        (e != ListenerWaitError::InterruptSignal).then_some(ExchangeError::Wait(e))
    }
}

/// Why the world process failed.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The run's `config.toml` could not be read.
    #[error("cannot read {}", path.display())]
    ReadConfig {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The run's `config.toml` is not a valid configuration.
    #[error("{}", path.display())]
    BadConfig {
        path: PathBuf,
        #[source]
        source: Box<swarm_model::config::ConfigError>,
    },
    /// Its node, a service or a port could not be made (iceoryx2 says why).
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The world could not be built from the configuration.
    #[error(transparent)]
    Init(#[from] crate::sim::init::InitError),
    /// The resume point could not be read.
    #[error(transparent)]
    Resume(#[from] crate::run::resume::ResumeError),
    /// The resume point does not fit the configuration.
    #[error(transparent)]
    Restore(#[from] crate::sim::step::RestoreError),
    /// The recorder failed.
    #[error(transparent)]
    Record(#[from] crate::run::record::RecordError),
    /// The exchange with the agents failed while they joined.
    #[error(transparent)]
    Exchange(#[from] ExchangeError),
    /// The step loop stopped on a failure.
    #[error(transparent)]
    Loop(#[from] crate::run::driver::LoopError<ExchangeError>),
    /// Not every agent said hello within the join timeout (the supervisor names them).
    #[error("not every agent joined in time")]
    JoinTimeout,
}
