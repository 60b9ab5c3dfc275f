//! The in-process engine: the world library and N agent libraries wired by direct
//! function calls, in simulated time. It is the reference that the multi-process
//! lockstep run reproduces bit for bit, and the fast path for sweeps.
//! Not for: processes, shared memory or wall-clock pacing.

use crate::error::{Result, SwarmError};
use crate::record::{RecordStats, Recorder, Snapshot};
use crate::rundir::EventLog;
use crate::signals;
use crate::summary::{Summary, SummaryParts};
use std::path::Path;
use std::time::Instant;
use swarm_agent::Agent;
use swarm_common::protocol::RadioMsg;
use swarm_common::Config;
use swarm_world::init::InitError;
use swarm_world::World;

/// World + agents in one process.
pub struct Engine {
    world: World,
    agents: Vec<Agent>,
    due: Vec<u32>,
    buf: Vec<RadioMsg>,
    /// Internal inconsistencies (an agent refusing a sample or the world a command);
    /// always 0 unless there is a bug, and reported as such.
    pub faults: u64,
}

impl Engine {
    /// Builds the world at t = 0 and joins every agent at its first tick.
    pub fn new(cfg: &Config) -> std::result::Result<Engine, InitError> {
        let mut world = World::new(cfg)?;
        let mut agents: Vec<Agent> = (0..cfg.agents).map(|i| Agent::new(i, cfg)).collect();
        for a in agents.iter_mut() {
            let first = a.first_tick();
            world.join(a.id(), first);
        }
        Ok(Engine {
            world,
            agents,
            due: Vec::new(),
            buf: Vec::new(),
            faults: 0,
        })
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    /// One world step: every due agent senses and answers, then the world advances.
    pub fn step(&mut self) {
        self.world.due_agents(&mut self.due);
        for &id in &self.due {
            let h = self.world.sense(id, &mut self.buf);
            match self.agents[id as usize].on_sense(&h, &self.buf) {
                Ok(c) => {
                    if self.world.submit(id, &c).is_err() {
                        self.faults += 1;
                    }
                }
                Err(_) => self.faults += 1,
            }
        }
        self.world.advance();
    }

    /// The true state now, as the recorder takes it.
    pub fn snapshot(&self) -> Snapshot {
        snapshot_of(&self.world)
    }
}

/// A world's true state as a [`Snapshot`].
pub fn snapshot_of(w: &World) -> Snapshot {
    Snapshot {
        step: w.step(),
        t: w.time(),
        pos: w.positions().to_vec(),
        vel: w.velocities().to_vec(),
        collisions: w.collisions(),
    }
}

/// What an in-process run produced.
pub struct Outcome {
    pub summary: Summary,
    pub record: RecordStats,
}

/// Runs a whole experiment in-process, writing `trajectory.csv`, `metrics.csv`,
/// `events.log` and `summary.json` into `dir` (which holds `config.toml` already).
/// SIGINT/SIGTERM end it early with everything recorded so far.
pub fn run(cfg: &Config, dir: &Path) -> Result<Outcome> {
    let mut engine = Engine::new(cfg)?;
    let mut log = EventLog::open(dir)?;
    let recorder = Recorder::start(dir, cfg)?;
    log.log(
        0.0,
        &format!(
            "engine start in-process agents={} seed={}",
            cfg.agents, cfg.seed
        ),
    );
    let total = cfg.total_steps();
    let started = Instant::now();
    let mut status = "completed";
    loop {
        let k = engine.world.step();
        if recorder.is_due(k) {
            recorder.record(engine.snapshot())?;
        }
        if k >= total {
            break;
        }
        if signals::interrupted() {
            status = "interrupted";
            break;
        }
        engine.step();
    }
    let record = recorder.finish()?;
    let wall_s = started.elapsed().as_secs_f64();
    let w = &engine.world;
    if engine.faults > 0 {
        log.log(
            w.time(),
            &format!("internal faults={} (a bug: please report)", engine.faults),
        );
    }
    log.log(w.time(), &format!("engine exit {status}"));
    let summary = Summary::new(
        cfg,
        SummaryParts {
            status,
            engine: "in-process",
            world: w.stats(),
            radio: w.radio_stats(),
            collisions: w.collisions(),
            record: &record,
            latency: None,
            restarts: 0,
            sim_s: w.time(),
            wall_s,
        },
    );
    summary.write(dir)?;
    if status == "interrupted" {
        return Err(SwarmError::Interrupted);
    }
    Ok(Outcome { summary, record })
}
