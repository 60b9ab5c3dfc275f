//! Turns the command line's configuration options into a validated [`Config`]: the
//! file, then every `--set` in order, then the dedicated flags (`--agents`,
//! `--duration`, `--seed`, `--mode`). Not for: running anything.

use crate::cli::ConfigArgs;
use crate::error::{Result, SwarmError};
use swarm_model::Config;

/// Reads and validates the configuration; `extra` are further `key=value` overrides
/// applied last.
pub fn resolve(args: &ConfigArgs, extra: &[String]) -> Result<Config> {
    let text = match &args.config {
        Some(path) => std::fs::read_to_string(path).map_err(|e| {
            SwarmError::BadInput(format!("cannot read config file {}: {e}", path.display()))
        })?,
        None => String::new(),
    };
    let mut overrides = args.set.clone();
    if let Some(n) = &args.agents {
        overrides.push(format!("agents={n}"));
    }
    if let Some(d) = &args.duration {
        overrides.push(format!("duration={d}"));
    }
    if let Some(s) = &args.seed {
        overrides.push(format!("seed={s}"));
    }
    overrides.extend(extra.iter().cloned());
    let cfg = Config::from_toml_with_overrides(&text, &overrides).map_err(|e| {
        let origin = args
            .config
            .as_ref()
            .map(|p| format!("{}: ", p.display()))
            .unwrap_or_default();
        SwarmError::BadInput(format!("{origin}{e}"))
    })?;
    Ok(cfg)
}
