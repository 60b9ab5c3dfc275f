//! The faults of a soak: SIGKILL or SIGSTOP/SIGCONT of random agents every so often, a
//! SIGKILL of the world once, busy competitors on every core (the hidden `swarm hog`
//! role); each logged in `events.log` with its recovery (the agent, or a restarted
//! world, flying again).
//! Not for: the health samples (see `probe`) or judging recoveries (see `verdict`).

use super::args::SoakArgs;
use super::probe::FaultCounts;
use crate::error::Result;
use anyhow::anyhow;
use rand::RngExt;
use serde::Serialize;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};
use swarm_ipc as ipc;
use swarm_ipc::sys;
use swarm_launch as launch;
use swarm_launch::Run;
use swarm_model::rng::{stream, SimRng, Stream};
use swarm_model::Config;

/// No fault is injected this close to the end, so every recovery can be judged.
const QUIET_END: Duration = Duration::from_secs(3);

/// An injected SIGKILL of an agent and when it flew again.
#[derive(Debug, Clone, Serialize)]
pub struct Kill {
    pub agent: u32,
    pub at_s: f64,
    pub recovered_after_s: Option<f64>,
}

/// An injected SIGSTOP/SIGCONT of an agent.
#[derive(Debug, Clone, Serialize)]
pub struct Stall {
    pub agent: u32,
    pub at_s: f64,
    /// Whether the world put it on failsafe while it was stopped.
    pub timed_out: bool,
    /// From SIGCONT until it flew under its own controller again.
    pub recovered_after_s: Option<f64>,
    #[serde(skip)]
    pid: u32,
    #[serde(skip)]
    resume_at: Instant,
    #[serde(skip)]
    resumed_at: Option<Instant>,
}

/// The fault schedule of one soak, and what became of each fault.
pub(super) struct Faults {
    kill_every: Option<Duration>,
    stall_every: Option<Duration>,
    stall_for: Duration,
    world_kill_at: Option<Duration>,
    /// Wall duration of the run.
    wall: Duration,
    rng: SimRng,
    next_kill: Duration,
    next_stall: Duration,
    pub(super) kills: Vec<Kill>,
    pub(super) stalls: Vec<Stall>,
    kill_started: Vec<Option<Instant>>,
    pub(super) world_killed_at: Option<f64>,
    /// When the world was killed, and how long until a restarted world flew again.
    world_killed: Option<Instant>,
    pub(super) world_recovered_after_s: Option<f64>,
}

impl Faults {
    /// The schedule of `args` for a run of `cfg` (random victims from the run's own
    /// fault stream).
    pub(super) fn new(args: &SoakArgs, cfg: &Config) -> Faults {
        let d = |s: f64| Duration::from_secs_f64(s);
        Faults {
            kill_every: args.kill_every.map(d),
            stall_every: args.stall_every.map(d),
            stall_for: d(args.stall_for),
            world_kill_at: args.world_kill_at.map(d),
            wall: d(cfg.duration / cfg.clock.speed),
            rng: stream(cfg.seed, Stream::Faults, 0),
            next_kill: args.kill_every.map(d).unwrap_or(Duration::MAX),
            next_stall: args.stall_every.map(d).unwrap_or(Duration::MAX),
            kills: Vec::new(),
            stalls: Vec::new(),
            kill_started: vec![None; cfg.agents as usize],
            world_killed_at: None,
            world_killed: None,
            world_recovered_after_s: None,
        }
    }

    /// The faults so far, for the progress line.
    pub(super) fn counts(&self) -> FaultCounts {
        FaultCounts {
            kills: self.kills.len(),
            kills_back: self
                .kills
                .iter()
                .filter(|k| k.recovered_after_s.is_some())
                .count(),
            stalls: self.stalls.len(),
        }
    }

    /// A random agent that is running and neither stalled nor recovering from a fault.
    fn victim(&mut self, run: &Run<'_>) -> Option<(u32, u32)> {
        let busy = |id: u32| {
            self.kill_started[id as usize].is_some()
                || self
                    .stalls
                    .iter()
                    .any(|s| s.agent == id && s.recovered_after_s.is_none())
        };
        let free: Vec<(u32, u32)> = (0..run.agents())
            .filter(|&id| !busy(id))
            .filter_map(|id| run.agent_pid(id).map(|p| (id, p)))
            .collect();
        if free.is_empty() {
            return None;
        }
        Some(free[self.rng.random_range(0..free.len())])
    }

