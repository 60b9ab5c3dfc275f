//! The agent's own sensor clock: period t_s, a phase, a per-agent rate error (drift)
//! and per-tick jitter, all drawn from the agent's own random stream (seed, agent id).
//!
//! Tick k is drawn at `phase + k · period + jitter · z_k` (not before 0), z_k standard
//! normal, so jitter never accumulates. The jitter rule: a drawn instant at or before
//! the instant being served (possible when `clock.jitter` is comparable to t_s) is not
//! redrawn but clamped to `now + clock.dt`, the next world step, the earliest a sensor
//! can fire after the reading being served. The clamp truncates the Gaussian's lower
//! tail there, consumes no extra draw (later ticks keep their jitter) and never moves a
//! lockstep tick: the world would serve a past instant at the next step too, but a
//! command now never names an instant that has already passed. Ticks are skipped only
//! for a tick served late (the computer was busy), never for the served tick's jitter.
//! Not for: mapping ticks to world steps (the world serves a tick at the first step at
//! or after it, docs/DESIGN.md §4).

use rand::RngExt;
use rand_distr::StandardNormal;
use swarm_model::config::{Config, Phase};
use swarm_model::rng::{stream, SimRng, Stream};

/// When this agent's sensors fire, in simulated seconds.
#[derive(Debug, Clone)]
pub struct SensorClock {
    /// Own period: `t_s (1 + drift)`.
    period: f64,
    phase: f64,
    jitter: f64,
    /// The world step (s): the earliest a sensor can fire after the reading being served.
    dt: f64,
    /// Index of the last tick handed out.
    k: u64,
    /// The instant handed out for tick `k` (after the clamp).
    at: f64,
    rng: SimRng,
}

impl SensorClock {
    /// The clock of agent `id`: phase 0 (`sync`) or uniform in `[0, t_s)` (`random`), a
    /// rate error uniform in `±clock.drift_ppm`, Gaussian jitter of `clock.jitter` s.
    pub fn new(cfg: &Config, id: u32) -> Self {
        let mut rng = stream(cfg.seed, Stream::Clock, id as u64);
        let t_s = cfg.robot.sensor_period;
        let u: f64 = rng.random();
        let phase = match cfg.clock.phase {
            Phase::Sync => 0.0,
            Phase::Random => u * t_s,
        };
        let w: f64 = rng.random();
        let drift = (2.0 * w - 1.0) * cfg.clock.drift_ppm * 1e-6;
        SensorClock {
            period: t_s * (1.0 + drift),
            phase,
            jitter: cfg.clock.jitter,
            dt: cfg.clock.dt,
            k: 0,
            at: phase,
            rng,
        }
    }

    fn tick_time(&mut self, k: u64) -> f64 {
        let nominal = self.phase + k as f64 * self.period;
        if self.jitter > 0.0 {
            let z: f64 = self.rng.sample(StandardNormal);
            (nominal + self.jitter * z).max(0.0)
        } else {
            nominal
        }
    }

    /// The time of the first tick.
    pub fn first_tick(&mut self) -> f64 {
        self.k = 0;
        self.at = self.tick_time(0);
        self.at
    }

