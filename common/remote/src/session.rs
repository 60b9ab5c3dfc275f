//! The zenoh sessions of a run, configured in code: the bridge is a peer that listens on
//! the run's endpoint, a remote agent a client that connects to it; neither scouts
//! (no multicast, no gossip), so a session reaches exactly the endpoint it was given.
//!
//! The bridge's session may start from the user's zenoh configuration file (`swarm run
//! --zenoh-config FILE`, zenoh's own JSON5 format, for what zenoh can do beyond this:
//! TLS settings, routers, scouting...). The file is the **base** and the run's settings
//! go on top, because the run's identity must not depend on it: `mode` is `peer` and
//! `listen/endpoints` is the `--listen` endpoint (the one the agents' lines name), the
//! file's own listen endpoints replaced. Scouting stays off as without a file, unless
//! the file names `multicast` or `gossip`: then that part of scouting is the file's
//! (zenoh's defaults for what it leaves out). A file that is missing or that zenoh
//! refuses is bad input, named.
//! Not for: what the sessions carry (see `bridge` and `agent`).

use crate::error::RemoteError;
use std::path::Path;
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

/// The user's zenoh configuration file, read and checked by zenoh, with the run's
/// settings on top (see the module's doc): bad input if zenoh refuses it.
pub fn user_config(path: &Path) -> Result<zenoh::Config, RemoteError> {
    let bad = |source| RemoteError::ZenohConfig {
        path: path.to_path_buf(),
        source,
    };
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.into()))?;
    let mut c = zenoh::Config::from_file(path).map_err(bad)?;
    let mut set = |key: &str, value: &str| c.insert_json5(key, value).map_err(bad);
    set("mode", "\"peer\"")?;
    for part in ["multicast", "gossip"] {
        if !text.contains(part) {
            set(&format!("scouting/{part}/enabled"), "false")?;
        }
    }
    Ok(c)
}

/// The bridge's session: a peer listening on `endpoint`, from the user's zenoh
/// configuration file if given.
pub fn listen(endpoint: &Endpoint, file: Option<&Path>) -> Result<zenoh::Session, RemoteError> {
    let mut c = match file {
        Some(f) => user_config(f)?,
        None => base("peer")?,
    };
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
