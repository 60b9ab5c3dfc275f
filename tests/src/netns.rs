//! A second host on this machine: two network namespaces joined by a veth pair, for the
//! tests of agents on other machines that need a real link between the world and the
//! agents, one that can be cut. Namespace A (the world's side) has `10.231.X.Y+1/30`, B
//! (the agents' side) `10.231.X.Y+2/30`, each with its loopback up; nothing else is
//! routed, so their traffic stays between them. The names and the /30 come from the test
//! process's pid and a counter, so parallel runs of the suite do not clash, and the veth
//! pair is made inside the namespaces (the host's interfaces are never touched).
//!
//! A [`NetnsPair`] runs commands in either namespace (`ip netns exec`, or
//! [`NetnsPair::within`] for helpers that spawn their own processes), pulls the link down
//! and up, and when dropped (also when its test panicked) kills what is still running
//! in them and deletes both namespaces, and so the veth pair. Making the namespaces needs
//! root (the tests and CI run as root): when `ip netns add` fails the test fails, unless
//! `SWARM_SKIP_NETNS=1` is set, then [`NetnsPair::create`] gives `None` and the test
//! says it skipped. A test process killed before the drop leaves its pair: the next
//! pair made deletes those of processes that are gone.
//!
//! iceoryx2's shared memory is not behind a network namespace (the mount namespace is
//! the same): a run's world, bridge and supervisor in A share it as on one host.
//! Not for: what zenoh or the run does over the link (the tests say that).

use std::net::Ipv4Addr;
use std::os::fd::AsRawFd;
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// The environment variable that turns "cannot make network namespaces" from a failure
/// into a skip.
pub const SKIP_VAR: &str = "SWARM_SKIP_NETNS";

/// The names of the tests' namespaces start so, then the pid of the test process.
const PREFIX: &str = "swarm-e2e-";

/// One of the two namespaces of a pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The world's host: the run, its bridge and its local agents.
    A,
    /// The boards' host: the remote agents.
    B,
}

impl Side {
    fn index(self) -> usize {
        match self {
            Side::A => 0,
            Side::B => 1,
        }
    }
}

/// Two network namespaces joined by a veth pair; both removed when dropped.
pub struct NetnsPair {
    names: [String; 2],
    links: [String; 2],
    addrs: [Ipv4Addr; 2],
}

/// Pairs made by this process so far (a second pair gets other names and another /30).
static MADE: AtomicU32 = AtomicU32::new(0);

impl NetnsPair {
    /// Makes the pair, or panics saying why; `None` only if it cannot be made and
    /// `SWARM_SKIP_NETNS=1` is set.
    pub fn create() -> Option<NetnsPair> {
        let pid = std::process::id();
        let k = MADE.fetch_add(1, Ordering::Relaxed);
        // 16384 /30 blocks in 10.231.0.0/16.
        let block = (pid.wrapping_mul(4).wrapping_add(k)) % 16384;
        let (x, y) = ((block / 64) as u8, (block % 64 * 4) as u8);
        let pair = NetnsPair {
            names: [
                format!("{PREFIX}{pid}-{k}-a"),
                format!("{PREFIX}{pid}-{k}-b"),
            ],
            links: ["veth-a".into(), "veth-b".into()],
            addrs: [
                Ipv4Addr::new(10, 231, x, y + 1),
                Ipv4Addr::new(10, 231, x, y + 2),
            ],
        };
        sweep_stale();
        let first = ip(&["netns", "add", &pair.names[0]]);
        if !first.status.success() {
            let why = String::from_utf8_lossy(&first.stderr).trim().to_string();
            if std::env::var(SKIP_VAR).is_ok_and(|v| v == "1") {
                eprintln!(
                    "skipped: cannot make a network namespace ({why}) and {SKIP_VAR}=1 is set"
                );
                return None;
            }
            panic!(
                "`ip netns add {}` failed: {why}. The namespace tests need root (CAP_SYS_ADMIN and \
                 CAP_NET_ADMIN) and iproute2; set {SKIP_VAR}=1 to skip them where that cannot be had",
                pair.names[0]
            );
        }
        // From here on Drop removes whatever was made, also if a step below panics.
        pair.ip_ok(&["netns", "add", &pair.names[1]]);
        let [a, b] = &pair.names;
        let [la, lb] = &pair.links;
        pair.ip_ok(&[
            "-n", a, "link", "add", la, "type", "veth", "peer", "name", lb, "netns", b,
        ]);
        for side in [Side::A, Side::B] {
            let ns = pair.name(side);
            let link = &pair.links[side.index()];
            let addr = format!("{}/30", pair.addr(side));
            pair.ip_ok(&["-n", ns, "addr", "add", &addr, "dev", link]);
            pair.ip_ok(&["-n", ns, "link", "set", "lo", "up"]);
            pair.ip_ok(&["-n", ns, "link", "set", link, "up"]);
        }
        pair.wait_reachable();
        Some(pair)
    }

    /// The namespace's name (as `ip netns` knows it).
    pub fn name(&self, side: Side) -> &str {
        &self.names[side.index()]
    }

    /// The namespace's address on the veth pair.
    pub fn addr(&self, side: Side) -> Ipv4Addr {
        self.addrs[side.index()]
    }

