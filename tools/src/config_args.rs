//! The configuration options shared by `swarm run`, `swarm sweep` and `swarm soak`
//! (the CONFIG file, `--set`, `--agents`, `--duration`, `--seed`), and how they resolve
//! into a validated [`Config`]: the file, then every `--set` in order, then the
//! dedicated flags, then the command's own overrides (such as `--mode`).
//! Not for: the options of one command (see its module under `cmd`), or running
//! anything.

use crate::error::{Result, SwarmError};
use clap::Args;
use std::path::PathBuf;
use swarm_model::Config;

/// The configuration options shared by `run`, `sweep` and `soak`.
#[derive(Debug, Args, Clone, Default)]
pub struct ConfigArgs {
    /// TOML configuration file; every key defaults to the paper's value.
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set radio.delay=0.5 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Number of agents (same as --set agents=N).
    #[arg(long, allow_negative_numbers = true)]
    pub agents: Option<String>,
    /// Simulated seconds (same as --set duration=S).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<String>,
    /// Random seed (same as --set seed=S).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<String>,
}

impl ConfigArgs {
    /// Reads and validates the configuration; `extra` are further `key=value`
    /// overrides applied last. Every error is bad input, naming the file if it is
    /// the file's.
    pub fn resolve(&self, extra: &[String]) -> Result<Config> {
        let text = match &self.config {
            Some(path) => std::fs::read_to_string(path).map_err(|e| {
                SwarmError::BadInput(format!("cannot read config file {}: {e}", path.display()))
            })?,
            None => String::new(),
        };
        let mut overrides = self.set.clone();
        if let Some(n) = &self.agents {
            overrides.push(format!("agents={n}"));
        }
        if let Some(d) = &self.duration {
            overrides.push(format!("duration={d}"));
        }
        if let Some(s) = &self.seed {
            overrides.push(format!("seed={s}"));
        }
        overrides.extend(extra.iter().cloned());
        let cfg = Config::from_toml_with_overrides(&text, &overrides).map_err(|e| {
            let origin = self
                .config
                .as_ref()
                .map(|p| format!("{}: ", p.display()))
                .unwrap_or_default();
            SwarmError::BadInput(format!("{origin}{e}"))
        })?;
        Ok(cfg)
    }
}
