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

use crate::gps::{gps_step, GpsError, GpsParams};
use crate::init::{initial_state, InitError};
use crate::radio::{RadioMedium, RadioParams, RadioStats};
use crate::record::AgeHistogram;
use crate::robot::{integrate, IntegrationParameters};
use rand::RngExt;
use rand_distr::StandardNormal;
use swarm_model::config::{BroadcastAt, Config};
use swarm_model::order::CollisionTracker;
use swarm_model::protocol::{Command, RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_model::rng::{stream, SimRng, Stream};
use swarm_model::vecmath::{arr, v3};
use swarm_model::Vec3;

/// Why a command was refused. The robot keeps its last valid command.
#[derive(Debug, Clone, PartialEq)]
pub enum Rejection {
    Version {
        got: u32,
    },
    UnknownAgent {
        slot: u32,
    },
    WrongAgent {
        slot: u32,
        claimed: u32,
    },
    /// No sense sample is awaiting an answer from this agent.
    NotAwaiting {
        got_seq: u64,
    },
    /// The command answers another sample than the one outstanding.
    StaleSequence {
        expected: u64,
        got: u64,
    },
    NonFinite {
        field: &'static str,
    },
    TooFast {
        speed: f64,
        v_max: f64,
    },
    /// A 2D run got a non-zero z component.
    OutOfPlane {
        field: &'static str,
    },
    /// `next_tick` is before 0 or absurdly far in the future.
    BadNextTick {
        next_tick: f64,
    },
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::Version { got } => {
                write!(f, "protocol version {got}, expected {PROTOCOL_VERSION}")
            }
            Rejection::UnknownAgent { slot } => write!(f, "no agent with id {slot}"),
            Rejection::WrongAgent { slot, claimed } => {
                write!(
                    f,
                    "command on agent {slot}'s service claims to be from agent {claimed}"
                )
            }
            Rejection::NotAwaiting { got_seq } => {
                write!(f, "seq {got_seq}: no sense sample is awaiting an answer")
            }
            Rejection::StaleSequence { expected, got } => {
                write!(f, "seq {got}, expected {expected}")
            }
            Rejection::NonFinite { field } => write!(f, "{field} is not finite"),
            Rejection::TooFast { speed, v_max } => {
                write!(f, "desired speed {speed} m/s exceeds v_max = {v_max} m/s")
            }
            Rejection::OutOfPlane { field } => write!(f, "{field} has a non-zero z in a 2D run"),
            Rejection::BadNextTick { next_tick } => {
                write!(f, "next_tick {next_tick} s is out of range")
            }
        }
    }
}

/// Where an agent slot stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotState {
    /// Not joined yet: the robot holds its initial velocity.
    Waiting,
    Active,
    /// Its process is gone: the robot hovers (desired velocity 0) and stays silent.
    Down,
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

/// Counters of the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct WorldStats {
    /// Sense samples sent.
    pub agent_ticks: u64,
    /// Commands committed.
    pub commands: u64,
    pub rejected_commands: u64,
    /// Commands committed after the agent's next tick was already due.
    pub late_ticks: u64,
}

