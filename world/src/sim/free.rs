//! Free mode's state in the world (`clock.mode = "free"`): the per-agent commands held
//! until they take effect, the sequences, the radio copies handed out, what the commits
//! took, and the counters. The rules that use them are `sim::step::free`.
//! Not for: the rules themselves, or the world process's pacing (`run::free`).

use serde::{Deserialize, Serialize};
use swarm_model::config::{ClockMode, Config};
use swarm_model::protocol::Command;

/// Commands of one agent held before their tick's step (a world catching up after a
/// stall); the oldest beyond it are dropped as superseded.
pub(crate) const MAX_HELD: usize = 64;

/// Free mode's counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FreeStats {
    /// Valid commands offered (one per tick the agents served), with those an agent's
    /// full command buffer dropped (see `World::offer`).
    pub commands: u64,
    /// Commands replaced by a newer one of the same agent before they took effect (in
    /// the world, or in a full command buffer).
    pub superseded: u64,
    /// Ticks the agents skipped because their timers woke them too late.
    pub skipped_ticks: u64,
}

/// A command that took effect, with what it measured (the world process folds these
/// into its distributions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Taken {
    pub agent: u32,
    /// Effect time minus the agent's tick time (simulated s).
    pub age_s: f64,
    /// The agent's tick time minus the time of the fix it read (simulated s).
    pub fix_age_s: f64,
    /// The agent's own measurements, as it sent them.
    pub wake_late_ns: u64,
    pub compute_ns: u64,
}

/// Per-agent state of free mode.
#[derive(Debug, Clone, Default)]
pub(crate) struct FreeSlots {
    pub(crate) on: bool,
    /// Offered commands not yet taken, in arrival (= seq) order.
    pub(crate) held: Vec<Vec<Command>>,
    /// The last accepted seq since the agent's hello.
    pub(crate) last_seq: Vec<u64>,
    /// Radio copies handed to the agent and not yet used by a taken command:
    /// (sender, emission step, step of delivery to the agent).
    pub(crate) delivered: Vec<Vec<(u32, u64, u64)>>,
    pub(crate) taken: Vec<Taken>,
    pub(crate) stats: FreeStats,
}

impl FreeSlots {
    pub(crate) fn new(cfg: &Config) -> FreeSlots {
        let n = cfg.agents as usize;
        if cfg.clock.mode != ClockMode::Free {
            return FreeSlots::default();
        }
        FreeSlots {
            on: true,
            held: vec![Vec::new(); n],
            last_seq: vec![0; n],
            delivered: vec![Vec::new(); n],
            taken: Vec::new(),
            stats: FreeStats::default(),
        }
    }

    /// Forgets agent `id`'s held commands and sequence (it joined or went down).
    pub(crate) fn reset(&mut self, id: u32) {
        if !self.on {
            return;
        }
        let i = id as usize;
        self.held[i].clear();
        self.last_seq[i] = 0;
        self.delivered[i].clear();
    }
}
