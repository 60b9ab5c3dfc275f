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
//!    robot, the GPS noise moves on (under `robot.gps_update = "tick"` it moves at each
//!    robot's fix instead, in stage 1), collisions are counted, and the radio delivers
//!    what falls due in step `k + 1`.
//!
//! The lockstep and realtime transports and the in-process engine all drive this same
//! pipeline; only when they call `advance` differs. The world also measures the age of
//! the information each committed command was computed from ([`AgeHistogram`]).
//!
//! This file holds the world's state, its construction and what it shows; each stage is
//! a file of its own under `step/`, all of them `impl World`:
//!
//! | stage | file |
//! | --- | --- |
//! | agents join, and go down when their process is gone | `join` |
//! | 1. who is due, the fixes, the broadcast at sense, the sense sample | `sense` |
//! | 2. the checks of an answer, holding it | `validate` |
//! | 3. the commit in id order, integration, collisions, radio delivery | `commit` |
//! | free mode's fixes, offers and commit (instead of 1–3) | `free` |
//! | continuing from a resume point's snapshot | `restore` |
//!
//! Not for: waiting, clocks, files.

use crate::sim::free::FreeSlots;
use crate::sim::gps::{stationary_gps_error, GpsError, GpsParams};
use crate::sim::init::{initial_state, InitError};
use crate::sim::newest::NewestPerSender;
use crate::sim::radio::{RadioMedium, RadioParams, RadioStats};
use crate::sim::robot::IntegrationParameters;
use crate::sim::stats::{Snapshot, WorldStats};
use swarm_model::aoi::AgeHistogram;
use swarm_model::config::{Config, GpsStart, MessageError};
use swarm_model::order::CollisionTracker;
use swarm_model::protocol::Command;
use swarm_model::rng::{stream, SimRng, Stream};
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
    /// The second GPS error process of each robot, the one its radio messages carry under
    /// `radio.message_error = "independent"` (empty otherwise), and its stream.
    gps_msg: Vec<GpsError>,
    gps_msg_rng: Vec<SimRng>,
    /// Under `robot.gps_update = "tick"`: when each robot's receivers last moved on (s).
    gps_at: Vec<f64>,
    /// Under `"independent"`: what each robot's message carries for its last fix (the
    /// command-carried broadcast is overwritten with it).
    msg_at_fix: Vec<([f64; 3], [f64; 3])>,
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
    /// stationary distribution (or zero, `robot.gps_start = "zero"`), every robot holding
    /// its initial velocity.
    pub fn new(cfg: &Config) -> Result<World, InitError> {
        let n = cfg.agents as usize;
        let dims = cfg.dims();
        let (pos, vel) = initial_state(cfg)?;
        let gps_p = GpsParams::from_sigma(cfg.robot.gps_sigma);
        let start = |r: &mut SimRng| match cfg.robot.gps_start {
            GpsStart::Stationary => stationary_gps_error(&gps_p, dims, r),
            GpsStart::Zero => GpsError::default(),
        };
        let streams = |which: Stream| -> Vec<SimRng> {
            (0..n).map(|i| stream(cfg.seed, which, i as u64)).collect()
        };
        let mut gps_rng = streams(Stream::Gps);
        let gps = gps_rng.iter_mut().map(start).collect();
        let independent = cfg.radio.message_error == MessageError::Independent;
        let mut gps_msg_rng = if independent {
            streams(Stream::GpsMessage)
        } else {
            Vec::new()
        };
        let gps_msg = gps_msg_rng.iter_mut().map(start).collect();
        let collisions = CollisionTracker::new(cfg.metrics.collision_distance, dims, &pos);
        let mut radio = RadioMedium::new(RadioParams::from_config(cfg), cfg.seed, n);
        radio.deliver(0, 0.0, &pos);
        let mut world = World {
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
            gps_msg,
            gps_msg_rng,
            gps_at: vec![0.0; n],
            msg_at_fix: vec![([0.0; 3], [0.0; 3]); if independent { n } else { 0 }],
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
        };
        world.record_messages();
        Ok(world)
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
}

mod commit;
mod free;
mod join;
mod restore;
mod sense;
#[cfg(test)]
mod tests;
mod validate;
