//! What the world and agent processes must agree on to find each other over iceoryx2:
//! the per-run iceoryx2 configuration (prefix and root path), the service names, the
//! service limits, and how a dead run's files are found and removed.
//!
//! Every limit is spelled out here once and used on both sides of every service, since
//! iceoryx2 refuses to open a service whose requested limits exceed the created ones.
//! Not for: the loops that use the services (see `swarm_world::process` and
//! `swarm_agent::process`).

use crate::protocol::{Command, RadioMsg, SenseHeader, TelemetryAgent, TelemetryHeader};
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
pub fn namespace() -> Result<String, String> {
    match std::env::var("SWARM_NAMESPACE") {
        Err(_) => Ok(DEFAULT_NAMESPACE.to_string()),
        Ok(ns) if !ns.is_empty() && ns.len() <= 8 && ns.bytes().all(|b| b.is_ascii_lowercase()) => {
            Ok(ns)
        }
        Ok(ns) => Err(format!(
            "SWARM_NAMESPACE = {ns:?}: must be 1 to 8 lowercase letters"
        )),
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
    pub fn parse(s: &str) -> Result<RunId, String> {
        let ok = !s.is_empty()
            && s.len() <= 40
            && s.bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit());
        if ok && split_run_id(s).is_some() {
            Ok(RunId(s.to_string()))
        } else {
            Err(format!(
                "run id {s:?} is not of the form <namespace><pid>x<hex>"
            ))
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
fn split_run_id(s: &str) -> Option<(&str, u32)> {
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
pub fn iceoryx_config(run: &RunId) -> Result<Config, String> {
    iceoryx_config_at(&run.prefix(), &format!("{}/", run.root().display()))
}

/// [`iceoryx_config`] for any prefix and root directory (`root` ends with `/`): the
/// raw ping-pong baseline of `swarm bench` measures iceoryx2 with the run's settings.
pub fn iceoryx_config_at(prefix: &str, root: &str) -> Result<Config, String> {
    let mut cfg = Config::default();
    cfg.global.prefix =
        FileName::new(prefix.as_bytes()).map_err(|e| format!("bad prefix: {e:?}"))?;
    cfg.global
        .set_root_path(&Path::new(root.as_bytes()).map_err(|e| format!("bad root path: {e:?}"))?);
    cfg.global.node.cleanup_dead_nodes_on_creation = false;
    cfg.global.node.cleanup_dead_nodes_on_destruction = false;
    cfg.global.service.cleanup_dead_nodes_on_open = false;
    cfg.defaults
        .publish_subscribe
        .subscriber_expired_connection_buffer = 2;
    Ok(cfg)
}

/// Service names of a run. Names are relative to the run's prefix.
pub fn sense_name(agent: u32) -> String {
    format!("swarm/agent/{agent}/sense")
}
pub fn command_name(agent: u32) -> String {
    format!("swarm/agent/{agent}/command")
}
pub fn wake_name(agent: u32) -> String {
    format!("swarm/agent/{agent}/wake")
}
/// The shared event on which agent `i` tells the world it answered, with event id `i`.
pub const ANSWERED_NAME: &str = "swarm/answered";
/// The world's true state for viewers (`swarm view`), see [`telemetry_service`].
pub const TELEMETRY_NAME: &str = "swarm/telemetry";
/// The node name every viewer takes, so that a viewer can tell dead viewers' nodes
/// (which it may clean) from the run's own.
pub const VIEWER_NODE_NAME: &str = "viewer";

/// Which end of the services a process is: the world creates them, agents open them
/// (an agent never creates a service a dead world left behind).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    World,
    Agent,
}

pub type SenseService = iceoryx2::service::port_factory::publish_subscribe::PortFactory<
    ipc::Service,
    [RadioMsg],
    SenseHeader,
>;
pub type CommandService =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Command, ()>;
pub type EventService = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;
pub type TelemetryService = iceoryx2::service::port_factory::publish_subscribe::PortFactory<
    ipc::Service,
    [TelemetryAgent],
    TelemetryHeader,
>;

/// Maps an iceoryx2 error to a message that says what was being done:
/// `.map_err(err("cannot create the answered listener"))`.
pub fn err<E: std::fmt::Debug>(what: &str) -> impl FnOnce(E) -> String + '_ {
    move |e| format!("{what}: {e:?}")
}

fn name(s: &str) -> Result<ServiceName, String> {
    ServiceName::new(s).map_err(|e| format!("bad service name {s:?}: {e:?}"))
}

fn opened<T, E: std::fmt::Debug>(r: Result<T, E>, side: Side, what: &str) -> Result<T, String> {
    r.map_err(|e| match side {
        Side::World => format!("cannot create {what}: {e:?}"),
        Side::Agent => format!("cannot open {what} (is the world running?): {e:?}"),
    })
}

/// Agent `id`'s sense service, with the settings both sides use.
pub fn sense_service(
    node: &Node<ipc::Service>,
    id: u32,
    side: Side,
) -> Result<SenseService, String> {
    let b = node
        .service_builder(&name(&sense_name(id))?)
        .publish_subscribe::<[RadioMsg]>()
        .user_header::<SenseHeader>()
        .max_publishers(limits::SENSE_PUBLISHERS)
        .max_subscribers(limits::SENSE_SUBSCRIBERS)
        .max_nodes(limits::PER_AGENT_NODES)
        .subscriber_max_buffer_size(limits::SENSE_BUFFER)
        .history_size(0)
        .enable_safe_overflow(true);
    let what = format!("the sense service of agent {id}");
    match side {
        Side::World => opened(b.open_or_create(), side, &what),
        Side::Agent => opened(b.open(), side, &what),
    }
}

/// Agent `id`'s command service, with the settings both sides use.
pub fn command_service(
    node: &Node<ipc::Service>,
    id: u32,
    side: Side,
) -> Result<CommandService, String> {
    let b = node
        .service_builder(&name(&command_name(id))?)
        .publish_subscribe::<Command>()
        .max_publishers(limits::COMMAND_PUBLISHERS)
        .max_subscribers(limits::COMMAND_SUBSCRIBERS)
        .max_nodes(limits::PER_AGENT_NODES)
        .subscriber_max_buffer_size(limits::COMMAND_BUFFER)
        .history_size(0)
        .enable_safe_overflow(true);
    let what = format!("the command service of agent {id}");
    match side {
        Side::World => opened(b.open_or_create(), side, &what),
        Side::Agent => opened(b.open(), side, &what),
    }
}

/// Agent `id`'s wake-up event, with the settings both sides use.
pub fn wake_service(
    node: &Node<ipc::Service>,
    id: u32,
    side: Side,
) -> Result<EventService, String> {
    let b = node
        .service_builder(&name(&wake_name(id))?)
        .event()
        .max_notifiers(limits::WAKE_NOTIFIERS)
        .max_listeners(limits::WAKE_LISTENERS)
        .max_nodes(limits::PER_AGENT_NODES);
    let what = format!("the wake event of agent {id}");
    match side {
        Side::World => opened(b.open_or_create(), side, &what),
        Side::Agent => opened(b.open(), side, &what),
    }
}

/// The shared answered event of a run of `agents` agents (event id = agent id; id
/// `agents` is sent when a dead notifier is cleaned up).
pub fn answered_service(
    node: &Node<ipc::Service>,
    agents: usize,
    side: Side,
) -> Result<EventService, String> {
    let b = node
        .service_builder(&name(ANSWERED_NAME)?)
        .event()
        .max_notifiers(limits::answered_notifiers(agents))
        .max_listeners(1)
        .max_nodes(limits::answered_notifiers(agents) + 2)
        .event_id_max_value(agents);
    match side {
        Side::World => opened(
            b.notifier_dead_event(EventId::new(agents)).open_or_create(),
            side,
            "the answered event",
        ),
        Side::Agent => opened(b.open(), side, "the answered event"),
    }
}

/// The run's telemetry: the world publishes its true state as a `[TelemetryAgent]` slice
/// with a `TelemetryHeader`, any number of viewers up to
/// [`limits::TELEMETRY_SUBSCRIBERS`] subscribe. The world creates it (`Side::World`); a
/// viewer only opens it (`Side::Agent`), so a viewer never creates a service in a run
/// that does not exist. Safe overflow: a slow or stopped viewer loses old frames, the
/// world never waits; history 1: a new viewer gets the last frame at once.
pub fn telemetry_service(
    node: &Node<ipc::Service>,
    side: Side,
) -> Result<TelemetryService, String> {
    let b = node
        .service_builder(&name(TELEMETRY_NAME)?)
        .publish_subscribe::<[TelemetryAgent]>()
        .user_header::<TelemetryHeader>()
        .max_publishers(limits::TELEMETRY_PUBLISHERS)
        .max_subscribers(limits::TELEMETRY_SUBSCRIBERS)
        .max_nodes(limits::TELEMETRY_NODES)
        .subscriber_max_buffer_size(limits::TELEMETRY_BUFFER)
        .subscriber_max_borrowed_samples(limits::TELEMETRY_BORROWED)
        .history_size(limits::TELEMETRY_HISTORY)
        .enable_safe_overflow(true);
    match side {
        Side::World => opened(b.open_or_create(), side, "the telemetry service"),
        Side::Agent => opened(b.open(), side, "the telemetry service"),
    }
}

/// Limits of the per-agent services, identical on both sides.
pub mod limits {
    /// One world; one agent process (a restart happens only after the world removed the
    /// dead one's ports, so a second publisher is always refused).
    pub const SENSE_PUBLISHERS: usize = 1;
    pub const SENSE_SUBSCRIBERS: usize = 2;
    pub const SENSE_BUFFER: usize = 2;
    pub const COMMAND_PUBLISHERS: usize = 1;
    pub const COMMAND_SUBSCRIBERS: usize = 1;
    /// Room for a burst of bad commands before the valid answer.
    pub const COMMAND_BUFFER: usize = 16;
    /// World + agent + a dead predecessor still being cleaned + a viewer.
    pub const PER_AGENT_NODES: usize = 4;
    pub const WAKE_NOTIFIERS: usize = 1;
    pub const WAKE_LISTENERS: usize = 2;
    /// Initial room for radio messages in one sense sample; grows by powers of two.
    pub const SENSE_INITIAL_SLICE: usize = 64;
    /// Notifiers on the shared answered event: every agent, plus headroom for restarts.
    pub fn answered_notifiers(agents: usize) -> usize {
        agents + agents / 4 + 8
    }
    /// Telemetry: the world publishes; up to 8 viewers at once.
    pub const TELEMETRY_PUBLISHERS: usize = 1;
    pub const TELEMETRY_SUBSCRIBERS: usize = 8;
    /// World + viewers + room for two dead viewers not yet cleaned.
    pub const TELEMETRY_NODES: usize = 1 + TELEMETRY_SUBSCRIBERS + 2;
    /// A viewer only wants the newest frame.
    pub const TELEMETRY_BUFFER: usize = 2;
    pub const TELEMETRY_BORROWED: usize = 2;
    pub const TELEMETRY_HISTORY: usize = 1;
}

/// A leftover run found on this machine: its files and directories in `/dev/shm`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StaleRun {
    pub id: String,
    pub entries: Vec<PathBuf>,
}

fn pid_alive(pid: u32) -> bool {
    // SAFETY: signal 0 only checks for existence and permission.
    let r = unsafe { libc::kill(pid as libc::pid_t, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Runs of `namespace` whose supervisor is no longer alive, with their files.
pub fn find_runs(namespace: &str) -> Vec<StaleRun> {
    use std::collections::BTreeMap;
    let mut runs: BTreeMap<String, StaleRun> = BTreeMap::new();
    if let Ok(dir) = std::fs::read_dir(SHM_DIR) {
        for e in dir.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some((id, _)) = name.split_once('_') else {
                continue;
            };
            match split_run_id(id) {
                Some((ns, pid)) if ns == namespace && !pid_alive(pid) => {}
                _ => continue,
            }
            runs.entry(id.to_string())
                .or_insert_with(|| StaleRun {
                    id: id.to_string(),
                    entries: vec![],
                })
                .entries
                .push(e.path());
        }
    }
    runs.into_values().collect()
}

/// Removes every file and directory of a run; returns how many entries went. Only call
/// it when no process of the run is alive.
pub fn remove_run_files(run: &StaleRun) -> std::io::Result<usize> {
    let mut n = 0;
    for p in &run.entries {
        let r = if p.is_dir() {
            std::fs::remove_dir_all(p)
        } else {
            std::fs::remove_file(p)
        };
        match r {
            Ok(()) => n += 1,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// All entries of one run id (alive or not), for the supervisor's own final cleanup.
pub fn files_of(run: &RunId) -> StaleRun {
    let prefix = run.prefix();
    let entries = std::fs::read_dir(SHM_DIR)
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
                .map(|e| e.path())
                .collect()
        })
        .unwrap_or_default();
    StaleRun {
        id: run.0.clone(),
        entries,
    }
}

/// Raises the soft `RLIMIT_NOFILE` to the hard limit; returns the new soft limit.
pub fn raise_fd_limit() -> std::io::Result<u64> {
    let mut rl = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: plain syscalls on a local struct.
    unsafe {
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut rl) != 0 {
            return Err(std::io::Error::last_os_error());
        }
        rl.rlim_cur = rl.rlim_max;
        if libc::setrlimit(libc::RLIMIT_NOFILE, &rl) != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(rl.rlim_cur)
}

/// Asks the kernel to send `SIGTERM` to this process when its parent dies, and exits if
/// the parent is already gone: no orphan outlives its supervisor.
pub fn die_with_parent() {
    // SAFETY: prctl with PR_SET_PDEATHSIG only sets a flag of this process.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
        if libc::getppid() == 1 {
            libc::_exit(1);
        }
    }
}

/// Whether process `pid` exists.
pub fn process_alive(pid: u32) -> bool {
    pid_alive(pid)
}

/// Runs of `namespace` whose supervisor is alive, by id (sorted). A run is listed once it
/// has a file in `/dev/shm`, that is from the moment its world created its services.
pub fn active_runs(namespace: &str) -> Vec<RunId> {
    let mut ids: Vec<String> = std::fs::read_dir(SHM_DIR)
        .map(|d| {
            d.flatten()
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    let (id, _) = name.split_once('_')?;
                    match split_run_id(id) {
                        Some((ns, pid)) if ns == namespace && pid_alive(pid) => {
                            Some(id.to_string())
                        }
                        _ => None,
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    ids.sort();
    ids.dedup();
    ids.into_iter().map(RunId).collect()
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
