//! The zenoh sessions of a run, configured in code: the bridge is a peer that listens on
//! the run's endpoint, a remote agent a client that connects to it; neither scouts
//! (no multicast, no gossip), so a session reaches exactly the endpoint it was given.
//! Not for: what the sessions carry (see `bridge` and `agent`).

use crate::error::RemoteError;
use swarm_ipc::Endpoint;
use zenoh::Wait;

fn base(mode: &str) -> Result<zenoh::Config, RemoteError> {
    let mut c = zenoh::Config::default();
    for (key, value) in [
        ("mode", format!("{mode:?}")),
        ("scouting/multicast/enabled", "false".into()),
        ("scouting/gossip/enabled", "false".into()),
    ] {
        c.insert_json5(key, &value)
            .map_err(RemoteError::zenoh(format!("cannot set zenoh's {key}")))?;
    }
    Ok(c)
}

/// The bridge's session: a peer listening on `endpoint`.
pub fn listen(endpoint: &Endpoint) -> Result<zenoh::Session, RemoteError> {
    let mut c = base("peer")?;
    c.insert_json5("listen/endpoints", &format!("[\"{endpoint}\"]"))
        .map_err(RemoteError::zenoh("cannot set zenoh's listen/endpoints"))?;
    zenoh::open(c).wait().map_err(RemoteError::zenoh(format!(
        "cannot listen on {endpoint} (is another run listening there? choose another --listen)"
    )))
}

/// A remote agent's session: a client of the bridge at `endpoint`.
pub fn connect(endpoint: &Endpoint) -> Result<zenoh::Session, RemoteError> {
    let mut c = base("client")?;
    c.insert_json5("connect/endpoints", &format!("[\"{endpoint}\"]"))
        .map_err(RemoteError::zenoh("cannot set zenoh's connect/endpoints"))?;
    zenoh::open(c)
        .wait()
        .map_err(RemoteError::zenoh(format!("cannot connect to {endpoint}")))
}
