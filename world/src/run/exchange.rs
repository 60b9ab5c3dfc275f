//! The world process's side of the step loop: sense samples out to the agent processes
//! and their commands back over iceoryx2, lockstep (wait for every due agent, up to
//! `clock.agent_timeout`) or realtime (paced to the wall clock, take what has arrived),
//! with rejoins, timeouts, health samples and the sense-to-command latency.
//! Not for: the services' set-up (see `ports`) or the process's lifecycle (see `process`).

use crate::run::awaited::Awaited;
use crate::run::control::{emit, ToSupervisor, ToWorld};
use crate::run::driver::Exchange;
use crate::run::error::ExchangeError;
use crate::run::free_state::FreeRun;
use crate::run::ports::Ports;
use crate::run::rejection_row::RejectionRow;
use crate::run::report::Health;
use crate::run::supervisor_link::SupervisorLink;
use crate::run::telemetry::Telemetry;
use crate::run::timing::Timing;
use crate::sim::step::{SlotState, World};
use crossbeam_channel::Receiver;
use iceoryx2::port::listener::ListenerWaitError;
use std::time::{Duration, Instant};
use swarm_ipc::signals;
use swarm_model::config::{ClockMode, Config};
use swarm_model::protocol::{Command, SenseHeader, HELLO_SEQ, PROTOCOL_VERSION, SENSE_FLAG_REJOIN};

/// The world's side of the sense/command exchange over iceoryx2.
pub(super) struct IpcExchange {
    pub(super) ports: Ports,
    mode: ClockMode,
    pub(super) agent_timeout: Duration,
    /// Whom the world waits for, and since when.
    awaited: Awaited,
    /// Lockstep: each agent's rejected commands in a row.
    rejection_row: RejectionRow,
    /// Latency and pacing.
    pub(super) timing: Timing,
    /// Control messages in, throttled reports out.
    link: SupervisorLink,
    pub(super) telemetry: Telemetry,
    /// Scratch: the commands read from one agent, the agents that notified.
    cmds: Vec<Command>,
    notified: Vec<u32>,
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

impl IpcExchange {
    /// The exchange of a run of `cfg` over `ports`, reading the supervisor's `control`
    /// messages; `iox` is the run's iceoryx2 configuration.
    pub(super) fn new(
        cfg: &Config,
        ports: Ports,
        iox: iceoryx2::config::Config,
        control: Receiver<ToWorld>,
        telemetry: Telemetry,
    ) -> IpcExchange {
        let n = cfg.agents as usize;
        IpcExchange {
            ports,
            mode: cfg.clock.mode,
            agent_timeout: Duration::from_secs_f64(cfg.clock.agent_timeout),
            awaited: Awaited::new(n),
            rejection_row: RejectionRow::new(n),
            timing: Timing::default(),
            link: SupervisorLink::new(control, iox, n),
            telemetry,
            cmds: Vec::new(),
            notified: Vec::new(),
            free: (cfg.clock.mode == ClockMode::Free).then(|| FreeRun::new(n)),
        }
    }

    /// Whether the supervisor asked the world to stop.
    pub(super) fn stop_requested(&self) -> bool {
        self.link.stop_requested()
    }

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
                self.awaited.forget(id);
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
                    Err(r) => self.link.report_rejection(world, id, &r),
                }
                continue;
            }
            match world.submit(id, c) {
                Ok(()) => {
                    if let Some(at) = self.awaited.sent_at(id) {
                        self.timing.add_latency(at.elapsed().as_secs_f64() * 1e6);
                    }
                    self.awaited.forget(id);
                    self.rejection_row.accepted(id);
                }
                Err(r) => {
                    self.link.report_rejection(world, id, &r);
                    if self.mode == ClockMode::Lockstep {
                        if let Some(count) = self.rejection_row.rejected(id) {
                            self.rejected_in_a_row(world, id, count);
                        }
                    }
                }
            }
        }
        self.cmds = cmds;
    }

    pub(super) fn poll_control(&mut self, world: &mut World) {
        while let Some(m) = self.link.next() {
            match m {
                // Noted by the link.
                ToWorld::Stop => {}
                ToWorld::Sample => {
                    let health = Health {
                        t: world.time(),
                        world: world.stats(),
                        radio: world.radio_stats(),
                        collisions: world.collisions(),
                        latency_us: self.timing.take_window(),
                        pacing: self.timing.pacing(),
                        active: (0..world.agents() as u32)
                            .filter(|&i| world.slot_state(i) == Some(SlotState::Active))
                            .count() as u32,
                    };
                    emit(&ToSupervisor::Health {
                        health: Box::new(health),
                    });
                }
                ToWorld::Down { agent } => {
                    if (agent as usize) < world.agents() {
                        world.set_down(agent);
                        self.telemetry.down(agent);
                        self.awaited.forget(agent);
                        let removed_nodes = self.link.clean_dead_nodes();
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
        self.awaited.forget(id);
        match &mut self.free {
            Some(f) => f.request_rejoin(id),
            None => self.rejoin_request(world, id),
        }
        emit(&ToSupervisor::AgentTimeout {
            agent: id,
            t: world.time(),
        });
    }

    /// Lockstep: agent `id`'s commands were rejected `count` times in a row
    /// (`limits::REJECTED_IN_A_ROW` or more). If its robot flies under its controller it
    /// goes on failsafe, as on a timeout, but at once and without a call to rejoin: the
    /// world waits for it no more (each wait would cost `clock.agent_timeout` of wall
    /// time) until it says hello again by itself.
    fn rejected_in_a_row(&mut self, world: &mut World, id: u32, count: u32) {
        if world.slot_state(id) != Some(SlotState::Active) {
            return;
        }
        world.set_down(id);
        self.telemetry.stalled(id);
        self.awaited.forget(id);
        emit(&ToSupervisor::RejectedInARow {
            agent: id,
            t: world.time(),
            count,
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
            if self.link.stop_requested() || (lockstep && self.awaited.n_waiting() == 0) {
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
                    for id in self.awaited.waiting_ids() {
                        if self.ports.has_command(id) {
                            notified.push(id);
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

    pub(super) fn progress(&mut self, world: &World) {
        self.link.progress(world);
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
                swarm_ipc::eline!(
                    "swarm world: agent {id} is unreachable (its sense sample reached no subscriber: \
                     process gone, or a file-descriptor limit hit); robot on failsafe"
                );
                self.time_out(world, id);
                continue;
            }
            self.awaited.sent(id, now);
        }
        match self.mode {
            // No agent is ever due in free mode, and nobody is waited for.
            ClockMode::Free => return self.free_step(world),
            ClockMode::Lockstep => {
                let deadline = now + self.agent_timeout;
                self.collect(world, deadline, WaitEnd::AllAnswered)?;
                if !self.link.stop_requested()
                    && self.awaited.n_waiting() > 0
                    && Instant::now() >= deadline
                {
                    for id in 0..self.awaited.agents() {
                        if self.awaited.is_waiting(id) {
                            self.time_out(world, id);
                        }
                    }
                }
            }
            ClockMode::Realtime => {
                let end = self.timing.realtime_end(world, now);
                self.collect(world, end, WaitEnd::Deadline)?;
                if let Some(stalled) = self.awaited.stalled(self.agent_timeout) {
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
        self.link.stop_requested() || signals::interrupted()
    }
}
