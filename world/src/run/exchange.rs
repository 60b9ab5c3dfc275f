//! The world process's side of the step loop: sense samples out to the agent processes
//! and their commands back over iceoryx2, lockstep (wait for every due agent, up to
//! `clock.agent_timeout`) or realtime (paced to the wall clock, take what has arrived),
//! with rejoins, timeouts, health samples and the sense-to-command latency.
//! Not for: the services' set-up (see `ports`) or the process's lifecycle (see `process`).

use crate::run::control::{emit, ToSupervisor, ToWorld};
use crate::run::driver::Exchange;
use crate::run::error::ExchangeError;
use crate::run::free_state::FreeRun;
use crate::run::ports::{clean_dead_nodes, Ports};
use crate::run::report::{Health, LatencyHistogram};
use crate::run::telemetry::Telemetry;
use crate::sim::rejection::Rejection;
use crate::sim::step::{SlotState, World};
use crossbeam_channel::Receiver;
use iceoryx2::port::listener::ListenerWaitError;
use std::time::{Duration, Instant};
use swarm_ipc::signals;
use swarm_model::config::ClockMode;
use swarm_model::protocol::{Command, SenseHeader, HELLO_SEQ, PROTOCOL_VERSION, SENSE_FLAG_REJOIN};
use swarm_rundir::Pacing;

/// The world's side of the sense/command exchange over iceoryx2.
pub(super) struct IpcExchange {
    pub(super) ports: Ports,
    pub(super) iox: iceoryx2::config::Config,
    pub(super) control: Receiver<ToWorld>,
    pub(super) mode: ClockMode,
    pub(super) agent_timeout: Duration,
    /// Realtime: wall instant of step 0 and wall seconds per step.
    pub(super) pace: Option<(Instant, u64, f64)>,
    /// When the outstanding sample of each agent was sent.
    pub(super) sent_at: Vec<Option<Instant>>,
    pub(super) waiting: Vec<bool>,
    pub(super) n_waiting: usize,
    /// Sense-to-command latency of the whole run, and since the last health sample.
    pub(super) latency: LatencyHistogram,
    pub(super) latency_window: LatencyHistogram,
    pub(super) pacing: Pacing,
    pub(super) rejected_reported: Vec<u32>,
    pub(super) stop: bool,
    pub(super) cmds: Vec<Command>,
    pub(super) notified: Vec<u32>,
    pub(super) last_progress: Instant,
    pub(super) last_stall_scan: Instant,
    pub(super) telemetry: Telemetry,
    /// Free mode only.
    pub(super) free: Option<FreeRun>,
}

/// Shorter waits are polled: iceoryx2's timed wait turns a timeout that rounds to
/// zero into "block forever".
const MIN_BLOCKING_WAIT: Duration = Duration::from_millis(1);

/// What ends a wait for the agents' words before its deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum WaitEnd {
    /// Nothing: the words are taken as they come until the deadline (realtime's step).
    Deadline,
    /// Every awaited agent has answered (lockstep's step); the wait polls briefly before
    /// it blocks.
    AllAnswered,
    /// Every robot is active: the last hello of the join has come.
    AllJoined,
}

/// How long a lockstep world polls (yielding) for answers before it blocks.
fn spin() -> Duration {
    static SPIN: std::sync::OnceLock<Duration> = std::sync::OnceLock::new();
    *SPIN.get_or_init(|| {
        let us = std::env::var("SWARM_SPIN_US")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(300);
        Duration::from_micros(us)
    })
}

/// Rejections logged per agent before the world only counts them.
const REJECTIONS_LOGGED_PER_AGENT: u32 = 20;

impl IpcExchange {
    fn rejoin_request(&mut self, world: &World, id: u32) {
        let h = SenseHeader {
            version: PROTOCOL_VERSION,
            agent: id,
            t: world.time(),
            step: world.step(),
            flags: SENSE_FLAG_REJOIN,
            ..Default::default()
        };
        let _ = self.ports.send(id, &h, &[]);
    }

    fn stop_waiting_for(&mut self, id: u32) {
        if self.waiting[id as usize] {
            self.waiting[id as usize] = false;
            self.n_waiting -= 1;
        }
        self.sent_at[id as usize] = None;
    }

