//! The restart policies: a dead agent is started again once the world has put it down
//! (unless it keeps dying), and with `--world-restart` a dead world is started again from
//! its last resume point (`resume.json`), with every agent.
//! Not for: noticing the deaths (see `watch`) or the final stop (see `teardown`).

use super::run::Run;
use super::setup::{spawn_world, WorldProc};
use crate::error::{LaunchError, Result};
use std::time::{Duration, Instant};
use swarm_ipc as ipc;

/// An agent restarted this often within [`RESTART_WINDOW`] is left on failsafe: it keeps
/// dying at start-up (a limit hit, a broken binary) and restarting it would only spin.
const MAX_RESTARTS_IN_WINDOW: usize = 5;
const RESTART_WINDOW: Duration = Duration::from_secs(10);

/// A world restarted this often in one run is not restarted again.
const MAX_WORLD_RESTARTS: u32 = 3;

impl Run<'_> {
    /// The world has put `agent` down: restarts its process if it died and restarts are
    /// on. An agent restarted [`MAX_RESTARTS_IN_WINDOW`] times within [`RESTART_WINDOW`]
    /// that dies again (so it died one time more than it was restarted) fails the run
    /// before the run started; after the start it is left on failsafe.
    pub(super) fn restart_agent(&mut self, agent: u32) -> Result<()> {
        let a = &mut self.agents[agent as usize];
        if a.awaiting_clean && a.child.is_none() && self.opts.restart && !self.stopping {
            a.recent_restarts.retain(|t| t.elapsed() < RESTART_WINDOW);
            if a.recent_restarts.len() >= MAX_RESTARTS_IN_WINDOW {
                a.awaiting_clean = false;
                // Its first process and the 5 restarted ones: 6 starts, 6 exits.
                let died = MAX_RESTARTS_IN_WINDOW + 1;
                if !self.joined {
                    let last = a.last_exit.clone().unwrap_or_default();
                    self.event(&format!(
                        "agent {agent} died {died} times ({MAX_RESTARTS_IN_WINDOW} restarts) before the run started"
                    ));
                    return Err(LaunchError::AgentKeepsDying {
                        agent: self.agent_name(agent),
                        times: died,
                        restarts: MAX_RESTARTS_IN_WINDOW,
                        last,
                    });
                }
                let what = format!(
                    "died {died} times ({MAX_RESTARTS_IN_WINDOW} restarts within {} s): not restarted again, robot stays on failsafe",
                    RESTART_WINDOW.as_secs()
                );
                self.event(&format!("agent {agent} {what}"));
                self.tell_user(agent, &what);
            } else {
                a.recent_restarts.push(Instant::now());
                self.restarts += 1;
                self.event(&format!("restart agent {agent}"));
                self.spawn_agent(agent)?;
            }
        }
        Ok(())
    }

    /// The world died: starts a new one from the last resume point, after the dead
    /// one's agents and shared memory are gone. `None` (with the reason in `events.log`)
    /// when it is not restarted: too many restarts, no resume point, or stale shared
    /// memory that cannot be removed.
    pub(super) fn restart_world(&mut self) -> Result<Option<WorldProc>> {
        if self.world_restarts >= MAX_WORLD_RESTARTS {
            self.event(&format!(
                "the world died {} times: not restarted again",
                MAX_WORLD_RESTARTS + 1
            ));
            return Ok(None);
        }
        let point = match swarm_world::ResumePoint::read(self.dir) {
            Ok(p) => p,
            Err(e) => {
                self.event(&format!("cannot restart the world: {}", ipc::chain(&e)));
                return Ok(None);
            }
        };
        // Every process of the run is gone (the agents exited by themselves, stragglers
        // are stopped now): its shared memory is stale and goes before the new world.
        self.stop_agents(Duration::from_millis(300));
        if let Err(e) = ipc::remove_run_files(&ipc::files_of(&self.run_id)) {
            self.event(&format!(
                "cannot remove the dead world's shared memory: {e}"
            ));
            return Ok(None);
        }
        let program = self.opts.program.as_ref();
        let mut world = spawn_world(program, self.dir, &self.run_id, true, true)?;
        self.world_restarts += 1;
        self.world_pid = world.child.id();
        self.world_in = world.child.stdin.take();
        self.world_died = false;
        self.stopping = false;
        self.joined = false;
        self.sim_t = point.t;
        for a in &mut self.agents {
            a.awaiting_clean = false;
            a.recent_restarts.clear();
        }
        self.event(&format!(
            "restart world pid={} from the resume point at t={:.3} (restart {} of at most {MAX_WORLD_RESTARTS})",
            self.world_pid, point.t, self.world_restarts
        ));
        Ok(Some(world))
    }
}
