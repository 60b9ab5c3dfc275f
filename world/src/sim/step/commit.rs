//! Stage 3, commit and integrate ([`World::advance`]): the held commands take effect in
//! agent-id order (desired velocity, next tick, the age of information, and with
//! `radio.broadcast_at = "command"` the broadcast the command carries), then Eq. (1) and
//! the GPS noise move every robot on, collisions are counted, and the radio delivers what
//! falls due in the next step.
//! Not for: the equations themselves (see `robot`, `gps`, `radio`) or free mode's commit
//! (see `free`).

use super::World;
use crate::sim::gps::gps_step;
use crate::sim::robot::integrate;
use rand::RngExt;
use rand_distr::StandardNormal;
use swarm_model::config::{BroadcastAt, GpsUpdate};
use swarm_model::protocol::RadioMsg;
use swarm_model::vecmath::v3;

impl World {
    /// Commits held commands in agent-id order, so arrival order never matters.
    fn commit(&mut self) {
        if self.free.on {
            self.commit_free();
            return;
        }
        if !self.any_pending {
            return;
        }
        self.any_pending = false;
        let t = self.time();
        for i in 0..self.pending.len() {
            let Some(c) = self.pending[i].take() else {
                continue;
            };
            let slot = &mut self.slots[i];
            slot.awaiting = false;
            let due = self.cfg.step_at_or_after(c.next_tick);
            if self.step > slot.sensed_step && due <= self.step {
                self.stats.late_ticks += 1;
            }
            slot.next_step = due.max(self.step + 1);
            self.desired[i] = v3(c.desired_vel);
            self.stats.commands += 1;
            for &(_, sent) in &self.aoi_sent[i] {
                self.aoi.add(self.step.saturating_sub(sent));
            }
            self.aoi_sent[i].clear();
            if c.broadcast.enabled != 0 && self.cfg.radio.broadcast_at == BroadcastAt::Command {
                // Under "independent" the world's message of the agent's fix replaces
                // what the agent put in it.
                let (pos, vel) = match self.msg_at_fix.get(i) {
                    Some(&m) => m,
                    None => (c.broadcast.pos, c.broadcast.vel),
                };
                let msg = RadioMsg {
                    sender: i as u32,
                    _reserved: 0,
                    sent_at: self.cfg.time_of(slot.sensed_step),
                    arrived_at: t,
                    pos,
                    vel,
                };
                self.radio.broadcast(self.step, t, i as u32, msg, &self.pos);
            }
        }
    }

    /// Ends the step: commits, integrates Eq. (1) and the GPS noise for every robot
    /// (under `robot.gps_update = "tick"` the GPS errors hold: they move on at fixes),
    /// counts collisions, moves to the next step and delivers its radio messages.
    pub fn advance(&mut self) {
        self.commit();
        let dims = self.ip.dims;
        let outer = self.ip.outer_noise > 0.0;
        let gps_on = !self.gps_p.is_off() && self.cfg.robot.gps_update == GpsUpdate::Step;
        for i in 0..self.pos.len() {
            let mut xi = [0.0; 3];
            if outer {
                for x in xi.iter_mut().take(dims) {
                    *x = self.outer_rng[i].sample(StandardNormal);
                }
            }
            integrate(
                &mut self.pos[i],
                &mut self.vel[i],
                &self.desired[i],
                &self.gps[i].vel,
                &xi,
                &self.ip,
            );
            if gps_on {
                let mut z = [0.0; 3];
                for x in z.iter_mut().take(dims) {
                    *x = self.gps_rng[i].sample(StandardNormal);
                }
                gps_step(&mut self.gps[i], &self.gps_p, self.ip.dt, &z, dims);
                if let Some(e) = self.gps_msg.get_mut(i) {
                    for x in z.iter_mut().take(dims) {
                        *x = self.gps_msg_rng[i].sample(StandardNormal);
                    }
                    gps_step(e, &self.gps_p, self.ip.dt, &z, dims);
                }
            }
        }
        self.collisions.update(&self.pos);
        self.step += 1;
        let t = self.time();
        self.radio.deliver(self.step, t, &self.pos);
        self.record_messages();
    }
}
