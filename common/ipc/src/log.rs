//! The log of a run's processes: one level for the supervisor, the world, every agent and
//! iceoryx2 itself, set by `SWARM_LOG` (`error`, `warn`, `info`, `debug`, `trace`) or by
//! `swarm -v` (info), `-vv` (debug), `-vvv` (trace), which sets `SWARM_LOG` for the
//! processes it starts. Lines go to stderr, which every process of a run shares with the
//! supervisor: `swarm[world 1234] debug: …`. Unset, our processes say warnings and errors
//! and iceoryx2 only errors (its warnings are about its own retries, which we handle);
//! set, iceoryx2 says one step less than ours (info: its warnings, debug: its info,
//! trace: everything).
//! Not for: `events.log`, the run's record of what happened, which is always written.

use crate::error::IpcError;
use std::sync::OnceLock;

/// The environment variable that sets the level of every process of a run.
pub const ENV: &str = "SWARM_LOG";

/// How much a process says, least first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Error,
    Warn,
    Info,
    Debug,
    Trace,
}

impl Level {
    /// The names `SWARM_LOG` takes, in order.
    pub const NAMES: [&'static str; 5] = ["error", "warn", "info", "debug", "trace"];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The level of a `SWARM_LOG` value (case-insensitive), or bad input whose message
    /// names the valid ones.
    pub fn parse(text: &str) -> Result<Level, IpcError> {
        let t = text.trim().to_ascii_lowercase();
        [
            Level::Error,
            Level::Warn,
            Level::Info,
            Level::Debug,
            Level::Trace,
        ]
        .into_iter()
        .find(|l| l.name() == t)
        .ok_or_else(|| {
            IpcError::BadLogLevel(format!(
                "{ENV}={text:?} is not a log level; valid: {}",
                Self::NAMES.join(", ")
            ))
        })
    }

    /// The level of `swarm -v…`: one `-v` is info, two debug, three or more trace.
    pub fn from_verbosity(count: u8) -> Option<Level> {
        match count {
            0 => None,
            1 => Some(Level::Info),
            2 => Some(Level::Debug),
            _ => Some(Level::Trace),
        }
    }
}

/// This process's role and level, fixed by [`init`].
struct Setup {
    role: String,
    level: Level,
    /// Whether `SWARM_LOG` was set (iceoryx2 is told only then).
    explicit: bool,
}

static SETUP: OnceLock<Setup> = OnceLock::new();

/// Reads `SWARM_LOG` once for this process, which takes `role` in the lines it writes
/// (`supervisor`, `world`, `agent 3`), and sets iceoryx2's level to match. An invalid
/// value is said once on stderr and the default kept: a process of a run must not stop
/// over its log level (the supervisor refuses one before starting anything, see
/// [`check_env`]).
pub fn init(role: &str) {
    let raw = std::env::var(ENV).ok().filter(|v| !v.trim().is_empty());
    let (level, explicit) = match raw.as_deref().map(Level::parse) {
        None => (Level::Warn, false),
        Some(Ok(l)) => (l, true),
        Some(Err(e)) => {
            write_line(role, "warn", format_args!("{e}"));
            (Level::Warn, false)
        }
    };
    let setup = SETUP.get_or_init(|| Setup {
        role: role.to_string(),
        level,
        explicit,
    });
    use iceoryx2::prelude::LogLevel;
    iceoryx2::prelude::set_log_level(if setup.explicit {
        // iceoryx2 one step quieter than ours: its debug level prints every service
        // it opens in full, hundreds of lines per agent.
        match setup.level {
            Level::Error => LogLevel::Error,
            Level::Warn | Level::Info => LogLevel::Warn,
            Level::Debug => LogLevel::Info,
            Level::Trace => LogLevel::Trace,
        }
    } else {
        LogLevel::Error
    });
}

/// `SWARM_LOG` is unset, empty or a level; else bad input naming the valid ones.
pub fn check_env() -> Result<(), IpcError> {
    match std::env::var(ENV) {
        Ok(v) if !v.trim().is_empty() => Level::parse(&v).map(|_| ()),
        _ => Ok(()),
    }
}

/// Whether a line of `level` is written.
pub fn enabled(level: Level) -> bool {
    level <= SETUP.get().map_or(Level::Warn, |s| s.level)
}

/// Writes one line of `level` to stderr if it is enabled (use the macros).
pub fn write(level: Level, message: std::fmt::Arguments<'_>) {
    if !enabled(level) {
        return;
    }
    let role = SETUP.get().map_or("swarm", |s| s.role.as_str());
    write_line(role, level.name(), message);
}

/// Writes `swarm[ROLE PID] LEVEL: MESSAGE` to stderr in one `write`:
/// `eprintln!` writes each formatted piece on its own, and the processes of
/// a run share one stderr pipe, so their lines came out interleaved mid-line.
/// A pipe write of at most PIPE_BUF (4096) bytes is atomic.
fn write_line(role: &str, level: &str, message: std::fmt::Arguments<'_>) {
    stderr_line(format_args!(
        "swarm[{role} {}] {level}: {message}",
        std::process::id()
    ));
}

/// Writes one line to stderr in one `write`, so that the lines of the
/// processes sharing a stderr pipe never interleave (use [`eline!`]).
pub fn stderr_line(message: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let line = format!("{message}\n");
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

/// `eline!("…", args)`: `eprintln!` in one `write` (see [`stderr_line`]); for
/// every process that shares its stderr with the others of a run.
#[macro_export]
macro_rules! eline {
    ($($t:tt)*) => { $crate::log::stderr_line(format_args!($($t)*)) };
}

/// `info!("…", args)`: a line of level info (see [`write`]).
#[macro_export]
macro_rules! info {
    ($($t:tt)*) => { if $crate::log::enabled($crate::log::Level::Info) { $crate::log::write($crate::log::Level::Info, format_args!($($t)*)) } };
}

/// `debug!("…", args)`: a line of level debug.
#[macro_export]
macro_rules! debug {
    ($($t:tt)*) => { if $crate::log::enabled($crate::log::Level::Debug) { $crate::log::write($crate::log::Level::Debug, format_args!($($t)*)) } };
}

/// `trace!("…", args)`: a line of level trace (per tick: costly, for small runs).
#[macro_export]
macro_rules! trace {
    ($($t:tt)*) => { if $crate::log::enabled($crate::log::Level::Trace) { $crate::log::write($crate::log::Level::Trace, format_args!($($t)*)) } };
}

#[cfg(test)]
mod tests {
    use super::Level;

    #[test]
    fn levels_parse_order_and_come_from_the_v_count() {
        assert_eq!(Level::parse("debug").ok(), Some(Level::Debug));
        assert_eq!(Level::parse(" TRACE ").ok(), Some(Level::Trace));
        let e = Level::parse("loud").unwrap_err();
        assert!(e.is_bad_input());
        let e = e.to_string();
        assert!(
            e.contains("SWARM_LOG") && e.contains("error, warn, info, debug, trace"),
            "{e}"
        );
        assert!(Level::Error < Level::Warn && Level::Debug < Level::Trace);
        assert_eq!(Level::from_verbosity(0), None);
        assert_eq!(Level::from_verbosity(1), Some(Level::Info));
        assert_eq!(Level::from_verbosity(2), Some(Level::Debug));
        assert_eq!(Level::from_verbosity(7), Some(Level::Trace));
        for (i, n) in Level::NAMES.iter().enumerate() {
            assert_eq!(Level::parse(n).map(|l| l as usize).ok(), Some(i));
        }
    }
}
