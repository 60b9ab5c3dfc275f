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
//! refuses is bad input, named. (The far end's file has its own rule, see
//! [`client_config`].)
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
    let mut c = config_file(path)?;
    let mut set = |key: &str, value: &str| c.insert_json5(key, value).map_err(bad);
    set("mode", "\"peer\"")?;
    for part in ["multicast", "gossip"] {
        if !text.contains(part) {
            set(&format!("scouting/{part}/enabled"), "false")?;
        }
    }
    Ok(c)
}

/// The bridge's session without a configuration file: a peer listening on `endpoint`.
pub fn listen(endpoint: &Endpoint) -> Result<zenoh::Session, RemoteError> {
    listen_with(endpoint, None)
}

/// The bridge's session: a peer listening on `endpoint`, from the user's zenoh
/// configuration file if given.
pub fn listen_with(
    endpoint: &Endpoint,
    file: Option<&Path>,
) -> Result<zenoh::Session, RemoteError> {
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

/// A remote agent's session: a client of the bridge at `endpoint`, configured by
/// [`client_config`] (`swarm agent --connect … --zenoh-config FILE`).
///
/// A client whose link drops (the bridge gone, a partition past the lease) reconnects
/// by itself, for as long as it lives, and declares its subscribers and queryables
/// again (zenoh 1.10: the runtime's `closed_session` retries the configured connect
/// endpoints; client mode only exits on failure at its first open, which `join`
/// retries). We retry every 250 ms, at most every second, instead of zenoh's 1 s
/// doubling to 4 s, so that the agent is back within a second of the link.
pub fn connect(config: &zenoh::Config, endpoint: &Endpoint) -> Result<zenoh::Session, RemoteError> {
    zenoh::open(config.clone())
        .wait()
        .map_err(RemoteError::zenoh(format!("cannot connect to {endpoint}")))
}

/// The configuration [`connect`] opens: ours, or `file`'s (a key the file sets to other
/// than zenoh's default is the file's), a client of `endpoint` only.
pub fn client_config(
    endpoint: &Endpoint,
    file: Option<&Path>,
) -> Result<zenoh::Config, RemoteError> {
    let ours = [
        ("scouting/multicast/enabled", "false"),
        ("scouting/gossip/enabled", "false"),
        (
            "connect/retry",
            "{period_init_ms: 250, period_max_ms: 1000, period_increase_factor: 2}",
        ),
    ];
    let mut c = match file {
        Some(path) => config_file(path)?,
        None => zenoh::Config::default(),
    };
    let default = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, key: &str, value: &str| {
        c.insert_json5(key, value)
            .map_err(RemoteError::zenoh(format!("cannot set zenoh's {key}")))
    };
    for (key, value) in ours {
        if file.is_none() || c.get_json(key).ok() == default.get_json(key).ok() {
            set(&mut c, key, value)?;
        }
    }
    set(&mut c, "mode", "\"client\"")?;
    set(&mut c, "connect/endpoints", &format!("[\"{endpoint}\"]"))?;
    Ok(c)
}

/// A zenoh configuration file (JSON5, zenoh's format); a bad one is bad input naming it.
fn config_file(path: &Path) -> Result<zenoh::Config, RemoteError> {
    zenoh::Config::from_file(path).map_err(|source| RemoteError::ZenohConfig {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_client_retries_quickly_unless_its_file_says_otherwise() {
        let ep = Endpoint::parse("tcp/127.0.0.1:7447").unwrap();
        let ours = client_config(&ep, None).unwrap();
        assert_eq!(
            ours.get_json("connect/retry").unwrap(),
            r#"{"period_init_ms":250,"period_max_ms":1000,"period_increase_factor":2.0}"#
        );
        assert_eq!(
            ours.get_json("connect/endpoints").unwrap(),
            r#"["tcp/127.0.0.1:7447"]"#
        );
        assert_eq!(
            ours.get_json("scouting/multicast/enabled").unwrap(),
            "false"
        );
        let dir = std::env::temp_dir().join(format!("swarm-session-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("z.json5");
        std::fs::write(
            &file,
            "{ scouting: { multicast: { enabled: true } }, connect: { retry: { period_max_ms: 3000 } } }",
        )
        .unwrap();
        let theirs = client_config(&ep, Some(&file)).unwrap();
        assert_eq!(
            theirs.get_json("scouting/multicast/enabled").unwrap(),
            "true"
        );
        assert!(theirs
            .get_json("connect/retry")
            .unwrap()
            .contains(r#""period_max_ms":3000"#));
        assert_eq!(theirs.get_json("mode").unwrap(), "\"client\"");
        // What the file leaves at zenoh's default is ours.
        assert_eq!(theirs.get_json("scouting/gossip/enabled").unwrap(), "false");
        std::fs::write(&file, "{ mode: ").unwrap();
        let e = client_config(&ep, Some(&file)).unwrap_err();
        assert!(e.is_bad_input());
        assert!(e.to_string().contains("z.json5"), "{e}");
        let e = client_config(&ep, Some(&dir.join("none.json5"))).unwrap_err();
        assert!(e.to_string().contains("none.json5"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
