//! Helpers for the end-to-end tests in `tests/tests/`: find the release `swarm`
//! executable, run it, and read what it left. Not for: anything the product uses.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `swarm` executable under test: `$SWARM_BIN`, else `target/release/swarm` next to
/// the test executable's profile directory.
pub fn swarm_bin() -> PathBuf {
    if let Ok(p) = std::env::var("SWARM_BIN") {
        return PathBuf::from(p);
    }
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
    release
}

/// Runs `swarm` with `args` in `cwd`, with its output captured.
pub fn swarm(cwd: &Path, args: &[&str]) -> Output {
    Command::new(swarm_bin())
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn swarm")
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

/// Pids of the processes whose command line contains every one of `needles`.
pub fn pids_with(needles: &[&str]) -> Vec<u32> {
    let mut out = Vec::new();
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return out;
    };
    for e in dir.flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(raw) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&raw).replace('\0', " ");
        if needles.iter().all(|n| cmd.contains(n)) {
            out.push(pid);
        }
    }
    out
}

/// iceoryx2 files left by the runs of supervisor `pid` in the tests' namespace.
pub fn leftovers_of(pid: u32) -> Vec<String> {
    let prefix = format!("{NAMESPACE}{pid}x");
    let mut out = Vec::new();
    for dir in ["/dev/shm"] {
        if let Ok(d) = std::fs::read_dir(dir) {
            for e in d.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with(&prefix) {
                    out.push(format!("{dir}/{name}"));
                }
            }
        }
    }
    out
}

/// Waits (up to 20 s) until the run in `dir` has every agent joined; panics otherwise.
pub fn wait_until_joined(dir: &Path) {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while !std::fs::read_to_string(dir.join("events.log")).is_ok_and(|s| s.contains("joined")) {
        assert!(
            std::time::Instant::now() < until,
            "the run in {} did not start",
            dir.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// The pid of agent `id` of the joined run in `dir`.
pub fn agent_pid(dir: &Path, id: u32) -> u32 {
    wait_until_joined(dir);
    let dir_s = dir.display().to_string();
    let needle = format!("--id {id} ");
    let pids = pids_with(&["agent", "--run-dir", &dir_s, &needle]);
    assert_eq!(pids.len(), 1, "agent {id} of {dir_s}: pids {pids:?}");
    pids[0]
}
