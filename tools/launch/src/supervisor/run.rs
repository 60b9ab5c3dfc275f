//! [`Run`]: a multi-process run as the supervisor sees it (its processes, its event log,
//! its counters), the state every stage of the supervisor shares, and the [`Options`] of
//! a run beyond its configuration. Also what a [`Watch`](super::Watch) may ask of a run.
//! Not for: starting, restarting or stopping processes (see `setup`, `restart`,
//! `teardown`).

use crate::agent_cmd::AgentCmds;
use crate::interrupt::Interrupt;
use crate::remote::RemoteAgents;
use crate::role::Program;
use crate::run_files::EventLog;
use std::io::Write;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Child, ChildStdin, ExitStatus};
use std::time::Instant;
use swarm_ipc::RunId;
use swarm_model::config::Config;
use swarm_world::ToWorld;

/// Options of a multi-process run beyond the configuration.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Restart agents that die.
    pub restart: bool,
    /// Agent ids started with `--hostile` (they send malformed commands too).
    pub hostile: Vec<u32>,
    /// When the world dies, restart it (and every agent) from the last resume point
    /// instead of stopping the run.
    pub world_restart: bool,
    /// The agents that run an external program (`--agent-cmd`) instead of ours.
    pub agent_cmds: AgentCmds,
    /// The program re-executed in the roles of the run (`swarm world`, `swarm
    /// agent`); `None`: this executable.
    pub program: Option<Program>,
    /// The iceoryx2 namespace of the run's id; `None`: `SWARM_NAMESPACE` or the default.
    pub namespace: Option<String>,
    /// Stops the run as SIGINT/SIGTERM does.
    pub interrupt: Interrupt,
    /// The agents that run on other machines, over zenoh (`--remote`).
    pub remote: Option<RemoteAgents>,
}

pub(super) struct AgentProc {
    pub(super) child: Option<Child>,
    /// Waiting for the world to clean the dead one's resources before a restart.
    pub(super) awaiting_clean: bool,
    /// Wall times of this agent's recent restarts.
    pub(super) recent_restarts: Vec<Instant>,
    /// How its last process ended, if one did.
    pub(super) last_exit: Option<String>,
    /// Rejections of its commands the world reported (the first few per agent; the
    /// world counts them all), and the first reason.
    pub(super) rejected: u64,
    pub(super) first_rejection: Option<String>,
    /// Times the world put it on failsafe for silence.
    pub(super) timeouts: u64,
    /// Times the world put it on failsafe for `limits::REJECTED_IN_A_ROW` rejections in
    /// a row (lockstep).
    pub(super) rejected_in_a_row: u64,
    /// A remote agent: hellos the bridge refused, and the first reason.
    pub(super) refused: u64,
    pub(super) first_refusal: Option<String>,
    /// A remote agent: the bridge admitted a hello of it.
    pub(super) admitted: bool,
}

impl AgentProc {
    pub(super) fn new() -> Self {
        AgentProc {
            child: None,
            awaiting_clean: false,
            recent_restarts: Vec::new(),
            last_exit: None,
            rejected: 0,
            first_rejection: None,
            timeouts: 0,
            rejected_in_a_row: 0,
            refused: 0,
            first_refusal: None,
            admitted: false,
        }
    }
}

/// The bridge of the remote agents and its reports (`None`: its stdout closed).
pub(super) struct BridgeProc {
    pub(super) child: Child,
    pub(super) reports: crossbeam_channel::Receiver<Option<swarm_ipc::BridgeReport>>,
}

pub(super) fn describe(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(c), _) if c == swarm_agent::process::EXIT_WORLD_GONE => {
            format!("exit code {c} (the world is gone)")
        }
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("signal {s}"),
        _ => "unknown status".into(),
    }
}

/// `exit code N` (or the signal) without the reading of [`describe`].
pub(super) fn describe_code(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("signal {s}"),
        _ => "unknown status".into(),
    }
}

