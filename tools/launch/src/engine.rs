//! The in-process engine: the world library and N agent libraries wired by direct
//! function calls, in simulated time. It is the reference that the multi-process
//! lockstep run reproduces bit for bit, and the fast path for sweeps.
//! Not for: processes, shared memory or wall-clock pacing.

use crate::error::{LaunchError, Result};
use crate::interrupt::Interrupt;
use crate::observe::{Observer, Progress};
use crate::run_files::EventLog;
use crate::run_files::Summary;
use std::path::Path;
use swarm_agent::Agent;
use swarm_ipc::signals;
use swarm_model::Config;
use swarm_world::driver::{self, Exchange, Status};
use swarm_world::InitError;
use swarm_world::Recorder;
use swarm_world::World;
use swarm_world::{TransportStats, WorldReport};

/// The agents of an in-process run, answering by direct calls.
pub struct InProcess {
    agents: Vec<Agent>,
    /// Internal inconsistencies (an agent refusing a sample or the world a command);
    /// always 0 unless there is a bug, and reported as such.
    pub faults: u64,
}

impl InProcess {
    /// The agents of `cfg`, each joined to `world` at its first tick.
    pub fn join_all(cfg: &Config, world: &mut World) -> InProcess {
        let mut agents: Vec<Agent> = (0..cfg.agents).map(|i| Agent::new(i, cfg)).collect();
        for a in agents.iter_mut() {
            let first = a.first_tick();
            world.join(a.id(), first);
        }
        InProcess { agents, faults: 0 }
    }
}

impl Exchange for InProcess {
    type Error = std::convert::Infallible;

    fn exchange(&mut self, world: &mut World, due: &[u32]) -> std::result::Result<(), Self::Error> {
        for &id in due {
            let agent = &mut self.agents[id as usize];
            match world.sense_with(id, |h, msgs| agent.on_sense(h, &msgs)) {
                Ok(c) => {
                    if world.submit(id, &c).is_err() {
                        self.faults += 1;
                    }
                }
                Err(_) => self.faults += 1,
            }
        }
        Ok(())
    }

    fn should_stop(&mut self) -> bool {
        signals::interrupted()
    }
}

/// World + agents in one process, stepped by hand (benchmarks, tests).
pub struct Engine {
    pub world: World,
    pub agents: InProcess,
    due: Vec<u32>,
}

impl Engine {
    pub fn new(cfg: &Config) -> std::result::Result<Engine, InitError> {
        let mut world = World::new(cfg)?;
        let agents = InProcess::join_all(cfg, &mut world);
        Ok(Engine {
            world,
            agents,
            due: Vec::new(),
        })
    }

    /// One world step: every due agent senses and answers, then the world advances.
    pub fn step(&mut self) {
        self.world.due_agents(&mut self.due);
        let _ = self.agents.exchange(&mut self.world, &self.due);
        self.world.advance();
    }
}

/// Refuses what the in-process engine cannot do: it has no wall clock, so
/// `clock.mode = "realtime"` and `"free"` (which measure the processes' own timing)
/// need processes.
pub fn check_in_process(cfg: &Config) -> Result<()> {
    let mode = cfg.clock.mode;
    if mode.is_paced() {
        return Err(LaunchError::NeedsProcesses(mode.name()));
    }
    Ok(())
}

/// The in-process agents with an observer told the time at every step, and an
/// interrupt besides SIGINT/SIGTERM.
struct Shown<'a> {
    agents: &'a mut InProcess,
    observer: &'a mut dyn Observer,
    interrupt: &'a Interrupt,
    duration: f64,
}

impl Exchange for Shown<'_> {
    type Error = std::convert::Infallible;

    fn exchange(&mut self, world: &mut World, due: &[u32]) -> std::result::Result<(), Self::Error> {
        self.observer.progress(Progress {
            t: world.time(),
            duration: self.duration,
        });
        self.agents.exchange(world, due)
    }

    fn should_stop(&mut self) -> bool {
        self.agents.should_stop() || self.interrupt.is_set()
    }
}

/// Runs a whole experiment in-process, writing `trajectory.csv`, `metrics.csv`,
/// `events.log` and `summary.json` into `dir` (which holds `config.toml` already).
/// SIGINT/SIGTERM end it early with everything recorded so far, and
/// [`LaunchError::Interrupted`].
pub fn run(cfg: &Config, dir: &Path) -> Result<Summary> {
    let summary = run_observed(cfg, dir, &mut (), &Interrupt::new())?;
    if summary.status == Status::Interrupted.name() {
        return Err(LaunchError::Interrupted);
    }
    Ok(summary)
}

/// [`run`], telling `observer` how far it is at every step and stopping at `interrupt`
/// too; an interrupted run is a summary whose status says so.
pub(crate) fn run_observed(
    cfg: &Config,
    dir: &Path,
    observer: &mut dyn Observer,
    interrupt: &Interrupt,
) -> Result<Summary> {
    let provenance = crate::run_files::provenance::now();
    let mut world = World::new(cfg)?;
    let mut agents = InProcess::join_all(cfg, &mut world);
    let mut log = EventLog::open(dir)?;
    let recorder = Recorder::start(dir, cfg)?;
    log.log(
        0.0,
        &format!(
            "engine start in-process agents={} seed={}",
            cfg.agents, cfg.seed
        ),
    );
    let mut shown = Shown {
        agents: &mut agents,
        observer,
        interrupt,
        duration: cfg.duration,
    };
    let out = driver::run(&mut world, &mut shown, recorder)?;
    if agents.faults > 0 {
        log.log(
            world.time(),
            &format!("internal faults={} (a bug: please report)", agents.faults),
        );
    }
    log.log(world.time(), &format!("engine exit {}", out.status.name()));
    let report = WorldReport::new(&world, &out, TransportStats::default());
    let mut summary = report.summary(cfg, "in-process", 0);
    summary.provenance = Some(provenance);
    summary.write(dir)?;
    Ok(summary)
}
