//! Running the real `swarm` executable: where it is, commands in the tests' namespace,
//! scratch directories, and the files a run leaves.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// The `swarm` executable under test: `$SWARM_BIN`, else `target/release/swarm` next to
/// the test executable's profile directory. Without `$SWARM_BIN` it must have been built
/// from the sources these tests were built from (its `swarm source-id` equals theirs):
/// a stale executable is refused instead of tested.
pub fn swarm_bin() -> PathBuf {
    static CHECKED: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    if let Ok(p) = std::env::var("SWARM_BIN") {
        return PathBuf::from(p);
    }
    CHECKED
        .get_or_init(|| {
            let exe = std::env::current_exe().expect("test executable path");
            // target/<profile>/deps/<test> -> target/<profile>
            let profile_dir = exe.parent().and_then(Path::parent).expect("target dir");
            let target = profile_dir.parent().expect("target root");
            let release = target.join("release").join("swarm");
            assert!(
                release.exists(),
                "{} is missing: run `cargo build --release` before the end-to-end tests (the README's test command does)",
                release.display()
            );
            let out = Command::new(&release)
                .arg("source-id")
                .output()
                .expect("run swarm source-id");
            let id = String::from_utf8_lossy(&out.stdout).trim().to_string();
            assert_eq!(
                id,
                env!("SWARM_SOURCE_ID"),
                "{} was built from other sources than these tests: run `cargo build --release` first (the README's test command does)",
                release.display()
            );
            release
        })
        .clone()
}

/// Runs `swarm` with `args` in `cwd`, with its output captured.
pub fn swarm(cwd: &Path, args: &[&str]) -> Output {
    Command::new(swarm_bin())
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn swarm")
}

/// The iceoryx2 namespace of the end-to-end tests: their runs never touch a user's.
pub const NAMESPACE: &str = "etoe";

/// A `swarm` command in `cwd` with the tests' namespace.
pub fn swarm_cmd(cwd: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(swarm_bin());
    c.args(args)
        .current_dir(cwd)
        .env("SWARM_NAMESPACE", NAMESPACE);
    c
}

/// Runs `swarm args` in `cwd` (the tests' namespace) and asserts it succeeded.
pub fn run_ok(cwd: &Path, args: &[&str]) {
    let out = swarm_cmd(cwd, args).output().expect("spawn swarm");
    assert!(
        out.status.success(),
        "swarm {args:?} failed ({:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Reads a file of a run directory.
pub fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()))
}

/// `summary.json` as JSON.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(dir, "summary.json")).expect("summary.json is JSON")
}

/// A fresh temporary directory, removed when dropped.
pub fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("swarm-e2e-")
        .tempdir()
        .expect("temp dir")
}

/// Polls `ready` every 20 ms until it gives a value and returns it; after `guard`
/// panics with `what()`. The guard only catches a hang: it is never a speed bound.
pub fn poll<T>(
    guard: Duration,
    what: impl Fn() -> String,
    mut ready: impl FnMut() -> Option<T>,
) -> T {
    let until = Instant::now() + guard;
    loop {
        if let Some(v) = ready() {
            return v;
        }
        assert!(Instant::now() < until, "{}", what());
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits (hang guard 120 s) until `dir/events.log` contains `needle`; returns the log.
pub fn wait_for_event(dir: &Path, needle: &str) -> String {
    let log = || std::fs::read_to_string(dir.join("events.log")).unwrap_or_default();
    poll(
        Duration::from_secs(120),
        || format!("no {needle:?} in {}/events.log:\n{}", dir.display(), log()),
        || Some(log()).filter(|ev| ev.contains(needle)),
    )
}

/// Waits until the run in `dir` has started (every agent joined).
pub fn wait_until_joined(dir: &Path) {
    wait_for_event(dir, "joined");
}

/// Waits (hang guard 120 s) until `dir/metrics.csv` has more than `rows` lines, header
/// included: a run under way.
pub fn wait_for_metrics_rows(dir: &Path, rows: usize) {
    let lines =
        || std::fs::read_to_string(dir.join("metrics.csv")).map_or(0, |s| s.lines().count());
    poll(
        Duration::from_secs(120),
        || format!("the run in {} did not get under way", dir.display()),
        || (lines() > rows).then_some(()),
    )
}

/// The asynchrony and noise settings of the determinism tests: random phases, clock
/// jitter and drift, radio delay, jitter and loss, inner and outer noise.
pub const EVERYTHING_ON: &[&str] = &[
    // A byte-equality check must not depend on how fast a loaded machine answers: no
    // agent may time out (1 s wall by default).
    "--set",
    "clock.agent_timeout=600",
    "--set",
    "clock.phase=random",
    "--set",
    "clock.jitter=0.02",
    "--set",
    "clock.drift_ppm=500",
    "--set",
    "radio.delay=0.7",
    "--set",
    "radio.jitter=0.2",
    "--set",
    "radio.loss=0.15",
    "--set",
    "robot.gps_sigma=0.005",
    "--set",
    "robot.outer_noise=0.2",
];
