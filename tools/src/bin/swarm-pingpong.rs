//! swarm-pingpong: raw iceoryx2 (0.10) event-driven ping-pong between two processes, or
//! (`--transport zenoh`) the same over zenoh on loopback.
//!
//! `swarm-pingpong [--transport iceoryx2|zenoh] [--iterations N] [--warmup N] [--timeout-ms MS] [--spin-us US | --busy] [--verbose]`
//!
//! The program re-executes itself (`std::env::current_exe`) as the "pong" child. Ping publishes
//! a 64-byte `#[repr(C)]` payload on pub/sub service `pp/ping` and notifies event `pp/ping_ev`;
//! pong blocks in `Listener::timed_wait`, reads the sample, publishes a reply on `pp/pong` and
//! notifies `pp/pong_ev`; ping waits likewise. The round trip (loan+send+notify -> wake-up ->
//! receive reply) is timed with `Instant` on the ping side and reported as one JSON line:
//! `{"round_trip_us":{"p50":..,"p99":..,"mean":..,"min":..,"max":..},"iterations":..,...}`.
//!
//! Three ways to wait, on both sides alike: **cold** (the default: block in the listener at
//! once, so an idle vCPU may halt into the hypervisor), **warm** (`--spin-us US`: poll the
//! subscriber, yielding the core, for up to US µs before blocking, as the lockstep world
//! waits for answers) and **busy** (`--busy`: poll and yield, never block: the floor).
//!
//! Every run uses its own iceoryx2 prefix and root directory, builds its `Config` in code (no
//! config file is read), turns off the dead-node scans, sets every service limit explicitly on
//! both sides and removes everything of its prefix on exit (including the global management
//! segment that iceoryx2 leaves in /dev/shm by design).
//!
//! **Over zenoh** (module `over_zenoh`, with the `remote` feature): ping is a peer that
//! listens on a free loopback tcp port, as the bridge of `swarm run --remote` does, and
//! pong a client that connects to it, as `swarm agent --connect` does; both configured
//! in code as theirs (no scouting), publishers with `CongestionControl::Block` and
//! `express`, subscribers with zenoh's default FIFO handler. Ping puts a sense sample's
//! size (a `SenseHeader`, 112 bytes, no radio messages) on `swarm-pingpong/ping`, pong
//! answers with a `Command`'s (144 bytes) on `swarm-pingpong/pong`. Cold blocks in the
//! subscriber's `recv_timeout`, warm polls `try_recv` first, busy never blocks (zenoh's
//! own threads block in the kernel whatever the way). Nothing is left behind (no shared
//! memory: a killed pair leaves only closed sockets).
//!
//! Dependencies: `iceoryx2` (with the run's settings from `swarm_ipc`; `thiserror` and
//! `anyhow` for its errors), `zenoh` with the `remote` feature, no libc: the child is
//! spawned *before* this process creates any iceoryx2 resource or zenoh session, so no
//! file descriptor of theirs leaks into it.
//! Not for: the run's own services (see `swarm_ipc`); `swarm bench` reports this
//! round trip as the baseline of a lockstep agent tick.

use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

