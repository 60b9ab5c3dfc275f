//! Every call of the workspace into libc, each behind a safe function whose doc says why the
//! standard library is not enough. Nothing else in the workspace writes `unsafe { libc::… }`
//! (test code that provokes a condition, e.g. a descriptor without close-on-exec, aside).
//! Not for: iceoryx2's own system calls, or anything the standard library already offers.

use std::io;
use std::time::Duration;

/// The signal numbers the workspace sends or handles.
pub use libc::{SIGCONT, SIGHUP, SIGINT, SIGKILL, SIGPIPE, SIGSTOP, SIGTERM};

/// A signal number (`SIGTERM`, …).
pub type Signal = libc::c_int;

/// A signal handler: it may only do async-signal-safe work (store to an atomic).
pub type Handler = extern "C" fn(libc::c_int);

/// Raises the soft open-file limit to the hard one and returns it: the world holds about
/// 15 descriptors per agent, and the standard library has no `setrlimit`.
pub fn raise_fd_limit() -> io::Result<u64> {
    let mut rl = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit/setrlimit on a local struct.
    unsafe {
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut rl) != 0 {
            return Err(io::Error::last_os_error());
        }
        rl.rlim_cur = rl.rlim_max;
        if libc::setrlimit(libc::RLIMIT_NOFILE, &rl) != 0 {
            return Err(io::Error::last_os_error());
        }
    }
    Ok(rl.rlim_cur)
}

/// Asks the kernel for SIGTERM when the parent dies (`PR_SET_PDEATHSIG`; it survives an
/// exec), so no process of a run outlives its supervisor. Async-signal-safe: usable
/// between fork and exec.
pub fn term_with_parent() {
    // SAFETY: prctl(PR_SET_PDEATHSIG) only sets a flag of this process.
    unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) };
}

/// The parent's pid (`getppid`; 1 once the parent has died and init adopted us).
pub fn parent_pid() -> u32 {
    // SAFETY: getppid has no preconditions.
    unsafe { libc::getppid() as u32 }
}

/// Ends the process at once, without unwinding or exit handlers (`_exit`): for a child
/// that finds its parent already gone before it owns anything.
pub fn exit_now(code: i32) -> ! {
    // SAFETY: _exit never returns and has no preconditions.
    unsafe { libc::_exit(code) }
}

