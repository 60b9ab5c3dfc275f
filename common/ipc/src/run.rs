//! A run's identity on this machine: its run id, iceoryx2 prefix and root path, and the
//! iceoryx2 configuration every process of the run builds in code.
//! Not for: service names and limits (see `services`, `limits`) or finding dead runs
//! (see `cleanup`).

use crate::error::IpcError;
use iceoryx2::prelude::*;
use std::path::PathBuf;

/// Where every run keeps its iceoryx2 files: shared-memory segments as
/// `/dev/shm/<prefix>*`, everything else in the directory `/dev/shm/<prefix>root/`.
/// The root is on tmpfs on purpose: on ext4 (`/tmp`) creating the thousands of small
/// files of a 1000-agent run took 9 s, mostly inode allocation in the kernel.
pub const SHM_DIR: &str = "/dev/shm";

/// The default namespace of run ids; tests set `SWARM_NAMESPACE` to keep to their own.
pub const DEFAULT_NAMESPACE: &str = "sw";

/// A run's identity: `<namespace><supervisor pid>x<nonce>`, e.g. `sw4242x1a2b`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunId(pub String);

/// The namespace from `SWARM_NAMESPACE`, if it is 1–8 lowercase letters.
pub fn namespace() -> Result<String, IpcError> {
    match std::env::var("SWARM_NAMESPACE") {
        Err(_) => Ok(DEFAULT_NAMESPACE.to_string()),
        Ok(ns) if !ns.is_empty() && ns.len() <= 8 && ns.bytes().all(|b| b.is_ascii_lowercase()) => {
            Ok(ns)
        }
        Ok(ns) => Err(IpcError::BadNamespace(ns)),
    }
}

impl RunId {
    /// A fresh id for a run supervised by this process.
    pub fn new(namespace: &str) -> RunId {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        RunId(format!(
            "{namespace}{}x{:x}",
            std::process::id(),
            nanos & 0xffff
        ))
    }

    /// Parses and checks an id given on the command line.
    pub fn parse(s: &str) -> Result<RunId, IpcError> {
        let ok = !s.is_empty()
            && s.len() <= 40
            && s.bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit());
        if ok && split_run_id(s).is_some() {
            Ok(RunId(s.to_string()))
        } else {
            Err(IpcError::BadRunId(s.to_string()))
        }
    }

    /// The iceoryx2 file prefix of this run.
    pub fn prefix(&self) -> String {
        format!("{}_", self.0)
    }

    /// The iceoryx2 root path of this run (it starts with the run's prefix too).
    pub fn root(&self) -> PathBuf {
        PathBuf::from(SHM_DIR).join(format!("{}root", self.prefix()))
    }

    /// The supervisor's pid, encoded in the id.
    pub fn supervisor_pid(&self) -> Option<u32> {
        split_run_id(&self.0).map(|(_, pid)| pid)
    }
}

/// `(namespace, pid)` of a run id.
pub(crate) fn split_run_id(s: &str) -> Option<(&str, u32)> {
    let x = s.rfind('x')?;
    let head = &s[..x];
    if s[x + 1..].is_empty() || !s[x + 1..].bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let digits = head.bytes().rev().take_while(u8::is_ascii_digit).count();
    if digits == 0 || digits == head.len() {
        return None;
    }
    let (ns, pid) = head.split_at(head.len() - digits);
    Some((ns, pid.parse().ok()?))
}

/// The iceoryx2 configuration of a run, built in code (no config file is read): its own
/// prefix and root, no dead-node scans on creation, destruction or open (they cost
/// O(nodes) each; the world cleans dead agents itself), small expired-connection buffers.
pub fn iceoryx_config(run: &RunId) -> Result<Config, IpcError> {
    iceoryx_config_at(&run.prefix(), &format!("{}/", run.root().display()))
}

/// [`iceoryx_config`] for any prefix and root directory (`root` ends with `/`): the
/// raw ping-pong baseline of `swarm bench` measures iceoryx2 with the run's settings.
pub fn iceoryx_config_at(prefix: &str, root: &str) -> Result<Config, IpcError> {
    let mut cfg = Config::default();
    cfg.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| IpcError::Config {
        what: format!("bad prefix {prefix:?}"),
        source: Box::new(e),
    })?;
    cfg.global
        .set_root_path(&Path::new(root.as_bytes()).map_err(|e| IpcError::Config {
            what: format!("bad root path {root:?}"),
            source: Box::new(e),
        })?);
    cfg.global.node.cleanup_dead_nodes_on_creation = false;
    cfg.global.node.cleanup_dead_nodes_on_destruction = false;
    cfg.global.service.cleanup_dead_nodes_on_open = false;
    cfg.defaults
        .publish_subscribe
        .subscriber_expired_connection_buffer = 2;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_ids_round_trip() {
        let id = RunId::new("sw");
        let parsed = RunId::parse(&id.0).unwrap();
        assert_eq!(parsed.supervisor_pid(), Some(std::process::id()));
        assert_eq!(split_run_id("test12x0f"), Some(("test", 12)));
        assert_eq!(split_run_id("sw12x"), None);
        assert_eq!(split_run_id("12x3"), None);
        assert!(RunId::parse("SW12x3").is_err());
        assert!(id.prefix().ends_with('_'));
        assert!(id.root().starts_with(SHM_DIR));
        assert!(id
            .root()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with(&id.prefix()));
    }
}
