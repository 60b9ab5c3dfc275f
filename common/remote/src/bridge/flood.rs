//! The flood limit of a remote agent (docs/AGENT_PROTOCOL.md, the zenoh transport): in
//! each second of wall time, counted from its first message, an agent may send
//! `16 + 4 ×` the sense samples the bridge forwarded to it in that second (lockstep and
//! realtime), or `16 + 4 ×` its ticks per second (free mode); once over, everything it
//! sends is dropped for the rest of that second. Its clock queries have a budget of
//! their own, [`CLOCK_QUERIES_PER_S`] a second.
//! Not for: counting what was dropped (see `record`).

use swarm_model::config::{ClockMode, Config};

/// What every agent may send in a second, whatever it was sent.
pub(super) const SLACK: u64 = 16;
/// What each sense sample (free mode: each tick) adds to it.
pub(super) const PER_SAMPLE: u64 = 4;
/// Clock queries a second: the 8 of an admission and one a second, twice over.
pub(super) const CLOCK_QUERIES_PER_S: u64 = 16;

const SECOND_NS: u64 = 1_000_000_000;

/// The allowance of one agent in one-second windows.
#[derive(Debug, Default)]
pub(super) struct Budget {
    /// The start of the current window (monotonic ns), if one began.
    start: Option<u64>,
    /// Messages passed in it.
    used: u64,
    /// The count of what earns allowance at its start.
    mark: u64,
    /// Over the limit: nothing passes until the window ends.
    over: bool,
}

/// What a window allows: `fixed`, and `per_earned` for each thing earned in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Limit {
    pub(super) fixed: u64,
    pub(super) per_earned: u64,
}

impl Limit {
    /// The command limit of a run: `16 + 4 ×` the sense samples of the window; in free
    /// mode `16 + 4 ×` the ticks a second of the agents' sensor clocks.
    pub(super) fn commands(cfg: &Config) -> Limit {
        match cfg.clock.mode {
            ClockMode::Free => {
                let ticks = (cfg.clock.speed / cfg.robot.sensor_period).ceil() as u64;
                Limit {
                    fixed: SLACK + PER_SAMPLE * ticks,
                    per_earned: 0,
                }
            }
            _ => Limit {
                fixed: SLACK,
                per_earned: PER_SAMPLE,
            },
        }
    }

    pub(super) fn clock_queries() -> Limit {
        Limit {
            fixed: CLOCK_QUERIES_PER_S,
            per_earned: 0,
        }
    }
}

impl Budget {
    /// Whether one more message passes at `now_ns`, `earned` being the running count of
    /// what earns allowance (the sense samples forwarded so far).
    pub(super) fn take(&mut self, now_ns: u64, earned: u64, limit: Limit) -> bool {
        if self
            .start
            .is_none_or(|s| now_ns.saturating_sub(s) >= SECOND_NS)
        {
            *self = Budget {
                start: Some(now_ns),
                used: 0,
                mark: earned,
                over: false,
            };
        }
        let allowed = limit.fixed + limit.per_earned * earned.saturating_sub(self.mark);
        if self.over || self.used >= allowed {
            self.over = true;
            return false;
        }
        self.used += 1;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    #[test]
    fn a_flooder_is_cut_for_the_rest_of_its_second_and_passes_again_in_the_next() {
        let l = Limit {
            fixed: 16,
            per_earned: 4,
        };
        let mut b = Budget::default();
        // 16, and 4 for each of 2 samples forwarded in the window.
        let passed = (0..100).filter(|&k| b.take(k * MS, 2, l)).count();
        assert_eq!(passed, 16, "nothing earned yet in this window");
        // Samples earned after the cut do not reopen it.
        assert!(!b.take(500 * MS, 10, l));
        let mut b = Budget::default();
        assert!(b.take(0, 0, l));
        let passed = (1..100).filter(|&k| b.take(k * MS, 2, l)).count();
        assert_eq!(passed + 1, 16 + 8);
        // The next second starts afresh.
        assert!(b.take(1000 * MS, 2, l));
    }

    #[test]
    fn an_agent_that_answers_each_sample_once_is_never_cut() {
        let l = Limit {
            fixed: 16,
            per_earned: 4,
        };
        let mut b = Budget::default();
        for k in 0..10_000u64 {
            assert!(b.take(k * MS / 3, k + 1, l), "command {k}");
        }
    }

    #[test]
    fn free_mode_allows_four_times_the_ticks_a_second() {
        let mut cfg = Config::default();
        cfg.clock.mode = ClockMode::Free;
        cfg.clock.speed = 2.0;
        cfg.robot.sensor_period = 0.1;
        assert_eq!(
            Limit::commands(&cfg),
            Limit {
                fixed: 16 + 4 * 20,
                per_earned: 0
            }
        );
        cfg.clock.mode = ClockMode::Realtime;
        assert_eq!(Limit::commands(&cfg).per_earned, 4);
    }
}
