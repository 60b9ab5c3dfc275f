//! The world's step pipeline over explicit state, with no clocks and no I/O.
//!
//! One step `k` (time `t = k dt`) is:
//! 1. [`World::due_agents`] / [`World::sense`]: every agent whose sensor tick falls in
//!    this step gets its GPS fix and the radio messages delivered since its last tick.
//!    With `radio.broadcast_at = "sense"` (the paper's semantics) the first sense of a
//!    step first puts the fix of every agent due in it on the air, so that with zero
//!    delay the step's senses already hold each other's fixes of the same instant;
//! 2. [`World::submit`]: the answers are validated as they arrive (from any process, in
//!    any order) and held;
//! 3. [`World::advance`]: held commands are committed in agent-id order (desired
//!    velocity, next tick, and with `radio.broadcast_at = "command"` the broadcast the
//!    command carries goes into the radio), Eq. (1) is integrated for every
//!    robot, the GPS noise moves on, collisions are counted, and the radio delivers
//!    what falls due in step `k + 1`.
//!
//! The lockstep and realtime transports and the in-process engine all drive this same
//! pipeline; only when they call `advance` differs. The world also measures the age of
//! the information each committed command was computed from ([`AgeHistogram`]).
//! Not for: waiting, clocks, files.

use crate::sim::free::FreeSlots;
use crate::sim::gps::{gps_step, stationary_gps_error, GpsError, GpsParams};
use crate::sim::init::{initial_state, InitError};
use crate::sim::newest::NewestPerSender;
use crate::sim::radio::{RadioMedium, RadioParams, RadioStats};
use crate::sim::rejection::Rejection;
use crate::sim::robot::{integrate, IntegrationParameters};
use crate::sim::stats::{Snapshot, WorldStats};
use rand::RngExt;
use rand_distr::StandardNormal;
use swarm_model::aoi::AgeHistogram;
use swarm_model::config::{BroadcastAt, Config};
use swarm_model::delivered::{Delivered, Indexed};
use swarm_model::order::CollisionTracker;
use swarm_model::protocol::{Command, RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_model::rng::{stream, SimRng, Stream};
use swarm_model::vecmath::{arr, v3};
use swarm_model::Vec3;

/// Where an agent slot stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotState {
    /// Not joined yet: the robot holds its initial velocity.
    Waiting,
    Active,
    /// Its process is gone: the robot hovers (desired velocity 0) and stays silent.
    Down,
}

/// Why a snapshot cannot be restored into this world.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RestoreError {
    /// It holds another number of robots than the configuration.
    #[error("the resume point holds {point} robots, the configuration {configured}")]
    RobotCount { point: usize, configured: usize },
    /// A position or velocity in it is NaN or infinite.
    #[error("the resume point holds a non-finite position or velocity")]
    NonFinite,
}

impl Slot {
    /// Whether this slot's sensor tick falls in step `k` and it may be sensed.
    fn is_due(&self, k: u64) -> bool {
        self.state == SlotState::Active && !self.awaiting && self.next_step <= k
    }
}

#[derive(Debug, Clone, Copy)]
struct Slot {
    state: SlotState,
    next_step: u64,
    seq: u64,
    awaiting: bool,
    sensed_step: u64,
    /// Step of the last fix this robot put on the air (broadcast at sense).
    emitted_step: Option<u64>,
}

/// The world: true states, noise processes, radio, and agent slots.
pub struct World {
    cfg: Config,
    ip: IntegrationParameters,
    gps_p: GpsParams,
    step: u64,
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    desired: Vec<Vec3>,
    gps: Vec<GpsError>,
    gps_rng: Vec<SimRng>,
    outer_rng: Vec<SimRng>,
    radio: RadioMedium,
    slots: Vec<Slot>,
    pending: Vec<Option<Command>>,
    any_pending: bool,
    collisions: CollisionTracker,
    stats: WorldStats,
    /// Per agent: (sender, emission step) of the newest message per sender in the sample
    /// awaiting an answer.
    aoi_sent: Vec<Vec<(u32, u64)>>,
    newest: NewestPerSender,
    aoi: AgeHistogram,
    /// Free mode's per-agent state (empty in the other modes).
    free: FreeSlots,
}