/// How a ping-pong fails.
#[derive(Debug, thiserror::Error)]
enum PingError {
    /// SIGINT or SIGTERM.
    #[error("interrupted")]
    Interrupted,
    /// The pong child's parent, ping, is gone.
    #[error("pong: parent died")]
    ParentDied,
    /// The per-run iceoryx2 configuration could not be built.
    #[error(transparent)]
    Config(#[from] swarm_ipc::IpcError),
    /// A call failed (iceoryx2's, the system's, an argument's parse): which one.
    #[error("{what}")]
    Call {
        what: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A zenoh call failed: which one.
    #[error("{what}")]
    Zenoh {
        what: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// Pong could not open what ping created, within the timeout.
    #[error("pong")]
    Pong(#[source] Box<PingError>),
    /// The exchange went wrong (a peer, a timeout, the run's leftovers), said in words.
    #[error("{0}")]
    Failed(String),
    /// A command-line argument is wrong (exit 2).
    #[error("{0}")]
    Usage(String),
}

type Res<T> = Result<T, PingError>;

/// An error and its causes on one line, `what: why: ...`.
fn chain(e: PingError) -> String {
    format!("{:#}", anyhow::Error::new(e))
}

/// 64-byte payload (the size the project notes measured).
#[repr(C)]
#[derive(Debug, Default, Clone, Copy, ZeroCopySend)]
#[type_name("swarm_pingpong::Msg_v1")]
struct Msg {
    seq: u64,
    pad: [u64; 7],
}

const STOP: u64 = u64::MAX;
const EV_DATA: EventId = EventId::new(0);
const EV_READY: EventId = EventId::new(1);

const SVC_PING: &str = "pp/ping";
const SVC_PONG: &str = "pp/pong";
const EV_PING: &str = "pp/ping_ev";
const EV_PONG: &str = "pp/pong_ev";

fn err<E: std::error::Error + Send + Sync + 'static>(
    what: &'static str,
) -> impl FnOnce(E) -> PingError {
    move |e| PingError::Call {
        what,
        source: Box::new(e),
    }
}

/// A listener's wait: a signal is [`PingError::Interrupted`].
fn waited(e: ListenerWaitError) -> PingError {
    match e {
        ListenerWaitError::InterruptSignal => PingError::Interrupted, // SIGINT/SIGTERM
        e => err("timed_wait")(e),
    }
}

/// The per-run iceoryx2 configuration, built in code with the emulator's settings.
fn make_config(prefix: &str, root: &str) -> Res<Config> {
    Ok(swarm_ipc::iceoryx_config_at(prefix, root)?)
}

type PubSub =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Msg, ()>;
type Event = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;

/// The same explicit limits on both sides; `create` on ping, `open` on pong.
fn pubsub(node: &Node<ipc::Service>, name: &str, create: bool) -> Res<PubSub> {
    let b = node
        .service_builder(&name.try_into().map_err(err("service name"))?)
        .publish_subscribe::<Msg>()
        .max_publishers(1)
        .max_subscribers(1)
        .max_nodes(2)
        .subscriber_max_buffer_size(2)
        .subscriber_max_borrowed_samples(1)
        .history_size(0)
        .enable_safe_overflow(true);
    if create {
        b.create().map_err(err("pubsub create"))
    } else {
        b.open().map_err(err("pubsub open"))
    }
}

fn event(node: &Node<ipc::Service>, name: &str, create: bool) -> Res<Event> {
    let b = node
        .service_builder(&name.try_into().map_err(err("service name"))?)
        .event()
        .max_notifiers(1)
        .max_listeners(1)
        .max_nodes(2)
        .event_id_max_value(1);
    if create {
        b.create().map_err(err("event create"))
    } else {
        b.open().map_err(err("event open"))
    }
}

/// How a side waits for the other's sample.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Wait {
    /// Poll, yielding, for up to this long before blocking (zero: block at once).
    Spin(Duration),
    /// Poll, yielding, and never block.
    Busy,
}

impl Wait {
    fn name(self) -> String {
        match self {
            Wait::Spin(d) if d.is_zero() => "cold".into(),
            Wait::Spin(d) => format!("warm {} us", d.as_micros()),
            Wait::Busy => "busy".into(),
        }
    }
}

struct Ports {
    publisher: Publisher<ipc::Service, Msg, ()>,
    subscriber: Subscriber<ipc::Service, Msg, ()>,
    notifier: Notifier<ipc::Service>,
    listener: Listener<ipc::Service>,
}

fn ports(tx: &PubSub, rx: &PubSub, tx_ev: &Event, rx_ev: &Event) -> Res<Ports> {
    Ok(Ports {
        publisher: tx
            .publisher_builder()
            .max_loaned_samples(1)
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(err("publisher"))?,
        subscriber: rx
            .subscriber_builder()
            .buffer_size(2)
            .create()
            .map_err(err("subscriber"))?,
        notifier: tx_ev
            .notifier_builder()
            .default_event_id(EV_DATA)
            .create()
            .map_err(err("notifier"))?,
        listener: rx_ev.listener_builder().create().map_err(err("listener"))?,
    })
}

impl Ports {
    fn send(&self, seq: u64) -> Res<()> {
        let s = self.publisher.loan_uninit().map_err(err("loan"))?;
        let s = s.write_payload(Msg { seq, pad: [seq; 7] });
        s.send().map_err(err("send"))?;
        self.notifier.notify().map_err(err("notify"))?;
        Ok(())
    }

    /// Blocks (on the listener) until a sample arrives; `None` on timeout. Every `SLICE`
    /// without a sample it calls `alive`, which fails if the peer is gone or we were signalled.
    fn recv(
        &self,
        wait: Wait,
        timeout: Duration,
        alive: &mut dyn FnMut() -> Res<()>,
    ) -> Res<Option<u64>> {
        const SLICE: Duration = Duration::from_millis(100);
        let start = Instant::now();
        let deadline = start + timeout;
        let mut polls = 0u64;
        loop {
            if let Some(s) = self.subscriber.receive().map_err(err("receive"))? {
                return Ok(Some(s.payload().seq));
            }
            let polling = match wait {
                Wait::Busy => true,
                Wait::Spin(d) => start.elapsed() < d,
            };
            if polling {
                polls += 1;
                if polls.is_multiple_of(100_000) {
                    alive()?;
                    if Instant::now() >= deadline {
                        return Ok(None);
                    }
                }
                std::thread::yield_now();
                continue;
            }
            if polls > 0 {
                // Once, when the polling ends: drain the notifications it left behind, so
                // that the wait below blocks for a new one, and look again. (A cold wait
                // never polls: its path is the plain receive-then-wait.)
                self.listener.try_wait(|_| {}).map_err(err("try_wait"))?;
                polls = 0;
                continue;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            let n = self
                .listener
                .timed_wait(|_| {}, left.min(SLICE))
                .map_err(waited)?;
            if n == 0 {
                alive()?;
            }
        }
    }
}

/// iceoryx2 installs its SIGINT/SIGTERM handler lazily, on the first `Node::wait` or WaitSet
/// wait. Without it a process blocked in `Listener::timed_wait` is killed by Ctrl-C and leaves
/// its shared memory behind. With it, a signal that arrives while we block makes the wait
/// return `ListenerWaitError::InterruptSignal`, and one that arrives while we run is only
/// recorded: we poll it with `Node::wait(ZERO)` (see `interrupted`).
fn install_signal_handler(node: &Node<ipc::Service>) {
    let _ = node.wait(Duration::ZERO);
}

fn interrupted(node: &Node<ipc::Service>) -> bool {
    node.wait(Duration::ZERO).is_err()
}

// ---------------------------------------------------------------- pong (child)

fn run_pong(prefix: &str, root: &str, parent: u32, timeout: Duration, wait: Wait) -> Res<()> {
    let cfg = make_config(prefix, root)?;
    let node = NodeBuilder::new()
        .name(&"swarm-pingpong-pong".try_into().map_err(err("node name"))?)
        .config(&cfg)
        .create::<ipc::Service>()
        .map_err(err("node"))?;
    install_signal_handler(&node);

    // Ping creates the services after it spawned us: retry `open` until they exist.
    let parent_died = || std::os::unix::process::parent_id() != parent;
    let t0 = Instant::now();
    let (ping, pong, ping_ev, pong_ev) = loop {
        let r = (|| -> Res<_> {
            Ok((
                pubsub(&node, SVC_PING, false)?,
                pubsub(&node, SVC_PONG, false)?,
                event(&node, EV_PING, false)?,
                event(&node, EV_PONG, false)?,
            ))
        })();
        match r {
            Ok(v) => break v,
            Err(_) if parent_died() => return Err(PingError::ParentDied),
            Err(e) if t0.elapsed() > timeout => return Err(PingError::Pong(Box::new(e))),
            Err(_) => std::thread::sleep(Duration::from_millis(1)),
        }
    };
    // Ping creates its ports right after the services: wait until they are all registered, or
    // READY could be sent before ping's listener exists (and be lost).
    while ping.dynamic_config().number_of_publishers() < 1
        || pong.dynamic_config().number_of_subscribers() < 1
        || ping_ev.dynamic_config().number_of_notifiers() < 1
        || pong_ev.dynamic_config().number_of_listeners() < 1
    {
        if parent_died() {
            return Err(PingError::ParentDied);
        }
        if t0.elapsed() > timeout {
            return Err(PingError::Failed(
                "pong: ping's ports did not appear".into(),
            ));
        }
        if interrupted(&node) {
            return Err(PingError::Interrupted);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let p = ports(&pong, &ping, &pong_ev, &ping_ev)?;
    let woken = p
        .notifier
        .notify_with_custom_event_id(EV_READY)
        .map_err(err("ready"))?;
    if woken != 1 {
        return Err(PingError::Failed(format!(
            "pong: READY reached {woken} listeners"
        )));
    }

    let mut alive = || -> Res<()> {
        if parent_died() {
            return Err(PingError::ParentDied);
        }
        if interrupted(&node) {
            return Err(PingError::Interrupted);
        }
        Ok(())
    };
    let mut served = 0u64;
    loop {
        match p.recv(wait, timeout, &mut alive)? {
            Some(STOP) => break,
            Some(seq) => p.send(seq)?,
            None => return Err(PingError::Failed("pong: no ping within the timeout".into())),
        }
        served += 1;
        if served & 255 == 0 {
            alive()?;
        }
    }
    Ok(())
    // ports, services and node drop here, in reverse order of declaration
}

// ---------------------------------------------------------------- ping (parent)

struct Stats {
    p50: f64,
    p99: f64,
    mean: f64,
    min: f64,
    max: f64,
}

fn stats(mut v: Vec<f64>) -> Stats {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    Stats {
        p50: q(0.50),
        p99: q(0.99),
        mean: v.iter().sum::<f64>() / v.len() as f64,
        min: v[0],
        max: v[v.len() - 1],
    }
}

fn ping_session(
    cfg: &Config,
    child: &mut Child,
    iterations: usize,
    warmup: usize,
    timeout: Duration,
    wait: Wait,
) -> Res<Vec<f64>> {
    let node = NodeBuilder::new()
        .name(&"swarm-pingpong-ping".try_into().map_err(err("node name"))?)
        .config(cfg)
        .create::<ipc::Service>()
        .map_err(err("node"))?;
    install_signal_handler(&node);
    let ping = pubsub(&node, SVC_PING, true)?;
    let pong = pubsub(&node, SVC_PONG, true)?;
    let ping_ev = event(&node, EV_PING, true)?;
    let pong_ev = event(&node, EV_PONG, true)?;
    let p = ports(&ping, &pong, &ping_ev, &pong_ev)?;

    // Wait for pong's READY event (it has opened everything and created its ports).
    let t0 = Instant::now();
    let mut ready = false;
    while !ready {
        if t0.elapsed() > timeout {
            return Err(PingError::Failed("timed out waiting for pong".into()));
        }
        if let Some(status) = child.try_wait().map_err(err("try_wait"))? {
            return Err(PingError::Failed(format!("pong exited early: {status}")));
        }
        if interrupted(&node) {
            return Err(PingError::Interrupted);
        }
        p.listener
            .timed_wait(|a| ready |= a.id == EV_READY, Duration::from_millis(100))
            .map_err(waited)?;
    }
    if ping.dynamic_config().number_of_subscribers() != 1
        || pong.dynamic_config().number_of_publishers() != 1
    {
        return Err(PingError::Failed("pong ports not visible".into()));
    }

    let mut rtt = Vec::with_capacity(iterations);
    let mut alive = || -> Res<()> {
        if let Some(status) = child.try_wait().map_err(err("try_wait"))? {
            return Err(PingError::Failed(format!("pong exited: {status}")));
        }
        if interrupted(&node) {
            return Err(PingError::Interrupted);
        }
        Ok(())
    };
    let mut outcome = Ok(());
    for i in 0..(warmup + iterations) as u64 {
        let t = Instant::now();
        p.send(i)?;
        match p.recv(wait, timeout, &mut alive) {
            Ok(Some(seq)) if seq == i => {}
            Ok(Some(seq)) => {
                return Err(PingError::Failed(format!(
                    "out of order: sent {i}, got {seq}"
                )))
            }
            Ok(None) => return Err(PingError::Failed(format!("timeout at iteration {i}"))),
            Err(e @ PingError::Interrupted) => {
                outcome = Err(e); // Ctrl-C while blocked: stop pong gracefully, then report
                break;
            }
            Err(e) => return Err(e),
        }
        if i as usize >= warmup {
            rtt.push(t.elapsed().as_nanos() as f64 / 1000.0);
        }
        if i & 255 == 255 {
            if let Err(e) = alive() {
                outcome = Err(e); // Ctrl-C: stop pong gracefully, then report
                break;
            }
        }
    }
    p.send(STOP)?;
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().map_err(err("try_wait"))? {
            if !status.success() {
                return Err(PingError::Failed(format!("pong failed: {status}")));
            }
            break;
        }
        if t0.elapsed() > timeout {
            return Err(PingError::Failed("pong did not exit".into()));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    outcome?;
    Ok(rtt)
    // p, services, node drop here
}

/// Removes every object of `prefix` in /dev/shm and the whole root directory; returns the
/// names it had to remove (after a clean run: only the `<prefix>node.0_10_0.global_mgmt` segment).
fn remove_all_of_prefix(prefix: &str, root: &str) -> Vec<String> {
    let mut removed = vec![];
    if let Ok(dir) = std::fs::read_dir("/dev/shm") {
        for e in dir.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with(prefix) && std::fs::remove_file(e.path()).is_ok() {
                removed.push(format!("/dev/shm/{name}"));
            }
        }
    }
    let _ = std::fs::remove_dir_all(root);
    removed
}

fn leftovers(prefix: &str, root: &str) -> usize {
    let shm = std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
                .count()
        })
        .unwrap_or(0);
    shm + std::path::Path::new(root).exists() as usize
}

/// Starts this program again as the pong child with `args` (its transport's), the
/// parent's pid, the timeout and the way of waiting.
fn spawn_pong(args: &[&str], timeout: Duration, wait: Wait) -> Res<Child> {
    let exe = std::env::current_exe().map_err(err("current_exe"))?;
    Command::new(exe)
        .arg("--pong")
        .args(args)
        .args(["--parent", &std::process::id().to_string()])
        .arg("--timeout-ms")
        .arg(timeout.as_millis().to_string())
        .args(match wait {
            Wait::Busy => vec!["--busy".to_string()],
            Wait::Spin(d) => vec!["--spin-us".to_string(), d.as_micros().to_string()],
        })
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .map_err(err("spawn pong"))
}

/// The report on stdout, one JSON line: the round trips' statistics (µs), the counts,
/// the payload's size, the way of waiting, then `tail` (the transport's own fields).
fn print_report(
    rtt: Vec<f64>,
    iterations: usize,
    warmup: usize,
    payload_bytes: usize,
    wait: Wait,
    tail: &str,
) {
    let measured = rtt.len();
    let s = stats(rtt);
    println!(
        "{{\"round_trip_us\":{{\"p50\":{:.2},\"p99\":{:.2},\"mean\":{:.2},\"min\":{:.2},\"max\":{:.2}}},\
         \"iterations\":{},\"measured\":{},\"warmup\":{},\"payload_bytes\":{},\"wait\":\"{}\",{}}}",
        s.p50,
        s.p99,
        s.mean,
        s.min,
        s.max,
        iterations,
        measured,
        warmup,
        payload_bytes,
        wait.name(),
        tail
    );
}

fn run_ping(
    iterations: usize,
    warmup: usize,
    timeout: Duration,
    wait: Wait,
    verbose: bool,
) -> Res<()> {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let pid = std::process::id();
    let prefix = format!("swpp_{pid}_{:x}_", nanos & 0xffff_ffff_ffff);
    let root = format!("/tmp/swarm-pingpong-{pid}-{:x}/", nanos & 0xffff_ffff_ffff);
    let cfg = make_config(&prefix, &root)?;

    // Spawn the child while this process holds no iceoryx2 resource (fds are not CLOEXEC).
    let mut child = spawn_pong(&["--prefix", &prefix, "--root", &root], timeout, wait)?;

    let result = ping_session(&cfg, &mut child, iterations, warmup, timeout, wait);
    if result.is_err() {
        let _ = child.kill();
    }
    let _ = child.wait();
    let removed = remove_all_of_prefix(&prefix, &root);
    let left = leftovers(&prefix, &root);
    if verbose {
        eprintln!("prefix {prefix} root {root}; removed at exit: {removed:?}; leftovers: {left}");
    }
    let rtt = result?;
    print_report(
        rtt,
        iterations,
        warmup,
        core::mem::size_of::<Msg>(),
        wait,
        &format!(
            "\"removed_at_exit\":{},\"leftovers\":{}",
            removed.len(),
            left
        ),
    );
    if left != 0 {
        return Err(PingError::Failed(format!(
            "{left} objects of prefix {prefix} left behind"
        )));
    }
    Ok(())
}

// ---------------------------------------------------------------- over zenoh

/// The round trip over zenoh on loopback: ping a listening peer (the bridge's side), pong
/// a client (a remote agent's side), with the payload sizes of a sense sample and a
/// command. See the top of the file.
#[cfg(feature = "remote")]
mod over_zenoh {
    use super::{print_report, spawn_pong, PingError, Res, Wait};
    use std::process::Child;
    use std::time::{Duration, Instant};
    use zenoh::pubsub::{Publisher, Subscriber};
    use zenoh::qos::CongestionControl;
    use zenoh::sample::Sample;
    use zenoh::Wait as _;

    /// Ping → pong: the size of a sense sample without radio messages (a `SenseHeader`).
    pub const PING_BYTES: usize = 112;
    /// Pong → ping: the size of a `Command`.
    pub const PONG_BYTES: usize = 144;
    const KEY_PING: &str = "swarm-pingpong/ping";
    const KEY_PONG: &str = "swarm-pingpong/pong";
    /// Sequence numbers of the probes that ping sends until pong answers (this bit set).
    const PROBE: u64 = 1 << 62;
    const STOP: u64 = u64::MAX;

    type Sub = Subscriber<zenoh::handlers::FifoChannelHandler<Sample>>;

    fn zerr(what: &'static str) -> impl FnOnce(zenoh::Error) -> PingError {
        move |source| PingError::Zenoh { what, source }
    }

    /// A session configured in code as `swarm_remote`'s: `mode`, no scouting, and
    /// `key` (`listen/endpoints` or `connect/endpoints`) set to `endpoint`.
    fn open(mode: &str, key: &str, endpoint: &str) -> Res<zenoh::Session> {
        let mut c = zenoh::Config::default();
        for (k, v) in [
            ("mode", format!("{mode:?}")),
            ("scouting/multicast/enabled", "false".into()),
            ("scouting/gossip/enabled", "false".into()),
            (key, format!("[\"{endpoint}\"]")),
        ] {
            c.insert_json5(k, &v).map_err(zerr("zenoh config"))?;
        }
        zenoh::open(c).wait().map_err(zerr("zenoh open"))
    }

    /// A publisher as the bridge's and the remote agent's.
    fn publisher(session: &zenoh::Session, key: &'static str) -> Res<Publisher<'static>> {
        session
            .declare_publisher(key)
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(zerr("declare publisher"))
    }

    fn subscriber(session: &zenoh::Session, key: &'static str) -> Res<Sub> {
        session
            .declare_subscriber(key)
            .wait()
            .map_err(zerr("declare subscriber"))
    }

    fn send(p: &Publisher<'_>, seq: u64, bytes: usize) -> Res<()> {
        let mut v = vec![0u8; bytes];
        v[..8].copy_from_slice(&seq.to_le_bytes());
        p.put(v).wait().map_err(zerr("put"))
    }

    /// The next sample's sequence number, waited for as `wait` says; `None` after
    /// `timeout`. Every `SLICE` without a sample it calls `alive`.
    fn recv(
        sub: &Sub,
        wait: Wait,
        timeout: Duration,
        alive: &mut dyn FnMut() -> Res<()>,
    ) -> Res<Option<u64>> {
        const SLICE: Duration = Duration::from_millis(100);
        let start = Instant::now();
        let deadline = start + timeout;
        let mut polls = 0u64;
        let seq = |s: Sample| -> Res<u64> {
            let b = s.payload().to_bytes();
            let head: [u8; 8] = b
                .get(..8)
                .and_then(|h| h.try_into().ok())
                .ok_or_else(|| PingError::Failed(format!("a sample of {} bytes", b.len())))?;
            Ok(u64::from_le_bytes(head))
        };
        loop {
            let polling = match wait {
                Wait::Busy => true,
                Wait::Spin(d) => start.elapsed() < d,
            };
            if polling {
                if let Some(s) = sub.try_recv().map_err(zerr("try_recv"))? {
                    return seq(s).map(Some);
                }
                polls += 1;
                if polls.is_multiple_of(100_000) {
                    alive()?;
                    if Instant::now() >= deadline {
                        return Ok(None);
                    }
                }
                std::thread::yield_now();
                continue;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            match sub
                .recv_timeout(left.min(SLICE))
                .map_err(zerr("recv_timeout"))?
            {
                Some(s) => return seq(s).map(Some),
                None => alive()?,
            }
        }
    }

    /// A free loopback endpoint: a port the system just gave out and took back.
    fn free_endpoint() -> Res<String> {
        let l = std::net::TcpListener::bind("127.0.0.1:0").map_err(super::err("bind"))?;
        let port = l.local_addr().map_err(super::err("local_addr"))?.port();
        Ok(format!("tcp/127.0.0.1:{port}"))
    }

    /// Pong: connects to ping's endpoint (retrying until ping listens), then answers
    /// every ping with a command-sized reply of the same sequence number, until STOP.
    pub fn pong(endpoint: &str, parent: u32, timeout: Duration, wait: Wait) -> Res<()> {
        let parent_died = || std::os::unix::process::parent_id() != parent;
        let t0 = Instant::now();
        let session = loop {
            match open("client", "connect/endpoints", endpoint) {
                Ok(s) => break s,
                Err(_) if parent_died() => return Err(PingError::ParentDied),
                Err(e) if t0.elapsed() > timeout => return Err(PingError::Pong(Box::new(e))),
                Err(_) => std::thread::sleep(Duration::from_millis(20)),
            }
        };
        let sub = subscriber(&session, KEY_PING)?;
        let publ = publisher(&session, KEY_PONG)?;
        let mut alive = || -> Res<()> {
            if parent_died() {
                return Err(PingError::ParentDied);
            }
            Ok(())
        };
        loop {
            match recv(&sub, wait, timeout, &mut alive)? {
                Some(STOP) => break,
                Some(seq) => send(&publ, seq, PONG_BYTES)?,
                None => return Err(PingError::Failed("pong: no ping within the timeout".into())),
            }
        }
        drop((sub, publ));
        session.close().wait().map_err(zerr("close"))
    }

    fn session(
        child: &mut Child,
        endpoint: &str,
        iterations: usize,
        warmup: usize,
        timeout: Duration,
        wait: Wait,
    ) -> Res<Vec<f64>> {
        let session = open("peer", "listen/endpoints", endpoint)?;
        let publ = publisher(&session, KEY_PING)?;
        let sub = subscriber(&session, KEY_PONG)?;
        let mut alive = || -> Res<()> {
            if let Some(status) = child.try_wait().map_err(super::err("try_wait"))? {
                return Err(PingError::Failed(format!("pong exited: {status}")));
            }
            Ok(())
        };
        // Probes until pong answers one: then both sides' declarations have arrived.
        let t0 = Instant::now();
        for k in 0.. {
            if t0.elapsed() > timeout {
                return Err(PingError::Failed("timed out waiting for pong".into()));
            }
            alive()?;
            send(&publ, PROBE | k, PING_BYTES)?;
            if sub
                .recv_timeout(Duration::from_millis(20))
                .map_err(zerr("recv_timeout"))?
                .is_some()
            {
                break;
            }
        }
        let mut rtt = Vec::with_capacity(iterations);
        for i in 0..(warmup + iterations) as u64 {
            let t = Instant::now();
            send(&publ, i, PING_BYTES)?;
            loop {
                match recv(&sub, wait, timeout, &mut alive)? {
                    Some(seq) if seq == i => break,
                    Some(seq) if seq & PROBE != 0 => {} // a late answer to a probe
                    Some(seq) => {
                        return Err(PingError::Failed(format!(
                            "out of order: sent {i}, got {seq}"
                        )))
                    }
                    None => return Err(PingError::Failed(format!("timeout at iteration {i}"))),
                }
            }
            if i as usize >= warmup {
                rtt.push(t.elapsed().as_nanos() as f64 / 1000.0);
            }
        }
        send(&publ, STOP, PING_BYTES)?;
        let t0 = Instant::now();
        loop {
            if let Some(status) = child.try_wait().map_err(super::err("try_wait"))? {
                if !status.success() {
                    return Err(PingError::Failed(format!("pong failed: {status}")));
                }
                break;
            }
            if t0.elapsed() > timeout {
                return Err(PingError::Failed("pong did not exit".into()));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        drop((sub, publ));
        session.close().wait().map_err(zerr("close"))?;
        Ok(rtt)
    }

    /// Ping: starts pong, listens, measures and prints the report.
    pub fn ping(
        iterations: usize,
        warmup: usize,
        timeout: Duration,
        wait: Wait,
        verbose: bool,
    ) -> Res<()> {
        let endpoint = free_endpoint()?;
        // Spawned before the session exists: no socket of zenoh's leaks into it.
        let mut child = spawn_pong(
            &["--transport", "zenoh", "--endpoint", &endpoint],
            timeout,
            wait,
        )?;
        let result = session(&mut child, &endpoint, iterations, warmup, timeout, wait);
        if result.is_err() {
            let _ = child.kill();
        }
        let _ = child.wait();
        if verbose {
            eprintln!("zenoh over {endpoint}");
        }
        print_report(
            result?,
            iterations,
            warmup,
            PING_BYTES,
            wait,
            &format!(
                "\"transport\":\"zenoh\",\"reply_bytes\":{PONG_BYTES},\"endpoint\":\"{endpoint}\""
            ),
        );
        Ok(())
    }
}

/// The zenoh transport's pong or ping (only ever called with the `remote` feature:
/// `--transport zenoh` is refused without it).
#[allow(clippy::too_many_arguments)]
fn run_zenoh(
    pong: bool,
    endpoint: &str,
    parent: u32,
    iterations: usize,
    warmup: usize,
    timeout: Duration,
    wait: Wait,
    verbose: bool,
) -> Res<()> {
    #[cfg(feature = "remote")]
    {
        if pong {
            over_zenoh::pong(endpoint, parent, timeout, wait)
        } else {
            over_zenoh::ping(iterations, warmup, timeout, wait, verbose)
        }
    }
    #[cfg(not(feature = "remote"))]
    {
        let _ = (
            pong, endpoint, parent, iterations, warmup, timeout, wait, verbose,
        );
        Err(PingError::Usage(
            "built without the `remote` feature".into(),
        ))
    }
}

fn main() -> ExitCode {
    set_log_level(LogLevel::Warn);
    let mut iterations = 20_000usize;
    let mut warmup = 2_000usize;
    let mut timeout = Duration::from_secs(10);
    let (mut pong, mut prefix, mut root) = (false, String::new(), String::new());
    let mut verbose = false;
    let mut parent = 0u32;
    let mut wait = Wait::Spin(Duration::ZERO);
    let mut zenoh = false;
    let mut endpoint = String::new();
    let mut args = std::env::args().skip(1);
    let usage = "usage: swarm-pingpong [--transport iceoryx2|zenoh] [--iterations N] [--warmup N] [--timeout-ms MS] [--spin-us US | --busy] [--verbose]";
    while let Some(a) = args.next() {
        let mut val = || {
            args.next()
                .ok_or_else(|| PingError::Usage(format!("{a} needs a value")))
        };
        let r: Res<()> = (|| {
            match a.as_str() {
                "--iterations" => iterations = val()?.parse().map_err(err("--iterations"))?,
                "--warmup" => warmup = val()?.parse().map_err(err("--warmup"))?,
                "--timeout-ms" => {
                    timeout = Duration::from_millis(val()?.parse().map_err(err("--timeout-ms"))?)
                }
                "--spin-us" => {
                    wait = Wait::Spin(Duration::from_micros(
                        val()?.parse().map_err(err("--spin-us"))?,
                    ))
                }
                "--busy" => wait = Wait::Busy,
                "--transport" => {
                    match val()?.as_str() {
                        "iceoryx2" => zenoh = false,
                        "zenoh" if cfg!(feature = "remote") => zenoh = true,
                        "zenoh" => return Err(PingError::Usage(
                            "--transport zenoh: built without the `remote` feature of swarm-tools"
                                .into(),
                        )),
                        other => {
                            return Err(PingError::Usage(format!(
                                "--transport {other}: iceoryx2 or zenoh\n{usage}"
                            )))
                        }
                    }
                }
                "--endpoint" => endpoint = val()?,
                "--pong" => pong = true,
                "--verbose" => verbose = true,
                "--prefix" => prefix = val()?,
                "--root" => root = val()?,
                "--parent" => parent = val()?.parse().map_err(err("--parent"))?,
                "-h" | "--help" => {
                    println!("{usage}");
                    std::process::exit(0);
                }
                other => {
                    return Err(PingError::Usage(format!(
                        "unknown argument {other}\n{usage}"
                    )))
                }
            }
            Ok(())
        })();
        if let Err(e) = r {
            eprintln!("swarm-pingpong: {}", chain(e));
            return ExitCode::from(2);
        }
    }
    if iterations == 0 {
        eprintln!("swarm-pingpong: --iterations must be at least 1");
        return ExitCode::from(2);
    }
    let r = if zenoh {
        run_zenoh(
            pong, &endpoint, parent, iterations, warmup, timeout, wait, verbose,
        )
    } else if pong {
        let r = run_pong(&prefix, &root, parent, timeout, wait);
        if matches!(&r, Err(PingError::ParentDied)) {
            // We are the last process of this run: remove everything of its prefix.
            remove_all_of_prefix(&prefix, &root);
        }
        r
    } else {
        run_ping(iterations, warmup, timeout, wait, verbose)
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("swarm-pingpong: {}", chain(e));
            ExitCode::FAILURE
        }
    }
}
