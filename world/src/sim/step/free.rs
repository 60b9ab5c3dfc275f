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
//!
//! The model choices in free mode: under `robot.gps_update = "tick"` a robot's GPS errors
//! move on when one of its commands takes effect (the world learns of a tick only then;
//! once per tick, so the next fix the agent reads holds the new error and the error holds
//! in between), and under `radio.message_error = "independent"` a command's broadcast
//! carries the message of the fix it names by its stamp (`sim::free::MessageHistory`).
//! Not for: timers and pacing (the world process and the agents keep them).

use super::{SlotState, World};
use crate::sim::free::{Taken, MAX_HELD};
use crate::sim::rejection::Rejection;
use swarm_model::protocol::{Command, Fix, RadioMsg, PROTOCOL_VERSION};
use swarm_model::vecmath::{arr, v3};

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
        let (k, cfg) = (self.step, &self.cfg);
        self.free.delivered[id as usize].extend(
            msgs.iter()
                .map(|m| (m.sender, cfg.step_at_or_after(m.sent_at), k)),
        );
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
                // What an agent reports of itself (a seq gap, its skipped ticks) only moves
                // counters, saturating: a hostile agent cannot overflow them.
                let lost = c.seq - self.free.last_seq[i] - 1;
                let skipped = c.skipped_ticks as u64;
                let add = |x: &mut u64, k: u64| *x = x.saturating_add(k);
                add(&mut self.free.stats.commands, lost + 1);
                add(&mut self.free.stats.superseded, lost);
                add(&mut self.free.stats.skipped_ticks, skipped);
                add(
                    &mut self.stats.agent_ticks,
                    (lost + 1).saturating_add(skipped),
                );
                add(&mut self.stats.late_ticks, lost.saturating_add(skipped));
                self.free.last_seq[i] = c.seq;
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
        let s = self.check_sender(slot, c)?;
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
            // The n held before it never took effect.
            let superseded = n as u64;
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
                let (pos, vel) = if self.free.history.is_on() {
                    self.free.history.at(self.cfg.step_at_or_after(stamp), i)
                } else {
                    (c.broadcast.pos, c.broadcast.vel)
                };
                let msg = RadioMsg {
                    sender: i as u32,
                    _reserved: 0,
                    sent_at: stamp,
                    arrived_at: t,
                    pos,
                    vel,
                };
                self.radio.broadcast(k, t, i as u32, msg, &self.pos);
            }
            // The tick this command answers is over: the robot's GPS errors move on for
            // the fix of its next one (`robot.gps_update = "tick"`).
            self.gps_tick(i);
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
        let cfg = &self.cfg;
        let handed = |at: u64| cfg.time_of(at) <= tick_at + 1e-9;
        let list = &mut self.free.delivered[i];
        let mut read: Vec<(u32, u64)> = list
            .iter()
            .filter(|&&(_, _, at)| handed(at))
            .map(|&(sender, emitted, _)| (sender, emitted))
            .collect();
        list.retain(|&(_, _, at)| !handed(at));
        self.newest.keep(&mut read);
        for (_, sent) in read {
            self.aoi.add(k.saturating_sub(sent));
        }
    }

    /// Free mode under `radio.message_error = "independent"`: records what every
    /// robot's message would carry if its agent read this step's fix.
    pub(super) fn record_messages(&mut self) {
        if !self.free.history.is_on() {
            return;
        }
        let step = self.step;
        let msgs = (0..self.pos.len()).map(|i| self.message_fix(i));
        let msgs: Vec<_> = msgs.collect();
        self.free.history.record(step, msgs.into_iter());
    }

    /// Free mode: the commands that took effect since the last call, oldest first.
    pub fn drain_taken(&mut self, out: &mut Vec<Taken>) {
        out.clear();
        std::mem::swap(&mut self.free.taken, out);
    }

    /// Free mode's counters.
    pub fn free_stats(&self) -> crate::sim::free::FreeStats {
        self.free.stats
    }
}

#[cfg(test)]
mod tests {
    //! Free mode's rules, step by step on a world of two or three robots at rest
    //! (no noise, dt = 0.01 s, t_s = 0.2 s).
    use super::*;
    use swarm_model::config::{ClockMode, Config, Phase};
    use swarm_model::protocol::Broadcast;

