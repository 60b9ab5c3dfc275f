//! The supervisor of a multi-process run: spawns the world and N agent processes,
//! relays agent deaths to the world and restarts agents, writes `events.log` and
//! `summary.json`, stops everything on Ctrl-C, and removes the run's shared memory.
//!
//! It holds no iceoryx2 resource itself, so no iceoryx2 file descriptor leaks into the
//! processes it spawns (every child also closes inherited descriptors before exec).
//! Not for: the robots' traffic, which never passes through here.

use super::role::role;
use crate::error::{Result, SwarmError};
use crate::rundir::EventLog;
use crate::rundir::Summary;
use crate::signals;
use anyhow::anyhow;
use crossbeam_channel::{unbounded, Receiver, RecvTimeoutError};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Child, ChildStdin, ExitStatus, Stdio};
use std::time::{Duration, Instant};
use swarm_common::config::{ClockMode, Config};
use swarm_common::ipc::{self, RunId};
use swarm_world::control::{ToSupervisor, ToWorld};
use swarm_world::report::WorldReport;

/// Options of a multi-process run beyond the configuration.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Restart agents that die.
    pub restart: bool,
    /// Agent ids started with `--hostile` (they send malformed commands too).
    pub hostile: Vec<u32>,
    /// Print progress and the summary.
    pub quiet: bool,
    /// When the world dies, restart it (and every agent) from the last resume point
    /// instead of stopping the run.
    pub world_restart: bool,
}

/// A world restarted this often in one run is not restarted again.
const MAX_WORLD_RESTARTS: u32 = 3;

/// Something that watches a run as it goes and may act on it: `swarm soak` samples the
/// run's health and injects faults through this. Called from the supervision loop, so
/// it must not block.
pub trait Watch {
    /// Called about every 20 ms once every agent has joined.
    fn tick(&mut self, run: &mut Run<'_>);
    /// Every message of the world, after the supervisor has handled it.
    fn on_world(&mut self, run: &mut Run<'_>, m: &ToSupervisor);
}

/// Removes the files of this namespace's runs whose supervisor is dead; returns how
/// many runs were removed.
pub fn clean_stale(namespace: &str) -> std::io::Result<(usize, usize)> {
    let mut runs = 0;
    let mut files = 0;
    for r in ipc::find_runs(namespace) {
        files += ipc::remove_run_files(&r)?;
        runs += 1;
    }
    Ok((runs, files))
}

struct AgentProc {
    child: Option<Child>,
    /// Waiting for the world to clean the dead one's resources before a restart.
    awaiting_clean: bool,
    /// Wall times of this agent's recent restarts.
    recent_restarts: Vec<Instant>,
}

/// An agent restarted this often within [`RESTART_WINDOW`] is left on failsafe: it keeps
/// dying at start-up (a limit hit, a broken binary) and restarting it would only spin.
const MAX_RESTARTS_IN_WINDOW: usize = 5;
const RESTART_WINDOW: Duration = Duration::from_secs(10);

fn describe(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("signal {s}"),
        _ => "unknown status".into(),
    }
}

/// A multi-process run as the supervisor sees it.
pub struct Run<'a> {
    cfg: &'a Config,
    dir: &'a Path,
    run_id: RunId,
    opts: &'a Options,
    log: EventLog,
    started: Instant,
    sim_t: f64,
    restarts: u64,
    world_pid: u32,
    world_in: Option<ChildStdin>,
    agents: Vec<AgentProc>,
    stopping: bool,
    /// Every agent has said hello and the run is under way.
    joined: bool,
    /// The world process died before the end of the run.
    world_died: bool,
    pub world_restarts: u32,
}