/// A GPS error drawn from the stationary law of the inner noise (Appendix B): zero
/// when the noise is off, else per axis position then velocity from `rng`.
fn stationary_gps_error(p: &GpsParams, dims: usize, rng: &mut SimRng) -> GpsError {
    let mut e = GpsError::default();
    if !p.is_off() {
        let (sx, sv) = p.stationary_std();
        for k in 0..dims {
            e.pos[k] = sx * rng.sample::<f64, _>(StandardNormal);
            e.vel[k] = sv * rng.sample::<f64, _>(StandardNormal);
        }
    }
    e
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
    aoi: AgeHistogram,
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
            aoi: AgeHistogram::default(),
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
        slot.next_step = at.max(self.step);
        self.pending[id as usize] = None;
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
        let i = id as usize;
        self.emit_fixes_before_sensing(i);
        self.radio.take_inbox(id, msgs);
        let sent = &mut self.aoi_sent[i];
        sent.clear();
        sent.extend(
            msgs.iter()
                .map(|m| (m.sender, self.cfg.step_at_or_after(m.sent_at))),
        );
        sent.sort_unstable();
        // Keep the newest message of each sender: the one the agent's table keeps.
        sent.reverse();
        sent.dedup_by_key(|m| m.0);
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
            n_msgs: msgs.len() as u32,
            flags: 0,
        }
    }

    fn check(&self, slot: u32, c: &Command) -> Result<(), Rejection> {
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
        if !s.awaiting || self.pending[slot as usize].is_some() {
            return Err(Rejection::NotAwaiting { got_seq: c.seq });
        }
        if c.seq != s.seq {
            return Err(Rejection::StaleSequence {
                expected: s.seq,
                got: c.seq,
            });
        }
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
    pub fn snapshot(&self) -> crate::record::Snapshot {
        crate::record::Snapshot {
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

    /// Continues from a resume point of a world of the same configuration that died: the
    /// true state, the step and every counter are restored; every agent must join again.
    /// What a snapshot does not hold starts afresh: radio messages in flight are lost (as
    /// in a radio outage), GPS errors are drawn again from their stationary law, and the
    /// noise streams are reseeded from the seed and the step (so a restarted run is
    /// reproducible from its resume point, but not equal to an uninterrupted one).
    pub fn restore(&mut self, p: &crate::resume::ResumePoint) -> Result<(), String> {
        let n = self.agents();
        if p.pos.len() != n || p.vel.len() != n {
            return Err(format!(
                "the resume point holds {} robots, the configuration {n}",
                p.pos.len()
            ));
        }
        if p.pos.iter().chain(&p.vel).flatten().any(|x| !x.is_finite()) {
            return Err("the resume point holds a non-finite position or velocity".into());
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
        self.pos = p.pos.iter().map(|&a| v3(a)).collect();
        self.vel = p.vel.iter().map(|&a| v3(a)).collect();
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

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::config::Phase;
    use swarm_model::protocol::Broadcast;

    fn quiet(n: u32) -> Config {
        let mut c = Config::default();
        c.agents = n;
        c.robot.gps_sigma = 0.0;
        c.robot.outer_noise = 0.0;
        c.clock.phase = Phase::Sync;
        c
    }

    fn answer(h: &SenseHeader, v: [f64; 3], next: f64) -> Command {
        Command {
            version: PROTOCOL_VERSION,
            agent: h.agent,
            seq: h.seq,
            desired_vel: v,
            next_tick: next,
            broadcast: Broadcast {
                pos: h.pos,
                vel: h.vel,
                stamp: h.t,
                enabled: 1,
                _reserved: 0,
            },
        }
    }

    #[test]
    fn ticks_follow_next_tick_on_the_step_grid() {
        let mut w = World::new(&quiet(2)).unwrap();
        w.join(0, 0.0);
        w.join(1, 0.055);
        let mut due = Vec::new();
        let mut buf = Vec::new();
        let mut seen = Vec::new();
        for _ in 0..30 {
            w.due_agents(&mut due);
            for &id in &due.clone() {
                let h = w.sense(id, &mut buf);
                seen.push((id, h.step));
                w.submit(id, &answer(&h, [0.0; 3], h.t + 0.2)).unwrap();
            }
            w.advance();
        }
        assert_eq!(seen, vec![(0, 0), (1, 6), (0, 20), (1, 26)]);
    }

    #[test]
    fn bad_commands_are_rejected_counted_and_change_nothing() {
        let mut w = World::new(&quiet(2)).unwrap();
        w.join(0, 0.0);
        w.join(1, 0.0);
        let mut buf = Vec::new();
        let h = w.sense(0, &mut buf);
        let before = w.desired()[0];
        type Case = (Command, fn(&Rejection) -> bool);
        let cases: Vec<Case> = vec![
            (
                {
                    let mut c = answer(&h, [0.0; 3], 0.2);
                    c.version = 9;
                    c
                },
                |r| matches!(r, Rejection::Version { .. }),
            ),
            (
                {
                    let mut c = answer(&h, [0.0; 3], 0.2);
                    c.agent = 1;
                    c
                },
                |r| matches!(r, Rejection::WrongAgent { .. }),
            ),
            (
                {
                    let mut c = answer(&h, [0.0; 3], 0.2);
                    c.seq = 0;
                    c
                },
                |r| matches!(r, Rejection::StaleSequence { .. }),
            ),
            (answer(&h, [f64::NAN, 0.0, 0.0], 0.2), |r| {
                matches!(r, Rejection::NonFinite { .. })
            }),
            (answer(&h, [f64::INFINITY, 0.0, 0.0], 0.2), |r| {
                matches!(r, Rejection::NonFinite { .. })
            }),
            (answer(&h, [5.0, 0.0, 0.0], 0.2), |r| {
                matches!(r, Rejection::TooFast { .. })
            }),
            (answer(&h, [0.0, 0.0, 1.0], 0.2), |r| {
                matches!(r, Rejection::OutOfPlane { .. })
            }),
            (answer(&h, [0.0; 3], f64::NAN), |r| {
                matches!(r, Rejection::NonFinite { .. })
            }),
            (answer(&h, [0.0; 3], 1e9), |r| {
                matches!(r, Rejection::BadNextTick { .. })
            }),
            (
                {
                    let mut c = answer(&h, [0.0; 3], 0.2);
                    c.broadcast.pos[0] = f64::NAN;
                    c
                },
                |r| matches!(r, Rejection::NonFinite { .. }),
            ),
        ];
        let n = cases.len() as u64;
        for (c, ok) in cases {
            let r = w.submit(0, &c).unwrap_err();
            assert!(ok(&r), "unexpected rejection {r}");
        }
        assert!(matches!(
            w.submit(7, &answer(&h, [0.0; 3], 0.2)),
            Err(Rejection::UnknownAgent { .. })
        ));
        // Agent 1 was never sensed: nothing is awaited from it.
        let mut c1 = answer(&h, [0.0; 3], 0.2);
        c1.agent = 1;
        assert!(matches!(
            w.submit(1, &c1),
            Err(Rejection::NotAwaiting { .. })
        ));
        assert_eq!(w.stats().rejected_commands, n + 2);
        w.advance();
        assert_eq!(
            w.desired()[0],
            before,
            "the robot keeps its last valid command"
        );
        // The valid answer is still accepted, once.
        w.submit(0, &answer(&h, [1.0, 0.0, 0.0], 0.2))
            .expect("the valid answer is accepted after the refusals");
        assert!(
            w.submit(0, &answer(&h, [1.0, 0.0, 0.0], 0.2)).is_err(),
            "a replay is refused"
        );
    }

    #[test]
    fn down_agent_hovers_and_is_not_due() {
        let mut w = World::new(&quiet(2)).unwrap();
        w.join(0, 0.0);
        w.set_down(0);
        let mut due = Vec::new();
        w.due_agents(&mut due);
        assert!(due.is_empty());
        assert_eq!(w.desired()[0], Vec3::zeros());
        for _ in 0..2000 {
            w.advance();
        }
        assert!(
            w.velocities()[0].norm() < 1e-6,
            "failsafe hover brings the robot to rest"
        );
    }

    #[test]
    fn age_of_information_by_hand_in_a_sync_case() {
        // Two sync agents, t_s = 0.2 s (20 steps), t_del = 0.3 s (30 steps): a message
        // sent at tick k arrives at k + 30 and is read at the next tick, k + 40. The
        // command takes effect in the step of its tick: every age is 40 steps (0.4 s).
        let mut cfg = quiet(2);
        cfg.radio.delay = 0.3;
        cfg.radio.range = 100.0;
        let mut w = World::new(&cfg).unwrap();
        w.join(0, 0.0);
        w.join(1, 0.0);
        let mut due = Vec::new();
        let mut buf = Vec::new();
        while w.step() < 100 {
            w.due_agents(&mut due);
            for &id in &due.clone() {
                let h = w.sense(id, &mut buf);
                w.submit(id, &answer(&h, [0.0; 3], h.t + 0.2)).unwrap();
            }
            w.advance();
        }
        // Ticks 40, 60, 80 each read one message per agent (ticks 0 and 20 read none).
        let h = w.age_histogram().clone();
        assert_eq!((h.total, h.max_steps, h.sum_steps), (6, 40, 240));
        assert_eq!(h.counts[40], 6);
        // Tick 100: agent 1 answers at once (age 100 - 60), agent 0 five steps late, as
        // a realtime command takes effect at the step it arrives in (age 105 - 60).
        w.due_agents(&mut due);
        assert_eq!(due, vec![0, 1]);
        let h0 = w.sense(0, &mut buf);
        assert_eq!(buf.len(), 1);
        assert_eq!(buf[0].sent_at, 0.6);
        let h1 = w.sense(1, &mut buf);
        w.submit(1, &answer(&h1, [0.0; 3], h1.t + 0.2)).unwrap();
        for _ in 0..5 {
            w.advance();
        }
        w.submit(0, &answer(&h0, [0.0; 3], h0.t + 0.2)).unwrap();
        w.advance();
        let h = w.age_histogram();
        assert_eq!((h.total, h.max_steps), (8, 45));
        assert_eq!((h.counts[40], h.counts[45]), (7, 1));
        let s = h.stats(|k| cfg.time_of(k)).unwrap();
        assert_eq!((s.p50, s.p99, s.max), (0.4, 0.45, 0.45));
        assert_eq!(w.snapshot().aoi, *h);
    }

    #[test]
    fn age_of_information_keeps_the_newest_message_per_sender() {
        // Agent 1 ticks every step, agent 0 every 20 steps; t_del = 5 steps. At step 20
        // agent 0 reads agent 1's messages sent at steps 0..=15: only the newest (age 5)
        // is what the agent's table keeps, so only it counts. Agent 1 reads agent 0's
        // tick-0 message at step 5 (age 5).
        let mut cfg = quiet(2);
        cfg.radio.delay = 0.05;
        let mut w = World::new(&cfg).unwrap();
        w.join(0, 0.0);
        w.join(1, 0.0);
        let mut buf = Vec::new();
        let mut due = Vec::new();
        while w.step() <= 20 {
            w.due_agents(&mut due);
            for &id in &due.clone() {
                let h = w.sense(id, &mut buf);
                if id == 0 && h.step == 20 {
                    assert_eq!(buf.len(), 16);
                }
                let next = if id == 1 { h.t + 0.01 } else { h.t + 0.2 };
                w.submit(id, &answer(&h, [0.0; 3], next)).unwrap();
            }
            w.advance();
        }
        let h = w.age_histogram();
        assert_eq!((h.total, h.counts[5], h.max_steps), (2, 2, 5));
    }

    /// Drives `w` for `steps` steps: every due agent is sensed and answers at once with
    /// desired velocity 0 and its next tick `t_s` later; `seen` gets (agent, header,
    /// messages) of every sense.
    fn drive(w: &mut World, steps: u64, seen: &mut Vec<(u32, SenseHeader, Vec<RadioMsg>)>) {
        let mut due = Vec::new();
        let mut buf = Vec::new();
        let t_s = w.config().robot.sensor_period;
        for _ in 0..steps {
            w.due_agents(&mut due);
            for &id in &due.clone() {
                let h = w.sense(id, &mut buf);
                seen.push((id, h, buf.clone()));
                w.submit(id, &answer(&h, [0.0; 3], h.t + t_s))
                    .expect("a prompt answer is accepted");
            }
            w.advance();
        }
    }

    #[test]
    fn a_zero_delay_copy_reaches_a_tick_one_step_later() {
        // Agent 0 ticks at step 0, agent 1 at step 1; with t_del = 0 agent 1's sense at
        // step 1 holds agent 0's copy of step 0, under both broadcast semantics. (The
        // copy used to go into the wheel slot of step 0 after step 0's deliveries were
        // out, and so arrived at step 2.)
        for at in [BroadcastAt::Sense, BroadcastAt::Command] {
            let mut cfg = quiet(2);
            cfg.radio.delay = 0.0;
            cfg.radio.broadcast_at = at;
            let mut w = World::new(&cfg).unwrap();
            w.set_state(0, Vec3::zeros(), Vec3::zeros());
            w.set_state(1, Vec3::new(10.0, 0.0, 0.0), Vec3::zeros());
            w.join(0, 0.0);
            w.join(1, 0.01);
            let mut seen = Vec::new();
            drive(&mut w, 2, &mut seen);
            let (id, h, msgs) = &seen[1];
            assert_eq!((*id, h.step), (1, 1), "{at:?}");
            assert_eq!(msgs.len(), 1, "{at:?}: agent 1 at step 1 got {msgs:?}");
            assert_eq!((msgs[0].sender, msgs[0].sent_at), (0, 0.0), "{at:?}");
        }
    }

    /// Ages (in steps) of every message used by an n-agent sync run with t_del = `delay`.
    fn sync_ages(at: BroadcastAt, delay: f64, steps: u64) -> AgeHistogram {
        let mut cfg = quiet(4);
        cfg.radio.delay = delay;
        cfg.radio.broadcast_at = at;
        let mut w = World::new(&cfg).unwrap();
        for i in 0..4 {
            w.set_state(i, Vec3::new(5.0 * i as f64, 0.0, 0.0), Vec3::zeros());
            w.join(i, 0.0);
        }
        drive(&mut w, steps, &mut Vec::new());
        w.age_histogram().clone()
    }

    #[test]
    fn broadcast_at_sense_with_sync_clocks_gives_age_exactly_t_del() {
        // The paper's x_j(t − t_del): t_del = 0 is the neighbours' fix of the same
        // instant (age 0), t_del = 1 s their fix of exactly 1 s ago (100 steps).
        for (delay, age) in [(0.0, 0), (1.0, 100)] {
            let h = sync_ages(BroadcastAt::Sense, delay, 401);
            assert!(h.total > 0);
            assert_eq!(
                (h.counts[age], h.max_steps),
                (h.total, age as u64),
                "t_del = {delay}: every message used has age {age} steps"
            );
        }
        // Broadcast at command: a zero-delay message waits for the next tick, t_s.
        let h = sync_ages(BroadcastAt::Command, 0.0, 401);
        assert_eq!((h.counts[20], h.max_steps), (h.total, 20));
    }

    #[test]
    fn with_zero_delay_a_sync_sense_holds_every_neighbours_fix_of_that_instant() {
        let mut cfg = quiet(3);
        cfg.robot.gps_sigma = 0.5;
        cfg.radio.delay = 0.0;
        let mut w = World::new(&cfg).unwrap();
        for i in 0..3 {
            w.join(i, 0.0);
        }
        let mut seen = Vec::new();
        drive(&mut w, 21, &mut seen);
        // Steps 0 and 20: each agent holds the two others' fixes sensed in that step.
        assert_eq!(seen.len(), 6);
        for (id, h, msgs) in &seen {
            let senders: Vec<u32> = msgs.iter().map(|m| m.sender).collect();
            let others: Vec<u32> = (0..3).filter(|j| j != id).collect();
            assert_eq!(senders, others, "agent {id} at step {}", h.step);
            for m in msgs {
                let (_, theirs, _) = seen
                    .iter()
                    .find(|(j, o, _)| *j == m.sender && o.step == h.step)
                    .unwrap();
                assert_eq!((m.pos, m.vel, m.sent_at), (theirs.pos, theirs.vel, h.t));
            }
        }
    }

    #[test]
    fn range_is_decided_at_send_time() {
        // t_del = 1 s. Agent 0 sends at step 0 from the origin: agent 1 is 40 m away (in
        // range) and leaves to 500 m right after; agent 2 is 500 m away and comes to
        // 10 m right after. At step 100 agent 1 holds the copy, agent 2 does not.
        for at in [BroadcastAt::Sense, BroadcastAt::Command] {
            let mut cfg = quiet(3);
            cfg.radio.broadcast_at = at;
            let mut w = World::new(&cfg).unwrap();
            let far = Vec3::new(500.0, 0.0, 0.0);
            w.set_state(0, Vec3::zeros(), Vec3::zeros());
            w.set_state(1, Vec3::new(40.0, 0.0, 0.0), Vec3::zeros());
            w.set_state(2, far, Vec3::zeros());
            w.join(0, 0.0);
            w.join(1, 1.0);
            w.join(2, 1.0);
            let mut seen = Vec::new();
            drive(&mut w, 1, &mut seen);
            w.set_state(1, far, Vec3::zeros());
            w.set_state(2, Vec3::new(10.0, 0.0, 0.0), Vec3::zeros());
            drive(&mut w, 100, &mut seen);
            let at100 = |a: u32| {
                let (_, _, m) = seen
                    .iter()
                    .find(|(j, h, _)| *j == a && h.step == 100)
                    .unwrap();
                m.iter().map(|m| (m.sender, m.sent_at)).collect::<Vec<_>>()
            };
            assert_eq!(
                at100(1),
                vec![(0, 0.0)],
                "{at:?}: left range after the send"
            );
            assert_eq!(at100(2), vec![], "{at:?}: entered range after the send");
        }
    }

    #[test]
    fn a_message_carries_the_senders_fix_of_its_tick() {
        // GPS error on, large: the copy agent 1 reads at step 100 holds agent 0's sensed
        // fix of step 0, not its true state then, nor its fix or state at delivery.
        for at in [BroadcastAt::Sense, BroadcastAt::Command] {
            let mut cfg = quiet(2);
            cfg.robot.gps_sigma = 0.5;
            cfg.radio.broadcast_at = at;
            let mut w = World::new(&cfg).unwrap();
            w.set_state(1, Vec3::new(10.0, 0.0, 0.0), Vec3::zeros());
            let true0 = (arr(&w.positions()[0]), arr(&w.velocities()[0]));
            w.join(0, 0.0);
            w.join(1, 1.0);
            let mut seen = Vec::new();
            drive(&mut w, 100, &mut seen);
            let true100 = (arr(&w.positions()[0]), arr(&w.velocities()[0]));
            drive(&mut w, 1, &mut seen);
            let fix = |a: u32, k: u64| {
                let (_, h, _) = seen
                    .iter()
                    .find(|(j, h, _)| *j == a && h.step == k)
                    .unwrap();
                (h.pos, h.vel)
            };
            let (_, _, msgs) = seen.iter().find(|(j, _, _)| *j == 1).unwrap();
            assert_eq!(msgs.len(), 1, "{at:?}");
            let got = (msgs[0].pos, msgs[0].vel);
            assert_eq!(got, fix(0, 0), "{at:?}");
            assert_ne!(got, true0, "{at:?}");
            assert_ne!(got, true100, "{at:?}");
            assert_ne!(got, fix(0, 100), "{at:?}");
        }
    }

    #[test]
    fn late_commands_are_counted() {
        let mut w = World::new(&quiet(1)).unwrap();
        w.join(0, 0.0);
        let mut buf = Vec::new();
        let h = w.sense(0, &mut buf);
        for _ in 0..25 {
            w.advance();
        }
        // The answer arrives at step 25, after its next tick (step 20) was due.
        w.submit(0, &answer(&h, [0.0; 3], 0.2)).unwrap();
        w.advance();
        assert_eq!(w.stats().late_ticks, 1);
        assert_eq!(w.next_step_of(0), Some(26));
    }
}
