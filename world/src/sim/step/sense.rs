//! Stage 1, sensing: which agents are due in this step ([`World::due_agents`]), the GPS
//! fix each senses, the broadcast at sense (with `radio.broadcast_at = "sense"` the fixes
//! of the step's due agents go on the air before its first sample is built) and the
//! sense sample itself, its header and the radio messages delivered since the agent's
//! last tick ([`World::sense`], [`World::sense_with`]). Under `robot.gps_update = "tick"`
//! a robot's GPS errors move on here, at its fix; under `radio.message_error =
//! "independent"` its messages carry its true state plus its second error.
//! Not for: carrying samples to the agents (the transports do) or free mode, which senses
//! nobody (see `free`).

use super::World;
use crate::sim::gps::gps_catch_up;
use swarm_model::config::{BroadcastAt, GpsUpdate};
use swarm_model::delivered::{Delivered, Indexed};
use swarm_model::protocol::{RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_model::vecmath::arr;
use swarm_model::Vec3;

impl World {
    /// Fills `out` with the active agents whose tick falls in this step, by id.
    pub fn due_agents(&self, out: &mut Vec<u32>) {
        out.clear();
        for (i, s) in self.slots.iter().enumerate() {
            if s.is_due(self.step) {
                out.push(i as u32);
            }
        }
    }

    /// The GPS fix robot `i` senses now: true state plus its receiver's error.
    pub(super) fn fix(&self, i: usize) -> ([f64; 3], [f64; 3]) {
        (
            arr(&(self.pos[i] + self.gps[i].pos)),
            arr(&(self.vel[i] + self.gps[i].vel)),
        )
    }

    /// Under `robot.gps_update = "tick"`: robot `i` takes a fix now, so its GPS errors
    /// (its own and, under `"independent"`, its messages') move on over the time since
    /// they last did. Idempotent within a step (the second call finds no time passed).
    pub(super) fn gps_tick(&mut self, i: usize) {
        if self.cfg.robot.gps_update != GpsUpdate::Tick || self.gps_p.is_off() {
            return;
        }
        let now = self.time();
        let gap = now - self.gps_at[i];
        if gap <= 0.0 {
            return;
        }
        self.gps_at[i] = now;
        let (p, t_s, dims) = (self.gps_p, self.cfg.robot.sensor_period, self.ip.dims);
        gps_catch_up(&mut self.gps[i], &p, gap, t_s, dims, &mut self.gps_rng[i]);
        if let (Some(e), Some(r)) = (self.gps_msg.get_mut(i), self.gps_msg_rng.get_mut(i)) {
            gps_catch_up(e, &p, gap, t_s, dims, r);
        }
    }

    /// What robot `i`'s radio message carries now: its own fix (`radio.message_error =
    /// "own"`), or its true state plus its second GPS error (`"independent"`).
    pub(super) fn message_fix(&self, i: usize) -> ([f64; 3], [f64; 3]) {
        match self.gps_msg.get(i) {
            Some(e) => (arr(&(self.pos[i] + e.pos)), arr(&(self.vel[i] + e.vel))),
            None => self.fix(i),
        }
    }

    /// Broadcast at sense: robot `i`'s radio sends the fix it senses in this step, to
    /// the robots in range of its true position now.
    fn emit_fix(&mut self, i: usize) {
        self.gps_tick(i);
        let (pos, vel) = self.message_fix(i);
        let t = self.time();
        let msg = RadioMsg {
            sender: i as u32,
            _reserved: 0,
            sent_at: t,
            arrived_at: t,
            pos,
            vel,
        };
        self.slots[i].emitted_step = Some(self.step);
        self.radio.broadcast(self.step, t, i as u32, msg, &self.pos);
    }

    /// Broadcast at sense, before the first sample of a step is built: every agent due
    /// in it puts its fix on the air (in id order, so the radio's draws are canonical),
    /// and so does agent `id` if it is sensed out of turn.
    fn emit_fixes_before_sensing(&mut self, id: usize) {
        if self.cfg.radio.broadcast_at != BroadcastAt::Sense {
            return;
        }
        let k = self.step;
        if self.slots[id].emitted_step != Some(k) {
            for i in 0..self.slots.len() {
                if self.slots[i].is_due(k) && self.slots[i].emitted_step != Some(k) {
                    self.emit_fix(i);
                }
            }
        }
        if self.slots[id].emitted_step != Some(k) {
            self.emit_fix(id);
        }
    }

    /// The target position at the current time.
    pub fn target_position(&self) -> Vec3 {
        self.cfg.target_at(self.time())
    }

    /// Builds agent `id`'s sense sample for this step; `msgs` receives the delivered
    /// radio messages. The agent now owes an answer with the returned `seq`.
    pub fn sense(&mut self, id: u32, msgs: &mut Vec<RadioMsg>) -> SenseHeader {
        self.sense_with(id, |h, delivered| {
            msgs.clear();
            msgs.extend(delivered.iter().copied());
            *h
        })
    }

    /// [`World::sense`] without the copy: `read` is given the sample's header and the
    /// delivered messages where the radio keeps them, and its result is returned. The
    /// inbox is empty afterwards. The in-process engine hands both straight to its
    /// agent.
    pub fn sense_with<R>(
        &mut self,
        id: u32,
        read: impl FnOnce(&SenseHeader, Indexed<'_>) -> R,
    ) -> R {
        let h = self.sense_header(id);
        let r = read(&h, self.radio.inbox(id));
        self.radio.clear_inbox(id);
        r
    }

    /// The bookkeeping of a sense and its header; the inbox is read, not emptied.
    fn sense_header(&mut self, id: u32) -> SenseHeader {
        let i = id as usize;
        self.gps_tick(i);
        self.emit_fixes_before_sensing(i);
        if !self.msg_at_fix.is_empty() {
            // The command this sample asks for may carry a broadcast: the world gives it
            // this fix's message.
            self.msg_at_fix[i] = self.message_fix(i);
        }
        let msgs = self.radio.inbox(id);
        let sent = &mut self.aoi_sent[i];
        sent.clear();
        sent.extend(
            msgs.iter()
                .map(|m| (m.sender, self.cfg.step_at_or_after(m.sent_at))),
        );
        self.newest.keep(sent);
        let n_msgs = msgs.count() as u32;
        let slot = &mut self.slots[i];
        slot.seq += 1;
        slot.awaiting = true;
        slot.sensed_step = self.step;
        self.stats.agent_ticks += 1;
        let seq = slot.seq;
        let (pos, vel) = self.fix(i);
        SenseHeader {
            version: PROTOCOL_VERSION,
            agent: id,
            seq,
            step: self.step,
            t: self.time(),
            pos,
            vel,
            target: arr(&self.target_position()),
            n_msgs,
            flags: 0,
        }
    }
}
