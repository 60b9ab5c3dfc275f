//! Free mode's state in the world (`clock.mode = "free"`): the per-agent commands held
//! until they take effect, the sequences, the radio copies handed out, what the commits
//! took, the counters, and under `radio.message_error = "independent"` the recent history
//! of what each robot's message would carry (`MessageHistory`). The rules that use them are `sim::step::free`.
//! Not for: the rules themselves, or the world process's pacing (`run::free`).

use serde::{Deserialize, Serialize};
use swarm_model::config::{ClockMode, Config, MessageError};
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
    /// Under `radio.message_error = "independent"`: the messages of the recent steps.
    pub(crate) history: MessageHistory,
}

/// Free mode under `radio.message_error = "independent"`: per world step, what each
/// robot's radio message carries if its agent read that step's fix (the true state plus
/// the second GPS error then), for the last `len` steps. An agent's command names its
/// fix by time (`broadcast.stamp`); the world looks the message up here. A fix older than
/// the history (an agent more than `len` steps behind) gets the oldest kept.
#[derive(Debug, Clone, Default)]
pub(crate) struct MessageHistory {
    agents: usize,
    /// The step each row holds (`u64::MAX`: none).
    steps: Vec<u64>,
    rows: Vec<([f64; 3], [f64; 3])>,
    /// The first step recorded, and the newest.
    first: u64,
    newest: u64,
}

impl MessageHistory {
    /// Room for `len` steps of `agents` robots.
    pub(crate) fn new(agents: usize, len: usize) -> MessageHistory {
        MessageHistory {
            agents,
            steps: vec![u64::MAX; len],
            rows: vec![([0.0; 3], [0.0; 3]); agents * len],
            first: u64::MAX,
            newest: 0,
        }
    }

    pub(crate) fn is_on(&self) -> bool {
        !self.steps.is_empty()
    }

    /// Starts over (a restored world): nothing before `step` is known.
    pub(crate) fn clear(&mut self) {
        self.steps.iter_mut().for_each(|s| *s = u64::MAX);
        self.first = u64::MAX;
    }

    /// Records step `step`'s messages, robot by robot.
    pub(crate) fn record(&mut self, step: u64, msgs: impl Iterator<Item = ([f64; 3], [f64; 3])>) {
        let row = (step % self.steps.len() as u64) as usize;
        self.steps[row] = step;
        let at = row * self.agents;
        for (slot, m) in self.rows[at..at + self.agents].iter_mut().zip(msgs) {
            *slot = m;
        }
        self.first = self.first.min(step);
        self.newest = step;
    }

    /// Robot `i`'s message of step `step`, clamped to the steps kept.
    pub(crate) fn at(&self, step: u64, i: usize) -> ([f64; 3], [f64; 3]) {
        let len = self.steps.len() as u64;
        let oldest = self.first.max((self.newest + 1).saturating_sub(len));
        let s = step.clamp(oldest, self.newest);
        let row = (s % len) as usize;
        debug_assert_eq!(self.steps[row], s);
        self.rows[row * self.agents + i]
    }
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
            history: if cfg.radio.message_error == MessageError::Independent {
                // 1 s and two sensor periods of simulated time: far more than a fix ages
                // between an agent's reading and its command's effect.
                let len = ((1.0 + 2.0 * cfg.robot.sensor_period) / cfg.clock.dt).ceil();
                MessageHistory::new(n, len as usize + 2)
            } else {
                MessageHistory::default()
            },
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

#[cfg(test)]
mod tests {
    use super::*;

    fn m(x: f64) -> ([f64; 3], [f64; 3]) {
        ([x, 0.0, 0.0], [0.0, x, 0.0])
    }

    #[test]
    fn the_history_gives_each_steps_messages_and_clamps_to_what_it_kept() {
        let mut h = MessageHistory::new(2, 3);
        h.record(10, [m(1.0), m(2.0)].into_iter());
        // Only step 10 is known: every step reads it.
        assert_eq!(h.at(4, 1), m(2.0));
        assert_eq!(h.at(12, 0), m(1.0));
        for k in 11..=14 {
            h.record(k, [m(k as f64), m(-(k as f64))].into_iter());
        }
        // Steps 12..=14 are kept; older ones read step 12, newer ones step 14.
        assert_eq!(h.at(13, 1), m(-13.0));
        assert_eq!(h.at(14, 0), m(14.0));
        assert_eq!(h.at(10, 0), m(12.0));
        assert_eq!(h.at(99, 1), m(-14.0));
        h.clear();
        h.record(20, [m(5.0), m(6.0)].into_iter());
        assert_eq!(h.at(18, 0), m(5.0));
    }
}