    /// `tcp/ADDR:PORT` on the side's address: an endpoint only the pair reaches.
    pub fn endpoint(&self, side: Side, port: u16) -> String {
        format!("tcp/{}:{port}", self.addr(side))
    }

    /// `program` as a command run in the side's namespace (`ip netns exec NS program`).
    pub fn command(&self, side: Side, program: &str) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", self.name(side), program]);
        c
    }

    /// Runs `f` with this thread in the side's network namespace, so that the processes
    /// it spawns (and theirs) live there; the thread is back in its own namespace after,
    /// also if `f` panics. For helpers that build their own `Command`.
    pub fn within<T>(&self, side: Side, f: impl FnOnce() -> T) -> T {
        let here = std::fs::File::open("/proc/thread-self/ns/net")
            .expect("open this thread's network namespace");
        let path = format!("/run/netns/{}", self.name(side));
        let there = std::fs::File::open(&path).unwrap_or_else(|e| panic!("open {path}: {e}"));
        set_netns(&there, &path);
        /// Puts the thread back where it was when dropped.
        struct Back(std::fs::File);
        impl Drop for Back {
            fn drop(&mut self) {
                set_netns(&self.0, "this thread's own network namespace");
            }
        }
        let _back = Back(here);
        f()
    }

    /// Pulls the link down (from inside A: both ends lose their carrier).
    pub fn link_down(&self) {
        self.ip_ok(&[
            "-n",
            self.name(Side::A),
            "link",
            "set",
            &self.links[0],
            "down",
        ]);
    }

    /// Brings the link up again and waits until B reaches A over it.
    pub fn link_up(&self) {
        self.ip_ok(&[
            "-n",
            self.name(Side::A),
            "link",
            "set",
            &self.links[0],
            "up",
        ]);
        self.wait_reachable();
    }

    /// The pids of the processes in the side's namespace (`ip netns pids`).
    pub fn pids(&self, side: Side) -> Vec<u32> {
        let out = ip(&["netns", "pids", self.name(side)]);
        String::from_utf8_lossy(&out.stdout)
            .split_whitespace()
            .filter_map(|p| p.parse().ok())
            .filter(|&p| p != std::process::id())
            .collect()
    }

    /// Whether a namespace of this name exists (for the checks that nothing is left).
    pub fn exists(name: &str) -> bool {
        std::path::Path::new("/run/netns").join(name).exists()
    }

    /// The names of both namespaces, to check after the drop that they are gone.
    pub fn names(&self) -> [String; 2] {
        self.names.clone()
    }

    /// Waits (hang guard 10 s) until a tcp connection from B reaches a listener on A's
    /// address: the link carries traffic.
    fn wait_reachable(&self) {
        let listener = self.within(Side::A, || {
            std::net::TcpListener::bind((self.addr(Side::A), 0)).unwrap_or_else(|e| {
                panic!("bind {} in {}: {e}", self.addr(Side::A), self.name(Side::A))
            })
        });
        let to = listener.local_addr().unwrap();
        let until = Instant::now() + Duration::from_secs(10);
        loop {
            let reached = self.within(Side::B, || {
                std::net::TcpStream::connect_timeout(&to, Duration::from_millis(500)).is_ok()
            });
            if reached {
                return;
            }
            assert!(
                Instant::now() < until,
                "{} does not reach {to} over the veth pair within 10 s",
                self.name(Side::B)
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// `ip args…`, which must succeed.
    fn ip_ok(&self, args: &[&str]) {
        let out = ip(args);
        assert!(
            out.status.success(),
            "`ip {}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
}

impl Drop for NetnsPair {
    /// Kills what still runs in the namespaces (a test that panicked left it), then
    /// deletes both, and with them the veth pair.
    fn drop(&mut self) {
        for side in [Side::A, Side::B] {
            if !Self::exists(self.name(side)) {
                continue;
            }
            for pid in self.pids(side) {
                crate::process::signal(pid, crate::process::SIGKILL);
            }
            let _ = ip(&["netns", "del", self.name(side)]);
        }
    }
}

/// Deletes the namespaces of test processes that are gone (killed before their pair's
/// drop could run), when nothing runs in them any more.
fn sweep_stale() {
    let Ok(dir) = std::fs::read_dir("/run/netns") else {
        return;
    };
    for e in dir.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(PREFIX)
            .and_then(|rest| rest.split('-').next())
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let running = ip(&["netns", "pids", &name]);
        if std::path::Path::new(&format!("/proc/{pid}")).exists() || !running.stdout.is_empty() {
            continue;
        }
        let _ = ip(&["netns", "del", &name]);
    }
}

/// `ip args…` with its output captured.
fn ip(args: &[&str]) -> Output {
    Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("cannot run `ip` (install iproute2): {e}"))
}

/// Moves this thread into the network namespace `ns` (`what` names it for the panic).
fn set_netns(ns: &std::fs::File, what: &str) {
    // SAFETY: setns(2) on a file descriptor we own; it changes only this thread.
    let r = unsafe { libc::setns(ns.as_raw_fd(), libc::CLONE_NEWNET) };
    assert_eq!(
        r,
        0,
        "setns into {what}: {}",
        std::io::Error::last_os_error()
    );
}