/// Whether a process with this pid exists (`kill(pid, 0)`; EPERM means it exists but is
/// not ours). The standard library only knows its own children.
pub fn process_alive(pid: u32) -> bool {
    // SAFETY: signal 0 only checks that the process exists.
    let r = unsafe { libc::kill(pid as libc::pid_t, 0) };
    r == 0 || io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Sends `signal` to process `pid` (`kill`): the standard library sends only SIGKILL, and
/// only to its own children. Ok if it was sent.
pub fn signal_process(pid: u32, signal: Signal) -> io::Result<()> {
    let pid =
        libc::pid_t::try_from(pid).map_err(|_| io::Error::from(io::ErrorKind::InvalidInput))?;
    // SAFETY: kill() with a positive pid and a valid signal number.
    match unsafe { libc::kill(pid, signal) } {
        0 => Ok(()),
        _ => Err(io::Error::last_os_error()),
    }
}

/// Sends `signal` to the process group led by `pid` (`kill(-pid)`): an agent program and
/// the children of its shell go together.
pub fn signal_group(pid: u32, signal: Signal) -> io::Result<()> {
    let pid =
        libc::pid_t::try_from(pid).map_err(|_| io::Error::from(io::ErrorKind::InvalidInput))?;
    // SAFETY: kill() with a negative pid names a process group.
    match unsafe { libc::kill(-pid, signal) } {
        0 => Ok(()),
        _ => Err(io::Error::last_os_error()),
    }
}

/// A signal's previous disposition, to put back with [`restore_signal`].
#[derive(Debug, Clone, Copy)]
pub struct Disposition(libc::sighandler_t);

/// Installs `handler` for `signal` (`signal(2)`): the standard library has no signal
/// handling. Returns the previous disposition.
pub fn handle_signal(signal: Signal, handler: Handler) -> Disposition {
    // SAFETY: the handler's contract (async-signal-safe work only) is the caller's.
    Disposition(unsafe { libc::signal(signal, handler as *const () as libc::sighandler_t) })
}

/// Ignores `signal` (SIGPIPE while the supervisor writes to a world that may have just
/// exited). Returns the previous disposition.
pub fn ignore_signal(signal: Signal) -> Disposition {
    // SAFETY: setting a disposition to SIG_IGN.
    Disposition(unsafe { libc::signal(signal, libc::SIG_IGN) })
}

/// Gives `signal` its default disposition (SIGPIPE for a user's command piped into
/// `head`, which Rust's runtime sets to ignored).
pub fn default_signal(signal: Signal) {
    // SAFETY: setting a disposition to SIG_DFL.
    unsafe { libc::signal(signal, libc::SIG_DFL) };
}

/// Puts back a disposition that [`handle_signal`] or [`ignore_signal`] replaced.
pub fn restore_signal(signal: Signal, previous: Disposition) {
    if previous.0 != libc::SIG_ERR {
        // SAFETY: restoring a disposition that signal(2) returned.
        unsafe { libc::signal(signal, previous.0) };
    }
}

/// `CLOCK_MONOTONIC` in nanoseconds: the one clock of every process of the machine (the
/// standard library's `Instant` cannot be sent to another process).
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime on a local struct.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sets this thread's timer slack (`PR_SET_TIMERSLACK`): the default 50 µs made the free
/// agents' median timer lateness about 100 µs.
pub fn set_timer_slack_ns(ns: u64) {
    // SAFETY: prctl(PR_SET_TIMERSLACK) only changes this thread's timer slack.
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, ns as libc::c_ulong, 0, 0, 0) };
}

/// Sleeps until an absolute instant of [`monotonic_ns`] (`clock_nanosleep` with
/// `TIMER_ABSTIME`, which `thread::sleep` does not offer); false if a signal woke it first.
pub fn sleep_until_ns(deadline_ns: u64) -> bool {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: clock_nanosleep with a valid timespec and no remainder pointer.
    let r = unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            std::ptr::null_mut(),
        )
    };
    r != libc::EINTR
}

/// What [`poll_fd`] found on a descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Polled {
    /// There is something to read.
    pub readable: bool,
    /// The other end hung up, or the descriptor is bad (`POLLHUP`, `POLLERR`, `POLLNVAL`).
    pub gone: bool,
}

/// Waits up to `timeout` (zero: not at all) for `fd` to become readable (`poll(2)`): an
/// iceoryx2 listener's socket or the terminal, which the standard library cannot wait on.
/// A signal ends the wait early, as nothing ready.
pub fn poll_fd(fd: i32, timeout: Duration) -> Polled {
    let mut p = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    let ms = timeout.as_micros().div_ceil(1000).min(i32::MAX as u128) as libc::c_int;
    // SAFETY: poll on one local pollfd.
    let n = unsafe { libc::poll(&mut p, 1, ms) };
    if n <= 0 {
        return Polled::default();
    }
    Polled {
        readable: p.revents & libc::POLLIN != 0,
        gone: p.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0,
    }
}

/// The size of a memory page (`sysconf(_SC_PAGESIZE)`), for `/proc/<pid>/statm`'s pages.
pub fn page_size() -> u64 {
    // SAFETY: sysconf has no preconditions.
    (unsafe { libc::sysconf(libc::_SC_PAGESIZE) }).max(1) as u64
}

/// Closes every descriptor above stderr (`close_range(3, ~0, 0)`). Async-signal-safe: for
/// the child of a fork, before exec, so an agent program inherits none of ours.
pub fn close_fds_above_stderr() {
    // SAFETY: close_range only closes descriptors of this process.
    unsafe { libc::syscall(libc::SYS_close_range, 3u32, u32::MAX, 0u32) };
}

