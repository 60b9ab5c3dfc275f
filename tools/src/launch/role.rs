//! Re-executing this executable in a role (`swarm world`, `swarm agent`, `swarm hog`):
//! the one way the tools start the processes of a run, and the isolation every child of a
//! run gets (external agent programs too).
//! Not for: what a role does (see `swarm-world`, `swarm-agent` and `cmd::soak`), or
//! watching the processes (see `supervisor`).

use crate::error::Result;
use anyhow::anyhow;
use std::os::unix::process::CommandExt;
use std::process::Command;

/// A command that re-executes this executable in a role, with every inherited file
/// descriptor above stderr closed in the child and the child in its own process group
/// (a terminal's Ctrl-C reaches the supervisor, which stops the children in order).
pub fn role(args: &[String]) -> Result<Command> {
    let exe = std::env::current_exe().map_err(|e| anyhow!("cannot find my own executable: {e}"))?;
    let mut c = Command::new(exe);
    c.args(args);
    isolate(&mut c);
    Ok(c)
}

/// Every inherited file descriptor above stderr closed in the child, and the child in its
/// own process group (signalled as a group: a shell's children go with it).
pub fn isolate(c: &mut Command) {
    // SAFETY: close_range and setpgid are async-signal-safe syscalls.
    unsafe {
        c.pre_exec(|| {
            libc::syscall(libc::SYS_close_range, 3u32, u32::MAX, 0u32);
            libc::setpgid(0, 0);
            Ok(())
        });
    }
}
