//! The [`Watch`] a soak hands the supervisor: on each tick it notes the run's pids,
//! asks for a health sample when one is due and injects the faults due; on each report
//! of the world it records samples and recoveries.
//! Not for: what a sample or a fault is (see `probe` and `faults`).

use super::args::SoakArgs;
use super::faults::Faults;
use super::probe::Probe;
use crate::error::Result;
use std::collections::BTreeSet;
use std::path::Path;
use std::time::{Duration, Instant};
use swarm_ipc::RunId;
use swarm_launch::{Run, Watch};
use swarm_model::Config;
use swarm_world::ToSupervisor;

/// The fault schedule and the health sampler of one soak.
pub(super) struct Soaker {
    /// When every agent had joined (the first tick).
    start: Option<Instant>,
    pub(super) probe: Probe,
    pub(super) faults: Faults,
    /// Every pid of the run seen while sampling, checked for survivors at the end.
    pub(super) pids: BTreeSet<u32>,
    pub(super) run_id: Option<RunId>,
}

impl Soaker {
    /// The soak of `args` for a run of `cfg` in `dir` (where `soak.csv` is created now).
    pub(super) fn new(args: &SoakArgs, cfg: &Config, dir: &Path) -> Result<Soaker> {
        Ok(Soaker {
            start: None,
            probe: Probe::new(args, cfg, dir)?,
            faults: Faults::new(args, cfg),
            pids: Default::default(),
            run_id: None,
        })
    }

    /// Wall time since every agent had joined.
    pub(super) fn since_start(&self) -> Duration {
        self.start.map(|s| s.elapsed()).unwrap_or_default()
    }
}

impl Watch for Soaker {
    fn tick(&mut self, run: &mut Run<'_>) {
        if self.start.is_none() {
            self.start = Some(Instant::now());
            self.run_id = Some(run.run_id().clone());
        }
        self.pids.insert(run.world_pid());
        self.faults.check_world_back(run);
        for id in 0..run.agents() {
            if let Some(pid) = run.agent_pid(id) {
                self.pids.insert(pid);
            }
        }
        let now = self.since_start();
        if self.probe.due(now) {
            run.request_health();
        }
        self.faults.inject(run, now);
    }

    fn on_world(&mut self, run: &mut Run<'_>, m: &ToSupervisor) {
        match m {
            ToSupervisor::Health { health } => {
                let wall_s = self.since_start().as_secs_f64();
                let counts = self.faults.counts();
                self.probe.record(run, (**health).clone(), wall_s, counts);
            }
            ToSupervisor::Rejoined { agent, .. } => self.faults.on_rejoined(run, *agent),
            ToSupervisor::AgentTimeout { agent, .. } => self.faults.on_timeout(*agent),
            ToSupervisor::Done { .. } => self.faults.resume_all(),
            _ => {}
        }
    }
}
