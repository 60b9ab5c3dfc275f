//! The world's telemetry publisher: its true state as one `[TelemetryAgent]` slice with
//! a `TelemetryHeader` on the run's `swarm/telemetry` service, for `swarm view` and any
//! other read-only viewer.
//!
//! Frames go out every `record.interval` of simulated time but at most about 30 times a
//! wall-clock second (a fast lockstep run does not spend its time publishing), plus a
//! last frame flagged `ENDED`. Publishing only reads the world: it draws no random
//! number and changes no state, and the service overwrites what a viewer has not read
//! (safe overflow), so viewers can neither slow the world down nor change a run.
//! A publishing error is counted and otherwise ignored.
//! Not for: recording (lossless, see [`crate::Recorder`]) or anything a viewer draws.

use crate::sim::step::{SlotState, World};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;
use std::time::{Duration, Instant};
use swarm_ipc::{self as run_ipc, IpcError, Side};
use swarm_model::config::{ClockMode, Scenario};
use swarm_model::grid::SpatialGrid;
use swarm_model::order::{psi_scal, psi_vel, spacing};
use swarm_model::protocol::{
    TelemetryAgent, TelemetryHeader, AGENT_ACTIVE, AGENT_DOWN, AGENT_FAILSAFE, AGENT_WAITING,
    PROTOCOL_VERSION, SCENARIO_FLOCKING, SCENARIO_HOVER, SCENARIO_TARGET, TELEMETRY_FLAG_ENDED,
    TELEMETRY_FLAG_INTERRUPTED, TELEMETRY_FLAG_JOINING,
};

/// The shortest wall-clock gap between two frames (about 30 per second).
pub const MIN_GAP: Duration = Duration::from_millis(33);

/// Why a robot is on failsafe, as far as the world knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DownReason {
    /// The supervisor reported its process dead.
    Dead,
    /// It stopped answering (timed out) or could not be reached.
    Stalled,
}

/// The world's end of the telemetry service.
pub struct Telemetry {
    publisher: Publisher<ipc::Service, [TelemetryAgent], TelemetryHeader>,
    every: u64,
    last: Option<Instant>,
    started: Option<Instant>,
    seq: u64,
    reasons: Vec<DownReason>,
    downs: u32,
    rejoins: u32,
    grid: SpatialGrid,
    buf: Vec<TelemetryAgent>,
    /// Frames that could not be sent (never fatal).
    pub errors: u64,
}

impl Telemetry {
    /// Creates the service and its publisher for a run of `world`'s configuration.
    pub fn create(node: &Node<ipc::Service>, world: &World) -> Result<Telemetry, IpcError> {
        let n = world.agents();
        let publisher = run_ipc::telemetry_service(node, Side::World)?
            .publisher_builder()
            .initial_max_slice_len(n.max(1))
            .allocation_strategy(AllocationStrategy::Static)
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(IpcError::port("cannot create the telemetry publisher"))?;
        let cfg = world.config();
        let every = cfg
            .record_every()
            .unwrap_or_else(|| ((cfg.robot.sensor_period / cfg.clock.dt).round() as u64).max(1));
        Ok(Telemetry {
            publisher,
            every,
            last: None,
            started: None,
            seq: 0,
            reasons: vec![DownReason::Dead; n],
            downs: 0,
            rejoins: 0,
            grid: SpatialGrid::new(),
            buf: Vec::with_capacity(n),
            errors: 0,
        })
    }

    /// The supervisor reported agent `id` dead.
    pub fn down(&mut self, id: u32) {
        if let Some(r) = self.reasons.get_mut(id as usize) {
            *r = DownReason::Dead;
            self.downs += 1;
        }
    }

    /// Agent `id` timed out or could not be reached.
    pub fn stalled(&mut self, id: u32) {
        if let Some(r) = self.reasons.get_mut(id as usize) {
            *r = DownReason::Stalled;
        }
    }

    /// Agent `id` said hello again after being down or on failsafe.
    pub fn rejoined(&mut self) {
        self.rejoins += 1;
    }

    /// While agents join: a frame flagged `JOINING`, rate-limited.
    pub fn joining(&mut self, world: &World) {
        if self.gap_passed() {
            self.publish(world, TELEMETRY_FLAG_JOINING);
        }
    }

    /// Called once per step before the exchange: publishes when the step is on the
    /// `record.interval` grid and the last frame is at least [`MIN_GAP`] old.
    pub fn step(&mut self, world: &World) {
        self.started.get_or_insert_with(Instant::now);
        if world.step().is_multiple_of(self.every) && self.gap_passed() {
            self.publish(world, 0);
        }
    }

    /// The last frame of the run.
    pub fn ended(&mut self, world: &World, interrupted: bool) {
        let flags = TELEMETRY_FLAG_ENDED
            | if interrupted {
                TELEMETRY_FLAG_INTERRUPTED
            } else {
                0
            };
        self.publish(world, flags);
    }

    fn gap_passed(&self) -> bool {
        self.last.is_none_or(|t| t.elapsed() >= MIN_GAP)
    }

    fn publish(&mut self, world: &World, flags: u32) {
        self.last = Some(Instant::now());
        let h = self.header(world, flags);
        let buf = &self.buf;
        let sent = match self.publisher.loan_slice_uninit(buf.len()) {
            Ok(mut s) => {
                *s.user_header_mut() = h;
                s.write_from_fn(|k| buf[k]).send().is_ok()
            }
            Err(_) => false,
        };
        if !sent {
            self.errors += 1;
        }
    }