    /// The time of the next tick after `now` (the instant of the tick being served).
    /// Jitter never accumulates: tick k is drawn at `phase + k · period + jitter_k`.
    /// If the tick being served came late (`now` after the instant this clock gave it:
    /// a late answer in realtime, or a process that rejoins mid-run), the ticks whose
    /// nominal instant fell within that delay after its own nominal instant are skipped,
    /// as a sensor that fires on its own schedule would have delivered them while the
    /// computer was busy. The jitter of the tick being served is no delay: served on
    /// time (lockstep), no tick is ever skipped, however large the jitter.
    ///
    /// A drawn instant at or before `now` is clamped to `now + clock.dt` (the next world
    /// step), not redrawn: the returned instant is always after `now`, and when
    /// `clock.jitter` is comparable to t_s the Gaussian's lower tail is cut off there.
    pub fn next_tick(&mut self, now: f64) -> f64 {
        let nominal = |k: u64| self.phase + k as f64 * self.period;
        // The nominal instant the sensor's schedule has reached: the served tick's own,
        // plus how late it was served. (Written as `now` less the served tick's jitter,
        // so that without jitter it is `now` to the bit, as it always was.)
        let reached = if now > self.at {
            now - (self.at - nominal(self.k))
        } else {
            nominal(self.k)
        };
        self.k += 1;
        if nominal(self.k) <= reached {
            let behind = ((reached - self.phase) / self.period).floor().max(0.0) as u64;
            self.k = self.k.max(behind);
            while nominal(self.k) <= reached {
                self.k += 1;
            }
        }
        let t = self.tick_time(self.k);
        self.at = if t <= now { now + self.dt } else { t };
        self.at
    }

    /// The index of the last tick handed out (0 for the first): how many ticks of its
    /// schedule this clock has passed, served or skipped.
    pub fn index(&self) -> u64 {
        self.k
    }

