//! Process helpers of every swarm process: raise the file-descriptor limit, die with
//! the parent, check that a pid is alive.
//! Not for: spawning or supervising processes (see `swarm_tools`).

use crate::sys;

pub use crate::sys::{process_alive, raise_fd_limit};

/// Asks the kernel to send `SIGTERM` to this process when its parent dies, and exits if
/// the parent is already gone: no orphan outlives its supervisor.
pub fn die_with_parent() {
    sys::term_with_parent();
    if sys::parent_pid() == 1 {
        sys::exit_now(1);
    }
}
