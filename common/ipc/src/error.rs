//! The error of every fallible operation of the IPC layer, by kind, so that a caller can
//! tell bad input (exit 2) from a failure of the machine or of iceoryx2 (exit 1), and
//! [`chain`], the one line every swarm process prints an error as: each link of its
//! `source()` chain once, the root after `caused by`.
//! Not for: errors of the loops that use the services (the world and agent processes).

/// What iceoryx2 (or the system under it) said, kept as the source of our error.
pub type Cause = Box<dyn std::error::Error + Send + Sync>;

/// Why an IPC operation failed.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// `SWARM_NAMESPACE` is not 1–8 lowercase letters (bad input).
    #[error("SWARM_NAMESPACE = {0:?}: must be 1 to 8 lowercase letters")]
    BadNamespace(String),
    /// A run id given by the user is not of the form `<namespace><pid>x<hex>` (bad input).
    #[error("run id {0:?} is not of the form <namespace><pid>x<hex>")]
    BadRunId(String),
    /// `SWARM_LOG` is not a log level (bad input); the message names the valid ones.
    #[error("{0}")]
    BadLogLevel(String),
    /// `SWARM_SENSE_SLICE` is not a whole number of at least 1 (bad input).
    #[error("{0}")]
    BadSenseSlice(String),
    /// The run's iceoryx2 configuration or a service name could not be built.
    #[error("{what}")]
    Config {
        what: String,
        #[source]
        source: Cause,
    },
    /// The world could not create a service.
    #[error("cannot create {what}")]
    Create {
        what: String,
        #[source]
        source: Cause,
    },
    /// An agent or a viewer could not open a service the world should have created.
    #[error("cannot open {what} (is the world running?)")]
    Open {
        what: String,
        #[source]
        source: Cause,
    },
    /// A node or a port of a service could not be made, or an operation on one (loan,
    /// send, receive, notify) failed; `what` says which.
    #[error("{what}")]
    Port {
        what: String,
        #[source]
        source: Cause,
    },
}

impl IpcError {
    /// Whether the user gave something invalid (rather than the machine failing).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            IpcError::BadNamespace(_)
                | IpcError::BadRunId(_)
                | IpcError::BadLogLevel(_)
                | IpcError::BadSenseSlice(_)
        )
    }

    /// Maps an iceoryx2 error of a node or a port to [`IpcError::Port`], keeping it as the
    /// source: `.map_err(IpcError::port("cannot create the answered listener"))`. The
    /// text becomes a `String` only when there is an error.
    pub fn port<E: std::error::Error + Send + Sync + 'static>(
        what: &'static str,
    ) -> impl FnOnce(E) -> IpcError {
        move |e| IpcError::Port {
            what: what.to_string(),
            source: Box::new(e),
        }
    }
}

/// An error as the one line the user sees: every link of its `source()` chain once,
/// outermost first, joined by `: `, the root cause after `caused by`:
/// `cannot create the services: cannot create the answered event: caused by
/// EventCreateError::…`. An error without a source is its own text.
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut next = e.source();
    while let Some(cause) = next {
        next = cause.source();
        out.push_str(if next.is_none() { ": caused by " } else { ": " });
        out.push_str(&cause.to_string());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("the root")]
    struct Root;

    #[derive(Debug, thiserror::Error)]
    #[error("the middle")]
    struct Middle(#[source] Root);

    #[test]
    fn the_chain_names_each_link_once_and_the_root_after_caused_by() {
        assert_eq!(chain(&Root), "the root");
        assert_eq!(chain(&Middle(Root)), "the middle: caused by the root");
        let e = IpcError::Create {
            what: "the answered event".into(),
            source: Box::new(Middle(Root)),
        };
        assert_eq!(
            chain(&e),
            "cannot create the answered event: the middle: caused by the root"
        );
        let e = IpcError::port::<Root>("cannot notify the world")(Root);
        assert_eq!(chain(&e), "cannot notify the world: caused by the root");
        assert!(!e.is_bad_input());
        assert!(IpcError::BadRunId("x".into()).is_bad_input());
    }
}