impl World {
    /// The world at t = 0: initial conditions drawn, GPS errors drawn from their
    /// stationary distribution, every robot holding its initial velocity.
    pub fn new(cfg: &Config) -> Result<World, InitError> {
        let n = cfg.agents as usize;
        let dims = cfg.dims();
        let (pos, vel) = initial_state(cfg)?;
        let gps_p = GpsParams::from_sigma(cfg.robot.gps_sigma);
        let mut gps_rng: Vec<SimRng> = (0..n)
            .map(|i| stream(cfg.seed, Stream::Gps, i as u64))
            .collect();
        let gps = gps_rng
            .iter_mut()
            .map(|r| stationary_gps_error(&gps_p, dims, r))
            .collect();
        let collisions = CollisionTracker::new(cfg.metrics.collision_distance, dims, &pos);
        let mut radio = RadioMedium::new(RadioParams::from_config(cfg), cfg.seed, n);
        radio.deliver(0, 0.0);
        Ok(World {
            ip: IntegrationParameters {
                dt: cfg.clock.dt,
                tau_ctrl: cfg.robot.tau_ctrl,
                a_max: cfg.robot.a_max,
                outer_noise: cfg.robot.outer_noise,
                dims,
            },
            gps_p,
            step: 0,
            desired: vel.clone(),
            pos,
            vel,
            gps,
            gps_rng,
            outer_rng: (0..n)
                .map(|i| stream(cfg.seed, Stream::Outer, i as u64))
                .collect(),
            radio,
            slots: vec![
                Slot {
                    state: SlotState::Waiting,
                    next_step: u64::MAX,
                    seq: 0,
                    awaiting: false,
                    sensed_step: 0,
                    emitted_step: None,
                };
                n
            ],
            pending: vec![None; n],
            any_pending: false,
            collisions,
            stats: WorldStats::default(),
            aoi_sent: vec![Vec::new(); n],
            newest: NewestPerSender::new(n),
            aoi: AgeHistogram::default(),
            free: FreeSlots::new(cfg),
            cfg: cfg.clone(),
        })
    }

    pub fn config(&self) -> &Config {
        &self.cfg
    }

    pub fn agents(&self) -> usize {
        self.pos.len()
    }

    /// Current step index.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Current simulated time (s).
    pub fn time(&self) -> f64 {
        self.cfg.time_of(self.step)
    }

    /// Whether the configured duration has been simulated.
    pub fn finished(&self) -> bool {
        self.step >= self.cfg.total_steps()
    }

    /// Agent `id` (re)joins; its sensor clock first fires at `first_tick` (s), or at the
    /// next step if that has passed. Its robot listens to the radio again.
    pub fn join(&mut self, id: u32, first_tick: f64) {
        let Some(slot) = self.slots.get_mut(id as usize) else {
            return;
        };
        let at = if first_tick.is_finite() {
            self.cfg.step_at_or_after(first_tick)
        } else {
            self.step
        };
        slot.state = SlotState::Active;
        slot.awaiting = false;
        // Free mode: the world never senses an agent; it keeps its own clock.
        slot.next_step = if self.free.on {
            u64::MAX
        } else {
            at.max(self.step)
        };
        self.pending[id as usize] = None;
        self.free.reset(id);
        self.radio.set_listening(id, true);
    }

    /// Agent `id`'s process is gone: its robot hovers on failsafe (desired velocity 0),
    /// stops broadcasting and stops receiving.
    pub fn set_down(&mut self, id: u32) {
        let Some(slot) = self.slots.get_mut(id as usize) else {
            return;
        };
        slot.state = SlotState::Down;
        slot.awaiting = false;
        slot.next_step = u64::MAX;
        self.pending[id as usize] = None;
        self.free.reset(id);
        self.desired[id as usize] = Vec3::zeros();
        self.radio.set_listening(id, false);
    }

    pub fn slot_state(&self, id: u32) -> Option<SlotState> {
        self.slots.get(id as usize).map(|s| s.state)
    }

    /// Whether agent `id` was sent a sample it has not answered yet.
    pub fn is_awaiting(&self, id: u32) -> bool {
        self.slots.get(id as usize).is_some_and(|s| s.awaiting)
    }

    /// Step at which agent `id` was last sensed.
    pub fn sensed_step(&self, id: u32) -> Option<u64> {
        self.slots.get(id as usize).map(|s| s.sensed_step)
    }

    /// Step of agent `id`'s next tick (`u64::MAX` if none is scheduled).
    pub fn next_step_of(&self, id: u32) -> Option<u64> {
        self.slots.get(id as usize).map(|s| s.next_step)
    }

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
    fn fix(&self, i: usize) -> ([f64; 3], [f64; 3]) {
        (
            arr(&(self.pos[i] + self.gps[i].pos)),
            arr(&(self.vel[i] + self.gps[i].vel)),
        )
    }

