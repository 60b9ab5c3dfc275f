//! What the bench's rows with remote agents report and are judged by: the clock figures
//! of a realtime or free run (sense-to-command latency, timer lateness, late ticks, the
//! world's pacing, and the round-trip times of the remote agents' clock exchanges from
//! summary.json's `"remote"` object), local against remote at the same N, and the
//! targets of issue 27 (the lockstep tick over zenoh within 3× of the local one at
//! N = 100; free-running remote agents with timer lateness p99 ≤ 2 ms and no late tick).
//! Not for: running anything (see the parent module and `remote_run`).

use serde::Serialize;
use swarm_rundir::remote::Remote;
use swarm_rundir::Summary;

/// The lockstep tick over zenoh may cost at most this many local ones (at N = 100).
pub const LOCKSTEP_TARGET: f64 = 3.0;

/// Free mode with remote agents: the agents' timer lateness p99 may be at most this.
pub const FREE_TIMER_P99_MS: f64 = 2.0;

/// Whether a lockstep tick over zenoh costing `ratio` local ones meets its target.
pub fn lockstep_on_target(ratio: f64) -> bool {
    ratio <= LOCKSTEP_TARGET
}

/// Round-trip times (ms).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rtt {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

/// What one realtime or free run's clocks did.
#[derive(Debug, Clone, Serialize)]
pub struct TimedFigures {
    /// Sense-to-command latency p99 (wall ms), where the run measured it.
    pub latency_p99_ms: Option<f64>,
    /// Free mode: the agents' timer lateness p99 (wall ms).
    pub timer_late_p99_ms: Option<f64>,
    pub agent_ticks: u64,
    pub late_ticks: u64,
    /// World steps that began more than a step late.
    pub behind_steps: Option<u64>,
    /// The remote agents' clock exchanges, all agents together (absent without remote
    /// agents, or from a build whose summary has no `"remote"` object).
    pub rtt_ms: Option<Rtt>,
    /// Free mode: timer lateness p99 ≤ [`FREE_TIMER_P99_MS`] and no late tick; `None`
    /// in realtime (no target of its own here).
    pub meets_target: Option<bool>,
}

impl TimedFigures {
    /// The figures of the run whose summary is `s`.
    pub fn of(s: &Summary) -> TimedFigures {
        let timer = s.free.and_then(|f| f.timer_late_us).map(|l| l.p99 * 1e-3);
        TimedFigures {
            latency_p99_ms: s.latency_us.map(|l| l.p99 * 1e-3),
            timer_late_p99_ms: timer,
            agent_ticks: s.agent_ticks,
            late_ticks: s.late_ticks,
            behind_steps: s.pacing.map(|p| p.behind_steps),
            rtt_ms: rtt_of(s.remote.as_ref()),
            meets_target: s
                .free
                .map(|_| timer.is_some_and(|p| p <= FREE_TIMER_P99_MS) && s.late_ticks == 0),
        }
    }
}

/// The total round-trip times of a summary's `"remote"` object.
fn rtt_of(remote: Option<&Remote>) -> Option<Rtt> {
    let r = remote?.total.rtt_ms?;
    Some(Rtt {
        p50: r.p50,
        p99: r.p99,
        max: r.max,
    })
}

/// A realtime or free run at speed 1, local and remote at the same N and duration.
#[derive(Debug, Clone, Serialize)]
pub struct TimedRow {
    pub mode: String,
    pub agents: u32,
    pub sim_s: f64,
    pub local: TimedFigures,
    pub remote: TimedFigures,
}

impl TimedRow {
    pub fn new(
        mode: &str,
        agents: u32,
        sim_s: f64,
        local: TimedFigures,
        remote: TimedFigures,
    ) -> TimedRow {
        TimedRow {
            mode: mode.to_string(),
            agents,
            sim_s,
            local,
            remote,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lockstep_target_is_three_local_ticks() {
        assert!(lockstep_on_target(3.0));
        assert!(!lockstep_on_target(3.01));
    }

    #[test]
    fn the_round_trips_are_the_remote_objects_total_or_absent() {
        let mut remote = Remote::default();
        assert_eq!(rtt_of(Some(&remote)), None, "no exchange, no round trip");
        remote.total.rtt_ms = Some(swarm_rundir::remote::RttMs {
            p50: 0.1,
            p99: 0.5,
            max: 2.0,
        });
        assert_eq!(
            rtt_of(Some(&remote)),
            Some(Rtt {
                p50: 0.1,
                p99: 0.5,
                max: 2.0
            })
        );
        assert_eq!(rtt_of(None), None);
    }
}
