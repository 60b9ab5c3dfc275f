//! The run's shared clock: `CLOCK_MONOTONIC` in nanoseconds, which every process of a
//! machine reads alike, and sleeping until an absolute instant of it
//! (`clock_nanosleep(TIMER_ABSTIME)`), so that a late wake-up never pushes the next
//! deadline back. Free-running agents keep their sensor clocks on it and the world
//! paces its steps on it (docs/DESIGN.md §2).
//! Not for: simulated time (the world's step index is its only clock).

pub use crate::sys::{monotonic_ns, set_timer_slack_ns};

/// How a sleep until a deadline ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// The deadline passed.
    Deadline,
    /// A signal arrived first (the caller checks its flags and sleeps again).
    Signal,
}

/// Sleeps until `CLOCK_MONOTONIC` reaches `deadline_ns`; returns at once if it has.
pub fn sleep_until(deadline_ns: u64) -> Wake {
    if crate::sys::sleep_until_ns(deadline_ns) {
        Wake::Deadline
    } else {
        Wake::Signal
    }
}

/// A run's pacing: simulated time `t` fell at the monotonic instant `ns`, and
/// simulated time passes at `speed` simulated seconds per wall second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Epoch {
    pub ns: u64,
    pub t: f64,
    pub speed: f64,
}

impl Epoch {
    /// The wall instant (monotonic ns) at which simulated time `t` falls; never before
    /// the epoch itself.
    pub fn wall_of(&self, t: f64) -> u64 {
        let ns = ((t - self.t) / self.speed * 1e9).round();
        if ns <= 0.0 {
            self.ns
        } else {
            self.ns.saturating_add(ns as u64)
        }
    }

    /// The simulated time that falls at wall instant `now_ns`.
    pub fn sim_of(&self, now_ns: u64) -> f64 {
        self.t + (now_ns as f64 - self.ns as f64) * 1e-9 * self.speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_and_sim_time_map_both_ways() {
        // Simulated 100 s at 5 s; at speed 10, simulated 102 s fall 0.2 s later.
        let e = Epoch {
            ns: 5_000_000_000,
            t: 100.0,
            speed: 10.0,
        };
        assert_eq!(e.wall_of(102.0), 5_200_000_000);
        assert_eq!(e.wall_of(100.0), 5_000_000_000);
        assert_eq!(e.wall_of(99.0), 5_000_000_000);
        assert!((e.sim_of(5_200_000_000) - 102.0).abs() < 1e-9);
        assert!((e.sim_of(4_900_000_000) - 99.0).abs() < 1e-9);
    }

    #[test]
    fn sleeping_until_an_absolute_deadline_never_wakes_early() {
        let start = monotonic_ns();
        let deadline = start + 3_000_000;
        while sleep_until(deadline) == Wake::Signal {}
        let woke = monotonic_ns();
        assert!(woke >= deadline, "woke {} ns early", deadline - woke);
        // A deadline in the past returns at once (the hang guard is the test's own).
        assert_eq!(sleep_until(start), Wake::Deadline);
    }
}
