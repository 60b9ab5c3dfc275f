//! The control line between the supervisor and the world process: one JSON object per
//! line on the world's stdin and stdout. It carries only lifecycle facts (created,
//! ready, joined, an agent is down, done); all robot traffic goes through iceoryx2.
//! Not for: anything per step (the world sends progress at most a few times a second).

use crate::run::report::{Health, WorldReport};
use serde::{Deserialize, Serialize};

/// World → supervisor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum ToSupervisor {
    /// The services of agents `0..agents` exist (and the shared ones they open): those
    /// of our agents may be started while the world creates the rest.
    Created { agents: u32 },
    /// Services exist; agents may be started.
    Ready,
    /// Every agent said hello; the run starts.
    Joined { wall_s: f64 },
    /// Not every agent said hello in time.
    JoinTimeout { missing: Vec<u32>, waited_s: f64 },
    /// Simulated time reached, for progress and event times.
    Progress { t: f64 },
    /// An agent did not answer within `clock.agent_timeout`: its robot hovers on failsafe.
    AgentTimeout { agent: u32, t: f64 },
    /// The world took the supervisor's word that an agent is down and removed its stale
    /// iceoryx2 resources: a new process may take its place.
    Cleaned {
        agent: u32,
        t: f64,
        removed_nodes: u32,
    },
    /// An agent (re)joined after a failure.
    Rejoined { agent: u32, t: f64 },
    /// A command was refused.
    Rejected { agent: u32, t: f64, reason: String },
    /// Lockstep: an agent's commands were refused `count` times in a row
    /// (`limits::REJECTED_IN_A_ROW`): its robot hovers on failsafe and the world no longer
    /// waits for it, until it says hello again.
    RejectedInARow { agent: u32, t: f64, count: u32 },
    /// The answer to `ToWorld::Sample`.
    Health { health: Box<Health> },
    /// The run ended; the world exits next.
    Done { report: Box<WorldReport> },
    /// The world cannot go on.
    Failed { message: String },
}

/// Supervisor → world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "command", rename_all = "snake_case")]
pub enum ToWorld {
    /// The agent's process exited.
    Down { agent: u32 },
    /// Report the world's health now (`swarm soak` samples it).
    Sample,
    /// End the run now (Ctrl-C); record what there is.
    Stop,
}

impl ToSupervisor {
    pub fn to_line(&self) -> String {
        serde_json::to_string(self).expect("control messages serialise")
    }
}

impl ToWorld {
    pub fn to_line(&self) -> String {
        serde_json::to_string(self).expect("control messages serialise")
    }
}

/// Writes one line to the supervisor (the world's stdout). A supervisor that is gone is
/// noticed on stdin; nothing to do here.
pub fn emit(msg: &ToSupervisor) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{}", msg.to_line());
    let _ = out.flush();
}
