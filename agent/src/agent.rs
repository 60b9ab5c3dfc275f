//! The agent: turns each `Sense` sample into a `Command`. It merges the delivered radio
//! messages into its neighbour table, evaluates its controller (`agent.controller`, the
//! scenario's controller of the paper by default) on measured states, caps the result at
//! v_max, broadcasts its own fix and says when its clock fires next. Not for: transport
//! (the multi-process agent loop and the in-process engine both call
//! [`Agent::on_sense`]) or physics.

use crate::clock::SensorClock;
use crate::controller::{Controller, ControllerError, Measured};
use crate::controllers;
use crate::neighbours::NeighbourTable;
use std::sync::Arc;
use swarm_model::config::Config;
use swarm_model::delivered::Delivered;
use swarm_model::protocol::{Broadcast, Command, SenseHeader, PROTOCOL_VERSION};
use swarm_model::vecmath::{arr, saturate, v3};
use swarm_model::Vec3;

/// Why a sense sample was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SenseError {
    Version {
        got: u32,
    },
    WrongAgent {
        got: u32,
        mine: u32,
    },
    NonFinite,
    /// The controller failed (a controller outside the registry): the agent must stop.
    Controller(ControllerError),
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
            SenseError::Controller(e) => write!(f, "{e}"),
        }
    }
}

/// One robot's on-board computer.
#[derive(Debug, Clone)]
pub struct Agent {
    id: u32,
    controller: Arc<dyn Controller>,
    v_max: f64,
    neighbour_timeout: f64,
    table: NeighbourTable,
    clock: SensorClock,
    ticks: u64,
}

impl Agent {
    /// Agent `id` of a validated configuration, running the controller it names.
    pub fn new(id: u32, cfg: &Config) -> Self {
        Self::with_controller(id, cfg, controllers::from_config(cfg))
    }

