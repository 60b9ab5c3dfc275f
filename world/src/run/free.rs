//! The world process's side of free mode (`clock.mode = "free"`): it never wakes and
//! never waits for an agent. Each step it sleeps until the step's wall instant on the
//! run's monotonic clock (an absolute deadline, so lateness never accumulates), writes
//! every robot's fix into the fixes blackboard, publishes the radio copies delivered to
//! each agent into its inbox without notifying it, and reads whatever commands have
//! arrived, which the step's commit then takes (the newest per agent whose tick has come).
//!
//! A world that fell behind (it was stopped, or the machine was busy) does not move its
//! clock: the agents keep theirs on the same epoch, so the world catches up, running its
//! steps back to back until it is on time again; `pacing` records how many steps started
//! more than one step late and the largest lag. Commands computed meanwhile from stale
//! fixes take effect at the steps their ticks fall in.
//! Not for: the rules of taking commands (see `sim::step::free`) or the agents' timers.

use super::exchange::IpcExchange;
use super::report::LatencyHistogram;
use crate::sim::step::{SlotState, Taken, World};
use std::time::{Duration, Instant};
use swarm_ipc::signals;
use swarm_ipc::timer::{monotonic_ns, sleep_until, Epoch, Wake};
use swarm_model::protocol::{Fix, RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_rundir::{FreeTiming, Latency};

/// How often the world looks for agents that fell silent.
const STALL_SCAN: Duration = Duration::from_millis(100);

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
    fn add(&mut self, t: &Taken) {
        self.wake_late_us.add(t.wake_late_ns as f64 * 1e-3);
        self.compute_us.add(t.compute_ns as f64 * 1e-3);
        self.age_us.add(t.age_s * 1e6);
        self.fix_age_us.add(t.fix_age_s * 1e6);
    }
}

/// Free mode's state in the world process.
pub(super) struct FreeRun {
    /// Set at the first step.
    epoch: Option<Epoch>,
    speed: f64,
    /// Per agent: how often its robot was put on failsafe (the fix carries it).
    rejoin: Vec<u32>,
    /// Per agent: inbox samples published.
    inbox_seq: Vec<u64>,
    /// Per agent: when the world last heard a valid command or hello.
    last_heard: Vec<Instant>,
    last_stall_scan: Instant,
    taken: Vec<Taken>,
    msgs: Vec<RadioMsg>,
    hist: FreeHistograms,
}

impl FreeRun {
    pub(super) fn new(agents: usize, speed: f64) -> FreeRun {
        swarm_ipc::timer::set_timer_slack_ns(1);
        FreeRun {
            epoch: None,
            speed,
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

impl IpcExchange {
    fn free_run(&mut self) -> &mut FreeRun {
        self.free.as_mut().expect("free mode")
    }

    /// One step of free mode (see the module doc).
    pub(super) fn free_step(&mut self, world: &mut World) -> Result<(), String> {
        // What the previous commit took.
        let mut taken = std::mem::take(&mut self.free_run().taken);
        world.drain_taken(&mut taken);
        for t in &taken {
            self.free_run().hist.add(t);
            let us = t.compute_ns as f64 * 1e-3;
            self.latency.add(us);
            self.latency_window.add(us);
        }
        self.free_run().taken = taken;
        // Pace: sleep until this step's wall instant.
        let t = world.time();
        let speed = self.free_run().speed;
        let epoch = *self.free_run().epoch.get_or_insert(Epoch {
            ns: monotonic_ns(),
            t,
            speed,
        });
        let deadline = epoch.wall_of(t);
        while sleep_until(deadline) == Wake::Signal {
            if signals::interrupted() {
                break;
            }
        }
        let per_step_ns = world.config().clock.dt / speed * 1e9;
        let lag_ns = monotonic_ns().saturating_sub(deadline) as f64;
        self.pacing.max_lag_s = self.pacing.max_lag_s.max(lag_ns * 1e-9);
        if lag_ns > per_step_ns {
            self.pacing.behind_steps += 1;
        }
        self.poll_control(world);
        // Every robot's fix, and the copies delivered to each since the last step.
        let n = world.agents() as u32;
        let f = self.free.as_mut().expect("free mode");
        if let Some(w) = &self.ports.fixes {
            for id in 0..n {
                w.write(
                    id,
                    Fix {
                        epoch_t: epoch.t,
                        epoch_ns: epoch.ns,
                        rejoin: f.rejoin[id as usize],
                        ..world.fix_of(id)
                    },
                );
            }
        }
        for id in 0..n {
            world.free_inbox(id, &mut f.msgs);
            if f.msgs.is_empty() {
                continue;
            }
            f.inbox_seq[id as usize] += 1;
            let h = SenseHeader {
                version: PROTOCOL_VERSION,
                agent: id,
                seq: f.inbox_seq[id as usize],
                step: world.step(),
                t: world.time(),
                n_msgs: f.msgs.len() as u32,
                ..Default::default()
            };
            // No subscriber (an agent being restarted): the copies are lost with it.
            self.ports.publish(id, &h, &f.msgs)?;
        }
        // Whatever has arrived; the commit takes what is due.
        for id in 0..n {
            self.handle(world, id);
        }
        // Agents silent for `clock.agent_timeout` go on failsafe.
        let timeout = self.agent_timeout;
        let f = self.free_run();
        if f.last_stall_scan.elapsed() >= STALL_SCAN {
            f.last_stall_scan = Instant::now();
            let silent: Vec<u32> = (0..n)
                .filter(|&id| f.last_heard[id as usize].elapsed() >= timeout)
                .filter(|&id| world.slot_state(id) == Some(SlotState::Active))
                .collect();
            for id in silent {
                self.time_out(world, id);
            }
        }
        self.progress(world);
        Ok(())
    }
}
