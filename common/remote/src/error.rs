//! Why the bridge or a remote agent stops, by kind ([`RemoteError`]), and why a payload
//! was not a message ([`WireError`]). Bad input (a wrong token file, a refused hello, a
//! bad command line) is exit 2; the world gone is exit 3 as for a local agent; anything
//! else 1. zenoh's and iceoryx2's own errors are kept as the source.
//! Not for: a refused hello as the bridge sees it (a `hello::Refusal`, counted, not fatal).

use std::path::PathBuf;

/// A payload whose length is not that of its message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WireError {
    /// A sense sample must be 112 bytes and whole 72-byte radio messages.
    #[error("a sense sample of {0} bytes (a 112-byte header and 72 bytes per radio message)")]
    SenseLength(usize),
    /// A command must be 144 bytes.
    #[error("a command of {0} bytes (a command is 144)")]
    CommandLength(usize),
    /// A fix (a free-mode blackboard entry) must be 120 bytes.
    #[error("a fix of {0} bytes (a fix is 120)")]
    FixLength(usize),
    /// A clock query must be 8 bytes (`t1`) or 24 (`t1` and the previous sample).
    #[error("a clock query of {0} bytes (8, or 24 with the previous sample)")]
    ClockQueryLength(usize),
    /// A clock reply must be 24 bytes (`t1`, `t2`, `t3`).
    #[error("a clock reply of {0} bytes (a reply is 24)")]
    ClockReplyLength(usize),
}

/// Why the bridge or a remote agent failed.
#[derive(Debug, thiserror::Error)]
pub enum RemoteError {
    /// The command line is wrong (bad input); the message names what is valid.
    #[error("{0}")]
    Usage(String),
    /// The token file cannot be read (bad input: the path the user gave).
    #[error("cannot read the token file {}", path.display())]
    ReadToken {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The token file holds no token (bad input).
    #[error("the token file {} is empty", .0.display())]
    EmptyToken(PathBuf),
    /// The run's `config.toml` cannot be read (the bridge).
    #[error("cannot read {}", path.display())]
    ReadConfig {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The configuration (the run directory's, or the one a welcome carried) is invalid.
    #[error("the run's configuration")]
    BadConfig(#[source] Box<swarm_model::config::ConfigError>),
    /// A zenoh session or one of its declarations failed; `what` says which.
    #[error("{what}")]
    Zenoh {
        what: String,
        #[source]
        source: zenoh::Error,
    },
    /// The zenoh configuration file (`--zenoh-config`) cannot be read or zenoh refuses it
    /// (bad input: the path the user gave).
    #[error("the zenoh configuration file {}", path.display())]
    ZenohConfig {
        path: PathBuf,
        #[source]
        source: zenoh::Error,
    },
    /// The world refused this agent's hello (bad input: the token, the run or the id).
    #[error("the world at {endpoint} refused my hello: {reason}")]
    Refused { endpoint: String, reason: String },
    /// No world of the run answered the hello in time.
    #[error("no world of run {run} answered at {endpoint} within {waited_s:.0} s (is `swarm run --remote` running, with this --listen?)")]
    NoWorld {
        run: String,
        endpoint: String,
        waited_s: f64,
    },
    /// The welcome was not what a bridge sends.
    #[error("a malformed welcome from the world")]
    BadWelcome(#[source] serde_json::Error),
    /// A payload that is not a message.
    #[error("a malformed message from the world")]
    Wire(#[from] WireError),
    /// The world went away without saying the run is over.
    #[error("the world of run {0} is gone")]
    WorldGone(String),
    /// The world's iceoryx2 side (the bridge).
    #[error(transparent)]
    Ipc(#[from] swarm_ipc::IpcError),
    /// The agent's controller could not be built or failed at a tick (a controller from
    /// outside the registry: a Python one).
    #[error(transparent)]
    Controller(#[from] swarm_agent::ControllerError),
}

impl RemoteError {
    /// Whether the user gave something invalid (exit 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            RemoteError::Usage(_)
                | RemoteError::ReadToken { .. }
                | RemoteError::EmptyToken(_)
                | RemoteError::ZenohConfig { .. }
                | RemoteError::Refused { .. }
        )
    }

    /// `.map_err(RemoteError::zenoh("cannot open the zenoh session"))`.
    pub(crate) fn zenoh(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> RemoteError {
        let what = what.into();
        move |source| RemoteError::Zenoh { what, source }
    }
}