    /// Broadcast at sense: robot `i`'s radio sends the fix it senses in this step, to
    /// the robots in range of its true position now.
    fn emit_fix(&mut self, i: usize) {
        let (pos, vel) = self.fix(i);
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
        self.emit_fixes_before_sensing(i);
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

    /// The checks of who sent a command, the same in every mode: the protocol version,
    /// a known slot, and the slot's own id.
    fn check_sender(&self, slot: u32, c: &Command) -> Result<&Slot, Rejection> {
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
        Ok(s)
    }

    fn check(&self, slot: u32, c: &Command) -> Result<(), Rejection> {
        let s = self.check_sender(slot, c)?;
        if !s.awaiting || self.pending[slot as usize].is_some() {
            return Err(Rejection::NotAwaiting { got_seq: c.seq });
        }
        if c.seq != s.seq {
            return Err(Rejection::StaleSequence {
                expected: s.seq,
                got: c.seq,
            });
        }
        self.check_values(c)
    }

    /// The checks of a command's values, the same in every mode.
    fn check_values(&self, c: &Command) -> Result<(), Rejection> {
        let finite = |a: &[f64; 3]| a.iter().all(|x| x.is_finite());
        if !finite(&c.desired_vel) {
            return Err(Rejection::NonFinite {
                field: "desired_vel",
            });
        }
        if !c.next_tick.is_finite() {
            return Err(Rejection::NonFinite { field: "next_tick" });
        }
        if c.broadcast.enabled != 0 && !(finite(&c.broadcast.pos) && finite(&c.broadcast.vel)) {
            return Err(Rejection::NonFinite { field: "broadcast" });
        }
        let speed = v3(c.desired_vel).norm();
        let v_max = self.cfg.robot.v_max;
        if speed > v_max * (1.0 + 1e-9) {
            return Err(Rejection::TooFast { speed, v_max });
        }
        if self.ip.dims == 2 {
            if c.desired_vel[2] != 0.0 {
                return Err(Rejection::OutOfPlane {
                    field: "desired_vel",
                });
            }
            if c.broadcast.enabled != 0 && (c.broadcast.pos[2] != 0.0 || c.broadcast.vel[2] != 0.0)
            {
                return Err(Rejection::OutOfPlane { field: "broadcast" });
            }
        }
        if c.next_tick < 0.0 || c.next_tick > self.time() + 1e4 {
            return Err(Rejection::BadNextTick {
                next_tick: c.next_tick,
            });
        }
        Ok(())
    }

    /// Takes agent `slot`'s answer; it is committed by the next [`advance`](Self::advance).
    /// A bad command is refused and counted, and changes nothing.
    pub fn submit(&mut self, slot: u32, c: &Command) -> Result<(), Rejection> {
        match self.check(slot, c) {
            Ok(()) => {
                self.pending[slot as usize] = Some(*c);
                self.any_pending = true;
                Ok(())
            }
            Err(r) => {
                self.stats.rejected_commands += 1;
                Err(r)
            }
        }
    }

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
                let msg = RadioMsg {
                    sender: i as u32,
                    _reserved: 0,
                    sent_at: self.cfg.time_of(slot.sensed_step),
                    arrived_at: t,
                    pos: c.broadcast.pos,
                    vel: c.broadcast.vel,
                };
                self.radio.broadcast(self.step, t, i as u32, msg, &self.pos);
            }
        }
    }

    /// Ends the step: commits, integrates Eq. (1) and the GPS noise for every robot,
    /// counts collisions, moves to the next step and delivers its radio messages.
    pub fn advance(&mut self) {
        self.commit();
        let dims = self.ip.dims;
        let outer = self.ip.outer_noise > 0.0;
        let gps_on = !self.gps_p.is_off();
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
            }
        }
        self.collisions.update(&self.pos);
        self.step += 1;
        self.radio.deliver(self.step, self.time());
    }

    /// True positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.pos
    }

    /// True velocities.
    pub fn velocities(&self) -> &[Vec3] {
        &self.vel
    }

    /// Desired velocities currently held.
    pub fn desired(&self) -> &[Vec3] {
        &self.desired
    }

    /// Collisions counted so far.
    pub fn collisions(&self) -> u64 {
        self.collisions.total()
    }

    pub fn stats(&self) -> WorldStats {
        self.stats
    }

    pub fn radio_stats(&self) -> RadioStats {
        self.radio.stats
    }

    /// The true state now, as the recorder takes it.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            step: self.step,
            t: self.time(),
            pos: self.pos.clone(),
            vel: self.vel.clone(),
            collisions: self.collisions(),
            aoi: self.aoi.clone(),
            world: self.stats,
            radio: self.radio.stats,
        }
    }

    /// Ages of information of every command committed so far.
    pub fn age_histogram(&self) -> &AgeHistogram {
        &self.aoi
    }

    /// Overwrites the true state (to restart from a snapshot, and for tests).
    pub fn set_state(&mut self, id: u32, pos: Vec3, vel: Vec3) {
        self.pos[id as usize] = pos;
        self.vel[id as usize] = vel;
    }

    /// Continues from the snapshot of a world of the same configuration that died (a
    /// resume point, `ResumePoint::apply`): the true state, the step and every counter
    /// are restored; every agent must join again. What a snapshot does not hold starts
    /// afresh: radio messages in flight are lost (as in a radio outage), GPS errors are
    /// drawn again from their stationary law, and the noise streams are reseeded from the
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
        self.step = p.step;
        self.pos.clone_from(&p.pos);
        self.vel.clone_from(&p.vel);
        self.desired.clone_from(&self.vel);
        self.stats = p.world;
        let mut radio = RadioMedium::new(RadioParams::from_config(&self.cfg), seed, n);
        radio.stats = p.radio;
        radio.deliver(p.step, self.time());
        self.radio = radio;
        self.collisions =
            CollisionTracker::new(self.cfg.metrics.collision_distance, self.ip.dims, &self.pos)
                .with_total(p.collisions);
        self.aoi.clone_from(&p.aoi);
        Ok(())
    }
}

mod free;
#[cfg(test)]
mod tests;
