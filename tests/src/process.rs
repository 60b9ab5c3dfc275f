//! The processes of the tests' runs: finding them by command line, signalling them, and
//! the shared memory they leave.

use crate::run::{wait_until_joined, NAMESPACE};
use std::path::Path;

pub use libc::{SIGCONT, SIGINT, SIGKILL, SIGSTOP, SIGTERM};

/// Sends signal `sig` to process `pid` (one the test started or found among its run's);
/// whether it still exists is not checked.
pub fn signal(pid: u32, sig: i32) {
    // SAFETY: kill(2) touches no memory of this process.
    unsafe { libc::kill(pid as libc::pid_t, sig) };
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

/// The pid of agent `id` of the joined run in `dir`.
pub fn agent_pid(dir: &Path, id: u32) -> u32 {
    wait_until_joined(dir);
    let dir_s = dir.display().to_string();
    let needle = format!("--id {id} ");
    let pids = pids_with(&["agent", "--run-dir", &dir_s, &needle]);
    assert_eq!(pids.len(), 1, "agent {id} of {dir_s}: pids {pids:?}");
    pids[0]
}
