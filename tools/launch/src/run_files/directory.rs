//! The run directory of docs/DESIGN.md §7: where it goes, `config.toml`, and `events.log`.
//! Not for: the trajectory and metrics files (see `record`) or the summary (see
//! `summary`).

use crate::error::{LaunchError, Result};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};
use swarm_model::Config;
use swarm_rundir::files;

/// The civil UTC date and time of now: year, month, day, hour, minute, second.
fn utc_now() -> [i64; 6] {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    [y, m, d, rem / 3600, rem % 3600 / 60, rem % 60]
}

/// `YYYYMMDD-HHMMSS` in UTC.
pub fn timestamp() -> String {
    let [y, m, d, hh, mm, ss] = utc_now();
    format!("{y:04}{m:02}{d:02}-{hh:02}{mm:02}{ss:02}")
}

/// `YYYY-MM-DDTHH:MM:SSZ`: now in UTC, ISO 8601.
pub fn iso8601_utc() -> String {
    let [y, m, d, hh, mm, ss] = utc_now();
    format!("{y:04}-{m:02}-{d:02}T{hh:02}:{mm:02}:{ss:02}Z")
}

/// `runs/<name>`, or `runs/<name>-2`, `-3`, ... if taken.
pub fn fresh(name: &str) -> PathBuf {
    let base = format!("runs/{name}");
    let mut dir = PathBuf::from(&base);
    let mut k = 2;
    while dir.exists() {
        dir = PathBuf::from(format!("{base}-{k}"));
        k += 1;
    }
    dir
}

/// The files whose presence means a directory holds a run, with results recorded (a
/// completed or interrupted run, or one whose world died): `--out` refuses it.
const A_RUN: &[&str] = &[files::SUMMARY, files::TRAJECTORY, files::METRICS];

/// What a run, a soak or a run with remote agents writes into its directory besides
/// [`A_RUN`] and `config.toml`: an earlier run that failed before it recorded anything (an
/// agent that kept dying, a join timeout) leaves some of them, and a new run into the
/// same `--out` removes them first, so that every such file there is its own (an
/// `events.log` of this run alone, no `soak.json` of an earlier soak). Files of other
/// names (the user's, a sweep's `stderr.log`) stay.
const STALE: &[&str] = &[
    files::EVENTS,
    files::AOI,
    files::RESUME,
    files::SOAK_CSV,
    files::SOAK_JSON,
    files::TRAJECTORY_PARQUET,
    files::METRICS_PARQUET,
    crate::remote::TOKEN_FILE,
];

/// Creates the run directory: `out` if given (it must not already hold a run; what an
/// earlier run that failed before recording left there is removed), else
/// `runs/<timestamp>-<scenario>` (with a numeric suffix if taken).
pub fn create(out: Option<&Path>, cfg: &Config) -> Result<PathBuf> {
    let dir = match out {
        Some(p) => {
            if A_RUN.iter().any(|f| p.join(f).exists()) {
                return Err(LaunchError::RunDirTaken(p.to_path_buf()));
            }
            for f in STALE {
                let path = p.join(f);
                match std::fs::remove_file(&path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(LaunchError::RemoveStale { path, source: e });
                    }
                    _ => {}
                }
            }
            p.to_path_buf()
        }
        None => fresh(&format!("{}-{}", timestamp(), cfg.scenario.name())),
    };
    std::fs::create_dir_all(&dir).map_err(|source| LaunchError::CreateDir {
        dir: dir.clone(),
        source,
    })?;
    std::fs::write(dir.join(swarm_rundir::files::CONFIG), cfg.to_toml()).map_err(|source| {
        LaunchError::WriteConfig {
            dir: dir.clone(),
            source,
        }
    })?;
    Ok(dir)
}

/// `events.log`: one line per event, flushed at once so that a crash loses nothing.
pub struct EventLog {
    file: File,
}

impl EventLog {
    pub fn open(dir: &Path) -> Result<EventLog> {
        let path = dir.join(swarm_rundir::files::EVENTS);
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|source| LaunchError::OpenEvents { path, source })?;
        Ok(EventLog { file })
    }

    /// Writes `t=<sim time> <what>`.
    pub fn log(&mut self, sim_t: f64, what: &str) {
        // A full disk must not stop the run; the summary still says what happened.
        let _ = writeln!(self.file, "t={sim_t:.3} {what}");
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn timestamp_has_the_documented_shape() {
        let t = super::timestamp();
        assert_eq!(t.len(), 15);
        assert_eq!(&t[8..9], "-");
        assert!(t.starts_with("20"));
    }

    #[test]
    fn iso8601_is_the_same_instant_as_the_timestamp() {
        let (a, i, b) = (super::timestamp(), super::iso8601_utc(), super::timestamp());
        assert_eq!(i.len(), 20, "{i}");
        let compact: String = i.chars().filter(|c| c.is_ascii_digit()).collect();
        let digits = |t: &str| t.replace('-', "");
        // Equal unless a second ticked between the calls.
        assert!(
            compact == digits(&a) || compact == digits(&b),
            "{i} vs {a}/{b}"
        );
        assert_eq!(
            (&i[4..5], &i[7..8], &i[10..11], &i[19..]),
            ("-", "-", "T", "Z")
        );
    }
}
