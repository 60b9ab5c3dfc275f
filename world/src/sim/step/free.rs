//! Free mode (`clock.mode = "free"`) in the step pipeline: agents tick on their own
//! timers, so the world senses nobody. Each step it publishes every robot's fix
//! ([`World::fix_of`]) and hands out the radio copies delivered to each
//! ([`World::free_inbox`]); commands are offered whenever they arrive
//! ([`World::offer`]) and the commit of step `k` takes, per agent, the newest command
//! whose tick falls at or before step `k` (a zero-order hold until the next one).
//!
//! What free mode measures here: the age of each command when it takes effect (effect
//! time minus the agent's tick time), the age of the fix it was computed from, late
//! ticks (a command that had not taken effect by the agent's next nominal tick:
//! superseded before it was taken, or taken after that tick; and ticks the agent
//! skipped because its timer woke it too late), and the age of information of the radio
//! messages the agent had read at its tick.
//! Not for: timers and pacing (the world process and the agents keep them).

use super::{SlotState, World};
use crate::sim::rejection::Rejection;
use serde::{Deserialize, Serialize};
use swarm_model::config::{ClockMode, Config};
use swarm_model::protocol::{Command, Fix, RadioMsg, PROTOCOL_VERSION};
use swarm_model::vecmath::{arr, v3};

/// Commands of one agent held before their tick's step (a world catching up after a
/// stall); the oldest beyond it are dropped as superseded.
const MAX_HELD: usize = 64;

/// Free mode's counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FreeStats {
    /// Valid commands offered (one per tick the agents served), with those an agent's
    /// full command buffer dropped (see [`World::offer`]).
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
pub(super) struct FreeSlots {
    pub(super) on: bool,
    /// Offered commands not yet taken, in arrival (= seq) order.
    held: Vec<Vec<Command>>,
    /// The last accepted seq since the agent's hello.
    last_seq: Vec<u64>,
    /// Radio copies handed to the agent and not yet used by a taken command:
    /// (sender, emission step, step of delivery to the agent).
    delivered: Vec<Vec<(u32, u64, u64)>>,
    taken: Vec<Taken>,
    stats: FreeStats,
}

impl FreeSlots {
    pub(super) fn new(cfg: &Config) -> FreeSlots {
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
    pub(super) fn reset(&mut self, id: u32) {
        if !self.on {
            return;
        }
        let i = id as usize;
        self.held[i].clear();
        self.last_seq[i] = 0;
        self.delivered[i].clear();
    }
}

impl World {
    /// Robot `id`'s fix now, as free mode publishes it (the run's clock fields, which
    /// only the world process knows, are 0).
    pub fn fix_of(&self, id: u32) -> Fix {
        let i = id as usize;
        let (pos, vel) = self.fix(i);
        Fix {
            version: PROTOCOL_VERSION,
            agent: id,
            step: self.step,
            t: self.time(),
            pos,
            vel,
            target: arr(&self.target_position()),
            ..Default::default()
        }
    }

    /// Free mode: moves the radio copies delivered to agent `id` so far into `msgs`
    /// (cleared first), for the world process to publish to its inbox.
    pub fn free_inbox(&mut self, id: u32, msgs: &mut Vec<RadioMsg>) {
        self.radio.take_inbox(id, msgs);
        if msgs.is_empty() || !self.free.on {
            return;
        }
        let k = self.step;
        let emitted = |m: &RadioMsg| self.cfg.step_at_or_after(m.sent_at);
        let list: Vec<(u32, u64, u64)> = msgs.iter().map(|m| (m.sender, emitted(m), k)).collect();
        self.free.delivered[id as usize].extend(list);
    }

    /// Free mode: offers agent `slot`'s command, whenever it arrives. A valid command
    /// is held until the step its tick falls in; `Ok(false)` means it was ignored because
    /// the robot is not flying under its controller (down, on failsafe or not joined: a
    /// late word of a stalled agent, not a fault). A bad command is refused and counted.
    pub fn offer(&mut self, slot: u32, c: &Command) -> Result<bool, Rejection> {
        let r = self.check_offer(slot, c);
        match r {
            Ok(true) => {
                let i = slot as usize;
                // An agent numbers its valid commands 1, 2, … since its hello: a gap is
                // commands its full command buffer dropped (the world was stopped for
                // longer than the buffer holds). Their ticks were served, and replaced
                // by newer commands before they could take effect: superseded.
                let lost = c.seq - self.free.last_seq[i] - 1;
                self.free.stats.commands += lost;
                self.free.stats.superseded += lost;
                self.stats.agent_ticks += lost;
                self.stats.late_ticks += lost;
                self.free.last_seq[i] = c.seq;
                self.free.stats.commands += 1;
                self.free.stats.skipped_ticks += c.skipped_ticks as u64;
                self.stats.agent_ticks += 1 + c.skipped_ticks as u64;
                self.stats.late_ticks += c.skipped_ticks as u64;
                let held = &mut self.free.held[i];
                held.push(*c);
                if held.len() > MAX_HELD {
                    held.remove(0);
                    self.free.stats.superseded += 1;
                    self.stats.late_ticks += 1;
                }
                Ok(true)
            }
            Ok(false) => Ok(false),
            Err(e) => {
                self.stats.rejected_commands += 1;
                Err(e)
            }
        }
    }

