//! The world process's bookkeeping in free mode: the run's epoch, each agent's rejoin
//! counter, inbox sequence and last word, and the distributions of what the agents and
//! the world measured (summary.json's `free`).
//! Not for: the step itself (see `run::free`).

use super::report::LatencyHistogram;
use crate::sim::free::Taken;
use crate::sim::step::World;
use std::time::{Duration, Instant};
use swarm_ipc::timer::Epoch;
use swarm_model::protocol::RadioMsg;
use swarm_rundir::{FreeTiming, Latency};

/// How far ahead of now the world puts its first step, so that agents woken to read the
/// epoch have it before their first tick: 50 ms, and 100 µs more per agent, because
/// the N agents woken at once compete with the world for the cores while it notifies
/// them (at N = 1 000 the first step began 18 ms late with 50 ms alone).
pub(super) fn start_lead(agents: u32) -> Duration {
    Duration::from_millis(50) + Duration::from_micros(100) * agents
}

/// How often the world looks for agents that fell silent.
pub(super) const STALL_SCAN: Duration = Duration::from_millis(100);

/// Free mode's distributions, as the world measures them and the agents report them.
#[derive(Debug, Clone, Default)]
pub(super) struct FreeHistograms {
    /// Agents' timer lateness (wall µs).
    wake_late_us: LatencyHistogram,
    /// Agents' wake-to-send time (wall µs).
    compute_us: LatencyHistogram,
    /// Command age at its effect step (simulated µs).
    age_us: LatencyHistogram,
    /// The age of the fix a command was computed from (simulated µs).
    fix_age_us: LatencyHistogram,
}

impl FreeHistograms {
    pub(super) fn add(&mut self, t: &Taken) {
        self.wake_late_us.add(t.wake_late_ns as f64 * 1e-3);
        self.compute_us.add(t.compute_ns as f64 * 1e-3);
        self.age_us.add(t.age_s * 1e6);
        self.fix_age_us.add(t.fix_age_s * 1e6);
    }
}

/// Free mode's state in the world process.
pub(super) struct FreeRun {
    /// Set at the first step.
    pub(super) epoch: Option<Epoch>,
    /// Per agent: how often its robot was put on failsafe (the fix carries it).
    pub(super) rejoin: Vec<u32>,
    /// Per agent: inbox samples published.
    pub(super) inbox_seq: Vec<u64>,
    /// Per agent: when the world last heard a valid command or hello.
    pub(super) last_heard: Vec<Instant>,
    pub(super) last_stall_scan: Instant,
    pub(super) taken: Vec<Taken>,
    pub(super) msgs: Vec<RadioMsg>,
    pub(super) hist: FreeHistograms,
}

impl FreeRun {
    pub(super) fn new(agents: usize) -> FreeRun {
        FreeRun {
            epoch: None,
            rejoin: vec![0; agents],
            inbox_seq: vec![0; agents],
            last_heard: vec![Instant::now(); agents],
            last_stall_scan: Instant::now(),
            taken: Vec::new(),
            msgs: Vec::new(),
            hist: FreeHistograms::default(),
        }
    }

    /// A valid command or hello of agent `id` arrived.
    pub(super) fn heard(&mut self, id: u32) {
        if let Some(t) = self.last_heard.get_mut(id as usize) {
            *t = Instant::now();
        }
    }

    /// Agent `id`'s robot went on failsafe: its next fix tells it to say hello again.
    pub(super) fn request_rejoin(&mut self, id: u32) {
        if let Some(r) = self.rejoin.get_mut(id as usize) {
            *r = r.wrapping_add(1);
        }
    }

    /// The figures for `summary.json`.
    pub(super) fn timing(&self, world: &World) -> FreeTiming {
        let s = world.free_stats();
        let seconds = |l: Option<Latency>| {
            l.map(|l| Latency {
                p50: l.p50 * 1e-6,
                p99: l.p99 * 1e-6,
                max: l.max * 1e-6,
            })
        };
        FreeTiming {
            timer_late_us: self.hist.wake_late_us.latency(),
            compute_us: self.hist.compute_us.latency(),
            command_age_s: seconds(self.hist.age_us.latency()),
            fix_age_s: seconds(self.hist.fix_age_us.latency()),
            commands: s.commands,
            superseded: s.superseded,
            skipped_ticks: s.skipped_ticks,
        }
    }
}
