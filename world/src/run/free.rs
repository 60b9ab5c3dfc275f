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

use super::error::ExchangeError;
use super::exchange::IpcExchange;
use super::free_state::{start_lead, FreeRun, STALL_SCAN};
use crate::sim::step::{SlotState, World};
use std::time::Instant;
use swarm_ipc::signals;
use swarm_ipc::timer::{monotonic_ns, sleep_until, Epoch, Wake};
use swarm_model::protocol::{Fix, SenseHeader, PROTOCOL_VERSION};

impl IpcExchange {
    fn free_run(&mut self) -> &mut FreeRun {
        self.free.as_mut().expect("free mode")
    }

    /// Writes every robot's fix now, with the run's epoch and its rejoin counter.
    fn write_fixes(&self, world: &World, epoch: Epoch) {
        let (Some(w), Some(f)) = (&self.ports.fixes, &self.free) else {
            return;
        };
        for id in 0..world.agents() as u32 {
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

    /// One step of free mode (see the module doc).
    pub(super) fn free_step(&mut self, world: &mut World) -> Result<(), ExchangeError> {
        // What the previous commit took.
        let mut taken = std::mem::take(&mut self.free_run().taken);
        world.drain_taken(&mut taken);
        for t in &taken {
            self.free_run().hist.add(t);
            self.timing.add_latency(t.compute_ns as f64 * 1e-3);
        }
        self.free_run().taken = taken;
        // Pace: sleep until this step's wall instant. The first step falls `start_lead`
        // from now, and its fixes (with the epoch) go out at once, so that every agent
        // waiting for the epoch has it before its first tick.
        let t = world.time();
        let speed = world.config().clock.speed;
        let epoch = match self.free_run().epoch {
            Some(e) => e,
            None => {
                let e = Epoch {
                    ns: monotonic_ns() + start_lead(world.agents() as u32).as_nanos() as u64,
                    t,
                    speed,
                };
                let f = self.free_run();
                f.epoch = Some(e);
                // Agents joined over a while: their silence counts from now.
                let now = Instant::now();
                f.last_heard.iter_mut().for_each(|h| *h = now);
                self.write_fixes(world, e);
                // The one wake-up of free mode: agents waiting for the epoch look now.
                for w in &self.ports.wake {
                    let _ = w.notify();
                }
                e
            }
        };
        let deadline = epoch.wall_of(t);
        while sleep_until(deadline) == Wake::Signal {
            if signals::interrupted() {
                break;
            }
        }
        let lag_ns = monotonic_ns().saturating_sub(deadline);
        self.timing
            .note_lag(world, lag_ns as f64 * 1e-9, world.config().clock.dt / speed);
        self.poll_control(world);
        // Every robot's fix, and the copies delivered to each since the last step.
        self.write_fixes(world, epoch);
        let n = world.agents() as u32;
        let f = self.free.as_mut().expect("free mode");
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