    fn free_world(n: u32, delay: f64) -> World {
        let mut c = Config::default();
        c.agents = n;
        c.robot.gps_sigma = 0.0;
        c.robot.outer_noise = 0.0;
        c.clock.phase = Phase::Sync;
        c.clock.mode = ClockMode::Free;
        c.radio.delay = delay;
        let mut w = World::new(&c).unwrap();
        for i in 0..n {
            w.join(i, 0.0);
        }
        w
    }

    /// Agent `id`'s command of tick `seq`, sensed at `tick_at` from the fix of `fix_t`.
    fn cmd(id: u32, seq: u64, tick_at: f64, vx: f64) -> Command {
        Command {
            version: PROTOCOL_VERSION,
            agent: id,
            seq,
            desired_vel: [vx, 0.0, 0.0],
            next_tick: tick_at + 0.2,
            broadcast: Broadcast {
                stamp: tick_at,
                enabled: 1,
                ..Default::default()
            },
            tick_at,
            wake_late_ns: 1_000 * seq,
            compute_ns: 20_000,
            ..Default::default()
        }
    }

    fn run_to(w: &mut World, step: u64) {
        while w.step() < step {
            w.advance();
        }
    }

    #[test]
    fn a_free_world_never_senses_anyone() {
        let mut w = free_world(3, 1.0);
        let mut due = vec![7];
        for _ in 0..50 {
            w.due_agents(&mut due);
            assert!(due.is_empty(), "step {}: {due:?}", w.step());
            w.advance();
        }
        assert_eq!(w.stats().agent_ticks, 0);
    }

    #[test]
    fn the_newest_due_command_takes_effect_and_older_ones_are_superseded() {
        let mut w = free_world(2, 1.0);
        let held = w.desired()[1];
        run_to(&mut w, 10); // t = 0.1 s
                            // Two ticks of agent 0 arrived before this step (a world that was late).
        assert_eq!(w.offer(0, &cmd(0, 1, 0.02, 1.0)), Ok(true));
        assert_eq!(w.offer(0, &cmd(0, 2, 0.07, 2.0)), Ok(true));
        w.advance();
        assert_eq!(w.desired()[0].x, 2.0);
        assert_eq!(
            w.desired()[1],
            held,
            "agent 1 said nothing: its velocity holds"
        );
        let s = w.free_stats();
        assert_eq!((s.commands, s.superseded), (2, 1));
        // The superseded tick is late (it never took effect before its successor); the
        // taken one took effect at 0.1 s, before its next tick at 0.27 s: on time.
        assert_eq!(w.stats().late_ticks, 1);
        assert_eq!(w.stats().commands, 1);
        let mut taken = Vec::new();
        w.drain_taken(&mut taken);
        assert_eq!(taken.len(), 1);
        assert_eq!(taken[0].agent, 0);
        assert!((taken[0].age_s - 0.03).abs() < 1e-12, "{:?}", taken[0]);
        assert_eq!(taken[0].fix_age_s, 0.0);
        assert_eq!(taken[0].wake_late_ns, 2_000);
        assert_eq!(taken[0].compute_ns, 20_000);
        // A zero-order hold: nothing new, nothing changes.
        w.advance();
        assert_eq!(w.desired()[0].x, 2.0);
        w.drain_taken(&mut taken);
        assert!(taken.is_empty());
    }

    #[test]
    fn a_command_from_a_tick_after_the_step_waits_for_its_step() {
        // A world catching up after a stall holds commands whose ticks it has not reached.
        let mut w = free_world(1, 1.0);
        let initial = w.desired()[0];
        run_to(&mut w, 10);
        assert_eq!(w.offer(0, &cmd(0, 1, 0.125, 1.0)), Ok(true));
        w.advance(); // step 10, t = 0.10: not yet
        assert_eq!(w.desired()[0], initial);
        run_to(&mut w, 12);
        w.advance(); // step 12, t = 0.12: still before 0.125
        assert_eq!(w.desired()[0], initial);
        w.advance(); // step 13, t = 0.13: its step (the first at or after 0.125)
        assert_eq!(w.desired()[0].x, 1.0);
        assert_eq!(w.stats().late_ticks, 0);
    }

