//! The age of information: how old the radio messages were that each committed command
//! was computed from, as an exact histogram in world steps, and its statistics.
//! Not for: measuring it (the world does, see `swarm_world`), or writing `aoi.csv` (see
//! `swarm_rundir`).

use serde::{Deserialize, Serialize};

/// Most age bins (steps) kept one by one; older ages are counted in `overflow`.
pub const AGE_BINS: usize = 1 << 16;

/// The age of the information agents used, in world steps (exact, so that equal runs
/// give equal histograms): for every committed command, per sender, the newest radio
/// message of the sense sample it answers; its age is the step at which the command takes
/// effect minus the step at which the message was emitted (its sender's tick). It sums
/// the injected delay (`radio.delay`, `radio.jitter`), the wait for the recipient's next
/// tick (clock phase, drift, jitter) and, in realtime, the OS latency of both agents'
/// answers. A held message that an agent reuses because no newer one arrived is not
/// counted again.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AgeHistogram {
    /// `counts[k]`: ages of `k` steps (`k < AGE_BINS`); grows to the largest age seen.
    pub counts: Vec<u64>,
    /// Ages of `AGE_BINS` steps or more.
    pub overflow: u64,
    pub total: u64,
    pub sum_steps: u64,
    pub max_steps: u64,
}

/// Age-of-information statistics (s) for `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AgeStats {
    /// Messages counted.
    pub count: u64,
    pub mean: f64,
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub max: f64,
}

impl AgeHistogram {
    /// Counts one age of `steps` world steps.
    #[inline]
    pub fn add(&mut self, steps: u64) {
        if (steps as usize) < AGE_BINS {
            let k = steps as usize;
            if self.counts.len() <= k {
                self.counts.resize(k + 1, 0);
            }
            self.counts[k] += 1;
        } else {
            self.overflow += 1;
        }
        self.total += 1;
        self.sum_steps += steps;
        self.max_steps = self.max_steps.max(steps);
    }

    /// The `q`-quantile in steps, nearest rank (the smallest age with at least
    /// `ceil(q · total)` ages at or below it); an overflowed rank reports the maximum.
    /// `None` when empty.
    pub fn quantile_steps(&self, q: f64) -> Option<u64> {
        if self.total == 0 {
            return None;
        }
        let rank = ((q * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0;
        for (k, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return Some(k as u64);
            }
        }
        Some(self.max_steps)
    }

    /// Mean, percentiles and maximum in seconds; `secs` turns steps into seconds
    /// (`Config::time_of`). `None` when no message was counted.
    pub fn stats(&self, secs: impl Fn(u64) -> f64) -> Option<AgeStats> {
        let q = |x| secs(self.quantile_steps(x).unwrap_or(0));
        (self.total > 0).then(|| AgeStats {
            count: self.total,
            mean: secs(1) * self.sum_steps as f64 / self.total as f64,
            p50: q(0.50),
            p90: q(0.90),
            p99: q(0.99),
            max: secs(self.max_steps),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn age_histogram_percentiles_by_hand() {
        let mut h = AgeHistogram::default();
        assert_eq!(h.stats(|k| k as f64), None);
        // 100 ages: 90 of 100 steps, 9 of 120, 1 of 150.
        for _ in 0..90 {
            h.add(100);
        }
        for _ in 0..9 {
            h.add(120);
        }
        h.add(150);
        let s = h.stats(|k| k as f64 / 100.0).unwrap();
        assert_eq!(s.count, 100);
        assert_eq!((s.p50, s.p90, s.p99, s.max), (1.0, 1.0, 1.2, 1.5));
        assert!((s.mean - 1.023).abs() < 1e-12, "mean {}", s.mean);
        // Beyond the dense bins: counted as overflow, the maximum stays exact.
        h.add(AGE_BINS as u64 + 5);
        assert_eq!(h.overflow, 1);
        assert_eq!(h.quantile_steps(1.0), Some(AGE_BINS as u64 + 5));
        assert_eq!(h.counts.len(), 151);
    }
}
