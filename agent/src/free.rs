//! The agent process in free mode (`clock.mode = "free"`): an on-board computer on its
//! own OS timer. It says hello, waits for the run's epoch (the first fix that carries
//! it; the world's one wake-up tells it when to look), then, for each tick of its
//! sensor clock, sleeps until the tick's instant on the machine's monotonic clock (an
//! absolute deadline: a late wake-up never pushes the next one back), reads its robot's
//! newest fix from the fixes blackboard and the radio copies its inbox received since
//! the last tick, computes, and publishes its command with what
//! it measured: how late the timer woke it, how long it took, how many ticks it skipped.
//! Once flying it never waits for the world; nothing wakes it but its timer.
//!
//! It starts over (a fresh controller and a hello) when its fix says the world put its
//! robot on failsafe, and exits on the shutdown flag, SIGINT/SIGTERM, when the world
//! is gone, or when its controller fails. The loop is the same over any transport ([`FreeLink`]): iceoryx2 on the
//! world's machine, zenoh on another (whose world instants it puts on its own clock).
//! Not for: the lockstep and realtime loop (see `process`), a transport's details (see
//! `free_ipc`).

use crate::agent::{Agent, SenseError};
use crate::controller::Controller;
use crate::free_link::FreeLink;
use crate::hostile::garbage;
use std::sync::Arc;
use std::time::{Duration, Instant};
use swarm_ipc::signals;
use swarm_ipc::timer::{monotonic_ns, sleep_until, Epoch, Wake};
use swarm_model::config::Config;
use swarm_model::protocol::{RadioMsg, SenseHeader, PROTOCOL_VERSION, SENSE_FLAG_SHUTDOWN};

/// How long a waiting agent (before the epoch) blocks on its wake event before it looks
/// at its fix again. The world notifies every agent once when it publishes the epoch,
/// 50 ms before its first step; a thousand agents polling every 10 ms instead slowed the
/// join of a 1000-agent run from 4 s to 15 s.
const EPOCH_WAIT: Duration = Duration::from_millis(500);
/// How often the agent checks that the world is still there.
const WORLD_CHECK: Duration = Duration::from_millis(500);

/// Who this agent is: its id, whether it is hostile, and its controller (the
/// registry's, `controllers::from_config`, or one its caller built).
pub struct Me {
    pub id: u32,
    pub hostile: bool,
    pub controller: Arc<dyn Controller>,
}

struct FreeAgent<'a, L: FreeLink> {
    args: &'a Me,
    cfg: &'a Config,
    link: &'a mut L,
    agent: Agent,
    /// Commands since the hello (the seq of the next is one more).
    seq: u64,
    /// The rejoin count this agent's hello answered.
    rejoin: u32,
    /// The run's epoch on the world's clock, as its fix gives it.
    epoch_world_ns: u64,
    msgs: Vec<RadioMsg>,
    last_world_check: Instant,
}

/// Runs the free-mode loop over `link` until the run ends.
pub fn run<L: FreeLink>(args: &Me, cfg: &Config, link: &mut L) -> Result<(), L::Error> {
    swarm_ipc::timer::set_timer_slack_ns(1);
    let rejoin = link.fix().rejoin;
    let mut a = FreeAgent {
        args,
        cfg,
        link,
        agent: Agent::with_controller(args.id, cfg, args.controller.clone()),
        seq: 0,
        rejoin,
        epoch_world_ns: 0,
        msgs: Vec::new(),
        last_world_check: Instant::now(),
    };
    a.fly()
}

