//! The world process's clock keeping: the sense-to-command latency (over the whole run
//! and since the last health sample), the wall-clock pace of a realtime run, and the
//! pacing figures of realtime and free mode (steps begun late, the largest lag).
//! Not for: free mode's sleep to each step's instant (see `run::free`) or the latency
//! histogram itself (see `run::report`).

use crate::run::report::LatencyHistogram;
use crate::sim::step::World;
use std::time::{Duration, Instant};
use swarm_rundir::{Latency, Pacing};

/// Latency and pacing of the world process's run.
#[derive(Default)]
pub(super) struct Timing {
    /// Realtime: wall instant of step 0 and wall seconds per step.
    pace: Option<(Instant, u64, f64)>,
    /// Sense-to-command latency of the whole run, and since the last health sample.
    latency: LatencyHistogram,
    latency_window: LatencyHistogram,
    pacing: Pacing,
}

impl Timing {
    /// A command came `us` µs after its sample (or, in free mode, after its wake-up).
    #[inline]
    pub(super) fn add_latency(&mut self, us: f64) {
        self.latency.add(us);
        self.latency_window.add(us);
    }

    /// The latency since the previous call (the previous health sample), which starts
    /// a new window.
    pub(super) fn take_window(&mut self) -> Option<Latency> {
        let l = self.latency_window.latency();
        self.latency_window.clear();
        l
    }

    /// The latency of the whole run.
    pub(super) fn run_latency(&self) -> Option<Latency> {
        self.latency.latency()
    }

    /// The pacing figures so far.
    pub(super) fn pacing(&self) -> Pacing {
        self.pacing
    }

    /// Realtime: the wall instant at which the current step ends (step 0 of the pace is
    /// the first step seen, at `now`), noting how late the step began.
    pub(super) fn realtime_end(&mut self, world: &World, now: Instant) -> Instant {
        let (t0, k0, per_step) = *self.pace.get_or_insert((now, world.step(), 0.0));
        let per_step = if per_step > 0.0 {
            per_step
        } else {
            let p = world.config().clock.dt / world.config().clock.speed;
            self.pace = Some((t0, k0, p));
            p
        };
        let end = t0 + Duration::from_secs_f64((world.step() + 1 - k0) as f64 * per_step);
        // Behind the clock by more than a whole step (the previous steps took too
        // long): count it. The lag is measured against the end of this step.
        let lag = Instant::now().saturating_duration_since(end - Duration::from_secs_f64(per_step));
        self.note_lag(world, lag.as_secs_f64() - per_step, per_step);
        end
    }

    /// The pacing of realtime and free mode: this step began `lag_s` after its wall
    /// instant; one that began more than a step (`per_step_s`) late is behind, counted
    /// and named in the debug log.
    pub(super) fn note_lag(&mut self, world: &World, lag_s: f64, per_step_s: f64) {
        self.pacing.max_lag_s = self.pacing.max_lag_s.max(lag_s.max(0.0));
        if lag_s > per_step_s {
            self.pacing.behind_steps += 1;
            swarm_ipc::debug!(
                "step {} (t = {:.3} s) began {:.1} ms late",
                world.step(),
                world.time(),
                lag_s * 1e3
            );
        }
    }
}
