//! Restoring a world from the snapshot of a world of the same configuration that died (a
//! resume point): what is restored, what starts afresh, and when a snapshot is refused
//! ([`RestoreError`]).
//! Not for: reading or writing resume points (see `run::resume`).

use super::{RestoreError, World};
use crate::sim::gps::stationary_gps_error;
use crate::sim::radio::{RadioMedium, RadioParams};
use crate::sim::stats::Snapshot;
use swarm_model::order::CollisionTracker;
use swarm_model::rng::{stream, Stream};
use swarm_model::Vec3;

impl World {
    /// Overwrites the true state (to restart from a snapshot, and for tests).
    pub fn set_state(&mut self, id: u32, pos: Vec3, vel: Vec3) {
        self.pos[id as usize] = pos;
        self.vel[id as usize] = vel;
    }

    /// Continues from the snapshot of a world of the same configuration that died (a
    /// resume point, `ResumePoint::apply`): the true state, the step and every counter
    /// are restored; every agent must join again. What a snapshot does not hold starts
    /// afresh: radio messages in flight are lost (as in a radio outage), GPS errors are
    /// drawn again from their stationary law (both processes, whatever
    /// `robot.gps_start` says: a world in mid-run), and the noise streams are reseeded from the
    /// seed and the step (so a restarted run is reproducible from its resume point, but
    /// not equal to an uninterrupted one).
    pub fn restore(&mut self, p: &Snapshot) -> Result<(), RestoreError> {
        let n = self.agents();
        if p.pos.len() != n || p.vel.len() != n {
            return Err(RestoreError::RobotCount {
                point: p.pos.len(),
                configured: n,
            });
        }
        if p.pos
            .iter()
            .chain(&p.vel)
            .any(|x| !x.iter().all(|c| c.is_finite()))
        {
            return Err(RestoreError::NonFinite);
        }
        let seed = self.cfg.seed ^ p.step.rotate_left(32);
        for i in 0..n {
            self.gps_rng[i] = stream(seed, Stream::Gps, i as u64);
            self.outer_rng[i] = stream(seed, Stream::Outer, i as u64);
        }
        for (e, r) in self.gps.iter_mut().zip(&mut self.gps_rng) {
            *e = stationary_gps_error(&self.gps_p, self.ip.dims, r);
        }
        for (i, (e, r)) in self
            .gps_msg
            .iter_mut()
            .zip(&mut self.gps_msg_rng)
            .enumerate()
        {
            *r = stream(seed, Stream::GpsMessage, i as u64);
            *e = stationary_gps_error(&self.gps_p, self.ip.dims, r);
        }
        self.step = p.step;
        self.pos.clone_from(&p.pos);
        self.vel.clone_from(&p.vel);
        self.desired.clone_from(&self.vel);
        self.stats = p.world;
        let mut radio = RadioMedium::new(RadioParams::from_config(&self.cfg), seed, n);
        radio.stats = p.radio;
        radio.deliver(p.step, self.time(), &self.pos);
        self.radio = radio;
        self.collisions =
            CollisionTracker::new(self.cfg.metrics.collision_distance, self.ip.dims, &self.pos)
                .with_total(p.collisions);
        self.aoi.clone_from(&p.aoi);
        self.gps_at
            .iter_mut()
            .for_each(|t| *t = self.cfg.time_of(p.step));
        self.free.history.clear();
        self.record_messages();
        Ok(())
    }
}