impl<L: FreeLink> FreeAgent<'_, L> {
    fn world_gone(&mut self) -> Result<(), L::Error> {
        if self.last_world_check.elapsed() >= WORLD_CHECK {
            self.last_world_check = Instant::now();
            self.link.check_world()?;
        }
        Ok(())
    }

    /// Says hello with a fresh controller and waits for the run's epoch; returns it
    /// with the first tick to serve, its inbox emptied (a new controller starts with an
    /// empty table). `None`: the run is over.
    fn hello(&mut self) -> Result<Option<(Epoch, f64)>, L::Error> {
        self.agent = Agent::with_controller(self.args.id, self.cfg, self.args.controller.clone());
        self.seq = 0;
        self.link.hello(&self.agent.hello())?;
        loop {
            let fix = self.link.fix();
            if fix.flags & SENSE_FLAG_SHUTDOWN != 0 || signals::interrupted() {
                return Ok(None);
            }
            if fix.epoch_ns != 0 {
                self.epoch_world_ns = fix.epoch_ns;
                let epoch = Epoch {
                    ns: self.link.local_ns(fix.epoch_ns),
                    t: fix.epoch_t,
                    speed: self.cfg.clock.speed,
                };
                self.rejoin = fix.rejoin;
                let now = epoch.sim_of(monotonic_ns());
                let mut first = self.agent.first_tick();
                if first < now {
                    // Joining mid-run (a restart, a rejoin): the ticks that passed are gone.
                    first = self.agent.skip_to(now);
                }
                if !self.drain_inbox(false)? {
                    return Ok(None);
                }
                return Ok(Some((epoch, first)));
            }
            self.world_gone()?;
            self.link.wait_world(EPOCH_WAIT);
        }
    }

    /// Takes every inbox sample that arrived: their messages into `msgs` if `keep`,
    /// else dropped (and `msgs` emptied). `false`: a sample said the run is over.
    fn drain_inbox(&mut self, keep: bool) -> Result<bool, L::Error> {
        if !keep {
            self.msgs.clear();
        }
        let (id, msgs) = (self.args.id, &mut self.msgs);
        let mut more = true;
        self.link.drain_inbox(&mut |h, payload| {
            if h.flags & SENSE_FLAG_SHUTDOWN != 0 {
                more = false;
                return false;
            }
            if h.version != PROTOCOL_VERSION || h.agent != id {
                swarm_ipc::eline!(
                    "swarm agent {}: ignoring an inbox sample for agent {} (version {})",
                    id,
                    h.agent,
                    h.version
                );
                return true;
            }
            if keep {
                msgs.extend_from_slice(payload);
            }
            true
        })?;
        Ok(more)
    }

    /// Flies until the shutdown flag or a signal (`Ok`) or a failure (`Err`).
    fn fly(&mut self) -> Result<(), L::Error> {
        let Some((mut epoch, mut next)) = self.hello()? else {
            return Ok(());
        };
        loop {
            // The world's clock on this machine's, as the link now estimates it.
            epoch.ns = self.link.local_ns(self.epoch_world_ns);
            let deadline = epoch.wall_of(next);
            if sleep_until(deadline) == Wake::Signal {
                if signals::interrupted() {
                    return Ok(());
                }
                continue;
            }
            let woke = monotonic_ns();
            if signals::interrupted() {
                return Ok(());
            }
            let fix = self.link.fix();
            if fix.flags & SENSE_FLAG_SHUTDOWN != 0 {
                return Ok(());
            }
            if fix.rejoin != self.rejoin {
                // The world put this robot on failsafe: start over on a clean slate.
                match self.hello()? {
                    Some((e, first)) => {
                        epoch = e;
                        next = first;
                        continue;
                    }
                    None => return Ok(()),
                }
            }
            if !self.drain_inbox(true)? {
                return Ok(());
            }
            let index = self.agent.clock_index();
            self.seq += 1;
            let now = epoch.sim_of(woke).max(next);
            let h = SenseHeader {
                version: PROTOCOL_VERSION,
                agent: self.args.id,
                seq: self.seq,
                step: fix.step,
                t: now,
                pos: fix.pos,
                vel: fix.vel,
                target: fix.target,
                n_msgs: self.msgs.len() as u32,
                flags: 0,
            };
            match self.agent.on_sense(&h, &self.msgs) {
                Ok(mut c) => {
                    // The broadcast carries the fix's own time, not the tick's.
                    c.broadcast.stamp = fix.t.min(now);
                    c.wake_late_ns = woke.saturating_sub(deadline);
                    c.skipped_ticks = (self.agent.clock_index() - index).saturating_sub(1) as u32;
                    next = c.next_tick;
                    if self.args.hostile {
                        for g in garbage(&c, self.cfg.robot.v_max, true) {
                            self.link.publish(&g)?;
                        }
                    }
                    c.compute_ns = monotonic_ns().saturating_sub(woke);
                    self.link.publish(&c)?;
                }
                Err(SenseError::Controller(e)) => return Err(e.into()),
                Err(e) => {
                    // A fix the controller refuses (not yet published, say): keep the
                    // schedule, skip this tick's command.
                    swarm_ipc::eline!("swarm agent {}: ignoring a fix: {e}", self.args.id);
                    self.seq -= 1;
                    next = self.agent.skip_to(now);
                }
            }
            self.msgs.clear();
            self.world_gone()?;
        }
    }
}
