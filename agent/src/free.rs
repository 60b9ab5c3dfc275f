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
//! robot on failsafe, and exits on the shutdown flag, SIGINT/SIGTERM, or when the world
//! process is gone.
//! Not for: the lockstep and realtime loop (see `process`).

use crate::agent::Agent;
use crate::error::AgentError;
use crate::hostile::garbage;
use crate::ports::Ports;
use iceoryx2::prelude::*;
use std::time::{Duration, Instant};
use swarm_ipc::timer::{monotonic_ns, sleep_until, Epoch, Wake};
use swarm_ipc::{self as run_ipc, signals, IpcError, Side};
use swarm_model::config::Config;
use swarm_model::protocol::{Fix, RadioMsg, SenseHeader, PROTOCOL_VERSION, SENSE_FLAG_SHUTDOWN};

type FixEntry = iceoryx2::port::reader::EntryHandle<ipc::Service, u32, Fix>;

/// How long a waiting agent (before the epoch) blocks on its wake event before it looks
/// at its fix again. The world notifies every agent once when it publishes the epoch,
/// 50 ms before its first step; a thousand agents polling every 10 ms instead slowed the
/// join of a 1000-agent run from 4 s to 15 s.
const EPOCH_WAIT: Duration = Duration::from_millis(500);
/// How often the agent checks that the world process is still there.
const WORLD_CHECK: Duration = Duration::from_millis(500);

/// Who this agent is: its id, the world it belongs to, and whether it is hostile.
pub(crate) struct Me {
    pub(crate) id: u32,
    pub(crate) world_pid: u32,
    pub(crate) hostile: bool,
}

/// The agent's reader of the fixes blackboard, on its own entry.
struct FixReader {
    entry: FixEntry,
    _reader: iceoryx2::port::reader::Reader<ipc::Service, u32>,
    _service: swarm_ipc::FixesService,
}

impl FixReader {
    fn open(node: &Node<ipc::Service>, id: u32, agents: usize) -> Result<FixReader, IpcError> {
        let service = run_ipc::fixes_service(node, agents, Side::Agent)?;
        let reader = service
            .reader_builder()
            .create()
            .map_err(IpcError::port("cannot read the fixes blackboard"))?;
        let entry = reader.entry::<Fix>(&id).map_err(IpcError::port(
            "my entry of the fixes blackboard is missing",
        ))?;
        Ok(FixReader {
            entry,
            _reader: reader,
            _service: service,
        })
    }

    fn get(&self) -> Fix {
        *self.entry.get()
    }
}

struct FreeAgent<'a> {
    args: &'a Me,
    cfg: &'a Config,
    ports: &'a Ports,
    fixes: FixReader,
    agent: Agent,
    /// Commands since the hello (the seq of the next is one more).
    seq: u64,
    /// The rejoin count this agent's hello answered.
    rejoin: u32,
    msgs: Vec<RadioMsg>,
    last_world_check: Instant,
}

/// Runs the free-mode loop until the run ends.
pub(crate) fn run(
    args: &Me,
    cfg: &Config,
    node: &Node<ipc::Service>,
    ports: &Ports,
) -> Result<(), AgentError> {
    swarm_ipc::timer::set_timer_slack_ns(1);
    let fixes = FixReader::open(node, args.id, cfg.agents as usize)?;
    let rejoin = fixes.get().rejoin;
    let mut a = FreeAgent {
        args,
        cfg,
        ports,
        fixes,
        agent: Agent::new(args.id, cfg),
        seq: 0,
        rejoin,
        msgs: Vec::new(),
        last_world_check: Instant::now(),
    };
    a.fly()
}

impl FreeAgent<'_> {
    fn world_gone(&mut self) -> Result<(), AgentError> {
        if self.last_world_check.elapsed() >= WORLD_CHECK {
            self.last_world_check = Instant::now();
            if !run_ipc::process_alive(self.args.world_pid) {
                return Err(AgentError::WorldGone(self.args.world_pid));
            }
        }
        Ok(())
    }

    /// Says hello with a fresh controller and waits for the run's epoch; returns it
    /// with the first tick to serve, its inbox emptied (a new controller starts with an
    /// empty table). `None`: the run is over.
    fn hello(&mut self) -> Result<Option<(Epoch, f64)>, AgentError> {
        self.agent = Agent::new(self.args.id, self.cfg);
        self.seq = 0;
        self.ports.send(&self.agent.hello())?;
        loop {
            let fix = self.fixes.get();
            if fix.flags & SENSE_FLAG_SHUTDOWN != 0 || signals::interrupted() {
                return Ok(None);
            }
            if fix.epoch_ns != 0 {
                let epoch = Epoch {
                    ns: fix.epoch_ns,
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
            self.ports.wait_woken(EPOCH_WAIT);
        }
    }

    /// Takes every inbox sample that arrived: their messages into `msgs` if `keep`,
    /// else dropped (and `msgs` emptied). `false`: a sample said the run is over.
    fn drain_inbox(&mut self, keep: bool) -> Result<bool, AgentError> {
        if !keep {
            self.msgs.clear();
        }
        while let Some(sample) = self
            .ports
            .sense
            .receive()
            .map_err(IpcError::port("cannot receive an inbox sample"))?
        {
            let h = sample.user_header();
            if h.flags & SENSE_FLAG_SHUTDOWN != 0 {
                return Ok(false);
            }
            if h.version != PROTOCOL_VERSION || h.agent != self.args.id {
                swarm_ipc::eline!(
                    "swarm agent {}: ignoring an inbox sample for agent {} (version {})",
                    self.args.id,
                    h.agent,
                    h.version
                );
                continue;
            }
            if keep {
                self.msgs.extend_from_slice(sample.payload());
            }
        }
        Ok(true)
    }

    /// Flies until the shutdown flag or a signal (`Ok`) or a failure (`Err`).
    fn fly(&mut self) -> Result<(), AgentError> {
        let Some((mut epoch, mut next)) = self.hello()? else {
            return Ok(());
        };
        loop {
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
            let fix = self.fixes.get();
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
                            self.ports.publish(&g)?;
                        }
                    }
                    c.compute_ns = monotonic_ns().saturating_sub(woke);
                    self.ports.publish(&c)?;
                }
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
