//! Setting a run up: the stale shared memory of dead runs goes, the world process starts
//! with its control line (stdin for orders, stdout for reports), and the agent
//! processes start (ours, or the external programs of `--agent-cmd`), each in its own
//! process group.
//! Not for: waiting for the world's services or watching the run (see `watch`).

use super::run::{AgentProc, Options, Run};
use crate::agent_cmd;
use crate::error::{LaunchError, Result};
use crate::role::{role, Program};
use crate::run_files::EventLog;
use crossbeam_channel::{unbounded, Receiver};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::Instant;
use swarm_ipc::sys;
use swarm_ipc::{self as ipc, AgentArgs, RoleArgs, RunId, WorldArgs};
use swarm_model::config::Config;
use swarm_world::ToSupervisor;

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

/// Ignores SIGPIPE while it lives and restores the previous disposition after. The
/// supervisor writes to its world's stdin; a world that has just exited must show as a
/// failed write (handled by `tell_world`), not kill the supervisor, whatever the command
/// chose for its own stdout (user commands take SIGPIPE's default, see `main.rs`).
pub(super) struct SigpipeIgnored(sys::Disposition);

impl SigpipeIgnored {
    pub(super) fn new() -> Self {
        SigpipeIgnored(sys::ignore_signal(sys::SIGPIPE))
    }
}

impl Drop for SigpipeIgnored {
    fn drop(&mut self) {
        sys::restore_signal(sys::SIGPIPE, self.0);
    }
}

/// The world process of a run and the messages of its control line (`None`: it ended).
pub(super) struct WorldProc {
    pub(super) child: Child,
    pub(super) from: Receiver<Option<ToSupervisor>>,
}

/// Sets up a run of `cfg` in `dir` (an absolute path, as its children need) in the
/// iceoryx2 namespace `ns`: opens `events.log`, removes stale runs' files, starts the
/// world and logs it. No agent is started yet.
pub(super) fn set_up<'a>(
    cfg: &'a Config,
    dir: &'a Path,
    opts: &'a Options,
    ns: &str,
) -> Result<(Run<'a>, WorldProc)> {
    let provenance = crate::run_files::provenance::now();
    let mut log = EventLog::open(dir)?;
    match clean_stale(ns) {
        Ok((0, _)) => {}
        Ok((runs, files)) => log.log(
            0.0,
            &format!("removed {files} stale iceoryx2 file(s) of {runs} dead run(s)"),
        ),
        Err(e) => swarm_ipc::eline!("swarm: could not remove stale iceoryx2 files: {e}"),
    }
    let _ = ipc::raise_fd_limit();
    let run_id = RunId::new(ns);
    let program = opts.program.as_ref();
    let mut world = spawn_world(program, dir, &run_id, opts.world_restart, false)?;
    let mut run = Run {
        cfg,
        dir,
        world_pid: world.child.id(),
        world_in: world.child.stdin.take(),
        run_id: run_id.clone(),
        opts,
        log,
        started: Instant::now(),
        provenance,
        sim_t: 0.0,
        restarts: 0,
        agents: (0..cfg.agents).map(|_| AgentProc::new()).collect(),
        stopping: false,
        joined: false,
        world_died: false,
        saw_world_gone: 0,
        world_restarts: 0,
        bridge: None,
        bridge_figures: None,
        refused_unnamed: 0,
    };
    run.event(&format!(
        "process start world pid={} run_id={}",
        run.world_pid, run_id.0
    ));
    Ok((run, world))
}

/// Starts the world role of run `run_id` in `dir`, with its control line (`program`:
/// the executable, `None` this one).
pub(super) fn spawn_world(
    program: Option<&Program>,
    dir: &Path,
    run_id: &RunId,
    write_resume: bool,
    resume: bool,
) -> Result<WorldProc> {
    let args = RoleArgs::World(WorldArgs {
        run_dir: dir.to_path_buf(),
        run_id: run_id.clone(),
        write_resume,
        resume,
    });
    let mut child = role(program, &args.to_argv())?
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(LaunchError::SpawnWorld)?;
    let from = reader(child.stdout.take().expect("piped stdout"));
    Ok(WorldProc { child, from })
}

/// The world's reports, line by line, from a thread; `None` when its stdout closes.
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
                Err(e) => {
                    swarm_ipc::eline!("swarm: ignoring a bad line from the world {line:?}: {e}")
                }
            }
        }
        let _ = tx.send(None);
    });
    rx
}

impl Run<'_> {
    /// Starts agent `id`'s process (again, after a restart).
    pub(super) fn spawn_agent(&mut self, id: u32) -> Result<()> {
        let mut args = AgentArgs {
            run_dir: self.dir.to_path_buf(),
            run_id: self.run_id.clone(),
            id,
            world_pid: self.world_pid,
            hostile: false,
        };
        let external = self.opts.agent_cmds.for_agent(id);
        let mut command = match external {
            Some(cmd) => {
                // Our agent's arguments, without the role.
                let mut c = agent_cmd::external(cmd, &args);
                // What it prints goes where the supervisor's errors go.
                c.stdout(std::io::stderr());
                c
            }
            None => {
                args.hostile = self.opts.hostile.contains(&id);
                let mut c = role(self.opts.program.as_ref(), &RoleArgs::Agent(args).to_argv())?;
                c.stdout(Stdio::null());
                c
            }
        };
        let child = command
            .stdin(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|source| LaunchError::SpawnAgent {
                agent: self.agent_name(id),
                source,
            })?;
        let pid = child.id();
        let what = match external {
            Some(cmd) => format!("process start agent {id} pid={pid} cmd={cmd:?}"),
            None => format!("process start agent {id} pid={pid}"),
        };
        let a = &mut self.agents[id as usize];
        a.child = Some(child);
        a.awaiting_clean = false;
        self.event(&what);
        Ok(())
    }
}
