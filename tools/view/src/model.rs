//! What the view shows, independent of where it came from: one [`Frame`] of the flock
//! (from the live telemetry service or a recorded run directory), the recent figures
//! for the sparklines and the trails ([`Scene`]), and how the run stands ([`RunStatus`]).
//! Not for: reading shared memory or files (see `live` and `replay`), or drawing (see
//! `draw`).

use std::collections::VecDeque;
use swarm_model::protocol::{
    TelemetryAgent, TelemetryHeader, AGENT_ACTIVE, AGENT_DOWN, AGENT_FAILSAFE, SCENARIO_FLOCKING,
    SCENARIO_HOVER, SCENARIO_TARGET, TELEMETRY_FLAG_JOINING,
};

/// How one robot stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgentState {
    Active,
    /// Not joined yet.
    Waiting,
    /// Its process is gone; the robot hovers on failsafe.
    Down,
    /// Its process stopped answering; the robot hovers on failsafe.
    Failsafe,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agent {
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    pub state: AgentState,
}

/// Where the flock flies: the arena of flocking runs or the target of target runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scenery {
    /// A square (cube) of side `size` centred on the origin.
    Arena { size: f64 },
    /// A target at `pos` with radius `r`.
    Target { pos: [f64; 3], r: f64 },
}

/// What the world reports beyond the recorded state (live runs only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveFigures {
    pub alive: u32,
    pub downs: u32,
    pub rejoins: u32,
    pub late_ticks: u64,
    pub wall_s: f64,
    /// The clock mode's name: lockstep, realtime or free.
    pub mode: &'static str,
    pub joining: bool,
}

/// The flock at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub t: f64,
    pub duration: f64,
    pub dims: u32,
    pub agents: Vec<Agent>,
    pub scenery: Scenery,
    pub scenario: &'static str,
    pub psi_scal: f64,
    pub psi_vel: f64,
    /// `None` with fewer than two agents.
    pub min_dist: Option<f64>,
    pub collisions: u64,
    pub live: Option<LiveFigures>,
}

impl Frame {
    /// A frame of the telemetry service.
    pub fn from_telemetry(h: &TelemetryHeader, agents: &[TelemetryAgent]) -> Frame {
        let (scenario, scenery) = match h.scenario {
            SCENARIO_TARGET | SCENARIO_HOVER => (
                if h.scenario == SCENARIO_TARGET {
                    "target"
                } else {
                    "hover"
                },
                Scenery::Target {
                    pos: h.target,
                    r: h.r_trg,
                },
            ),
            SCENARIO_FLOCKING => ("flocking", Scenery::Arena { size: h.arena_size }),
            _ => ("?", Scenery::Arena { size: h.arena_size }),
        };
        Frame {
            t: h.t,
            duration: h.duration,
            dims: h.dims,
            agents: agents
                .iter()
                .map(|a| Agent {
                    pos: a.pos,
                    vel: a.vel,
                    state: match a.state {
                        AGENT_ACTIVE => AgentState::Active,
                        AGENT_DOWN => AgentState::Down,
                        AGENT_FAILSAFE => AgentState::Failsafe,
                        _ => AgentState::Waiting,
                    },
                })
                .collect(),
            scenery,
            scenario,
            psi_scal: h.psi_scal,
            psi_vel: h.psi_vel,
            min_dist: h.min_dist.is_finite().then_some(h.min_dist),
            collisions: h.collisions,
            live: Some(LiveFigures {
                alive: h.alive,
                downs: h.downs,
                rejoins: h.rejoins,
                late_ticks: h.late_ticks,
                wall_s: h.wall_s,
                mode: match h.mode {
                    0 => "lockstep",
                    1 => "realtime",
                    2 => "free",
                    _ => "?",
                },
                joining: h.flags & TELEMETRY_FLAG_JOINING != 0,
            }),
        }
    }
}

/// One point of the sparklines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    pub t: f64,
    pub psi_scal: f64,
    pub psi_vel: f64,
    pub min_dist: Option<f64>,
    pub collisions: u64,
}

impl Figures {
    pub fn of(f: &Frame) -> Figures {
        Figures {
            t: f.t,
            psi_scal: f.psi_scal,
            psi_vel: f.psi_vel,
            min_dist: f.min_dist,
            collisions: f.collisions,
        }
    }
}

/// Sparkline points kept (more than any panel is wide).
pub const HISTORY: usize = 400;
/// Past positions kept per agent for trails.
pub const TRAIL: usize = 16;

/// The frame on display with its recent past.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    pub frame: Option<Frame>,
    pub history: VecDeque<Figures>,
    /// Past positions, oldest first, one `Vec` per frame.
    pub trails: VecDeque<Vec<[f64; 3]>>,
}

impl Scene {
    /// Shows `f`, keeping what came before as history and trails. A frame from the past
    /// (a replay seeking back) starts over.
    pub fn push(&mut self, f: Frame) {
        if let Some(old) = &self.frame {
            if f.t < old.t {
                self.clear();
            }
        }
        if self.history.back().is_none_or(|h| h.t < f.t) {
            self.history.push_back(Figures::of(&f));
            if self.history.len() > HISTORY {
                self.history.pop_front();
            }
            self.trails
                .push_back(f.agents.iter().map(|a| a.pos).collect());
            if self.trails.len() > TRAIL {
                self.trails.pop_front();
            }
        }
        self.frame = Some(f);
    }

    pub fn clear(&mut self) {
        self.frame = None;
        self.history.clear();
        self.trails.clear();
    }
}

/// How the watched run stands.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// Attached, no frame yet.
    Waiting,
    Live,
    /// Attached, but no frame for this many seconds (a stalled or paused world).
    Silent(u64),
    /// The world sent its last frame.
    Ended {
        interrupted: bool,
    },
    /// Its processes are gone without a last frame.
    Died(String),
    /// Playing a recorded run.
    Replay {
        playing: bool,
        speed: f64,
    },
}
