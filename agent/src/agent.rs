//! The agent: turns each `Sense` sample into a `Command`. It merges the delivered radio
//! messages into its neighbour table, evaluates its scenario's controller on measured
//! states, caps the result at v_max, broadcasts its own fix and says when its clock
//! fires next. Not for: transport (the multi-process agent loop and the in-process
//! engine both call [`Agent::on_sense`]) or physics.

use crate::clock::SensorClock;
use crate::flocking::{flocking_velocity, FlockingParams};
use crate::neighbours::NeighbourTable;
use crate::pair::PairParams;
use crate::tracking::{tracking_velocity, TrackingParams};
use swarm_model::config::{Config, Scenario};
use swarm_model::protocol::{Broadcast, Command, RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_model::vecmath::{arr, saturate, v3};
use swarm_model::Vec3;

/// Which controller an agent runs, with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Controller {
    /// Eq. (2)–(7).
    Flocking(FlockingParams),
    /// Eq. (8)–(10).
    Tracking(TrackingParams),
}

impl Controller {
    /// The controller the configuration's scenario calls for.
    pub fn from_config(cfg: &Config) -> Self {
        let pair = PairParams {
            repulsion: cfg.flocking.repulsion,
            r0: cfg.flocking.r0,
            friction: cfg.flocking.friction,
            r_min: cfg.flocking.r_min,
        };
        match cfg.scenario {
            Scenario::Flocking => Controller::Flocking(FlockingParams {
                v_flock: cfg.flocking.v_flock,
                pair,
                arena_size: cfg.flocking.arena_size,
                shill: cfg.flocking.shill,
                wall_width: cfg.flocking.wall_width,
                dims: cfg.dims(),
            }),
            Scenario::Target | Scenario::Hover => Controller::Tracking(TrackingParams {
                v0: cfg.target.v0,
                r_com: cfg.target.r_com,
                r_trg: cfg.target.r_trg,
                transition: cfg.target.transition,
                pair,
            }),
        }
    }
}

/// Why a sense sample was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SenseError {
    Version { got: u32 },
    WrongAgent { got: u32, mine: u32 },
    NonFinite,
}

impl std::fmt::Display for SenseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SenseError::Version { got } => {
                write!(
                    f,
                    "sense sample has protocol version {got}, this agent speaks {PROTOCOL_VERSION}"
                )
            }
            SenseError::WrongAgent { got, mine } => {
                write!(f, "sense sample for agent {got} reached agent {mine}")
            }
            SenseError::NonFinite => write!(
                f,
                "sense sample holds a non-finite time, position or velocity"
            ),
        }
    }
}

/// One robot's on-board computer.
#[derive(Debug, Clone)]
pub struct Agent {
    id: u32,
    controller: Controller,
    v_max: f64,
    neighbour_timeout: f64,
    table: NeighbourTable,
    clock: SensorClock,
    ticks: u64,
}

impl Agent {
    pub fn new(id: u32, cfg: &Config) -> Self {
        Agent {
            id,
            controller: Controller::from_config(cfg),
            v_max: cfg.robot.v_max,
            neighbour_timeout: cfg.radio.neighbour_timeout,
            table: NeighbourTable::new(),
            clock: SensorClock::new(cfg, id),
            ticks: 0,
        }
    }

    pub fn id(&self) -> u32 {
        self.id
    }

    /// When this agent's sensors first fire (s).
    pub fn first_tick(&mut self) -> f64 {
        self.clock.first_tick()
    }

    /// The hello an agent process sends first: `seq = 0`, its first tick, no broadcast.
    pub fn hello(&mut self) -> Command {
        Command {
            version: PROTOCOL_VERSION,
            agent: self.id,
            seq: swarm_model::protocol::HELLO_SEQ,
            desired_vel: [0.0; 3],
            next_tick: self.first_tick(),
            broadcast: Broadcast::default(),
            ..Default::default()
        }
    }

    /// Sense samples answered so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The index of this agent's last sensor tick on its clock's schedule (served or
    /// skipped): two commands apart by more than one skipped the ticks between.
    pub fn clock_index(&self) -> u64 {
        self.clock.index()
    }

    /// Fast-forwards the clock to the first tick after `now` (s), skipping those that
    /// passed: what a free-running agent does when it starts or rejoins mid-run.
    pub fn skip_to(&mut self, now: f64) -> f64 {
        self.clock.next_tick(now)
    }

    /// The neighbour table as it stands.
    pub fn neighbours(&self) -> &NeighbourTable {
        &self.table
    }

    /// The desired velocity for the agent's measured state, from its neighbour table,
    /// capped at v_max.
    pub fn desired_velocity(&self, x_i: &Vec3, v_i: &Vec3, target: &Vec3) -> Vec3 {
        let neighbours = self.table.iter().map(|n| (&n.pos, &n.vel));
        let v_d = match &self.controller {
            Controller::Flocking(p) => flocking_velocity(x_i, v_i, neighbours, p),
            Controller::Tracking(p) => tracking_velocity(x_i, v_i, target, neighbours, p),
        };
        saturate(&v_d, self.v_max)
    }