/// Puts this process in a process group of its own (`setpgid(0, 0)`), so that it and its
/// children are signalled together. Async-signal-safe: for the child of a fork.
pub fn own_process_group() {
    // SAFETY: setpgid on this process.
    unsafe { libc::setpgid(0, 0) };
}

/// Marks every descriptor above stderr close-on-exec (`close_range` with
/// `CLOSE_RANGE_CLOEXEC`, Linux ≥ 5.11; where that fails, one by one with `fcntl`), so a
/// child started by `posix_spawn` inherits none: iceoryx2's node files lack the flag.
pub fn mark_fds_cloexec_above_stderr() {
    const CLOSE_RANGE_CLOEXEC: libc::c_uint = 1 << 2;
    // SAFETY: close_range with CLOSE_RANGE_CLOEXEC only changes descriptor flags.
    let r = unsafe { libc::syscall(libc::SYS_close_range, 3u32, u32::MAX, CLOSE_RANGE_CLOEXEC) };
    if r == 0 {
        return;
    }
    let Ok(dir) = std::fs::read_dir("/proc/self/fd") else {
        return;
    };
    let fds: Vec<i32> = dir
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse().ok())
        .filter(|&fd| fd > 2)
        .collect();
    for fd in fds {
        set_cloexec(fd);
    }
}

/// Sets close-on-exec on one descriptor (`fcntl(F_SETFD)`); a closed one is left alone.
pub fn set_cloexec(fd: i32) {
    // SAFETY: F_GETFD/F_SETFD on a descriptor number; a closed one only fails.
    unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFD);
        if flags >= 0 {
            libc::fcntl(fd, libc::F_SETFD, flags | libc::FD_CLOEXEC);
        }
    }
}

/// Whether `fd` is open and has close-on-exec set (`fcntl(F_GETFD)`): `None` if closed.
pub fn is_cloexec(fd: i32) -> Option<bool> {
    // SAFETY: F_GETFD on a descriptor number.
    let flags = unsafe { libc::fcntl(fd, libc::F_GETFD) };
    (flags >= 0).then_some(flags & libc::FD_CLOEXEC != 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_a_free_pid_is_not() {
        assert!(process_alive(std::process::id()));
        // pid_max is at most 2^22 on Linux.
        assert!(!process_alive(1 << 23));
        assert!(signal_process(1 << 23, 0).is_err());
    }

    #[test]
    fn a_descriptor_marked_close_on_exec_says_so() {
        let f = std::fs::File::open("/dev/null").unwrap();
        use std::os::fd::AsRawFd;
        let fd = f.as_raw_fd();
        // The standard library opens with O_CLOEXEC.
        assert_eq!(is_cloexec(fd), Some(true));
        drop(f);
        assert_eq!(is_cloexec(fd), None);
    }

    #[test]
    fn the_monotonic_clock_advances_and_an_absolute_sleep_never_wakes_early() {
        let start = monotonic_ns();
        let deadline = start + 2_000_000;
        while !sleep_until_ns(deadline) {}
        assert!(monotonic_ns() >= deadline);
        assert!(sleep_until_ns(start), "a past deadline returns at once");
    }

    #[test]
    fn polling_a_pipe_sees_data_and_hang_up() {
        let (r, mut w) = std::io::pipe().unwrap();
        use std::io::Write;
        use std::os::fd::AsRawFd;
        assert_eq!(poll_fd(r.as_raw_fd(), Duration::ZERO), Polled::default());
        w.write_all(b"x").unwrap();
        assert!(poll_fd(r.as_raw_fd(), Duration::from_secs(1)).readable);
        drop(w);
        assert!(poll_fd(r.as_raw_fd(), Duration::ZERO).gone);
        assert!(page_size() >= 4096);
    }
}
