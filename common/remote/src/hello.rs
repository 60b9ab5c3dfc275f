//! The hello over zenoh: before its first command, a remote agent asks the bridge to
//! admit it with a query on `swarm/<run>/agent/<id>/hello` whose payload is a [`Hello`]
//! (JSON: protocol version, run id, agent id, the run's token). The bridge answers with
//! a [`Welcome`] (a session key that the agent attaches to every command, and the run's
//! `config.toml`) or with an error reply naming the [`Refusal`].
//! Not for: deciding (see `gate`) or the iceoryx2 hello (`seq = HELLO_SEQ`), which the
//! agent still sends, as its first command, once admitted.

use serde::{Deserialize, Serialize};

/// What a remote agent asks to be admitted with.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Hello {
    /// `PROTOCOL_VERSION` of the agent.
    pub protocol: u32,
    /// The run id it was told.
    pub run: String,
    /// Its agent id.
    pub agent: u32,
    /// The run's token.
    pub token: String,
}

/// The bridge's answer to an admitted agent.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Welcome {
    /// Attached to every command; commands without it are dropped.
    pub session: String,
    /// The run's resolved `config.toml`.
    pub config: String,
}

/// Why a hello was refused; the text is the error reply's payload.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    /// The payload is not a `Hello`.
    #[error("not a hello (JSON with protocol, run, agent, token)")]
    Malformed,
    /// Another protocol version.
    #[error("protocol version {got}, expected {expected}")]
    Version { got: u32, expected: u32 },
    /// A hello for another run (or whose body names another run than its key).
    #[error("wrong run id {0:?}")]
    WrongRun(String),
    /// The key's agent id and the body's differ.
    #[error("the hello of agent {body} came on the key of agent {key}")]
    WrongAgent { key: u32, body: u32 },
    /// An id that is not one of the run's remote agents.
    #[error("agent {id} is not a remote agent of this run (remote: {remote})")]
    NotRemote { id: u32, remote: String },
    /// The token is not the run's.
    #[error("wrong token")]
    WrongToken,
}
