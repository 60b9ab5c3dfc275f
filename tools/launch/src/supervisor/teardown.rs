//! Tearing a run down: whatever happened, the world and every agent stop (the world
//! first, given time to write its last records; agents by SIGTERM, then SIGKILL, each to its process group), the
//! bridge of the remote agents last (its figures waited for), the run's shared memory
//! goes, and `summary.json` is written from the world's report (and the bridge's figures).
//! Not for: deciding that the run is over (see `watch`).

use super::run::{describe, describe_code, Run};
use super::setup::WorldProc;
use crate::error::Result;
use crate::run_files::Summary;
use std::time::{Duration, Instant};
use swarm_ipc as ipc;
use swarm_world::WorldReport;

impl Run<'_> {
    /// Forgets the agent processes that have exited (without reporting them) and returns
    /// the ids of those still running.
    fn still_running(&mut self) -> Vec<usize> {
        let mut left = Vec::new();
        for (id, a) in self.agents.iter_mut().enumerate() {
            if let Some(c) = a.child.as_mut() {
                match c.try_wait() {
                    Ok(Some(_)) | Err(_) => a.child = None,
                    Ok(None) => left.push(id),
                }
            }
        }
        left
    }

    /// Forgets the agent processes that have exited, logging those that exited because
    /// the world is gone, and returns the ids of those still running.
    fn orphans_running(&mut self) -> Vec<usize> {
        let mut left = Vec::new();
        for id in 0..self.agents.len() {
            let Some(c) = self.agents[id].child.as_mut() else {
                continue;
            };
            match c.try_wait() {
                Ok(None) => left.push(id),
                Ok(Some(s)) => {
                    self.agents[id].child = None;
                    if s.code() == Some(swarm_agent::process::EXIT_WORLD_GONE) {
                        self.saw_world_gone += 1;
                        let pid = self.world_pid;
                        self.event(&format!(
                            "process exit agent {id} {}: the world (pid {pid}) is gone",
                            describe_code(s)
                        ));
                    }
                }
                Err(_) => self.agents[id].child = None,
            }
        }
        left
    }

    /// After the world died: the agents notice by themselves (they watch its pid) and
    /// exit. Waits up to `limit` for that and logs how long it took, or who was left;
    /// says once on stderr how many agents noticed (each one's exit is in
    /// `events.log`, its own line at `-v`).
    pub(super) fn await_orphans(&mut self, limit: Duration) {
        self.stopping = true;
        let since = Instant::now();
        loop {
            let left = self.orphans_running();
            if left.is_empty() {
                let s = since.elapsed().as_secs_f64();
                self.event(&format!(
                    "every agent exited by itself {s:.2} s after the world died"
                ));
                self.say_world_gone();
                return;
            }
            if since.elapsed() >= limit {
                let ids: Vec<String> = left.iter().take(20).map(|i| i.to_string()).collect();
                self.event(&format!(
                    "{} agent(s) still running {:.1} s after the world died (agents {}): stopping them",
                    left.len(),
                    limit.as_secs_f64(),
                    ids.join(",")
                ));
                self.say_world_gone();
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// The one line on stderr for the agents that noticed the world's death.
    fn say_world_gone(&mut self) {
        let n = std::mem::take(&mut self.saw_world_gone);
        if n > 0 {
            swarm_ipc::eline!(
                "swarm: the world (pid {}) is gone: {n} of {} agents noticed and exited (each in {})",
                self.world_pid,
                self.cfg.agents,
                swarm_rundir::files::EVENTS
            );
        }
    }

    /// Stops every agent still running: SIGTERM, then SIGKILL after `grace`.
    pub(super) fn stop_agents(&mut self, grace: Duration) {
        self.stopping = true;
        for id in 0..self.agents.len() as u32 {
            self.signal_agent(id, swarm_ipc::sys::SIGTERM);
        }
        let until = Instant::now() + grace;
        loop {
            if self.still_running().is_empty() {
                return;
            }
            if Instant::now() >= until {
                for id in 0..self.agents.len() as u32 {
                    self.signal_agent(id, swarm_ipc::sys::SIGKILL);
                }
                for a in &mut self.agents {
                    if let Some(mut c) = a.child.take() {
                        let _ = c.wait();
                    }
                }
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Stops every process of the run and removes its shared memory: the world's control
    /// line closes and it gets 1.5 s to end by itself, then the agents get 0.3 s.
    pub(super) fn tear_down(&mut self, world: &mut WorldProc) {
        self.stopping = true;
        self.world_in = None;
        let world_grace = Instant::now() + Duration::from_millis(1500);
        loop {
            match world.child.try_wait() {
                Ok(Some(s)) => {
                    self.event(&format!("process exit world {}", describe(s)));
                    break;
                }
                Ok(None) if Instant::now() < world_grace => {
                    std::thread::sleep(Duration::from_millis(10))
                }
                _ => {
                    let _ = world.child.kill();
                    let _ = world.child.wait();
                    self.event("process exit world (killed)");
                    break;
                }
            }
        }
        self.stop_agents(Duration::from_millis(300));
        // The bridge ends within a poll (200 ms) of SIGTERM and says its figures first;
        // a loaded machine gets time for that.
        self.stop_bridge(Duration::from_secs(2));
        match ipc::remove_run_files(&ipc::files_of(&self.run_id)) {
            Ok(_) => {}
            Err(e) => {
                swarm_ipc::eline!(
                    "swarm: could not remove the run's iceoryx2 files: {e} (run `swarm clean`)"
                )
            }
        }
    }

    /// The end of a torn-down run: `summary.json` from the world's report, the last
    /// event, and the outcome (the summary and whether the run was interrupted, or why
    /// there is no summary).
    pub(super) fn summarise(
        &mut self,
        result: Result<(WorldReport, bool)>,
    ) -> Result<(Summary, bool)> {
        let (report, interrupted) = result?;
        let engine = self.cfg.clock.mode.name();
        let mut summary = report.summary(self.cfg, engine, self.restarts);
        summary.world_restarts = self.world_restarts;
        summary.provenance = Some(self.provenance.clone());
        summary.remote = self.remote_summary();
        summary.write(self.dir)?;
        self.event(&format!("run {}", report.status));
        Ok((summary, interrupted))
    }
}