    /// Reads and applies everything agent `id` sent.
    pub(super) fn handle(&mut self, world: &mut World, id: u32) {
        if id as usize >= self.ports.command.len() {
            return;
        }
        let mut cmds = std::mem::take(&mut self.cmds);
        self.ports.receive(id, &mut cmds);
        for c in &cmds {
            if c.seq == HELLO_SEQ && c.version == PROTOCOL_VERSION && c.agent == id {
                let was = world.slot_state(id);
                world.join(id, c.next_tick);
                self.stop_waiting_for(id);
                if let Some(f) = &mut self.free {
                    f.heard(id);
                }
                if was != Some(SlotState::Waiting) {
                    self.telemetry.rejoined();
                    emit(&ToSupervisor::Rejoined {
                        agent: id,
                        t: world.time(),
                    });
                }
                continue;
            }
            if self.free.is_some() {
                match world.offer(id, c) {
                    Ok(true) => {
                        if let Some(f) = &mut self.free {
                            f.heard(id);
                        }
                    }
                    Ok(false) => {}
                    Err(r) => self.report_rejection(world, id, &r),
                }
                continue;
            }
            match world.submit(id, c) {
                Ok(()) => {
                    if let Some(at) = self.sent_at[id as usize] {
                        let us = at.elapsed().as_secs_f64() * 1e6;
                        self.latency.add(us);
                        self.latency_window.add(us);
                    }
                    self.stop_waiting_for(id);
                }
                Err(r) => self.report_rejection(world, id, &r),
            }
        }
        self.cmds = cmds;
    }

    fn report_rejection(&mut self, world: &World, id: u32, r: &Rejection) {
        let n = &mut self.rejected_reported[id as usize];
        *n += 1;
        if *n <= REJECTIONS_LOGGED_PER_AGENT {
            let mut reason = r.to_string();
            if *n == REJECTIONS_LOGGED_PER_AGENT {
                reason.push_str(" (further rejections of this agent are only counted)");
            }
            emit(&ToSupervisor::Rejected {
                agent: id,
                t: world.time(),
                reason,
            });
        }
    }

    pub(super) fn poll_control(&mut self, world: &mut World) {
        while let Ok(m) = self.control.try_recv() {
            match m {
                ToWorld::Stop => self.stop = true,
                ToWorld::Sample => {
                    let health = Health {
                        t: world.time(),
                        world: world.stats(),
                        radio: world.radio_stats(),
                        collisions: world.collisions(),
                        latency_us: self.latency_window.latency(),
                        pacing: self.pacing,
                        active: (0..world.agents() as u32)
                            .filter(|&i| world.slot_state(i) == Some(SlotState::Active))
                            .count() as u32,
                    };
                    self.latency_window.clear();
                    emit(&ToSupervisor::Health {
                        health: Box::new(health),
                    });
                }
                ToWorld::Down { agent } => {
                    if (agent as usize) < world.agents() {
                        world.set_down(agent);
                        self.telemetry.down(agent);
                        self.stop_waiting_for(agent);
                        let removed_nodes = clean_dead_nodes(&self.iox);
                        emit(&ToSupervisor::Cleaned {
                            agent,
                            t: world.time(),
                            removed_nodes,
                        });
                    }
                }
            }
        }
    }

    /// An agent that has not answered for `clock.agent_timeout` goes on failsafe.
    pub(super) fn time_out(&mut self, world: &mut World, id: u32) {
        world.set_down(id);
        self.telemetry.stalled(id);
        self.stop_waiting_for(id);
        match &mut self.free {
            Some(f) => f.request_rejoin(id),
            None => self.rejoin_request(world, id),
        }
        emit(&ToSupervisor::AgentTimeout {
            agent: id,
            t: world.time(),
        });
    }

