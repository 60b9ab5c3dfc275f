//! What a world reports when its run ends: its counters, the radio's, the recorder's
//! time averages and, for processes, the sense-to-command latency. Serialisable, since
//! the world process hands it to the supervisor, which writes `summary.json`.
//! Not for: the summary's layout (see `swarm_tools::summary`).

use crate::radio::RadioStats;
use crate::record::RecordStats;
use crate::world::WorldStats;
use serde::{Deserialize, Serialize};

/// Sense-to-command latency percentiles (µs, wall clock).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Latency {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

impl Latency {
    /// Percentiles of `samples_us` (nearest rank), or `None` if there are none.
    pub fn of(samples_us: &mut [f32]) -> Option<Latency> {
        if samples_us.is_empty() {
            return None;
        }
        samples_us.sort_by(f32::total_cmp);
        // Samples are f32 µs: report them to 0.1 µs, not as f32 noise.
        let tenth = |x: f32| (x as f64 * 10.0).round() / 10.0;
        let at = |q: f64| {
            let i = ((q * samples_us.len() as f64).ceil() as usize).clamp(1, samples_us.len()) - 1;
            tenth(samples_us[i])
        };
        Some(Latency {
            p50: at(0.50),
            p99: at(0.99),
            max: tenth(samples_us[samples_us.len() - 1]),
        })
    }
}

/// How well a realtime world kept to its clock.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pacing {
    /// Steps that began more than one step duration after their wall-clock start.
    pub behind_steps: u64,
    /// The largest delay of a step's start behind the wall clock (s).
    pub max_lag_s: f64,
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
    /// Realtime runs only.
    pub pacing: Option<Pacing>,
    pub sim_s: f64,
    pub wall_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_hand() {
        let mut v: Vec<f32> = (1..=100).rev().map(|x| x as f32).collect();
        let l = Latency::of(&mut v).unwrap();
        assert_eq!((l.p50, l.p99, l.max), (50.0, 99.0, 100.0));
        assert!(Latency::of(&mut []).is_none());
    }
}
