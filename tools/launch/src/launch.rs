//! [`Launch`]: one run built from a resolved configuration and what it needs beyond it
//! (its [`Mode`], run directory, agent programs, restart options), checked, then run in
//! this thread ([`Launch::run`]) or started on its own ([`Launch::start`], a
//! [`Running`] handle); either way it ends as a [`Finished`] run: its `Summary` and its
//! run directory.
//! Not for: how a run goes (see `engine` and `supervisor`), or a command line (front
//! ends such as `swarm run` parse their own options into a `Launch`).

use crate::agent_cmd::AgentCmds;
use crate::error::{LaunchError, Result};
use crate::interrupt::Interrupt;
use crate::observe::{Observer, Progress};
use crate::remote::RemoteAgents;
use crate::role::Program;
use crate::run_files;
use crate::supervisor::{self, Options, Run, Watch};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use swarm_model::config::ClockMode;
use swarm_model::Config;
use swarm_rundir::Summary;
use swarm_world::ToSupervisor;

/// How a run is executed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// World and agents in this process, in simulated time: the reference engine
    /// (`clock.mode` must be `lockstep`).
    InProcess,
    /// Processes, the world waiting for every due agent (`clock.mode = "lockstep"`): the
    /// same results as in-process, bit for bit.
    Lockstep,
    /// Processes paced to the wall clock (`clock.mode = "realtime"`).
    Realtime,
    /// Processes, each agent on its own timer (`clock.mode = "free"`).
    Free,
}

impl Mode {
    /// The processes mode of a configuration's `clock.mode`.
    pub fn processes(clock: ClockMode) -> Mode {
        match clock {
            ClockMode::Lockstep => Mode::Lockstep,
            ClockMode::Realtime => Mode::Realtime,
            ClockMode::Free => Mode::Free,
        }
    }

    /// The clock mode it runs in; `None` in-process (the configuration's own).
    fn clock(self) -> Option<ClockMode> {
        match self {
            Mode::InProcess => None,
            Mode::Lockstep => Some(ClockMode::Lockstep),
            Mode::Realtime => Some(ClockMode::Realtime),
            Mode::Free => Some(ClockMode::Free),
        }
    }
}

/// A run to be started: its configuration, mode and options.
#[derive(Debug, Clone)]
pub struct Launch {
    cfg: Config,
    mode: Mode,
    out: Option<PathBuf>,
    dir: Option<PathBuf>,
    opts: Options,
}

impl Launch {
    /// A run of `cfg` in `mode` (a processes mode sets `clock.mode`), into a fresh
    /// `runs/<timestamp>-<scenario>`, agents restarted when they die, our agents only.
    pub fn new(mut cfg: Config, mode: Mode) -> Launch {
        if let Some(clock) = mode.clock() {
            cfg.clock.mode = clock;
        }
        Launch {
            cfg,
            mode,
            out: None,
            dir: None,
            opts: Options {
                restart: true,
                ..Options::default()
            },
        }
    }

    /// The run directory (it must not hold a run yet).
    pub fn out(mut self, dir: impl Into<PathBuf>) -> Launch {
        self.out = Some(dir.into());
        self
    }

    /// The agents that run an external program instead of ours.
    pub fn agent_cmds(mut self, cmds: AgentCmds) -> Launch {
        self.opts.agent_cmds = cmds;
        self
    }

    /// Whether agent processes that die are restarted (on by default).
    pub fn restart(mut self, on: bool) -> Launch {
        self.opts.restart = on;
        self
    }

    /// Whether a dead world is restarted (with every agent) from its last resume point
    /// instead of ending the run.
    pub fn world_restart(mut self, on: bool) -> Launch {
        self.opts.world_restart = on;
        self
    }

    /// (testing) Agents started as hostile processes that also send malformed commands
    /// (multi-process runs; ignored in-process).
    pub fn hostile(mut self, ids: Vec<u32>) -> Launch {
        self.opts.hostile = ids;
        self
    }