    #[test]
    fn a_command_taken_after_the_next_nominal_tick_is_late_and_skipped_ticks_count() {
        let mut w = free_world(1, 1.0);
        run_to(&mut w, 30); // t = 0.3 s
        let mut c = cmd(0, 1, 0.05, 1.0); // next tick 0.25 s, already past
        c.skipped_ticks = 3;
        assert_eq!(w.offer(0, &c), Ok(true));
        w.advance();
        assert_eq!(w.desired()[0].x, 1.0);
        // One late take and three ticks its timer skipped; all four are agent ticks.
        assert_eq!(w.stats().late_ticks, 4);
        assert_eq!(w.stats().agent_ticks, 4);
        assert_eq!(w.free_stats().skipped_ticks, 3);
    }

    #[test]
    fn a_hostile_seq_jump_cannot_overflow_the_counters() {
        let mut w = free_world(1, 1.0);
        let mut c = cmd(0, u64::MAX, 0.0, 1.0);
        c.skipped_ticks = u32::MAX;
        assert_eq!(w.offer(0, &c), Ok(true));
        assert_eq!(w.stats().agent_ticks, u64::MAX);
        assert_eq!(w.free_stats().superseded, u64::MAX - 1);
        // Nothing after it is accepted (its seq cannot grow), nothing panics.
        assert!(w.offer(0, &cmd(0, u64::MAX, 0.0, 1.0)).is_err());
        w.advance();
        assert_eq!(w.desired()[0].x, 1.0);
    }

    #[test]
    fn sequences_must_grow_and_bad_values_are_refused_and_counted() {
        let mut w = free_world(2, 1.0);
        assert_eq!(w.offer(0, &cmd(0, 5, 0.0, 1.0)), Ok(true));
        let stale = w.offer(0, &cmd(0, 5, 0.0, 1.0));
        assert_eq!(
            stale,
            Err(Rejection::StaleSequence {
                expected: 6,
                got: 5
            })
        );
        let mut c = cmd(0, 6, 0.0, 1.0);
        c.agent = 1;
        assert!(matches!(w.offer(0, &c), Err(Rejection::WrongAgent { .. })));
        let mut c = cmd(0, 6, 0.0, 1.0);
        c.tick_at = f64::NAN;
        assert_eq!(
            w.offer(0, &c),
            Err(Rejection::NonFinite { field: "tick_at" })
        );
        let mut c = cmd(0, 6, 0.0, 1.0);
        c.next_tick = -0.1;
        assert!(matches!(w.offer(0, &c), Err(Rejection::BadNextTick { .. })));
        let mut c = cmd(0, 6, 0.3, 1.0);
        c.next_tick = 0.2;
        assert!(matches!(w.offer(0, &c), Err(Rejection::BadTickTime { .. })));
        let c = cmd(0, 6, 0.0, 1e6);
        assert!(matches!(w.offer(0, &c), Err(Rejection::TooFast { .. })));
        assert!(matches!(
            w.offer(7, &cmd(7, 1, 0.0, 0.0)),
            Err(Rejection::UnknownAgent { slot: 7 })
        ));
        assert_eq!(w.stats().rejected_commands, 7);
        // None of them was held: the one valid command takes effect.
        w.advance();
        assert_eq!(w.desired()[0].x, 1.0);
        // Its seq 5 says four commands before it were lost on the way (a full buffer).
        let s = w.free_stats();
        assert_eq!((s.commands, s.superseded), (5, 4));
    }

    #[test]
    fn a_robot_on_failsafe_ignores_its_agents_late_words_until_it_joins_again() {
        let mut w = free_world(1, 1.0);
        w.set_down(0);
        assert_eq!(w.offer(0, &cmd(0, 1, 0.0, 1.0)), Ok(false));
        w.advance();
        assert_eq!(w.desired()[0].x, 0.0);
        assert_eq!(w.stats().rejected_commands, 0);
        // After a hello the agent counts from 1 again.
        w.join(0, 0.0);
        assert_eq!(w.offer(0, &cmd(0, 1, 0.01, 1.0)), Ok(true));
        w.advance();
        assert_eq!(w.desired()[0].x, 1.0);
    }