impl Run<'_> {
    /// Writes `what` to `events.log` with the simulated and the wall time.
    pub fn event(&mut self, what: &str) {
        let wall = self.started.elapsed().as_secs_f64();
        self.log.log(self.sim_t, &format!("wall={wall:.3} {what}"));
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

    /// Whether every agent has joined (again, after a world restart).
    pub fn joined(&self) -> bool {
        self.joined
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

    /// Wall time since the supervisor started the run.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    /// Asks the world for a `Health` message.
    pub fn request_health(&mut self) {
        self.tell_world(&ToWorld::Sample);
    }

    fn tell_world(&mut self, m: &ToWorld) {
        if let Some(w) = self.world_in.as_mut() {
            if writeln!(w, "{}", m.to_line())
                .and_then(|_| w.flush())
                .is_err()
            {
                self.world_in = None;
            }
        }
    }

    fn spawn_agent(&mut self, id: u32) -> Result<()> {
        let mut args = vec![
            "agent".to_string(),
            "--run-dir".into(),
            self.dir.display().to_string(),
            "--run-id".into(),
            self.run_id.0.clone(),
            "--id".into(),
            id.to_string(),
            "--world-pid".into(),
            self.world_pid.to_string(),
        ];
        if self.opts.hostile.contains(&id) {
            args.push("--hostile".into());
        }
        let child = role(&args)?
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| {
                anyhow!("cannot start agent {id}: {e} (process or file-descriptor limit?)")
            })?;
        let pid = child.id();
        let a = &mut self.agents[id as usize];
        a.child = Some(child);
        a.awaiting_clean = false;
        self.event(&format!("process start agent {id} pid={pid}"));
        Ok(())
    }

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
            self.agents[id as usize].child = None;
            if self.stopping {
                continue;
            }
            self.event(&format!("process exit agent {id} {}", describe(status)));
            self.agents[id as usize].awaiting_clean = true;
            self.tell_world(&ToWorld::Down { agent: id });
        }
    }

    fn on_world(&mut self, m: ToSupervisor) -> Result<Option<WorldReport>> {
        match m {
            ToSupervisor::Progress { t } => self.sim_t = t,
            ToSupervisor::AgentTimeout { agent, t } => {
                self.sim_t = t;
                self.event(&format!("agent {agent} timed out: robot on failsafe hover"));
            }
            ToSupervisor::Cleaned {
                agent,
                t,
                removed_nodes,
            } => {
                self.sim_t = t;
                self.event(&format!("world put agent {agent} down (failsafe hover), removed {removed_nodes} dead node(s)"));
                let a = &mut self.agents[agent as usize];
                if a.awaiting_clean && a.child.is_none() && self.opts.restart && !self.stopping {
                    a.recent_restarts.retain(|t| t.elapsed() < RESTART_WINDOW);
                    if a.recent_restarts.len() >= MAX_RESTARTS_IN_WINDOW {
                        a.awaiting_clean = false;
                        if !self.joined {
                            self.event(&format!("agent {agent} died {MAX_RESTARTS_IN_WINDOW} times before the run started"));
                            return Err(SwarmError::Failed(anyhow!(
                                "agent {agent} died {MAX_RESTARTS_IN_WINDOW} times before the run started; see its errors above"
                            )));
                        }
                        self.event(&format!(
                            "agent {agent} died {MAX_RESTARTS_IN_WINDOW} times within {} s: not restarted again, robot stays on failsafe",
                            RESTART_WINDOW.as_secs()
                        ));
                    } else {
                        a.recent_restarts.push(Instant::now());
                        self.restarts += 1;
                        self.event(&format!("restart agent {agent}"));
                        self.spawn_agent(agent)?;
                    }
                }
            }
            ToSupervisor::Rejoined { agent, t } => {
                self.sim_t = t;
                self.event(&format!("agent {agent} rejoined: robot flies on"));
            }
            ToSupervisor::Rejected { agent, t, reason } => {
                self.sim_t = t;
                self.event(&format!("rejected command from agent {agent}: {reason}"));
            }
            ToSupervisor::Done { report } => {
                self.sim_t = report.sim_s;
                return Ok(Some(*report));
            }
            ToSupervisor::Failed { message } => {
                return Err(SwarmError::Failed(anyhow!("the world failed: {message}")));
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
                return Err(SwarmError::Failed(anyhow!(
                    "{} of {} agents did not join within {waited_s:.0} s: agents {}{more}; see their errors above",
                    missing.len(),
                    self.cfg.agents,
                    list.join(", ")
                )));
            }
            ToSupervisor::Ready | ToSupervisor::Joined { .. } | ToSupervisor::Health { .. } => {}
        }
        Ok(None)
    }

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

    /// After the world died: the agents notice by themselves (they watch its pid) and
    /// exit. Waits up to `limit` for that and logs how long it took, or who was left.
    fn await_orphans(&mut self, limit: Duration) {
        self.stopping = true;
        let since = Instant::now();
        loop {
            let left = self.still_running();
            if left.is_empty() {
                let s = since.elapsed().as_secs_f64();
                self.event(&format!(
                    "every agent exited by itself {s:.2} s after the world died"
                ));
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
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Stops every agent still running: SIGTERM, then SIGKILL after `grace`.
    fn stop_agents(&mut self, grace: Duration) {
        self.stopping = true;
        for a in &mut self.agents {
            if let Some(c) = a.child.as_mut() {
                // SAFETY: signalling our own child.
                unsafe { libc::kill(c.id() as libc::pid_t, libc::SIGTERM) };
            }
        }
        let until = Instant::now() + grace;
        loop {
            if self.still_running().is_empty() {
                return;
            }
            if Instant::now() >= until {
                for a in &mut self.agents {
                    if let Some(mut c) = a.child.take() {
                        let _ = c.kill();
                        let _ = c.wait();
                    }
                }
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

fn reader(stdout: std::process::ChildStdout) -> Receiver<Option<ToSupervisor>> {
    let (tx, rx) = unbounded();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            match serde_json::from_str::<ToSupervisor>(&line) {
                Ok(m) => {
                    if tx.send(Some(m)).is_err() {
                        return;
                    }
                }
                Err(e) => eprintln!("swarm: ignoring a bad line from the world {line:?}: {e}"),
            }
        }
        let _ = tx.send(None);
    });
    rx
}

/// Runs an experiment as processes. `dir` holds `config.toml` already.
pub fn run(cfg: &Config, dir: &Path, opts: &Options) -> Result<Summary> {
    run_watched(cfg, dir, opts, None)
}

/// Ignores SIGPIPE while it lives and restores the previous disposition after. The
/// supervisor writes to its world's stdin; a world that has just exited must show as a
/// failed write (handled by `tell_world`), not kill the supervisor, whatever the command
/// chose for its own stdout (user commands take SIGPIPE's default, see `main.rs`).
struct SigpipeIgnored(libc::sighandler_t);

impl SigpipeIgnored {
    fn new() -> Self {
        // SAFETY: setting a signal's disposition to SIG_IGN.
        SigpipeIgnored(unsafe { libc::signal(libc::SIGPIPE, libc::SIG_IGN) })
    }
}

impl Drop for SigpipeIgnored {
    fn drop(&mut self) {
        if self.0 != libc::SIG_ERR {
            // SAFETY: restoring the disposition `new` replaced.
            unsafe { libc::signal(libc::SIGPIPE, self.0) };
        }
    }
}

/// [`run`] with a [`Watch`] that sees the run as it goes.
pub fn run_watched(
    cfg: &Config,
    dir: &Path,
    opts: &Options,
    mut watch: Option<&mut dyn Watch>,
) -> Result<Summary> {
    let _sigpipe = SigpipeIgnored::new();
    let ns = ipc::namespace().map_err(SwarmError::BadInput)?;
    // Children get an absolute path: they may resolve it from elsewhere.
    let abs =
        std::fs::canonicalize(dir).map_err(|e| anyhow!("cannot resolve {}: {e}", dir.display()))?;
    let dir = abs.as_path();
    let mut log = EventLog::open(dir)?;
    match clean_stale(&ns) {
        Ok((0, _)) => {}
        Ok((runs, files)) => log.log(
            0.0,
            &format!("removed {files} stale iceoryx2 file(s) of {runs} dead run(s)"),
        ),
        Err(e) => eprintln!("swarm: could not remove stale iceoryx2 files: {e}"),
    }
    let _ = ipc::raise_fd_limit();
    let run_id = RunId::new(&ns);
    let (mut world, mut from_world) = spawn_world(dir, &run_id, opts.world_restart, false)?;
    let mut run = Run {
        cfg,
        dir,
        world_pid: world.id(),
        world_in: world.stdin.take(),
        run_id: run_id.clone(),
        opts,
        log,
        started: Instant::now(),
        sim_t: 0.0,
        restarts: 0,
        agents: (0..cfg.agents)
            .map(|_| AgentProc {
                child: None,
                awaiting_clean: false,
                recent_restarts: Vec::new(),
            })
            .collect(),
        stopping: false,
        joined: false,
        world_died: false,
        world_restarts: 0,
    };
    run.event(&format!(
        "process start world pid={} run_id={}",
        run.world_pid, run_id.0
    ));
    let result = loop {
        let r = supervise(&mut run, &mut world, &from_world, &mut watch);
        if !(r.is_err() && run.world_died && opts.world_restart) {
            break r;
        }
        if run.world_restarts >= MAX_WORLD_RESTARTS {
            run.event(&format!(
                "the world died {} times: not restarted again",
                MAX_WORLD_RESTARTS + 1
            ));
            break r;
        }
        let point = match swarm_world::resume::ResumePoint::read(dir) {
            Ok(p) => p,
            Err(e) => {
                run.event(&format!("cannot restart the world: {e}"));
                break r;
            }
        };
        // Every process of the run is gone (the agents exited by themselves, stragglers
        // are stopped now): its shared memory is stale and goes before the new world.
        run.stop_agents(Duration::from_millis(300));
        if let Err(e) = ipc::remove_run_files(&ipc::files_of(&run_id)) {
            run.event(&format!(
                "cannot remove the dead world's shared memory: {e}"
            ));
            break r;
        }
        let (w, rx) = match spawn_world(dir, &run_id, true, true) {
            Ok(x) => x,
            Err(e) => break Err(e),
        };
        world = w;
        from_world = rx;
        run.world_restarts += 1;
        run.world_pid = world.id();
        run.world_in = world.stdin.take();
        run.world_died = false;
        run.stopping = false;
        run.joined = false;
        run.sim_t = point.t;
        for a in &mut run.agents {
            a.awaiting_clean = false;
            a.recent_restarts.clear();
        }
        run.event(&format!(
            "restart world pid={} from the resume point at t={:.3} (restart {} of at most {MAX_WORLD_RESTARTS})",
            run.world_pid, point.t, run.world_restarts
        ));
    };
    // Whatever happened: every child stops, the run's shared memory goes.
    run.stopping = true;
    run.world_in = None;
    let world_grace = Instant::now() + Duration::from_millis(1500);
    loop {
        match world.try_wait() {
            Ok(Some(s)) => {
                run.event(&format!("process exit world {}", describe(s)));
                break;
            }
            Ok(None) if Instant::now() < world_grace => {
                std::thread::sleep(Duration::from_millis(10))
            }
            _ => {
                let _ = world.kill();
                let _ = world.wait();
                run.event("process exit world (killed)");
                break;
            }
        }
    }
    run.stop_agents(Duration::from_millis(300));
    match ipc::remove_run_files(&ipc::files_of(&run_id)) {
        Ok(_) => {}
        Err(e) => {
            eprintln!("swarm: could not remove the run's iceoryx2 files: {e} (run `swarm clean`)")
        }
    }
    let (report, interrupted) = result?;
    let engine = match cfg.clock.mode {
        ClockMode::Lockstep => "lockstep",
        ClockMode::Realtime => "realtime",
    };
    let mut summary = Summary::new(cfg, engine, &report, run.restarts);
    summary.world_restarts = run.world_restarts;
    summary.write(dir)?;
    run.event(&format!("run {}", report.status));
    if interrupted {
        return Err(SwarmError::Interrupted);
    }
    Ok(summary)
}

/// Starts the world role of run `run_id` in `dir`, with its control line.
fn spawn_world(
    dir: &Path,
    run_id: &RunId,
    write_resume: bool,
    resume: bool,
) -> Result<(Child, Receiver<Option<ToSupervisor>>)> {
    let mut args = vec![
        "world".to_string(),
        "--run-dir".into(),
        dir.display().to_string(),
        "--run-id".into(),
        run_id.0.clone(),
    ];
    if write_resume {
        args.push("--write-resume".into());
    }
    if resume {
        args.push("--resume".into());
    }
    let mut world = role(&args)?
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| anyhow!("cannot start the world process: {e}"))?;
    let from_world = reader(world.stdout.take().expect("piped stdout"));
    Ok((world, from_world))
}

/// The supervision loop; returns the world's report and whether the run was interrupted.
fn supervise(
    run: &mut Run<'_>,
    world: &mut Child,
    from_world: &Receiver<Option<ToSupervisor>>,
    watch: &mut Option<&mut dyn Watch>,
) -> Result<(WorldReport, bool)> {
    // 1. The world creates the services.
    let ready_by = Instant::now() + Duration::from_secs(60);
    loop {
        match from_world.recv_timeout(Duration::from_millis(50)) {
            Ok(Some(ToSupervisor::Ready)) => break,
            Ok(Some(m)) => {
                run.on_world(m)?;
            }
            Ok(None) | Err(RecvTimeoutError::Disconnected) => {
                let s = world.wait().map(describe).unwrap_or_default();
                return Err(SwarmError::Failed(anyhow!(
                    "the world process ended before it was ready ({s})"
                )));
            }
            Err(RecvTimeoutError::Timeout) => {
                if Instant::now() > ready_by {
                    return Err(SwarmError::Failed(anyhow!(
                        "the world did not create its services within 60 s"
                    )));
                }
                if signals::interrupted() {
                    return Err(SwarmError::Interrupted);
                }
            }
        }
    }
    // 2. The agents.
    for id in 0..run.cfg.agents {
        run.spawn_agent(id)?;
    }
    // 3. Watch.
    let mut interrupted = false;
    let mut stop_sent_at: Option<Instant> = None;
    loop {
        if signals::interrupted() && stop_sent_at.is_none() {
            interrupted = true;
            run.event("interrupted: stopping the run");
            // From now on exits are expected: neither reported to the world nor restarted.
            run.stopping = true;
            run.tell_world(&ToWorld::Stop);
            stop_sent_at = Some(Instant::now());
        }
        if let Some(at) = stop_sent_at {
            if at.elapsed() > Duration::from_millis(1200) {
                return Err(SwarmError::Interrupted);
            }
        }
        run.reap_agents();
        if run.joined && stop_sent_at.is_none() {
            if let Some(w) = watch.as_deref_mut() {
                w.tick(run);
            }
        }
        match from_world.recv_timeout(Duration::from_millis(20)) {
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
                let s = world.wait().map(describe).unwrap_or_default();
                if stop_sent_at.is_some() {
                    // Stopped before the run began (Ctrl-C while agents were joining).
                    return Err(SwarmError::Interrupted);
                }
                run.event(&format!("process exit world {s} before the end of the run"));
                run.world_died = true;
                run.await_orphans(Duration::from_millis(2500));
                return Err(SwarmError::Failed(anyhow!(
                    "the world process died ({s}); what it recorded so far is in {}",
                    run.dir.display()
                )));
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
    }
}