    /// Answers one sense sample.
    pub fn on_sense(&mut self, s: &SenseHeader, msgs: &[RadioMsg]) -> Result<Command, SenseError> {
        if s.version != PROTOCOL_VERSION {
            return Err(SenseError::Version { got: s.version });
        }
        if s.agent != self.id {
            return Err(SenseError::WrongAgent {
                got: s.agent,
                mine: self.id,
            });
        }
        let finite = s.t.is_finite()
            && s.pos
                .iter()
                .chain(&s.vel)
                .chain(&s.target)
                .all(|x| x.is_finite());
        if !finite {
            return Err(SenseError::NonFinite);
        }
        self.table.merge(self.id, msgs);
        self.table.expire(s.t, self.neighbour_timeout);
        let (x_i, v_i) = (v3(s.pos), v3(s.vel));
        let v_d = self.desired_velocity(&x_i, &v_i, &v3(s.target));
        self.ticks += 1;
        Ok(Command {
            version: PROTOCOL_VERSION,
            agent: self.id,
            seq: s.seq,
            desired_vel: arr(&v_d),
            next_tick: self.clock.next_tick(s.t),
            broadcast: Broadcast {
                pos: s.pos,
                vel: s.vel,
                stamp: s.t,
                enabled: 1,
                _reserved: 0,
            },
            tick_at: s.t,
            ..Default::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::config::Phase;

    fn sense(id: u32, t: f64, pos: [f64; 3], vel: [f64; 3]) -> SenseHeader {
        SenseHeader {
            version: PROTOCOL_VERSION,
            agent: id,
            seq: 1,
            t,
            pos,
            vel,
            ..Default::default()
        }
    }

    #[test]
    fn desired_velocity_saturates_at_v_max() {
        let mut cfg = Config::default();
        cfg.flocking.v_flock = 10.0;
        let mut a = Agent::new(0, &cfg);
        let c = a
            .on_sense(&sense(0, 0.0, [0.0; 3], [1.0, 0.0, 0.0]), &[])
            .unwrap();
        assert_eq!(c.desired_vel, [4.0, 0.0, 0.0]);
    }

    #[test]
    fn command_echoes_seq_broadcasts_fix_and_schedules_next_tick() {
        let mut cfg = Config::default();
        cfg.clock.phase = Phase::Sync;
        let mut a = Agent::new(2, &cfg);
        assert_eq!(a.first_tick(), 0.0);
        let mut s = sense(2, 0.0, [1.0, 2.0, 0.0], [0.5, 0.0, 0.0]);
        s.seq = 41;
        let c = a.on_sense(&s, &[]).unwrap();
        assert_eq!(c.seq, 41);
        assert_eq!(c.agent, 2);
        assert_eq!(c.broadcast.pos, [1.0, 2.0, 0.0]);
        assert_eq!(c.broadcast.stamp, 0.0);
        assert_eq!(c.next_tick, 0.2);
        // SPP only: v_flock along (1, 0).
        assert_eq!(c.desired_vel, [2.0, 0.0, 0.0]);
    }

    #[test]
    fn refuses_foreign_or_broken_samples() {
        let cfg = Config::default();
        let mut a = Agent::new(1, &cfg);
        assert_eq!(
            a.on_sense(&sense(2, 0.0, [0.0; 3], [0.0; 3]), &[]),
            Err(SenseError::WrongAgent { got: 2, mine: 1 })
        );
        let mut s = sense(1, 0.0, [0.0; 3], [0.0; 3]);
        s.version = 99;
        assert_eq!(a.on_sense(&s, &[]), Err(SenseError::Version { got: 99 }));
        let s = sense(1, f64::NAN, [0.0; 3], [0.0; 3]);
        assert_eq!(a.on_sense(&s, &[]), Err(SenseError::NonFinite));
        assert_eq!(a.ticks(), 0);
    }

    #[test]
    fn uses_neighbours_from_delivered_messages() {
        let mut cfg = Config::default();
        cfg.flocking.friction = 0.0;
        let mut a = Agent::new(0, &cfg);
        let m = RadioMsg {
            sender: 1,
            sent_at: 0.0,
            arrived_at: 1.0,
            pos: [3.0, 4.0, 0.0],
            vel: [0.0; 3],
            ..Default::default()
        };
        // At rest (no SPP); repulsion from (3, 4): (−1.8, −2.4).
        let c = a
            .on_sense(&sense(0, 1.0, [0.0; 3], [0.0; 3]), &[m])
            .unwrap();
        assert!((c.desired_vel[0] + 1.8).abs() < 1e-15 && (c.desired_vel[1] + 2.4).abs() < 1e-15);
        // 1.5 s later with nothing new the neighbour has timed out.
        let c = a.on_sense(&sense(0, 2.5, [0.0; 3], [0.0; 3]), &[]).unwrap();
        assert_eq!(c.desired_vel, [0.0; 3]);
    }
}