    /// This clock's own period (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// This clock's phase (s).
    pub fn phase(&self) -> f64 {
        self.phase
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sync_clock_ticks_on_multiples_of_t_s() {
        let mut cfg = Config::default();
        cfg.clock.phase = Phase::Sync;
        let mut c = SensorClock::new(&cfg, 3);
        assert_eq!(c.first_tick(), 0.0);
        assert_eq!(c.next_tick(0.0), 0.2);
        assert_eq!(c.next_tick(0.2), 0.4);
    }

    #[test]
    fn missed_ticks_are_skipped() {
        let mut cfg = Config::default();
        cfg.clock.phase = Phase::Sync;
        let mut c = SensorClock::new(&cfg, 3);
        c.first_tick();
        // Served at 0.0 but the answer came 0.5 s later: ticks 0.2 and 0.4 are gone, and
        // the next is the schedule's nominal tick 3, phase + 3 t_s = 0.6.
        let t = c.next_tick(0.5);
        assert!((t - 0.6).abs() < 1e-12, "{t}");
        // A process rejoining at t = 100.05 resumes on its own schedule.
        let t = c.next_tick(100.05);
        assert!(t > 100.05 && t <= 100.25, "{t}");
    }

    #[test]
    fn random_phases_are_in_range_and_differ() {
        let cfg = Config::default();
        let phases: Vec<f64> = (0..50).map(|i| SensorClock::new(&cfg, i).phase()).collect();
        assert!(phases.iter().all(|p| (0.0..0.2).contains(p)));
        let mut sorted = phases.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup();
        assert_eq!(sorted.len(), 50);
    }

    #[test]
    fn drift_changes_the_period_within_bounds() {
        let mut cfg = Config::default();
        cfg.clock.drift_ppm = 1000.0;
        for i in 0..20 {
            let p = SensorClock::new(&cfg, i).period();
            assert!((p - 0.2).abs() <= 0.2 * 1e-3 + 1e-15);
            assert_ne!(p, 0.2);
        }
    }

    #[test]
    fn jitter_does_not_accumulate() {
        let mut cfg = Config::default();
        cfg.clock.phase = Phase::Sync;
        cfg.clock.jitter = 0.01;
        let mut c = SensorClock::new(&cfg, 1);
        c.first_tick();
        let mut last = 0.0;
        for _ in 0..999 {
            last = c.next_tick(0.0);
        }
        assert!((last - 999.0 * 0.2).abs() < 0.1, "tick 999 at {last}");
    }

    #[test]
    fn large_jitter_neither_names_a_past_instant_nor_skips_ticks() {
        // t_s = 0.2 s, jitter 0.5 s = 2.5 t_s, each tick served at its own grid step.
        // Tick k+1 is often drawn at or before the instant served for tick k (39 % of
        // pairs of draws, z_k − z_{k+1} ≥ 0.4, and more once a clamp has moved a served
        // instant ahead of its draw): it is clamped to the next step. A tick served on
        // time skips none however large its jitter, so tick 1000 falls near its nominal
        // 1000 t_s = 200 s (a 0.5 s jitter): skipping the ticks whose nominal instant the
        // served tick's jitter had passed ended this run at 363 s.
        let mut cfg = Config::default();
        cfg.clock.phase = Phase::Sync;
        cfg.clock.jitter = 0.5;
        let dt = cfg.clock.dt;
        let mut c = SensorClock::new(&cfg, 4);
        let mut now = c.first_tick();
        let mut clamped = 0;
        for _ in 0..1000 {
            // The world serves each tick at its own grid step.
            let step = cfg.step_at_or_after(now);
            now = cfg.time_of(step);
            let next = c.next_tick(now);
            assert!(next > now, "tick after {now} at {next}");
            if next == now + dt {
                clamped += 1;
                assert_eq!(cfg.step_at_or_after(next), step + 1);
            }
            now = next;
        }
        assert!(clamped >= 200, "{clamped} of 1000 clamped");
        assert!((now - 200.0).abs() < 2.0, "tick 1000 at {now} s");
    }

    #[test]
    fn the_next_step_after_a_grid_instant_is_the_following_step() {
        // The clamp relies on it: `now + dt` from a served step's time maps to the step
        // after it, not to the one after that, over runs of up to 2 · 10⁶ steps.
        for dt in [0.01, 0.005, 0.02, 0.03] {
            let mut cfg = Config::default();
            cfg.clock.dt = dt;
            for step in 0..2_000_000u64 {
                let next = cfg.step_at_or_after(cfg.time_of(step) + dt);
                assert_eq!(next, step + 1, "dt = {dt}, step {step}");
            }
        }
    }

    #[test]
    fn without_jitter_the_next_tick_is_the_first_nominal_instant_after_now() {
        // Drifting clock, random phase, no jitter; a fifth of the ticks answered up to
        // 0.5 s late. The next tick is the first of phase + j · period, j past the last
        // one handed out, that lies after `now`: late answers skip, on-time ones do not.
        let mut cfg = Config::default();
        cfg.clock.drift_ppm = 500.0;
        let mut c = SensorClock::new(&cfg, 7);
        let (phase, period) = (c.phase(), c.period());
        let mut rng = stream(1, Stream::Faults, 0);
        let mut now = c.first_tick();
        assert_eq!(now, phase);
        let (mut j, mut skipped) = (0u64, 0u64);
        for _ in 0..2000 {
            let late = if rng.random::<f64>() < 0.2 {
                0.5 * rng.random::<f64>()
            } else {
                0.0
            };
            now = cfg.time_of(cfg.step_at_or_after(now + late));
            let next = c.next_tick(now);
            j += 1;
            while phase + j as f64 * period <= now {
                j += 1;
                skipped += 1;
            }
            assert_eq!(next, phase + j as f64 * period, "after {now}");
            now = next;
        }
        assert!(skipped > 100, "{skipped} skipped");
    }

    #[test]
    fn jitter_is_gaussian_with_its_standard_deviation() {
        // σ = 0.01 s against t_s = 0.2 s (20 σ): no draw comes near the clamp. Each
        // tick served on time, the offsets from the nominal grid are σ z, z standard
        // normal: mean 0 (se 0.007), variance 1 (se 1 %), kurtosis 3 (se 0.035; a
        // uniform law of the same variance has 1.8, a Laplace law 6).
        let mut cfg = Config::default();
        cfg.clock.phase = Phase::Sync;
        cfg.clock.jitter = 0.01;
        let mut c = SensorClock::new(&cfg, 4);
        let mut t = c.first_tick();
        let n = 20_000;
        let mut z = Vec::with_capacity(n);
        for k in 1..=n {
            t = c.next_tick(t);
            z.push((t - k as f64 * 0.2) / 0.01);
        }
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let kurt = z.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64 / var.powi(2);
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.04, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.15, "kurtosis {kurt}");
    }
}
