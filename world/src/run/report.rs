//! What a world reports when its run ends: its counters, the radio's, the recorder's
//! time averages and, for processes, the sense-to-command latency. Serialisable, since
//! the world process hands it to the supervisor, which writes `summary.json`.
//! Not for: the summary's layout (see `swarm_rundir::summary`).

use crate::run::averages::RecordStats;
use crate::run::driver::LoopResult;
use crate::sim::radio::RadioStats;
use crate::sim::stats::WorldStats;
use crate::sim::step::World;
use serde::{Deserialize, Serialize};
use swarm_model::Config;
use swarm_rundir::{FreeTiming, Latency, Messages, Pacing, Summary};

/// A latency distribution in constant memory: log-spaced bins 1 % wide from 1 µs to
/// about 100 s, plus the exact maximum. A soak of hours keeps one of these instead of
/// every sample (which grew the world by megabytes per hour).
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyHistogram {
    counts: Vec<u64>,
    total: u64,
    max_us: f64,
}

/// Bin `k` holds samples in [1.01^k, 1.01^(k+1)) µs; bin 0 also holds everything below.
const LATENCY_BINS: usize = 1852;
const LATENCY_BASE: f64 = 1.01;

impl Default for LatencyHistogram {
    fn default() -> Self {
        LatencyHistogram {
            counts: vec![0; LATENCY_BINS],
            total: 0,
            max_us: 0.0,
        }
    }
}

impl LatencyHistogram {
    /// Adds one sample (µs). Non-finite or negative samples count as 0 µs.
    pub fn add(&mut self, us: f64) {
        let us = if us.is_finite() { us.max(0.0) } else { 0.0 };
        let k = if us <= 1.0 {
            0
        } else {
            ((us.ln() / LATENCY_BASE.ln()) as usize).min(LATENCY_BINS - 1)
        };
        self.counts[k] += 1;
        self.total += 1;
        self.max_us = self.max_us.max(us);
    }

    pub fn count(&self) -> u64 {
        self.total
    }

    /// Forgets every sample (the soak's sampling window starts again).
    pub fn clear(&mut self) {
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.total = 0;
        self.max_us = 0.0;
    }

    /// Nearest-rank percentile `q` in (0, 1]: the geometric middle of its bin (within
    /// 0.5 % of the true sample), never above the maximum.
    fn percentile(&self, q: f64) -> f64 {
        let rank = ((q * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0;
        for (k, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                let mid = LATENCY_BASE.powf(k as f64 + 0.5);
                let v = if k == 0 { mid.min(1.0) } else { mid };
                return v.min(self.max_us);
            }
        }
        self.max_us
    }

    /// p50, p99 and max to 0.1 µs, or `None` without samples.
    pub fn latency(&self) -> Option<Latency> {
        if self.total == 0 {
            return None;
        }
        let tenth = |x: f64| (x * 10.0).round() / 10.0;
        Some(Latency {
            p50: tenth(self.percentile(0.50)),
            p99: tenth(self.percentile(0.99)),
            max: tenth(self.max_us),
        })
    }
}

/// The world's health at one instant of a soak (`ToWorld::Sample`): counters since the
/// start, and the latency of the commands since the previous sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Health {
    pub t: f64,
    pub world: WorldStats,
    pub radio: RadioStats,
    pub collisions: u64,
    /// Sense-to-command latency since the previous sample; `None` if no command came.
    pub latency_us: Option<Latency>,
    pub pacing: Pacing,
    /// Agents flying under their own controller now (not down, not on failsafe).
    pub active: u32,
}

/// The world's account of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldReport {
    pub status: String,
    pub world: WorldStats,
    pub radio: RadioStats,
    pub collisions: u64,
    pub record: RecordStats,
    pub latency_us: Option<Latency>,
    /// Realtime and free runs only.
    pub pacing: Option<Pacing>,
    pub sim_s: f64,
    pub wall_s: f64,
    /// Free runs only.
    #[serde(default)]
    pub free: Option<FreeTiming>,
}

/// What the world process's transport measured on the wall clock, for its report; the
/// in-process engine measures none of it (`TransportStats::default()`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TransportStats {
    /// Sense-to-command latency (see [`LatencyHistogram::latency`]).
    pub latency_us: Option<Latency>,
    /// Realtime and free runs only.
    pub pacing: Option<Pacing>,
    /// Free runs only.
    pub free: Option<FreeTiming>,
}

impl WorldReport {
    /// The account of `world`'s run that the step loop ended with `out`, with what the
    /// transport measured.
    pub fn new(world: &World, out: &LoopResult, transport: TransportStats) -> WorldReport {
        WorldReport {
            status: out.status.name().to_string(),
            world: world.stats(),
            radio: world.radio_stats(),
            collisions: world.collisions(),
            record: out.record,
            latency_us: transport.latency_us,
            pacing: transport.pacing,
            sim_s: world.time(),
            wall_s: out.wall_s,
            free: transport.free,
        }
    }

    /// The `summary.json` of a run of `cfg` by `engine` ("in-process", "lockstep",
    /// "realtime") that this report ends, with the supervisor's restart count.
    pub fn summary(&self, cfg: &Config, engine: &str, restarts: u64) -> Summary {
        let r = self;
        Summary {
            status: r.status.clone(),
            engine: engine.to_string(),
            scenario: cfg.scenario.name().to_string(),
            agents: cfg.agents,
            seed: cfg.seed,
            order: r.record.order,
            collisions: r.collisions,
            agent_ticks: r.world.agent_ticks,
            late_ticks: r.world.late_ticks,
            latency_us: r.latency_us,
            pacing: r.pacing,
            messages: Messages {
                sent: r.radio.sent,
                delivered: r.radio.delivered,
                lost: r.radio.lost,
            },
            rejected_commands: r.world.rejected_commands,
            restarts,
            world_restarts: 0,
            more: r.record.more,
            steady_after: cfg.record.steady_after,
            records: r.record.rows,
            sim_s: r.sim_s,
            wall_s: r.wall_s,
            speedup: if r.wall_s > 0.0 {
                r.sim_s / r.wall_s
            } else {
                0.0
            },
            free: r.free,
            provenance: None,
            remote: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_percentiles_are_within_a_bin_of_the_samples() {
        let mut h = LatencyHistogram::default();
        assert!(h.latency().is_none());
        // 1..=1000 µs: p50 = 500, p99 = 990, max = 1000 exactly.
        for x in 1..=1000 {
            h.add(x as f64);
        }
        let l = h.latency().unwrap();
        assert!((l.p50 - 500.0).abs() <= 5.0, "{l:?}");
        assert!((l.p99 - 990.0).abs() <= 10.0, "{l:?}");
        assert_eq!(l.max, 1000.0);
        assert_eq!(h.count(), 1000);
        // Bad samples are counted as 0 µs, not lost and not NaN.
        h.add(f64::NAN);
        h.add(-3.0);
        assert_eq!(h.count(), 1002);
        assert!(h.latency().unwrap().p50.is_finite());
        h.clear();
        assert!(h.latency().is_none());
        // Huge samples land in the last bin; p99 never exceeds the maximum.
        h.add(1e12);
        assert_eq!(h.latency().unwrap().max, 1e12);
        assert!(h.latency().unwrap().p99 <= 1e12);
    }
}
