//! The command line of `swarm soak`.
//! Not for: what the options do (see `command` and the parts it runs).

use crate::config_args::ConfigArgs;
use clap::Args;
use std::path::PathBuf;

/// A value of a seconds option that is not a positive, finite number.
#[derive(Debug, thiserror::Error)]
#[error("{0:?} is not a positive number of seconds (e.g. 10 or 0.5)")]
struct NotSeconds(String);

/// A positive, finite number of seconds (for clap).
fn seconds(s: &str) -> std::result::Result<f64, NotSeconds> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(NotSeconds(s.to_string())),
    }
}

#[derive(Debug, Args)]
pub struct SoakArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Seconds of wall time between two health samples (rows of soak.csv).
    #[arg(long, default_value = "10", value_parser = seconds, allow_negative_numbers = true)]
    pub sample: f64,
    /// SIGKILL a random agent every S seconds (it must be flying again within 2 s).
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub kill_every: Option<f64>,
    /// SIGSTOP a random agent every S seconds, for --stall-for seconds, then SIGCONT.
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub stall_every: Option<f64>,
    /// How long a stalled agent stays stopped.
    #[arg(long, value_name = "S", default_value = "3", value_parser = seconds, allow_negative_numbers = true)]
    pub stall_for: f64,
    /// Run one busy competing process per core for the whole soak.
    #[arg(long)]
    pub hog: bool,
    /// SIGKILL the world once, S seconds into the run.
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub world_kill_at: Option<f64>,
    /// When the world dies, restart it and every agent from the last resume point
    /// (otherwise the soak stops, keeping what was recorded).
    #[arg(long)]
    pub world_restart: bool,
    /// Seconds after which memory growth is judged (default: 20 % of the run).
    #[arg(long, value_name = "S", value_parser = seconds, allow_negative_numbers = true)]
    pub warmup: Option<f64>,
    /// Start CMD as the agent process of every robot, or of the robots IDS
    /// ('0-2=python3 my_agent.py'); repeatable (see `swarm run --help`). Kills and stalls
    /// hit its whole process group.
    #[arg(long = "agent-cmd", value_name = "[IDS=]CMD")]
    pub agent_cmd: Vec<String>,
    /// Run directory (default runs/<timestamp>-<scenario>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors and the verdict.
    #[arg(long, short)]
    pub quiet: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_rejects_what_is_not_a_positive_duration() {
        assert_eq!(seconds("2.5").unwrap(), 2.5);
        for bad in ["0", "-1", "nan", "inf", "ten", ""] {
            assert!(seconds(bad)
                .unwrap_err()
                .to_string()
                .contains("positive number of seconds"));
        }
    }
}