/// A multi-process run as the supervisor sees it.
pub struct Run<'a> {
    pub(super) cfg: &'a Config,
    pub(super) dir: &'a Path,
    pub(super) run_id: RunId,
    pub(super) opts: &'a Options,
    pub(super) log: EventLog,
    pub(super) started: Instant,
    /// Where the run comes from, found out at its start (for `summary.json`).
    pub(super) provenance: swarm_rundir::Provenance,
    pub(super) sim_t: f64,
    pub(super) restarts: u64,
    pub(super) world_pid: u32,
    pub(super) world_in: Option<ChildStdin>,
    pub(super) agents: Vec<AgentProc>,
    pub(super) stopping: bool,
    /// Every agent has said hello and the run is under way.
    pub(super) joined: bool,
    /// The world process died before the end of the run.
    pub(super) world_died: bool,
    /// Agents that exited because the world is gone (since its last start).
    pub(super) saw_world_gone: u32,
    pub world_restarts: u32,
    /// The bridge of the remote agents, once started.
    pub(super) bridge: Option<BridgeProc>,
    /// The figures the bridge said at its end (`None`: not yet, or it never did).
    pub(super) bridge_figures: Option<swarm_rundir::remote::Remote>,
    /// Hellos the bridge refused that named no agent of this run.
    pub(super) refused_unnamed: u64,
}

impl Run<'_> {
    /// Writes `what` to `events.log` with the simulated and the wall time.
    pub fn event(&mut self, what: &str) {
        let wall = self.started.elapsed().as_secs_f64();
        swarm_ipc::debug!("t={:.3} wall={wall:.3} {what}", self.sim_t);
        self.log.log(self.sim_t, &format!("wall={wall:.3} {what}"));
    }

    /// Whether the run was asked to stop (SIGINT/SIGTERM or its [`Interrupt`]).
    pub(super) fn interrupted(&self) -> bool {
        self.opts.interrupt.is_set()
    }

    /// The simulated time the world last reported (s).
    pub fn sim_time(&self) -> f64 {
        self.sim_t
    }

    /// The pid of agent `id`'s process, if it is running.
    pub fn agent_pid(&self, id: u32) -> Option<u32> {
        self.agents
            .get(id as usize)
            .and_then(|a| a.child.as_ref())
            .map(|c| c.id())
    }

    pub fn world_pid(&self) -> u32 {
        self.world_pid
    }

    pub fn agents(&self) -> u32 {
        self.cfg.agents
    }

    pub fn run_id(&self) -> &RunId {
        &self.run_id
    }

    pub fn restarts(&self) -> u64 {
        self.restarts
    }

    /// Asks the world for a `Health` message.
    pub fn request_health(&mut self) {
        self.tell_world(&ToWorld::Sample);
    }

    /// Sends `signal` to agent `id`'s process group (an external program's children
    /// too); false if it is not running.
    pub fn signal_agent(&self, id: u32, signal: swarm_ipc::sys::Signal) -> bool {
        match self.agent_pid(id) {
            // The group of our own unreaped child (its pid is its pgid).
            Some(pid) => swarm_ipc::sys::signal_group(pid, signal).is_ok(),
            None => false,
        }
    }

    /// Whether agent `id` runs on another machine (`--remote`).
    pub(super) fn is_remote(&self, id: u32) -> bool {
        self.opts.remote.as_ref().is_some_and(|r| r.has(id))
    }

    /// "agent 3" for our agents, "agent 3 (`python3 my_agent.py`)" for an external one,
    /// "agent 3 (remote)" for one on another machine.
    pub(super) fn agent_name(&self, id: u32) -> String {
        match self.opts.agent_cmds.for_agent(id) {
            Some(cmd) => format!("agent {id} (`{cmd}`)"),
            None if self.is_remote(id) => format!("agent {id} (remote)"),
            None => format!("agent {id}"),
        }
    }

    /// What the user must hear of an external or a remote agent (its rejections, deaths,
    /// silences): on stderr as well as in `events.log`. Our agents' show in `events.log` only.
    pub(super) fn tell_user(&mut self, id: u32, what: &str) {
        if self.opts.agent_cmds.for_agent(id).is_some() || self.is_remote(id) {
            swarm_ipc::eline!("swarm: {}: {what}", self.agent_name(id));
        }
    }

    pub(super) fn tell_world(&mut self, m: &ToWorld) {
        if let Some(w) = self.world_in.as_mut() {
            if writeln!(w, "{}", m.to_line())
                .and_then(|_| w.flush())
                .is_err()
            {
                self.world_in = None;
            }
        }
    }
}
