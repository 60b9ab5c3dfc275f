//! The bridge of the remote agents (`--remote`): started once the world's services
//! exist (the hidden role `swarm bridge`, its own process group like every child), with
//! the line each remote agent is to be started with printed for the user; its reports
//! (`admitted`, `refused`, and at its end its `figures`, `swarm_ipc::BridgeReport`) read
//! from its stdout by a thread; its death during the run a failure of the run, as the
//! world's; stopped at teardown after the world, its figures waited for (a bounded
//! time) and made the `"remote"` object of `summary.json`, with its warnings said.
//! Not for: what the bridge does (see `swarm-remote`).

use super::run::{describe, BridgeProc, Run};
use crate::error::{LaunchError, Result};
use crate::remote_figures;
use crate::role::role;
use crossbeam_channel::{unbounded, Receiver};
use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::{Duration, Instant};
use swarm_ipc::BridgeReport;

impl Run<'_> {
    /// Starts the bridge, if the run has remote agents, and tells the user how to start
    /// each of them.
    pub(super) fn start_bridge(&mut self) -> Result<()> {
        let Some(remote) = self.opts.remote.clone() else {
            return Ok(());
        };
        if self.bridge.is_some() {
            return Ok(());
        }
        let token_file = remote.token_file(self.dir)?;
        let args = remote.bridge_args(self.dir, &self.run_id, self.world_pid, &token_file);
        let mut argv = vec!["bridge".to_string()];
        argv.extend(args.to_argv());
        let mut child = role(self.opts.program.as_ref(), &argv)?
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(LaunchError::SpawnBridge)?;
        let reports = reader(child.stdout.take().expect("piped stdout"));
        let ids: Vec<String> = remote.ids().iter().map(u32::to_string).collect();
        self.event(&format!(
            "process start bridge pid={} listen={} remote agents {}",
            child.id(),
            remote.listen(),
            ids.join(",")
        ));
        self.bridge = Some(BridgeProc { child, reports });
        if !remote.listen().is_loopback() && !remote.listen().is_tls() {
            swarm_ipc::eline!(
                "swarm: warning: listening on {} beyond this machine, without TLS: anyone on the network can read the traffic, and whoever has the token file can fly these robots (for TLS: --listen tls/HOST:PORT and its certificates in --zenoh-config)",
                remote.listen()
            );
        }
        swarm_ipc::eline!(
            "swarm: agent(s) {} run on other machines; start each there (with a copy of the token file), within {} s:",
            ids.join(","),
            swarm_world::process::join_timeout(self.cfg.agents).as_secs_f64()
        );
        for &id in remote.ids() {
            swarm_ipc::eline!("  {}", remote.agent_line(&self.run_id, id, &token_file));
        }
        Ok(())
    }

    /// Takes the bridge's reports and notices its death: an error of the run unless it
    /// ended because the world did (whose own end is handled as such).
    pub(super) fn watch_bridge(&mut self) -> Result<()> {
        let Some(b) = self.bridge.as_mut() else {
            return Ok(());
        };
        let mut reports: Vec<BridgeReport> = b.reports.try_iter().flatten().collect();
        let exited = b.child.try_wait().ok().flatten();
        if exited.is_some() {
            // Its last lines (its figures) may still be in the pipe.
            reports.extend(drain(&b.reports, LAST_LINES));
        }
        for r in reports {
            self.on_bridge(r);
        }
        if let Some(status) = exited {
            let how = describe(status);
            self.bridge = None;
            self.event(&format!("process exit bridge {how}"));
            let world_gone = status.code() == Some(swarm_agent::process::EXIT_WORLD_GONE);
            if !self.stopping && !world_gone {
                return Err(LaunchError::BridgeDied {
                    how,
                    dir: self.dir.to_path_buf(),
                });
            }
        }
        Ok(())
    }

    fn on_bridge(&mut self, r: BridgeReport) {
        match r {
            BridgeReport::Admitted(id) => {
                self.event(&format!("bridge admitted the hello of agent {id}"));
                if let Some(a) = self.agents.get_mut(id as usize) {
                    a.admitted = true;
                }
            }
            BridgeReport::Figures(json) => match serde_json::from_str(&json) {
                Ok(f) => self.bridge_figures = Some(f),
                Err(e) => swarm_ipc::eline!("swarm: ignoring the bridge's figures: {e}"),
            },
            BridgeReport::Refused { agent, reason } => {
                let first = match agent.and_then(|id| self.agents.get_mut(id as usize)) {
                    Some(a) => {
                        a.refused += 1;
                        a.first_refusal.get_or_insert(reason.clone());
                        a.refused == 1
                    }
                    None => {
                        self.refused_unnamed += 1;
                        true
                    }
                };
                let who = agent.map_or("a hello of no agent of this run".to_string(), |id| {
                    format!("a hello for agent {id}")
                });
                self.event(&format!("bridge refused {who}: {reason}"));
                if first {
                    swarm_ipc::eline!(
                        "swarm: the bridge refused {who}: {reason} (the first; the others are counted in {})",
                        swarm_rundir::files::EVENTS
                    );
                }
            }
        }
    }

    /// Why remote agent `id` is not flying at the join timeout.
    pub(super) fn why_remote_not_joined(&self, id: u32) -> String {
        let a = &self.agents[id as usize];
        let listen = self
            .opts
            .remote
            .as_ref()
            .map(|r| r.listen().to_string())
            .unwrap_or_default();
        match (&a.first_refusal, a.admitted) {
            (_, true) => {
                format!("admitted over zenoh on {listen}, but its hello never reached the world")
            }
            (Some(r), false) => format!(
                "the bridge on {listen} refused its hellos ({} refused), the first: {r}",
                a.refused
            ),
            (None, false) => format!("no hello reached the bridge on {listen}"),
        }
    }

    /// Stops the bridge: SIGTERM, then SIGKILL after `grace`; its last reports (its
    /// figures) are waited for up to [`LAST_LINES`] after its exit.
    pub(super) fn stop_bridge(&mut self, grace: Duration) {
        let Some(mut b) = self.bridge.take() else {
            return;
        };
        let _ = swarm_ipc::sys::signal_group(b.child.id(), swarm_ipc::sys::SIGTERM);
        let until = Instant::now() + grace;
        let how = loop {
            match b.child.try_wait() {
                Ok(Some(s)) => break describe(s),
                Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(10)),
                _ => {
                    let _ = b.child.kill();
                    let _ = b.child.wait();
                    break "(killed)".to_string();
                }
            }
        };
        for r in drain(&b.reports, LAST_LINES) {
            self.on_bridge(r);
        }
        self.event(&format!("process exit bridge {how}"));
    }

    /// The `"remote"` object of `summary.json` (`None` without remote agents), its
    /// warnings said on stderr and in `events.log`.
    pub(super) fn remote_summary(&mut self) -> Option<swarm_rundir::remote::Remote> {
        let remote = self.opts.remote.as_ref()?;
        let agents = &self.agents;
        let r = remote_figures::summary(
            self.cfg,
            remote.ids(),
            self.bridge_figures.take(),
            |id| agents.get(id as usize).map_or(0, |a| a.refused),
            self.refused_unnamed,
        );
        for w in &r.warnings {
            swarm_ipc::eline!("swarm: warning: {w}");
            self.event(&format!("warning: {w}"));
        }
        Some(r)
    }
}

/// How long the supervisor waits for the lines a bridge wrote before it exited.
const LAST_LINES: Duration = Duration::from_secs(1);

/// The reports still to come from a bridge that exited, until its stdout closes or
/// `limit` passes.
fn drain(reports: &Receiver<Option<BridgeReport>>, limit: Duration) -> Vec<BridgeReport> {
    let until = Instant::now() + limit;
    let mut out = Vec::new();
    while let Ok(Some(r)) = reports.recv_deadline(until) {
        out.push(r);
    }
    out
}

/// The bridge's reports, line by line, from a thread; `None` when its stdout closes.
fn reader(stdout: std::process::ChildStdout) -> Receiver<Option<BridgeReport>> {
    let (tx, rx) = unbounded();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            match BridgeReport::parse(&line) {
                Some(r) => {
                    if tx.send(Some(r)).is_err() {
                        return;
                    }
                }
                None => swarm_ipc::eline!("swarm: ignoring a bad line from the bridge {line:?}"),
            }
        }
        let _ = tx.send(None);
    });
    rx
}