    /// Fills `self.buf` with the agents and returns the header of a frame.
    fn header(&mut self, world: &World, flags: u32) -> TelemetryHeader {
        let cfg = world.config();
        let n = world.agents();
        self.buf.clear();
        let mut alive = 0;
        for i in 0..n {
            let state = match world.slot_state(i as u32) {
                Some(SlotState::Active) => {
                    alive += 1;
                    AGENT_ACTIVE
                }
                Some(SlotState::Down) => match self.reasons[i] {
                    DownReason::Dead => AGENT_DOWN,
                    DownReason::Stalled => AGENT_FAILSAFE,
                },
                _ => AGENT_WAITING,
            };
            let (p, v) = (world.positions()[i], world.velocities()[i]);
            self.buf.push(TelemetryAgent {
                pos: [p.x, p.y, p.z],
                vel: [v.x, v.y, v.z],
                state,
                _reserved: 0,
            });
        }
        self.seq += 1;
        let cell = cfg.flocking.r0.max(cfg.metrics.collision_distance).max(1.0);
        let min_dist = spacing(world.positions(), cfg.dims(), cell, &mut self.grid)
            .map_or(f64::NAN, |s| s.min_dist);
        let trg = world.target_position();
        TelemetryHeader {
            version: PROTOCOL_VERSION,
            flags,
            seq: self.seq,
            step: world.step(),
            t: world.time(),
            duration: cfg.duration,
            agents: n as u32,
            alive,
            downs: self.downs,
            rejoins: self.rejoins,
            late_ticks: world.stats().late_ticks,
            collisions: world.collisions(),
            psi_scal: psi_scal(world.velocities()),
            psi_vel: psi_vel(world.velocities()),
            min_dist,
            wall_s: self.started.map_or(0.0, |s| s.elapsed().as_secs_f64()),
            world_pid: std::process::id(),
            dims: cfg.space.dims,
            scenario: match cfg.scenario {
                Scenario::Flocking => SCENARIO_FLOCKING,
                Scenario::Target => SCENARIO_TARGET,
                Scenario::Hover => SCENARIO_HOVER,
            },
            mode: match cfg.clock.mode {
                ClockMode::Lockstep => 0,
                ClockMode::Realtime => 1,
                ClockMode::Free => 2,
            },
            arena_size: cfg.flocking.arena_size,
            target: [trg.x, trg.y, trg.z],
            r_trg: cfg.target.r_trg,
            collision_distance: cfg.metrics.collision_distance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_ipc::RunId;
    use swarm_model::config::Config;

    #[test]
    fn frames_carry_states_and_figures_are_rate_limited_and_end_flagged() {
        let run = RunId::new("wtel");
        let iox = run_ipc::iceoryx_config(&run).unwrap();
        {
            let node = NodeBuilder::new()
                .signal_handling_mode(SignalHandlingMode::Disabled)
                .config(&iox)
                .create::<ipc::Service>()
                .unwrap();
            let mut cfg = Config::default();
            cfg.agents = 4;
            let mut world = World::new(&cfg).unwrap();
            // A viewer cannot open the service before the world created it.
            assert!(run_ipc::telemetry_service(&node, Side::Agent).is_err());
            let mut tel = Telemetry::create(&node, &world).unwrap();
            let sub = run_ipc::telemetry_service(&node, Side::Agent)
                .unwrap()
                .subscriber_builder()
                .create()
                .unwrap();
            world.join(0, 0.0);
            world.join(1, 0.0);
            world.join(2, 0.0);
            world.set_down(1);
            tel.down(1);
            world.set_down(2);
            tel.stalled(2);
            tel.step(&world);
            let s = sub.receive().unwrap().expect("a frame");
            let h = *s.user_header();
            assert_eq!(
                (h.version, h.seq, h.agents, h.alive, h.downs),
                (PROTOCOL_VERSION, 1, 4, 1, 1)
            );
            assert_eq!(h.flags, 0);
            assert_eq!(h.world_pid, std::process::id());
            assert_eq!(h.duration, cfg.duration);
            assert_eq!(h.psi_vel, psi_vel(world.velocities()));
            assert!(h.min_dist > 0.0);
            let states: Vec<u32> = s.payload().iter().map(|a| a.state).collect();
            assert_eq!(
                states,
                vec![AGENT_ACTIVE, AGENT_DOWN, AGENT_FAILSAFE, AGENT_WAITING]
            );
            let p = world.positions()[3];
            assert_eq!(s.payload()[3].pos, [p.x, p.y, p.z]);
            drop(s);
            // Within MIN_GAP of the last frame: nothing new.
            tel.step(&world);
            assert!(sub.receive().unwrap().is_none());
            // The last frame is sent whatever the gap, flagged.
            tel.ended(&world, true);
            let h = *sub
                .receive()
                .unwrap()
                .expect("the last frame")
                .user_header();
            assert_eq!(h.flags, TELEMETRY_FLAG_ENDED | TELEMETRY_FLAG_INTERRUPTED);
            assert_eq!(h.seq, 2);
            assert_eq!(tel.errors, 0);
        }
        let _ = run_ipc::remove_run_files(&run_ipc::files_of(&run));
        assert!(run_ipc::files_of(&run).entries.is_empty());
    }
}