    #[test]
    fn a_broadcast_leaves_when_its_command_takes_effect_and_reaches_the_inbox() {
        // Zero delay: a copy sent at step 10's commit reaches the neighbour's inbox in
        // step 11, stamped with the fix time the sender measured.
        let mut w = free_world(2, 0.0);
        run_to(&mut w, 10);
        let mut c = cmd(0, 1, 0.095, 0.5);
        c.broadcast.stamp = 0.09;
        c.broadcast.pos = [1.0, 2.0, 0.0];
        w.offer(0, &c).unwrap();
        w.advance();
        let mut msgs = Vec::new();
        w.free_inbox(1, &mut msgs);
        assert_eq!(msgs.len(), 1);
        assert_eq!(msgs[0].sender, 0);
        assert_eq!(msgs[0].sent_at, 0.09);
        assert_eq!(msgs[0].pos, [1.0, 2.0, 0.0]);
        w.free_inbox(0, &mut msgs);
        assert!(msgs.is_empty(), "a robot does not hear itself");
        // Agent 1 read it at its tick at 0.115 s; its command takes effect at step 12:
        // the message is 12 - 9 = 3 steps old (emitted at the step of 0.09 s).
        run_to(&mut w, 12);
        w.offer(1, &cmd(1, 1, 0.115, 0.0)).unwrap();
        w.advance();
        let a = w.age_histogram().stats(|k| k as f64).expect("one age");
        assert_eq!((a.count, a.max), (1, 3.0));
    }

    #[test]
    fn the_fix_is_the_true_state_now_without_gps_noise() {
        let mut w = free_world(2, 1.0);
        run_to(&mut w, 7);
        let f = w.fix_of(1);
        assert_eq!((f.version, f.agent, f.step), (PROTOCOL_VERSION, 1, 7));
        assert!((f.t - 0.07).abs() < 1e-12);
        assert_eq!(f.pos, arr(&w.positions()[1]));
        assert_eq!(f.vel, arr(&w.velocities()[1]));
        assert_eq!((f.epoch_ns, f.rejoin, f.flags), (0, 0, 0));
    }

    /// A free world of `n` robots 1 m apart with GPS noise on, changed by `f`.
    fn noisy_free_world(n: u32, f: impl FnOnce(&mut Config)) -> World {
        let mut c = Config::default();
        c.agents = n;
        c.robot.outer_noise = 0.0;
        c.clock.phase = Phase::Sync;
        c.clock.mode = ClockMode::Free;
        c.radio.delay = 0.0;
        f(&mut c);
        let mut w = World::new(&c).unwrap();
        for i in 0..n {
            w.set_state(
                i,
                swarm_model::Vec3::new(i as f64, 0.0, 0.0),
                Default::default(),
            );
            w.join(i, 0.0);
        }
        w
    }

    #[test]
    fn an_independent_free_broadcast_carries_the_message_of_the_fix_its_stamp_names() {
        use swarm_model::config::MessageError;
        let mut w = noisy_free_world(2, |c| c.radio.message_error = MessageError::Independent);
        run_to(&mut w, 9);
        // The agent reads the fix of step 9 and answers at step 12.
        let fix = w.fix_of(0);
        let e = w.gps_msg[0];
        let want = (
            arr(&(w.positions()[0] + e.pos)),
            arr(&(w.velocities()[0] + e.vel)),
        );
        run_to(&mut w, 12);
        let mut c = cmd(0, 1, 0.1, 0.0);
        c.broadcast.stamp = fix.t;
        c.broadcast.pos = fix.pos;
        c.broadcast.vel = fix.vel;
        w.offer(0, &c).unwrap();
        w.advance();
        let mut msgs = Vec::new();
        w.free_inbox(1, &mut msgs);
        assert_eq!(msgs.len(), 1);
        assert_eq!((msgs[0].pos, msgs[0].vel), want);
        assert_ne!(
            (msgs[0].pos, msgs[0].vel),
            (fix.pos, fix.vel),
            "not its own fix"
        );
        assert_eq!(msgs[0].sent_at, fix.t);
    }

    #[test]
    fn under_tick_a_free_robots_gps_error_moves_when_its_command_takes_effect() {
        use swarm_model::config::GpsUpdate;
        let mut w = noisy_free_world(1, |c| c.robot.gps_update = GpsUpdate::Tick);
        let start = w.gps[0];
        run_to(&mut w, 15);
        assert_eq!(w.gps[0], start, "no command, no tick: the error holds");
        w.offer(0, &cmd(0, 1, 0.15, 0.0)).unwrap();
        w.advance();
        let after = w.gps[0];
        assert_ne!(after, start);
        run_to(&mut w, 30);
        assert_eq!(w.gps[0], after, "held until the next tick");
    }
}