    /// The `swarm` executable re-executed in the roles of a multi-process run (`swarm
    /// world`, `swarm agent`); by default this process's own, which must then be `swarm`
    /// (a front end of its own names the installed one).
    pub fn program(mut self, swarm: impl Into<PathBuf>) -> Launch {
        self.opts.program = Some(Program::swarm(swarm));
        self
    }

    /// The program re-executed in the roles, with arguments before the role's: for a
    /// front end whose roles are not a `swarm` executable's (the Python package runs
    /// `python -m swarm._role world …`).
    pub fn program_with_args(mut self, program: Program) -> Launch {
        self.opts.program = Some(program);
        self
    }

    /// The agents that run on other machines, over zenoh.
    pub fn remote(mut self, remote: RemoteAgents) -> Launch {
        self.opts.remote = Some(remote);
        self
    }

    /// The iceoryx2 namespace of the run (1–8 lowercase letters); by default
    /// `SWARM_NAMESPACE`, else `sw`.
    pub fn namespace(mut self, ns: &str) -> Launch {
        self.opts.namespace = Some(ns.to_string());
        self
    }

    /// A handle that stops the run as SIGINT does, from any thread.
    pub fn interrupt(&self) -> Interrupt {
        self.opts.interrupt.clone()
    }

    /// Stops the run when `stop` is set (instead of a handle of its own): one handle for
    /// several runs, such as a sweep's.
    pub fn interrupt_with(mut self, stop: Interrupt) -> Launch {
        self.opts.interrupt = stop;
        self
    }

    /// The configuration the run uses (with the mode's `clock.mode`).
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Refuses what cannot run, before anything is written (bad input): a paced clock
    /// in-process, external agents or a world restart without processes, agent ids
    /// that do not exist, a namespace that is not one.
    pub fn check(&self) -> Result<()> {
        if self.mode == Mode::InProcess {
            crate::engine::check_in_process(&self.cfg)?;
            if !self.opts.agent_cmds.is_empty() {
                return Err(LaunchError::ProcessesOnly("an external agent program"));
            }
            if self.opts.world_restart {
                return Err(LaunchError::ProcessesOnly("a world restart"));
            }
        }
        if let Some(ns) = &self.opts.namespace {
            swarm_ipc::RunId::parse(&format!("{ns}1x0"))?;
        }
        if let Some(r) = &self.opts.remote {
            self.check_remote(r)?;
        }
        Ok(())
    }

    /// Remote agents need processes (in any clock mode), and no id may be both remote
    /// and an external program or hostile.
    fn check_remote(&self, r: &RemoteAgents) -> Result<()> {
        let with = |what: String| Err(LaunchError::RemoteWith(what));
        if self.mode == Mode::InProcess {
            return with("starts agents on other machines: drop --in-process (the in-process engine runs every controller in this one process)".into());
        }
        if self.opts.world_restart {
            return with("cannot go with --world-restart yet (a restarted world would need its remote agents back): drop one".into());
        }
        if let Some(&id) = r
            .ids()
            .iter()
            .find(|&&id| self.opts.agent_cmds.for_agent(id).is_some())
        {
            return with(format!("{id}: that agent runs an --agent-cmd program here; name each agent in one of --remote and --agent-cmd"));
        }
        if let Some(&id) = r.ids().iter().find(|id| self.opts.hostile.contains(id)) {
            return with(format!(
                "{id}: that agent is --hostile here; only local agents can be made hostile"
            ));
        }
        Ok(())
    }

    /// Checks the run and creates its directory with `config.toml` (once: later calls
    /// give the same directory); returns the directory.
    pub fn create_dir(&mut self) -> Result<&Path> {
        if self.dir.is_none() {
            self.check()?;
            self.dir = Some(run_files::create(self.out.as_deref(), &self.cfg)?);
        }
        Ok(self.dir.as_deref().expect("created"))
    }

