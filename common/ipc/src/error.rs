//! The error of every fallible operation of the IPC layer, by kind, so that a caller can
//! tell bad input (exit 2) from a failure of the machine or of iceoryx2 (exit 1).
//! Not for: errors of the loops that use the services (the world and agent processes).

/// Why an IPC operation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IpcError {
    /// `SWARM_NAMESPACE` is not 1–8 lowercase letters (bad input).
    #[error("SWARM_NAMESPACE = {0:?}: must be 1 to 8 lowercase letters")]
    BadNamespace(String),
    /// A run id given by the user is not of the form `<namespace><pid>x<hex>` (bad input).
    #[error("run id {0:?} is not of the form <namespace><pid>x<hex>")]
    BadRunId(String),
    /// The run's iceoryx2 configuration or a service name could not be built.
    #[error("{0}")]
    Config(String),
    /// The world could not create a service (iceoryx2 said why).
    #[error("cannot create {what}: {detail}")]
    Create { what: String, detail: String },
    /// An agent or a viewer could not open a service the world should have created.
    #[error("cannot open {what} (is the world running?): {detail}")]
    Open { what: String, detail: String },
}

impl IpcError {
    /// Whether the user gave something invalid (rather than the machine failing).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, IpcError::BadNamespace(_) | IpcError::BadRunId(_))
    }
}

/// The process loops report errors as text; an IPC error keeps its message.
impl From<IpcError> for String {
    fn from(e: IpcError) -> String {
        e.to_string()
    }
}
