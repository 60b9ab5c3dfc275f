//! Watching one life of a world process: waiting for its services, starting the agents,
//! then the supervision loop (Ctrl-C, exited agents, the world's reports, its death)
//! with the [`Watch`] hook that `swarm soak` samples and injects faults through.
//! Not for: the restart policies (see `restart`) or stopping processes (see `teardown`).

use super::run::{describe, Run};
use super::setup::WorldProc;
use crate::error::{LaunchError, Result};
use crossbeam_channel::RecvTimeoutError;
use std::time::{Duration, Instant};
use swarm_world::WorldReport;
use swarm_world::{ToSupervisor, ToWorld};

/// Something that watches a run as it goes and may act on it: `swarm soak` samples the
/// run's health and injects faults through this. Called from the supervision loop, so
/// it must not block.
pub trait Watch {
    /// Called about every 20 ms once every agent has joined.
    fn tick(&mut self, run: &mut Run<'_>);
    /// Every message of the world, after the supervisor has handled it.
    fn on_world(&mut self, run: &mut Run<'_>, m: &ToSupervisor);
}

/// One life of the world process: its services, the agents, then the supervision loop.
/// Returns the world's report and whether the run was interrupted.
pub(super) fn supervise(
    run: &mut Run<'_>,
    world: &mut WorldProc,
    watch: &mut Option<&mut dyn Watch>,
) -> Result<(WorldReport, bool)> {
    // 1. The world creates the services; our agents start as soon as theirs exist, so
    //    that their start-up overlaps the world's work on the other core.
    let mut spawned = vec![false; run.cfg.agents as usize];
    if let Err(e) = await_ready(run, world, &mut spawned) {
        // The agents started so far would only see the world vanish (a world still
        // creating services reads no stop order): they are stopped first, quietly.
        run.stop_agents(Duration::from_millis(300));
        return Err(e);
    }
    // 2. The other agents: external programs are started once every service exists,
    //    as docs/AGENT_PROTOCOL.md promises them; so is the bridge of the remote ones.
    spawn_up_to(run, &mut spawned, run.cfg.agents, true)?;
    run.start_bridge()?;
    // 3. Watch.
    watch_until_done(run, world, watch)
}

/// Starts the agents below `upto` not started yet; external programs only when `all`.
fn spawn_up_to(run: &mut Run<'_>, spawned: &mut [bool], upto: u32, all: bool) -> Result<()> {
    for id in 0..upto.min(spawned.len() as u32) {
        let ours = run.opts.agent_cmds.for_agent(id).is_none();
        if run.is_remote(id) {
            // Started on its own machine by its user; the bridge stands in for it here.
            spawned[id as usize] = true;
        }
        if !spawned[id as usize] && (all || ours) {
            spawned[id as usize] = true;
            run.spawn_agent(id)?;
        }
    }
    Ok(())
}

/// Waits (up to 60 s) for the world to say it has created the run's services, starting
/// our agents whose services it reports created on the way.
fn await_ready(run: &mut Run<'_>, world: &mut WorldProc, spawned: &mut [bool]) -> Result<()> {
    let ready_by = Instant::now() + Duration::from_secs(60);
    loop {
        // Checked at every message too: the world reports its progress often.
        if run.interrupted() {
            return Err(LaunchError::Interrupted);
        }
        if Instant::now() > ready_by {
            return Err(LaunchError::WorldNotReady);
        }
        match world.from.recv_timeout(Duration::from_millis(50)) {
            Ok(Some(ToSupervisor::Ready)) => return Ok(()),
            Ok(Some(ToSupervisor::Created { agents })) => {
                spawn_up_to(run, spawned, agents, false)?;
            }
            Ok(Some(m)) => {
                run.on_world(m)?;
            }
            Ok(None) | Err(RecvTimeoutError::Disconnected) => {
                let s = world.child.wait().map(describe).unwrap_or_default();
                return Err(LaunchError::WorldEndedEarly { how: s });
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
    }
}

/// The supervision loop, until the world's final report, its death or an interrupt.
fn watch_until_done(
    run: &mut Run<'_>,
    world: &mut WorldProc,
    watch: &mut Option<&mut dyn Watch>,
) -> Result<(WorldReport, bool)> {
    let mut interrupted = false;
    let mut stop_sent_at: Option<Instant> = None;
    loop {
        if run.interrupted() && stop_sent_at.is_none() {
            interrupted = true;
            run.event("interrupted: stopping the run");
            // From now on exits are expected: neither reported to the world nor restarted.
            run.stopping = true;
            run.tell_world(&ToWorld::Stop);
            stop_sent_at = Some(Instant::now());
        }
        if let Some(at) = stop_sent_at {
            if at.elapsed() > Duration::from_millis(1200) {
                return Err(LaunchError::Interrupted);
            }
        }
        run.reap_agents();
        run.watch_bridge()?;
        if run.joined && stop_sent_at.is_none() {
            if let Some(w) = watch.as_deref_mut() {
                w.tick(run);
            }
        }
        match world.from.recv_timeout(Duration::from_millis(20)) {
            Ok(Some(ToSupervisor::Joined { wall_s })) => {
                run.joined = true;
                run.event(&format!(
                    "all {} agents joined in {wall_s:.2} s",
                    run.cfg.agents
                ));
            }
            Ok(Some(m)) => {
                let seen = watch.is_some().then(|| m.clone());
                let done = run.on_world(m)?;
                if let (Some(w), Some(m)) = (watch.as_deref_mut(), seen) {
                    w.on_world(run, &m);
                }
                if let Some(report) = done {
                    let stopped = interrupted || report.status == "interrupted";
                    return Ok((report, stopped));
                }
            }
            Ok(None) | Err(RecvTimeoutError::Disconnected) => {
                let s = world.child.wait().map(describe).unwrap_or_default();
                if stop_sent_at.is_some() {
                    // Stopped before the run began (Ctrl-C while agents were joining).
                    return Err(LaunchError::Interrupted);
                }
                run.event(&format!("process exit world {s} before the end of the run"));
                run.world_died = true;
                run.await_orphans(Duration::from_millis(2500));
                return Err(LaunchError::WorldDied {
                    how: s,
                    dir: run.dir.to_path_buf(),
                });
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
    }
}

impl Run<'_> {
    /// Reaps agents that exited: logs them and asks the world to put them down.
    fn reap_agents(&mut self) {
        for id in 0..self.agents.len() as u32 {
            let status = match self.agents[id as usize]
                .child
                .as_mut()
                .map(|c| c.try_wait())
            {
                Some(Ok(Some(s))) => s,
                _ => continue,
            };
            let how = describe(status);
            if status.code() == Some(swarm_agent::process::EXIT_WORLD_GONE) {
                self.saw_world_gone += 1;
            }
            let a = &mut self.agents[id as usize];
            a.child = None;
            a.last_exit = Some(how.clone());
            if self.stopping {
                continue;
            }
            self.event(&format!("process exit agent {id} {how}"));
            if !status.success() {
                self.tell_user(id, &format!("exited ({how})"));
            }
            self.agents[id as usize].awaiting_clean = true;
            self.tell_world(&ToWorld::Down { agent: id });
        }
    }

    /// Handles one message of the world; returns its final report when it is one.
    fn on_world(&mut self, m: ToSupervisor) -> Result<Option<WorldReport>> {
        match m {
            ToSupervisor::Progress { t } => self.sim_t = t,
            ToSupervisor::AgentTimeout { agent, t } => {
                self.sim_t = t;
                self.event(&format!("agent {agent} timed out: robot on failsafe hover"));
                let a = &mut self.agents[agent as usize];
                a.timeouts += 1;
                if a.timeouts == 1 {
                    self.tell_user(
                        agent,
                        &format!(
                            "sent no valid command for clock.agent_timeout = {} s: robot on failsafe hover until it says hello again (the first time; the others are in events.log)",
                            self.cfg.clock.agent_timeout
                        ),
                    );
                }
            }
            ToSupervisor::Cleaned {
                agent,
                t,
                removed_nodes,
            } => {
                self.sim_t = t;
                self.event(&format!("world put agent {agent} down (failsafe hover), removed {removed_nodes} dead node(s)"));
                self.restart_agent(agent)?;
            }
            ToSupervisor::Rejoined { agent, t } => {
                self.sim_t = t;
                self.event(&format!("agent {agent} rejoined: robot flies on"));
            }
            ToSupervisor::Rejected { agent, t, reason } => {
                self.sim_t = t;
                self.event(&format!("rejected command from agent {agent}: {reason}"));
                let a = &mut self.agents[agent as usize];
                a.rejected += 1;
                if a.first_rejection.is_none() {
                    a.first_rejection = Some(reason.clone());
                    self.tell_user(agent, &format!("the world rejected its command: {reason} (the first; the others are in events.log)"));
                }
            }
            ToSupervisor::RejectedInARow { agent, t, count } => {
                self.sim_t = t;
                let what = format!("the world rejected {count} of its commands in a row: robot on failsafe hover, no longer waited for, until it says hello again");
                self.event(&format!("agent {agent}: {what}"));
                let a = &mut self.agents[agent as usize];
                a.rejected_in_a_row += 1;
                if a.rejected_in_a_row == 1 {
                    self.tell_user(
                        agent,
                        &format!("{what} (the first time; the others are in events.log)"),
                    );
                }
            }
            ToSupervisor::Done { report } => {
                self.sim_t = report.sim_s;
                return Ok(Some(*report));
            }
            ToSupervisor::Failed { message } => {
                return Err(LaunchError::WorldFailed(message));
            }
            ToSupervisor::JoinTimeout { missing, waited_s } => {
                let list: Vec<String> = missing.iter().take(20).map(|i| i.to_string()).collect();
                let more = if missing.len() > 20 {
                    format!(" and {} more", missing.len() - 20)
                } else {
                    String::new()
                };
                self.event(&format!(
                    "join timeout after {waited_s:.1} s; missing agents {}{more}",
                    list.join(",")
                ));
                let why: Vec<String> = missing
                    .iter()
                    .take(20)
                    .map(|&id| format!("{}: {}", self.agent_name(id), self.why_not_joined(id)))
                    .collect();
                return Err(LaunchError::NotJoined {
                    missing: missing.len(),
                    agents: self.cfg.agents,
                    waited_s,
                    ids: format!("{}{more}", list.join(", ")),
                    why: why.join("\n  "),
                });
            }
            ToSupervisor::Created { .. }
            | ToSupervisor::Ready
            | ToSupervisor::Joined { .. }
            | ToSupervisor::Health { .. } => {}
        }
        Ok(None)
    }
}

impl Run<'_> {
    /// Why agent `id` is not flying at the join timeout, from what the supervisor saw.
    fn why_not_joined(&self, id: u32) -> String {
        let a = &self.agents[id as usize];
        if self.is_remote(id) {
            return self.why_remote_not_joined(id);
        }
        let process = match (&a.child, &a.last_exit) {
            (Some(_), _) => "its process is running".to_string(),
            (None, Some(e)) => format!("its process ended ({e})"),
            (None, None) => "no process".to_string(),
        };
        match &a.first_rejection {
            // The world reports only the first rejections of each agent: a count of
            // reports, not of rejections.
            Some(r) => format!(
                "{process}; the world rejected its commands ({} reported), the first: {r}",
                a.rejected
            ),
            None => format!("{process} but never said hello (no command arrived)"),
        }
    }
}
