//! The processes of the tests' runs: starting a realtime run, finding processes by
//! command line, signalling them, waiting for conditions with hang guards only, and the
//! shared memory they leave.

use crate::run::{poll, swarm_cmd, wait_until_joined, NAMESPACE};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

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

/// Waits for `child` to exit; kills it and panics after `guard` (a hang, not slowness).
pub fn wait_or_kill(child: &mut std::process::Child, guard: Duration) -> std::process::ExitStatus {
    let until = Instant::now() + guard;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() >= until {
            let _ = child.kill();
            panic!("swarm did not exit within {guard:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits until no process has `dir_s` on its command line; `until` is only a hang guard.
pub fn assert_no_process_of(dir_s: &str, until: Instant) {
    poll(
        until.saturating_duration_since(Instant::now()),
        || format!("orphans: {:?}", pids_with(&["--run-dir", dir_s])),
        || pids_with(&["--run-dir", dir_s]).is_empty().then_some(()),
    )
}

/// Starts a 120 s realtime run in `tmp/r` and waits until every agent joined; returns
/// the supervisor, its pid, the run directory and that directory as a string.
pub fn start_realtime_run(
    tmp: &Path,
    stderr: Stdio,
) -> (std::process::Child, u32, PathBuf, String) {
    let child = swarm_cmd(
        tmp,
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--duration",
            "120",
            "--out",
            "r",
        ],
    )
    .stderr(stderr)
    .spawn()
    .unwrap();
    let pid = child.id();
    let dir = tmp.join("r");
    let dir_s = dir.display().to_string();
    wait_until_joined(&dir);
    (child, pid, dir, dir_s)
}

/// Polls (hang guard 120 s) until agent `id` of `dir` runs as a process other than
/// `old`; returns its pid.
pub fn next_agent_pid(dir: &Path, id: u32, old: u32) -> u32 {
    let dir_s = dir.display().to_string();
    let needle = format!("--id {id} ");
    poll(
        Duration::from_secs(120),
        || format!("agent {id} was not restarted"),
        || match pids_with(&["agent", "--run-dir", &dir_s, &needle])[..] {
            [p] if p != old => Some(p),
            _ => None,
        },
    )
}