    /// Takes the agents' words (answers, hellos) that arrive until `until` passes, or
    /// until `end` is reached if that is sooner. A wait that a signal ended goes round
    /// to the checks; one that failed otherwise is an error.
    pub(super) fn collect(
        &mut self,
        world: &mut World,
        until: Instant,
        end: WaitEnd,
    ) -> Result<(), ExchangeError> {
        let n = self.ports.command.len() as u32;
        let all_active =
            |world: &World| (0..n).all(|i| world.slot_state(i) == Some(SlotState::Active));
        let lockstep = end == WaitEnd::AllAnswered;
        loop {
            self.poll_control(world);
            if self.stop || (lockstep && self.n_waiting == 0) {
                return Ok(());
            }
            let now = Instant::now();
            if now >= until {
                return Ok(());
            }
            let slice = (until - now).min(Duration::from_millis(50));
            self.notified.clear();
            let notified = &mut self.notified;
            // Lockstep: poll and yield the core for a short while before blocking. The
            // answers usually come within tens of microseconds, and a blocked world lets
            // its vCPU halt, which costs a hypervisor wake-up per step on this kind of VM
            // (see docs/PERFORMANCE.md). Yielding keeps the core for the agents.
            // The poll looks at the awaited agents' command subscribers, in shared memory
            // (no system call); the event is drained once it found something, so that
            // the agents' notifications never fill its socket.
            let mut r: Result<u64, ListenerWaitError> = Ok(0);
            if lockstep {
                let spin_until = Instant::now() + spin();
                while notified.is_empty() && Instant::now() < spin_until {
                    for (id, _) in self.waiting.iter().enumerate().filter(|(_, w)| **w) {
                        if self.ports.has_command(id as u32) {
                            notified.push(id as u32);
                        }
                    }
                    if !notified.is_empty() {
                        r = self
                            .ports
                            .answered
                            .try_wait(|e| notified.push(e.id.as_value() as u32));
                        break;
                    }
                    std::thread::yield_now();
                }
            }
            if notified.is_empty() && r.is_ok() {
                if slice < MIN_BLOCKING_WAIT {
                    // A timeout that rounds to zero would make the wait block forever
                    // (SO_RCVTIMEO = 0): poll out the last moments instead.
                    r = self
                        .ports
                        .answered
                        .try_wait(|e| notified.push(e.id.as_value() as u32));
                    std::thread::yield_now();
                } else {
                    r = swarm_ipc::wait_and_take(&self.ports.answered, slice, |e| {
                        notified.push(e.id.as_value() as u32)
                    });
                }
            }
            if let Err(e) = r {
                match ExchangeError::of_wait(e) {
                    Some(failed) => return Err(failed),
                    // Interrupted wait (a signal): loop to the checks.
                    None => continue,
                }
            }
            self.notified.sort_unstable();
            self.notified.dedup();
            for k in 0..self.notified.len() {
                let id = self.notified[k];
                self.handle(world, id);
            }
            if end == WaitEnd::AllJoined && !self.notified.is_empty() && all_active(world) {
                return Ok(());
            }
        }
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

    pub(super) fn progress(&mut self, world: &World) {
        if self.last_progress.elapsed() >= Duration::from_millis(500) {
            self.last_progress = Instant::now();
            emit(&ToSupervisor::Progress { t: world.time() });
        }
    }
}

impl Exchange for IpcExchange {
    type Error = ExchangeError;

    fn exchange(&mut self, world: &mut World, due: &[u32]) -> Result<(), ExchangeError> {
        self.telemetry.step(world);
        let now = Instant::now();
        for &id in due {
            let ports = &mut self.ports;
            if !world.sense_with(id, |h, msgs| ports.send(id, h, &msgs))? {
                // Unreachable: put it on failsafe now rather than wait for a timeout.
                eprintln!(
                    "swarm world: agent {id} is unreachable (its sense sample reached no subscriber: \
                     process gone, or a file-descriptor limit hit); robot on failsafe"
                );
                self.time_out(world, id);
                continue;
            }
            self.sent_at[id as usize] = Some(now);
            if !self.waiting[id as usize] {
                self.waiting[id as usize] = true;
                self.n_waiting += 1;
            }
        }
        match self.mode {
            // No agent is ever due in free mode, and nobody is waited for.
            ClockMode::Free => return self.free_step(world),
            ClockMode::Lockstep => {
                let deadline = now + self.agent_timeout;
                self.collect(world, deadline, WaitEnd::AllAnswered)?;
                if !self.stop && self.n_waiting > 0 && Instant::now() >= deadline {
                    for id in 0..self.waiting.len() as u32 {
                        if self.waiting[id as usize] {
                            self.time_out(world, id);
                        }
                    }
                }
            }
            ClockMode::Realtime => {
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
                let lag = Instant::now()
                    .saturating_duration_since(end - Duration::from_secs_f64(per_step));
                self.note_lag(world, lag.as_secs_f64() - per_step, per_step);
                self.collect(world, end, WaitEnd::Deadline)?;
                if self.last_stall_scan.elapsed() >= Duration::from_millis(100) {
                    self.last_stall_scan = Instant::now();
                    let stalled: Vec<u32> = (0..self.sent_at.len() as u32)
                        .filter(|&i| {
                            self.sent_at[i as usize]
                                .is_some_and(|t| t.elapsed() >= self.agent_timeout)
                        })
                        .collect();
                    for id in stalled {
                        self.time_out(world, id);
                    }
                }
            }
        }
        self.progress(world);
        Ok(())
    }

    fn should_stop(&mut self) -> bool {
        self.stop || signals::interrupted()
    }
}
