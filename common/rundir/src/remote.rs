//! The `"remote"` object of `summary.json`, there only in a run with agents on other
//! machines (`swarm run --remote`): per remote agent and in total, the round-trip times
//! and clock offsets of its clock exchanges (as the agent measured them and reported
//! them to the bridge), the commands the bridge dropped and the hellos it refused; and
//! the warnings of the figures the run's clock cannot hide.
//! Not for: measuring them (the bridge, `swarm-remote`) or judging them (the
//! supervisor, `swarm-launch`).

use serde::{Deserialize, Serialize};

/// The round-trip times of the exchanges (wall ms): nearest-rank p50 and p99, and the
/// greatest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RttMs {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

/// The clock offset (world clock minus agent clock, ms) of the exchanges: the last one
/// reported, the least and the greatest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OffsetMs {
    pub last: f64,
    pub min: f64,
    pub max: f64,
}

/// What the link of one remote agent (or all of them together) measured and counted.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LinkFigures {
    /// Clock exchanges reported to the bridge.
    pub exchanges: u64,
    /// Their round-trip times (wall ms); null without an exchange.
    pub rtt_ms: Option<RttMs>,
    /// Their offsets; null without an exchange.
    pub offset_ms: Option<OffsetMs>,
    /// Commands the bridge did not pass to the world: without the agent's session key,
    /// malformed, or beyond the flood limit.
    pub dropped_commands: u64,
    /// Clock queries the bridge did not answer (beyond their own flood limit).
    pub dropped_clock_queries: u64,
    /// Hellos the bridge refused (wrong token, run, id...).
    pub refused_hellos: u64,
}

/// One remote agent's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentLink {
    pub agent: u32,
    #[serde(flatten)]
    pub figures: LinkFigures,
}

/// The `"remote"` object: every remote agent in increasing id order, the total (its
/// `rtt_ms` percentiles over every exchange of every agent, its `offset_ms` the last
/// exchange reported and the extremes of all; refused hellos that named no agent of
/// the run count in the total only), and the warnings.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Remote {
    pub agents: Vec<AgentLink>,
    pub total: LinkFigures,
    #[serde(default)]
    pub warnings: Vec<String>,
}