    /// Injects the faults due `now` (wall time since the run began) and sends SIGCONT
    /// to the stalled agents whose time is up.
    pub(super) fn inject(&mut self, run: &mut Run<'_>, now: Duration) {
        // No agent fault close before the end or the world's death: each is judged alone.
        let world_kill_near = self
            .world_kill_at
            .is_some_and(|at| now + self.stall_for + QUIET_END >= at && now <= at + QUIET_END);
        let quiet_end = now + QUIET_END >= self.wall || world_kill_near;
        if now >= self.next_kill {
            self.next_kill += self.kill_every.unwrap_or(Duration::MAX);
            if !quiet_end {
                if let Some((id, pid)) = self.victim(run) {
                    signal_group(pid, sys::SIGKILL);
                    run.event(&format!("fault: SIGKILL agent {id} pid={pid}"));
                    self.kill_started[id as usize] = Some(Instant::now());
                    self.kills.push(Kill {
                        agent: id,
                        at_s: now.as_secs_f64(),
                        recovered_after_s: None,
                    });
                }
            }
        }
        if now >= self.next_stall {
            self.next_stall += self.stall_every.unwrap_or(Duration::MAX);
            if now + self.stall_for + QUIET_END < self.wall && !world_kill_near {
                if let Some((id, pid)) = self.victim(run) {
                    signal_group(pid, sys::SIGSTOP);
                    run.event(&format!(
                        "fault: SIGSTOP agent {id} pid={pid} for {:.1} s",
                        self.stall_for.as_secs_f64()
                    ));
                    self.stalls.push(Stall {
                        agent: id,
                        at_s: now.as_secs_f64(),
                        timed_out: false,
                        recovered_after_s: None,
                        pid,
                        resume_at: Instant::now() + self.stall_for,
                        resumed_at: None,
                    });
                }
            }
        }
        let mut resumed = Vec::new();
        for s in &mut self.stalls {
            if s.resumed_at.is_none() && Instant::now() >= s.resume_at {
                signal_group(s.pid, sys::SIGCONT);
                s.resumed_at = Some(Instant::now());
                resumed.push((s.agent, s.timed_out));
                if !s.timed_out {
                    // It never missed its deadline for long: it flew on all along.
                    s.recovered_after_s = Some(0.0);
                }
            }
        }
        for (id, timed_out) in resumed {
            run.event(&format!(
                "fault end: SIGCONT agent {id}{}",
                if timed_out {
                    " (it timed out: waiting for it to rejoin)"
                } else {
                    " (it never timed out)"
                }
            ));
        }
        if let Some(at) = self.world_kill_at {
            if now >= at && self.world_killed_at.is_none() {
                let pid = run.world_pid();
                // A child of this process.
                let _ = sys::signal_process(pid, sys::SIGKILL);
                self.world_killed_at = Some(now.as_secs_f64());
                self.world_killed = Some(Instant::now());
                run.event(&format!("fault: SIGKILL world pid={pid}"));
            }
        }
    }

    /// Resumes every stalled agent (at the end, so that none stays stopped).
    pub(super) fn resume_all(&mut self) {
        for s in &mut self.stalls {
            if s.resumed_at.is_none() {
                // A reaped pid is harmless within the instant between its exit and the
                // end of the soak.
                signal_group(s.pid, sys::SIGCONT);
                s.resumed_at = Some(Instant::now());
            }
        }
    }

    /// Once a killed world has been restarted and every agent has joined it again:
    /// logs its recovery.
    pub(super) fn check_world_back(&mut self, run: &mut Run<'_>) {
        if let (Some(at), None, true) = (
            self.world_killed,
            self.world_recovered_after_s,
            run.world_restarts > 0,
        ) {
            let after = at.elapsed().as_secs_f64();
            self.world_recovered_after_s = Some(after);
            run.event(&format!(
                "recovery: a restarted world and all {} agents flying again {after:.3} s after the world's SIGKILL",
                run.agents()
            ));
        }
    }

    /// `agent` flies under its own controller again: the recovery of its kill or stall.
    pub(super) fn on_rejoined(&mut self, run: &mut Run<'_>, agent: u32) {
        let id = agent as usize;
        if let Some(at) = self.kill_started.get_mut(id).and_then(|k| k.take()) {
            let after = at.elapsed().as_secs_f64();
            if let Some(k) = self.kills.iter_mut().rev().find(|k| k.agent == agent) {
                k.recovered_after_s = Some(after);
            }
            run.event(&format!(
                "recovery: agent {agent} flying again {after:.3} s after its SIGKILL"
            ));
        }
        if let Some(s) = self
            .stalls
            .iter_mut()
            .rev()
            .find(|s| s.agent == agent && s.recovered_after_s.is_none())
        {
            if let Some(at) = s.resumed_at {
                let after = at.elapsed().as_secs_f64();
                s.recovered_after_s = Some(after);
                run.event(&format!(
                    "recovery: agent {agent} flying again {after:.3} s after its SIGCONT"
                ));
            }
        }
    }

    /// The world put `agent` on failsafe: a stalled agent timed out.
    pub(super) fn on_timeout(&mut self, agent: u32) {
        if let Some(s) = self
            .stalls
            .iter_mut()
            .rev()
            .find(|s| s.agent == agent && s.resumed_at.is_none())
        {
            s.timed_out = true;
        }
    }
}

/// Busy processes competing for every core: the hidden `swarm hog` role.
pub(super) fn start_hogs(run_log: &mut Vec<String>) -> Result<Vec<Child>> {
    let n = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    let mut hogs = Vec::new();
    for _ in 0..n {
        let c = launch::role(None, &["hog".to_string()])?
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .map_err(|e| anyhow!("cannot start a hog process: {e}"))?;
        run_log.push(format!("fault: hog process pid={} (busy loop)", c.id()));
        hogs.push(c);
    }
    Ok(hogs)
}

/// The hidden `swarm hog` role: spins until its parent dies or it is killed.
pub fn hog() -> ! {
    ipc::die_with_parent();
    let mut x: u64 = 1;
    loop {
        x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
    }
}

/// Signals the process group of agent process `pid` (it leads its own group): an external
/// agent program's children share its fault.
fn signal_group(pid: u32, signal: sys::Signal) {
    // The group of a child of this process; a failure (it just ended) is harmless.
    let _ = sys::signal_group(pid, signal);
}