    fn check_offer(&self, slot: u32, c: &Command) -> Result<bool, Rejection> {
        if c.version != PROTOCOL_VERSION {
            return Err(Rejection::Version { got: c.version });
        }
        let Some(s) = self.slots.get(slot as usize) else {
            return Err(Rejection::UnknownAgent { slot });
        };
        if c.agent != slot {
            return Err(Rejection::WrongAgent {
                slot,
                claimed: c.agent,
            });
        }
        if !self.free.on {
            return Err(Rejection::NotAwaiting { got_seq: c.seq });
        }
        if s.state != SlotState::Active {
            return Ok(false);
        }
        let last = self.free.last_seq[slot as usize];
        if c.seq <= last {
            return Err(Rejection::StaleSequence {
                expected: last + 1,
                got: c.seq,
            });
        }
        self.check_values(c)?;
        if !c.tick_at.is_finite() {
            return Err(Rejection::NonFinite { field: "tick_at" });
        }
        if c.tick_at < 0.0 || c.tick_at > self.time() + 1e4 || c.next_tick < c.tick_at {
            return Err(Rejection::BadTickTime {
                tick_at: c.tick_at,
                next_tick: c.next_tick,
            });
        }
        Ok(true)
    }

    /// Free mode's commit of step `k`: per agent (in id order) the newest held command
    /// whose tick falls at or before `k` takes effect; older ones are superseded.
    pub(super) fn commit_free(&mut self) {
        let k = self.step;
        let t = self.time();
        for i in 0..self.slots.len() {
            if self.free.held[i].is_empty() {
                continue;
            }
            let held = &self.free.held[i];
            let Some(n) = held
                .iter()
                .rposition(|c| self.cfg.step_at_or_after(c.tick_at) <= k)
            else {
                continue;
            };
            let c = held[n];
            let superseded = held[..n].len() as u64;
            self.free.held[i].drain(..=n);
            self.free.stats.superseded += superseded;
            self.stats.late_ticks += superseded;
            if k > self.cfg.step_at_or_after(c.next_tick) {
                self.stats.late_ticks += 1;
            }
            self.desired[i] = v3(c.desired_vel);
            self.stats.commands += 1;
            self.free_age_of_information(i, c.tick_at);
            let stamp = c.broadcast.stamp.clamp(0.0, c.tick_at.min(t));
            if c.broadcast.enabled != 0 {
                let msg = RadioMsg {
                    sender: i as u32,
                    _reserved: 0,
                    sent_at: stamp,
                    arrived_at: t,
                    pos: c.broadcast.pos,
                    vel: c.broadcast.vel,
                };
                self.radio.broadcast(k, t, i as u32, msg, &self.pos);
            }
            self.free.taken.push(Taken {
                agent: i as u32,
                age_s: (t - c.tick_at).max(0.0),
                fix_age_s: (c.tick_at - stamp).max(0.0),
                wake_late_ns: c.wake_late_ns,
                compute_ns: c.compute_ns,
            });
        }
    }

    /// The ages of the radio messages agent `i` had been handed by its tick at `tick_at`
    /// (newest per sender), counted at the effect step as in the other modes.
    fn free_age_of_information(&mut self, i: usize, tick_at: f64) {
        let k = self.step;
        let list = &mut self.free.delivered[i];
        let read: Vec<(u32, u64, u64)> = list
            .iter()
            .copied()
            .filter(|&(_, _, at)| self.cfg.time_of(at) <= tick_at + 1e-9)
            .collect();
        list.retain(|&(_, _, at)| self.cfg.time_of(at) > tick_at + 1e-9);
        let mut newest: Vec<(u32, u64)> = read.iter().map(|&(s, e, _)| (s, e)).collect();
        newest.sort_unstable();
        newest.reverse();
        newest.dedup_by_key(|m| m.0);
        for (_, sent) in newest {
            self.aoi.add(k.saturating_sub(sent));
        }
    }

    /// Free mode: the commands that took effect since the last call, oldest first.
    pub fn drain_taken(&mut self, out: &mut Vec<Taken>) {
        out.clear();
        std::mem::swap(&mut self.free.taken, out);
    }

    /// Free mode's counters.
    pub fn free_stats(&self) -> FreeStats {
        self.free.stats
    }
}
