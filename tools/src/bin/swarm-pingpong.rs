//! swarm-pingpong: raw iceoryx2 (0.10) event-driven ping-pong between two processes.
//!
//! `swarm-pingpong [--iterations N] [--warmup N] [--timeout-ms MS] [--spin-us US | --busy] [--verbose]`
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
//! Dependencies: `iceoryx2` only (no libc): the child is spawned *before* this process creates
//! any iceoryx2 resource, so no iceoryx2 file descriptor leaks into it.
//! Not for: the run's own services (see `swarm_ipc`); `swarm bench` reports this
//! round trip as the baseline of a lockstep agent tick.

use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

type Res<T> = Result<T, String>;

/// 64-byte payload (the size the project notes measured).
#[repr(C)]
#[derive(Debug, Default, Clone, Copy, ZeroCopySend)]
#[type_name("swarm_pingpong::Msg_v1")]
struct Msg {
    seq: u64,
    pad: [u64; 7],
}

const STOP: u64 = u64::MAX;
const INTERRUPTED: &str = "interrupted";
const PARENT_DIED: &str = "pong: parent died";
const EV_DATA: EventId = EventId::new(0);
const EV_READY: EventId = EventId::new(1);

const SVC_PING: &str = "pp/ping";
const SVC_PONG: &str = "pp/pong";
const EV_PING: &str = "pp/ping_ev";
const EV_PONG: &str = "pp/pong_ev";

fn err<E: core::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> String {
    move |e| format!("{what}: {e:?}")
}

/// The per-run iceoryx2 configuration, built in code with the emulator's settings.
fn make_config(prefix: &str, root: &str) -> Res<Config> {
    swarm_ipc::iceoryx_config_at(prefix, root).map_err(|e| swarm_ipc::chain(&e))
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
                .map_err(|e| match e {
                    ListenerWaitError::InterruptSignal => INTERRUPTED.to_string(), // SIGINT/SIGTERM
                    e => format!("timed_wait: {e:?}"),
                })?;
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
            Err(_) if parent_died() => return Err(PARENT_DIED.into()),
            Err(e) if t0.elapsed() > timeout => return Err(format!("pong: {e}")),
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
            return Err(PARENT_DIED.into());
        }
        if t0.elapsed() > timeout {
            return Err("pong: ping's ports did not appear".into());
        }
        if interrupted(&node) {
            return Err(INTERRUPTED.into());
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let p = ports(&pong, &ping, &pong_ev, &ping_ev)?;
    let woken = p
        .notifier
        .notify_with_custom_event_id(EV_READY)
        .map_err(err("ready"))?;
    if woken != 1 {
        return Err(format!("pong: READY reached {woken} listeners"));
    }

    let mut alive = || -> Res<()> {
        if parent_died() {
            return Err(PARENT_DIED.into());
        }
        if interrupted(&node) {
            return Err(INTERRUPTED.into());
        }
        Ok(())
    };
    let mut served = 0u64;
    loop {
        match p.recv(wait, timeout, &mut alive)? {
            Some(STOP) => break,
            Some(seq) => p.send(seq)?,
            None => return Err("pong: no ping within the timeout".into()),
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
            return Err("timed out waiting for pong".into());
        }
        if let Some(status) = child.try_wait().map_err(err("try_wait"))? {
            return Err(format!("pong exited early: {status}"));
        }
        if interrupted(&node) {
            return Err(INTERRUPTED.into());
        }
        p.listener
            .timed_wait(|a| ready |= a.id == EV_READY, Duration::from_millis(100))
            .map_err(|e| match e {
                ListenerWaitError::InterruptSignal => INTERRUPTED.to_string(),
                e => format!("timed_wait: {e:?}"),
            })?;
    }
    if ping.dynamic_config().number_of_subscribers() != 1
        || pong.dynamic_config().number_of_publishers() != 1
    {
        return Err("pong ports not visible".into());
    }

    let mut rtt = Vec::with_capacity(iterations);
    let mut alive = || -> Res<()> {
        if let Some(status) = child.try_wait().map_err(err("try_wait"))? {
            return Err(format!("pong exited: {status}"));
        }
        if interrupted(&node) {
            return Err(INTERRUPTED.into());
        }
        Ok(())
    };
    let mut outcome = Ok(());
    for i in 0..(warmup + iterations) as u64 {
        let t = Instant::now();
        p.send(i)?;
        match p.recv(wait, timeout, &mut alive) {
            Ok(Some(seq)) if seq == i => {}
            Ok(Some(seq)) => return Err(format!("out of order: sent {i}, got {seq}")),
            Ok(None) => return Err(format!("timeout at iteration {i}")),
            Err(e) if e == INTERRUPTED => {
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
                return Err(format!("pong failed: {status}"));
            }
            break;
        }
        if t0.elapsed() > timeout {
            return Err("pong did not exit".into());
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
    let exe = std::env::current_exe().map_err(err("current_exe"))?;
    let mut child = Command::new(exe)
        .args(["--pong", "--prefix", &prefix, "--root", &root])
        .args(["--parent", &pid.to_string()])
        .arg("--timeout-ms")
        .arg(timeout.as_millis().to_string())
        .args(match wait {
            Wait::Busy => vec!["--busy".to_string()],
            Wait::Spin(d) => vec!["--spin-us".to_string(), d.as_micros().to_string()],
        })
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .map_err(err("spawn pong"))?;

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
    let measured = rtt.len();
    let s = stats(rtt);
    println!(
        "{{\"round_trip_us\":{{\"p50\":{:.2},\"p99\":{:.2},\"mean\":{:.2},\"min\":{:.2},\"max\":{:.2}}},\
         \"iterations\":{},\"measured\":{},\"warmup\":{},\"payload_bytes\":{},\"wait\":\"{}\",\
         \"removed_at_exit\":{},\"leftovers\":{}}}",
        s.p50,
        s.p99,
        s.mean,
        s.min,
        s.max,
        iterations,
        measured,
        warmup,
        core::mem::size_of::<Msg>(),
        wait.name(),
        removed.len(),
        left
    );
    if left != 0 {
        return Err(format!("{left} objects of prefix {prefix} left behind"));
    }
    Ok(())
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
    let mut args = std::env::args().skip(1);
    let usage = "usage: swarm-pingpong [--iterations N] [--warmup N] [--timeout-ms MS] [--spin-us US | --busy] [--verbose]";
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or_else(|| format!("{a} needs a value"));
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
                "--pong" => pong = true,
                "--verbose" => verbose = true,
                "--prefix" => prefix = val()?,
                "--root" => root = val()?,
                "--parent" => parent = val()?.parse().map_err(err("--parent"))?,
                "-h" | "--help" => {
                    println!("{usage}");
                    std::process::exit(0);
                }
                other => return Err(format!("unknown argument {other}\n{usage}")),
            }
            Ok(())
        })();
        if let Err(e) = r {
            eprintln!("swarm-pingpong: {e}");
            return ExitCode::from(2);
        }
    }
    if iterations == 0 {
        eprintln!("swarm-pingpong: --iterations must be at least 1");
        return ExitCode::from(2);
    }
    let r = if pong {
        let r = run_pong(&prefix, &root, parent, timeout, wait);
        if matches!(&r, Err(e) if e == PARENT_DIED) {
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
            eprintln!("swarm-pingpong: {e}");
            ExitCode::FAILURE
        }
    }
}
