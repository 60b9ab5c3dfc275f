//! Re-executing this executable in a role (`swarm world`, `swarm agent`, `swarm bridge`,
//! `swarm hog`):
//! the one way the tools start the processes of a run, the isolation every child of a
//! run gets (external agent programs too), and recognising a role's command line.
//! Not for: what a role does (see `swarm-world`, `swarm-agent` and `cmd::soak`), or
//! watching the processes (see `supervisor`).

use crate::error::{LaunchError, Result};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::Command;
use swarm_ipc::sys;

/// The program a run re-executes in its roles: an executable and the arguments that
/// come before the role's (none for `swarm` itself; `python -m swarm._role` for the
/// Python package, whose extension module holds the roles).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Program {
    /// The executable.
    pub exe: PathBuf,
    /// Its arguments before the role (`world`, `agent`, ...) and the role's own.
    pub args: Vec<String>,
}

impl Program {
    /// A `swarm` executable: the role is its first argument.
    pub fn swarm(exe: impl Into<PathBuf>) -> Program {
        Program {
            exe: exe.into(),
            args: Vec::new(),
        }
    }
}

/// A command that re-executes `program` (`None`: this executable) in a role, isolated
/// as [`isolate`] does,
/// but without code run in the child between fork and exec, so that the standard
/// library starts it with `posix_spawn` (a `vfork`: nothing of the supervisor's memory
/// is copied) instead of `fork`. Spawn it right away: the descriptors it must not
/// inherit are marked close-on-exec when it is made.
pub fn role(program: Option<&Program>, args: &[String]) -> Result<Command> {
    let mut c = match program {
        Some(p) => {
            let mut c = Command::new(&p.exe);
            c.args(&p.args);
            c
        }
        None => Command::new(std::env::current_exe().map_err(LaunchError::OwnExecutable)?),
    };
    c.args(args);
    isolate_spawned(&mut c);
    Ok(c)
}

/// `Some((role, its arguments))` when the command line is `swarm world …`, `swarm
/// agent …` or `swarm bridge …` exactly as a supervisor starts them (the role first, every argument UTF-8);
/// anything else, `swarm -v agent …` included, goes through clap, which gives the same
/// result for a role and the usual errors for the rest.
pub fn role_args(argv: impl Iterator<Item = std::ffi::OsString>) -> Option<(String, Vec<String>)> {
    let mut argv = argv.skip(1).map(|a| a.into_string().ok());
    let role = argv.next()??;
    if role != "world" && role != "agent" && role != "bridge" {
        return None;
    }
    let args = argv.collect::<Option<Vec<String>>>()?;
    Some((role, args))
}

/// Every inherited file descriptor above stderr closed in the child, and the child in its
/// own process group (signalled as a group: a shell's children go with it).
pub fn isolate(c: &mut Command) {
    // SAFETY: close_range and setpgid are async-signal-safe syscalls (no allocation).
    unsafe {
        c.pre_exec(|| {
            sys::close_fds_above_stderr();
            sys::own_process_group();
            Ok(())
        });
    }
}

/// The isolation of [`isolate`] without a `pre_exec` closure: every descriptor of this
/// process above stderr is marked close-on-exec now (those of the standard library and
/// iceoryx2's shared-memory files are already; iceoryx2's node and service files, and
/// whatever this process inherited, are not), and the child gets its own process group
/// through `posix_spawn`'s attributes. The command's own stdio is dup'ed onto 0–2, which
/// clears the flag there.
pub fn isolate_spawned(c: &mut Command) {
    sys::mark_fds_cloexec_above_stderr();
    c.process_group(0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::process::Stdio;

    /// A descriptor without close-on-exec (as iceoryx2's node files are) does not reach a
    /// child started with `isolate_spawned`, and the child leads its own process group.
    #[test]
    fn a_spawned_role_inherits_no_descriptor_and_has_its_own_group() {
        // SAFETY: open(2) of a constant path without O_CLOEXEC.
        let fd = unsafe { libc::open(c"/dev/null".as_ptr(), libc::O_RDONLY) };
        assert!(fd > 2);
        assert_eq!(sys::is_cloexec(fd), Some(false));
        let mut c = Command::new("/bin/sh");
        // Fields of /proc/PID/stat: pid (comm) state ppid pgrp ...
        let script = format!(
            "test -e /proc/self/fd/{fd} && echo leaked; read -r l < /proc/$$/stat; set -- $l; echo $5; echo $$"
        );
        c.args(["-c", &script]);
        isolate_spawned(&mut c);
        let out = c.stdout(Stdio::piped()).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        let lines: Vec<&str> = text.lines().map(str::trim).collect();
        // SAFETY: closing the descriptor this test opened.
        unsafe { libc::close(fd) };
        assert!(!text.contains("leaked"), "{text}");
        assert_eq!(lines.len(), 2, "{text}");
        assert_eq!(lines[0], lines[1], "pgid = pid: {text}");
    }

    use std::ffi::OsString;

    fn argv(a: &[&str]) -> impl Iterator<Item = OsString> {
        a.iter().map(OsString::from).collect::<Vec<_>>().into_iter()
    }

    #[test]
    fn the_roles_are_recognised_before_clap_and_nothing_else_is() {
        let (role, args) = role_args(argv(&["swarm", "agent", "--id", "3"])).unwrap();
        assert_eq!(
            (role.as_str(), args),
            ("agent", vec!["--id".into(), "3".into()])
        );
        let (role, args) = role_args(argv(&["/x/swarm", "world"])).unwrap();
        assert_eq!((role.as_str(), args.len()), ("world", 0));
        for other in [
            &["swarm"][..],
            &["swarm", "run", "--agents", "3"],
            &["swarm", "-v", "agent", "--id", "3"],
            &["swarm", "agents"],
            &["swarm", "Agent"],
        ] {
            assert_eq!(role_args(argv(other)), None, "{other:?}");
        }
    }

    #[test]
    fn a_role_with_an_argument_that_is_not_utf8_goes_through_clap() {
        use std::os::unix::ffi::OsStringExt;
        let bad = OsString::from_vec(vec![b'-', 0xff]);
        let v = vec![OsString::from("swarm"), OsString::from("agent"), bad];
        assert_eq!(role_args(v.into_iter()), None);
    }
}