    /// Runs it in this thread, telling `observer` how far it is.
    pub fn run(mut self, observer: &mut dyn Observer) -> Result<Finished> {
        self.create_dir()?;
        let dir = self.dir.clone().expect("created");
        let (summary, interrupted) = if self.mode == Mode::InProcess {
            let s = crate::engine::run_observed(&self.cfg, &dir, observer, &self.opts.interrupt)?;
            let interrupted = s.status == swarm_world::driver::Status::Interrupted.name();
            (s, interrupted)
        } else {
            let mut watch = Observed {
                observer,
                duration: self.cfg.duration,
            };
            supervisor::run_watched(&self.cfg, &dir, &self.opts, Some(&mut watch))?
        };
        Ok(Finished {
            summary,
            dir,
            interrupted,
        })
    }

    /// Runs it as processes in this thread with a [`Watch`] that may act on them (the
    /// soak's fault injection); in-process is bad input here.
    pub fn run_watched(mut self, watch: &mut dyn Watch) -> Result<Finished> {
        if self.mode == Mode::InProcess {
            return Err(LaunchError::ProcessesOnly("watching processes"));
        }
        self.create_dir()?;
        let dir = self.dir.clone().expect("created");
        let (summary, interrupted) =
            supervisor::run_watched(&self.cfg, &dir, &self.opts, Some(watch))?;
        Ok(Finished {
            summary,
            dir,
            interrupted,
        })
    }

    /// Checks it and creates its directory here, then runs it on a thread of its own.
    /// The processes of a multi-process run are children of that thread (they are
    /// stopped if it ends), so the [`Running`] handle is the way to wait for it.
    pub fn start(mut self) -> Result<Running> {
        self.create_dir()?;
        let dir = self.dir.clone().expect("created");
        let interrupt = self.interrupt();
        let duration = self.cfg.duration;
        let t = Arc::new(AtomicU64::new(0f64.to_bits()));
        let seen = t.clone();
        let thread = std::thread::Builder::new()
            .name("swarm-run".into())
            .spawn(move || {
                let mut note = |p: Progress| seen.store(p.t.to_bits(), Ordering::Relaxed);
                self.run(&mut note)
            })
            .map_err(LaunchError::SpawnThread)?;
        Ok(Running {
            dir,
            interrupt,
            duration,
            t,
            thread,
        })
    }
}

/// A run going on on its own thread.
#[derive(Debug)]
pub struct Running {
    dir: PathBuf,
    interrupt: Interrupt,
    duration: f64,
    t: Arc<AtomicU64>,
    thread: JoinHandle<Result<Finished>>,
}

impl Running {
    /// Its run directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// How far it is (the latest report).
    pub fn progress(&self) -> Progress {
        Progress {
            t: f64::from_bits(self.t.load(Ordering::Relaxed)),
            duration: self.duration,
        }
    }

    /// Asks it to stop; [`wait`](Running::wait) then gives an interrupted run.
    pub fn interrupt(&self) {
        self.interrupt.interrupt();
    }

    /// A handle that stops it, for another thread.
    pub fn interrupt_handle(&self) -> Interrupt {
        self.interrupt.clone()
    }

    /// Whether it has ended.
    pub fn is_finished(&self) -> bool {
        self.thread.is_finished()
    }

    /// Waits for its end.
    pub fn wait(self) -> Result<Finished> {
        match self.thread.join() {
            Ok(r) => r,
            Err(p) => std::panic::resume_unwind(p),
        }
    }
}

/// A run that ended with a summary.
#[derive(Debug, Clone)]
pub struct Finished {
    /// What `summary.json` says.
    pub summary: Summary,
    /// The run directory, as created.
    pub dir: PathBuf,
    /// Stopped early by SIGINT/SIGTERM or an [`Interrupt`]; the summary covers what ran.
    pub interrupted: bool,
}

/// A multi-process run tells its observer the simulated time the world reports.
struct Observed<'a> {
    observer: &'a mut dyn Observer,
    duration: f64,
}

impl Watch for Observed<'_> {
    fn tick(&mut self, run: &mut Run<'_>) {
        self.observer.progress(Progress {
            t: run.sim_time(),
            duration: self.duration,
        });
    }

    fn on_world(&mut self, _run: &mut Run<'_>, _m: &ToSupervisor) {}
}