    /// Agent `id` of a validated configuration, running `controller` (built by the
    /// caller, e.g. a Python controller) instead of the one the configuration names.
    pub fn with_controller(id: u32, cfg: &Config, controller: Arc<dyn Controller>) -> Self {
        Agent {
            id,
            controller,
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

    /// The controller this agent runs.
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }

    /// The desired velocity for the agent's measured state, from its neighbour table,
    /// capped at v_max.
    pub fn desired_velocity(&self, own: &Measured) -> Vec3 {
        saturate(
            &self.controller.desired_velocity(own, &self.table),
            self.v_max,
        )
    }

    /// Answers one sense sample.
    pub fn on_sense<M: Delivered + ?Sized>(
        &mut self,
        s: &SenseHeader,
        msgs: &M,
    ) -> Result<Command, SenseError> {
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
        let own = Measured {
            t: s.t,
            pos: v3(s.pos),
            vel: v3(s.vel),
            target: v3(s.target),
        };
        let v_d = saturate(
            &self
                .controller
                .try_desired_velocity(&own, &self.table)
                .map_err(SenseError::Controller)?,
            self.v_max,
        );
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
    use swarm_model::config::{Phase, Scenario};
    use swarm_model::protocol::RadioMsg;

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

    /// The scripted run of [`script`]: agent 3 of a synchronous run in an arena of side 20
    /// (the shill wall acts), eight ticks 0.2 s apart, moving, with neighbours 1, 2 and 5
    /// (one far, two within r_0) heard on a rotating two of three ticks and a target
    /// that moves.
    fn script(cfg: &Config) -> Vec<[f64; 3]> {
        let mut a = Agent::new(3, cfg);
        let mut out = Vec::new();
        for k in 0..8u64 {
            let t = 0.2 * k as f64;
            let f = k as f64;
            let pos = [10.0 + 1.5 * f, -4.0 + 0.5 * f, 0.0];
            let vel = [1.0 - 0.3 * f, 0.2 * f, 0.0];
            let msgs: Vec<RadioMsg> = [(1u32, 4.0, 3.0), (2, -6.0, 1.0), (5, 30.0, -20.0)]
                .iter()
                .map(|&(sender, dx, dy)| RadioMsg {
                    sender,
                    sent_at: t,
                    arrived_at: t,
                    pos: [pos[0] + dx + 0.1 * f, pos[1] + dy - 0.2 * f, 0.0],
                    vel: [0.5 * sender as f64, 1.0 - 0.1 * f, 0.0],
                    ..Default::default()
                })
                .filter(|m| k % 3 != m.sender as u64 % 3)
                .collect();
            let s = SenseHeader {
                version: PROTOCOL_VERSION,
                agent: 3,
                seq: k + 1,
                t,
                pos,
                vel,
                target: [100.0 - 5.0 * f, 3.0 * f, 0.0],
                ..Default::default()
            };
            out.push(a.on_sense(&s, &msgs).unwrap().desired_vel);
        }
        out
    }

    fn script_config(scenario: Scenario, controller: &str) -> Config {
        let mut cfg = Config::default();
        cfg.clock.phase = Phase::Sync;
        cfg.flocking.arena_size = 20.0;
        cfg.scenario = scenario;
        cfg.agent.controller = controller.to_string();
        cfg
    }

    fn bits(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
        v.iter().map(|d| d.map(f64::to_bits)).collect()
    }

    // The commands of `script`, bit for bit, as the agent gave them before controllers
    // had a trait (the `Controller` enum chosen by scenario, commit f562653): flocking
    // (Eq. 7) for scenario flocking, tracking (Eq. 10) for target and hover.
    const ENUM_FLOCKING: [[u64; 3]; 8] = [
        [0x3ff1d3e1117c3dbe, 0xbfe84be9c481ba3c, 0x0000000000000000],
        [0xc00fbbb36387f4f6, 0xbfe07e830040943b, 0x0000000000000000],
        [0xc00fe5dd3919df04, 0x3fd46ed77af959e1, 0x0000000000000000],
        [0xc00a690dd376cd35, 0xbfaf655d77237b00, 0x0000000000000000],
        [0xc00b2d38c50660ec, 0xc000e509028011c7, 0x0000000000000000],
        [0xc00de2d9c775672e, 0xbff6e00e4d182ba4, 0x0000000000000000],
        [0xbff69c8b64fbf7ea, 0xc0061477d2f9ea92, 0x0000000000000000],
        [0xbfc99b57fd697335, 0xc00ff5bf85cc33ae, 0x0000000000000000],
    ];
    const ENUM_TRACKING: [[u64; 3]; 8] = [
        [0x3ff1ae16f83fd484, 0xbfe228046396a041, 0x0000000000000000],
        [0x3fe74c1fb50c5c82, 0xbff783bd0f82b24e, 0x0000000000000000],
        [0x3fd29706494b1a00, 0xbfe7c3d56a541978, 0x0000000000000000],
        [0x40039bd08c98008f, 0xbff065e7dd2a55dc, 0x0000000000000000],
        [0x400405d61df17c80, 0xc002e3020095cfcb, 0x0000000000000000],
        [0x3ff643c3e4398728, 0xbff0378651ce3bd7, 0x0000000000000000],
        [0x400e612f79379262, 0xbff41b861e6a076d, 0x0000000000000000],
        [0x400a72e191abbbe4, 0xc002034b464d185b, 0x0000000000000000],
    ];

    #[test]
    fn paper_gives_the_commands_the_scenario_enum_gave() {
        assert_ne!(
            ENUM_FLOCKING, ENUM_TRACKING,
            "the script tells the two apart"
        );
        for (scenario, expect) in [
            (Scenario::Flocking, &ENUM_FLOCKING),
            (Scenario::Target, &ENUM_TRACKING),
            (Scenario::Hover, &ENUM_TRACKING),
        ] {
            let got = bits(&script(&script_config(scenario, "paper")));
            assert_eq!(got, expect.to_vec(), "paper, scenario {scenario:?}");
        }
        // The default configuration runs `paper`.
        let mut cfg = script_config(Scenario::Target, "paper");
        cfg.agent = Default::default();
        assert_eq!(bits(&script(&cfg)), ENUM_TRACKING.to_vec());
    }

    #[test]
    fn a_named_controller_runs_whatever_the_scenario() {
        for scenario in [Scenario::Flocking, Scenario::Target, Scenario::Hover] {
            let flocking = bits(&script(&script_config(scenario, "flocking")));
            assert_eq!(flocking, ENUM_FLOCKING.to_vec(), "flocking, {scenario:?}");
            let tracking = bits(&script(&script_config(scenario, "tracking")));
            assert_eq!(tracking, ENUM_TRACKING.to_vec(), "tracking, {scenario:?}");
            let boids = bits(&script(&script_config(scenario, "boids")));
            assert!(
                boids != flocking && boids != tracking,
                "boids, {scenario:?}"
            );
            let a = Agent::new(0, &script_config(scenario, "boids"));
            assert_eq!(a.controller().name(), "boids");
        }
    }
}
