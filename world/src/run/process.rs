//! The world as an OS process (`swarm world` / `swarm-world`): the same [`World`] and
//! step loop as the in-process engine, with iceoryx2 services to N agent processes and
//! a JSON control line to the supervisor on stdin/stdout.
//!
//! Per agent `i`: a `Sense` slice service world → agent (`[RadioMsg]` with a
//! `SenseHeader` user header), a `Command` service agent → world, and a wake-up event
//! the world notifies. One shared `answered` event on which agent `i` notifies with
//! event id `i`, so the world reads only the agents that answered. Lockstep waits for
//! every due agent (up to `clock.agent_timeout`); realtime paces steps to the wall clock
//! and takes what has arrived. Not for: spawning processes (the supervisor does).

use crate::run::control::{ToSupervisor, ToWorld};
use crate::run::driver::{self, Exchange, Status};
use crate::run::record::Recorder;
use crate::run::report::{Health, LatencyHistogram, WorldReport};
use crate::run::resume::ResumePoint;
use crate::run::telemetry::Telemetry;
use crate::sim::rejection::Rejection;
use crate::sim::step::{SlotState, World};
use crossbeam_channel::{unbounded, Receiver};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use swarm_ipc::signals;
use swarm_ipc::{self as run_ipc, err, limits, RunId, Side};
use swarm_model::config::{ClockMode, Config};
use swarm_model::protocol::{
    Command, RadioMsg, SenseHeader, HELLO_SEQ, PROTOCOL_VERSION, SENSE_FLAG_REJOIN,
    SENSE_FLAG_SHUTDOWN,
};
use swarm_rundir::Pacing;

/// Arguments of the world role.
#[derive(Debug, Clone)]
pub struct WorldArgs {
    /// The run directory: `config.toml` is read from it, the recorder writes into it.
    pub run_dir: PathBuf,
    pub run_id: RunId,
    /// Write resume points (`resume.json`) as the recorder flushes.
    pub write_resume: bool,
    /// Continue the run from the run directory's resume point.
    pub resume: bool,
}

impl WorldArgs {
    /// Parses `--run-dir DIR --run-id ID [--write-resume] [--resume]`.
    pub fn parse(args: &[String]) -> Result<WorldArgs, String> {
        let mut run_dir = None;
        let mut run_id = None;
        let (mut write_resume, mut resume) = (false, false);
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut value = || {
                it.next()
                    .cloned()
                    .ok_or_else(|| format!("{a} needs a value"))
            };
            match a.as_str() {
                "--run-dir" => run_dir = Some(PathBuf::from(value()?)),
                "--run-id" => run_id = Some(RunId::parse(&value()?)?),
                "--write-resume" => write_resume = true,
                "--resume" => resume = true,
                other => {
                    return Err(format!(
                        "unknown argument {other:?}; expected --run-dir DIR --run-id ID [--write-resume] [--resume]"
                    ))
                }
            }
        }
        Ok(WorldArgs {
            run_dir: run_dir.ok_or("missing --run-dir DIR")?,
            run_id: run_id.ok_or("missing --run-id ID")?,
            write_resume,
            resume,
        })
    }
}

/// Emits one control message to the supervisor.
fn emit(msg: &ToSupervisor) {
    let mut out = std::io::stdout().lock();
    // The supervisor being gone is noticed on stdin; nothing to do here.
    let _ = writeln!(out, "{}", msg.to_line());
    let _ = out.flush();
}

/// Entry point of the world role; returns the process exit code.
pub fn main(args: WorldArgs) -> i32 {
    run_ipc::die_with_parent();
    match run(&args) {
        Ok(Status::Completed) => 0,
        Ok(Status::Interrupted) => 130,
        Err(message) => {
            eprintln!("swarm world: {message}");
            emit(&ToSupervisor::Failed { message });
            1
        }
    }
}

type SensePub = Publisher<ipc::Service, [RadioMsg], SenseHeader>;
type CommandSub = Subscriber<ipc::Service, Command, ()>;

/// The world's end of every service.
struct Ports {
    sense: Vec<SensePub>,
    command: Vec<CommandSub>,
    wake: Vec<Notifier<ipc::Service>>,
    answered: Listener<ipc::Service>,
}

impl Ports {
    fn create(node: &Node<ipc::Service>, n: usize) -> Result<Ports, String> {
        let answered = run_ipc::answered_service(node, n, Side::World)?
            .listener_builder()
            .create()
            .map_err(err("cannot create the answered listener"))?;
        let mut ports = Ports {
            sense: Vec::with_capacity(n),
            command: Vec::with_capacity(n),
            wake: Vec::with_capacity(n),
            answered,
        };
        for i in 0..n as u32 {
            let sense = run_ipc::sense_service(node, i, Side::World)?
                .publisher_builder()
                .initial_max_slice_len(limits::SENSE_INITIAL_SLICE)
                .allocation_strategy(AllocationStrategy::PowerOfTwo)
                .backpressure_strategy(BackpressureStrategy::DiscardData)
                .create()
                .map_err(err("cannot create a sense publisher"))?;
            let command = run_ipc::command_service(node, i, Side::World)?
                .subscriber_builder()
                .buffer_size(limits::COMMAND_BUFFER)
                .create()
                .map_err(err("cannot create a command subscriber"))?;
            let wake = run_ipc::wake_service(node, i, Side::World)?
                .notifier_builder()
                .create()
                .map_err(err("cannot create a wake notifier"))?;
            ports.sense.push(sense);
            ports.command.push(command);
            ports.wake.push(wake);
        }
        Ok(ports)
    }

    /// Publishes a sense sample to agent `id` and wakes it.
    /// Returns whether the sample reached a subscriber and the wake-up a listener:
    /// iceoryx2 reports a connection it could not establish (for instance when file
    /// descriptors ran out) only as zero deliveries.
    fn send(&self, id: u32, h: &SenseHeader, msgs: &[RadioMsg]) -> Result<bool, String> {
        let i = id as usize;
        let mut sample = self.sense[i]
            .loan_slice_uninit(msgs.len())
            .map_err(err("cannot loan a sense sample"))?;
        *sample.user_header_mut() = *h;
        let sample = sample.write_from_fn(|k| msgs[k]);
        let delivered = sample.send().map_err(err("cannot send a sense sample"))?;
        let woken = self.wake[i].notify().map_err(err("cannot wake an agent"))?;
        Ok(delivered > 0 && woken > 0)
    }

    /// Tells every agent the run is over.
    fn shutdown_all(&self, world: &World) {
        for i in 0..self.sense.len() as u32 {
            let h = SenseHeader {
                version: PROTOCOL_VERSION,
                agent: i,
                t: world.time(),
                step: world.step(),
                flags: SENSE_FLAG_SHUTDOWN,
                ..Default::default()
            };
            let _ = self.send(i, &h, &[]);
        }
    }

    /// Takes every command waiting from agent `id`.
    fn receive(&self, id: u32, out: &mut Vec<Command>) {
        out.clear();
        let sub = &self.command[id as usize];
        // A receive error means a broken connection to a dying agent: stop reading it;
        // the supervisor or the timeout reports the agent.
        while let Ok(Some(s)) = sub.receive() {
            out.push(*s.payload());
        }
    }
}

/// Removes the stale iceoryx2 resources of dead nodes; returns how many were removed.
fn clean_dead_nodes(iox: &iceoryx2::config::Config) -> u32 {
    let mut removed = 0;
    let _ = Node::<ipc::Service>::list(iox, |state| {
        if let NodeState::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                removed += 1;
            }
        }
        CallbackProgression::Continue
    });
    removed
}

/// The world's side of the sense/command exchange over iceoryx2.
struct IpcExchange {
    ports: Ports,
    iox: iceoryx2::config::Config,
    control: Receiver<ToWorld>,
    mode: ClockMode,
    agent_timeout: Duration,
    /// Realtime: wall instant of step 0 and wall seconds per step.
    pace: Option<(Instant, u64, f64)>,
    /// When the outstanding sample of each agent was sent.
    sent_at: Vec<Option<Instant>>,
    waiting: Vec<bool>,
    n_waiting: usize,
    /// Sense-to-command latency of the whole run, and since the last health sample.
    latency: LatencyHistogram,
    latency_window: LatencyHistogram,
    pacing: Pacing,
    rejected_reported: Vec<u32>,
    stop: bool,
    buf: Vec<RadioMsg>,
    cmds: Vec<Command>,
    notified: Vec<u32>,
    last_progress: Instant,
    last_stall_scan: Instant,
    telemetry: Telemetry,
}

/// Shorter waits are polled: iceoryx2's timed wait turns a timeout that rounds to
/// zero into "block forever".
const MIN_BLOCKING_WAIT: Duration = Duration::from_millis(1);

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
    fn rejoin_request(&self, world: &World, id: u32) {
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
    fn handle(&mut self, world: &mut World, id: u32) {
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
                if was != Some(SlotState::Waiting) {
                    self.telemetry.rejoined();
                    emit(&ToSupervisor::Rejoined {
                        agent: id,
                        t: world.time(),
                    });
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

    fn poll_control(&mut self, world: &mut World) {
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
    fn time_out(&mut self, world: &mut World, id: u32) {
        world.set_down(id);
        self.telemetry.stalled(id);
        self.stop_waiting_for(id);
        self.rejoin_request(world, id);
        emit(&ToSupervisor::AgentTimeout {
            agent: id,
            t: world.time(),
        });
    }

    /// Waits for answers until `done` holds or `until` passes; returns on either.
    fn collect(&mut self, world: &mut World, until: Instant, lockstep: bool) {
        loop {
            self.poll_control(world);
            if self.stop || (lockstep && self.n_waiting == 0) {
                return;
            }
            let now = Instant::now();
            if now >= until {
                return;
            }
            let slice = (until - now).min(Duration::from_millis(50));
            self.notified.clear();
            let notified = &mut self.notified;
            // Lockstep: poll and yield the core for a short while before blocking. The
            // answers usually come within tens of microseconds, and a blocked world lets
            // its vCPU halt, which costs a hypervisor wake-up per step on this kind of VM
            // (see docs/PERFORMANCE.md). Yielding keeps the core for the agents.
            let mut r = Ok(0);
            if lockstep {
                let spin_until = Instant::now() + spin();
                while notified.is_empty() && Instant::now() < spin_until {
                    r = self
                        .ports
                        .answered
                        .try_wait(|e| notified.push(e.id.as_value() as u32));
                    if r.is_err() || !notified.is_empty() {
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
                    r = self
                        .ports
                        .answered
                        .timed_wait(|e| notified.push(e.id.as_value() as u32), slice);
                }
            }
            if r.is_err() {
                // Interrupted wait (a signal): loop to the checks.
                continue;
            }
            self.notified.sort_unstable();
            self.notified.dedup();
            for k in 0..self.notified.len() {
                let id = self.notified[k];
                self.handle(world, id);
            }
        }
    }

    fn progress(&mut self, world: &World) {
        if self.last_progress.elapsed() >= Duration::from_millis(500) {
            self.last_progress = Instant::now();
            emit(&ToSupervisor::Progress { t: world.time() });
        }
    }
}

impl Exchange for IpcExchange {
    fn exchange(&mut self, world: &mut World, due: &[u32]) -> Result<(), String> {
        self.telemetry.step(world);
        let now = Instant::now();
        for &id in due {
            let h = world.sense(id, &mut self.buf);
            if !self.ports.send(id, &h, &self.buf)? {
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
            ClockMode::Lockstep => {
                let deadline = now + self.agent_timeout;
                self.collect(world, deadline, true);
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
                let lag = lag.as_secs_f64() - per_step;
                self.pacing.max_lag_s = self.pacing.max_lag_s.max(lag.max(0.0));
                if lag > per_step {
                    self.pacing.behind_steps += 1;
                }
                self.collect(world, end, false);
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

/// Reads the supervisor's control lines; EOF (the supervisor is gone) means stop.
fn control_reader() -> Receiver<ToWorld> {
    let (tx, rx) = unbounded();
    std::thread::Builder::new()
        .name("control".into())
        .spawn(move || {
            let stdin = std::io::stdin();
            for line in stdin.lock().lines() {
                let Ok(line) = line else { break };
                match serde_json::from_str::<ToWorld>(&line) {
                    Ok(m) => {
                        if tx.send(m).is_err() {
                            return;
                        }
                    }
                    Err(e) => eprintln!("swarm world: ignoring a bad control line {line:?}: {e}"),
                }
            }
            let _ = tx.send(ToWorld::Stop);
        })
        .expect("spawn the control thread");
    rx
}

/// How long the world waits for every agent's hello.
fn join_timeout(agents: u32) -> Duration {
    Duration::from_secs_f64((30.0f64).max(agents as f64 * 0.05))
}

fn run(args: &WorldArgs) -> Result<Status, String> {
    signals::install();
    let _ = run_ipc::raise_fd_limit();
    let path = args.run_dir.join(swarm_rundir::files::CONFIG);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let cfg = Config::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let iox = run_ipc::iceoryx_config(&args.run_id)?;
    iceoryx2::prelude::set_log_level(LogLevel::Error);
    let node = NodeBuilder::new()
        .name(&NodeName::new("world").map_err(err("bad node name"))?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(&iox)
        .create::<ipc::Service>()
        .map_err(err("cannot create the world's iceoryx2 node"))?;
    let n = cfg.agents as usize;
    let ports = Ports::create(&node, n)?;
    let mut world = World::new(&cfg).map_err(|e| e.to_string())?;
    let resume = if args.resume {
        let p = ResumePoint::read(&args.run_dir).map_err(|e| e.to_string())?;
        p.apply(&mut world).map_err(|e| e.to_string())?;
        Some(p)
    } else {
        None
    };
    let control = control_reader();
    let telemetry = Telemetry::create(&node, &world)?;
    emit(&ToSupervisor::Ready);

    let mut ex = IpcExchange {
        ports,
        iox,
        control,
        mode: cfg.clock.mode,
        agent_timeout: Duration::from_secs_f64(cfg.clock.agent_timeout),
        pace: None,
        sent_at: vec![None; n],
        waiting: vec![false; n],
        n_waiting: 0,
        latency: LatencyHistogram::default(),
        latency_window: LatencyHistogram::default(),
        pacing: Pacing::default(),
        rejected_reported: vec![0; n],
        stop: false,
        buf: Vec::new(),
        cmds: Vec::new(),
        notified: Vec::new(),
        last_progress: Instant::now(),
        last_stall_scan: Instant::now(),
        telemetry,
    };

    // Join: every agent says hello with its first tick before step 0.
    let started = Instant::now();
    let deadline = started + join_timeout(cfg.agents);
    loop {
        // An agent that died before its hello is down, not joined: still missing.
        let missing: Vec<u32> = (0..n as u32)
            .filter(|&i| world.slot_state(i) != Some(SlotState::Active))
            .collect();
        if missing.is_empty() {
            break;
        }
        if Instant::now() >= deadline {
            emit(&ToSupervisor::JoinTimeout {
                missing,
                waited_s: started.elapsed().as_secs_f64(),
            });
            ex.ports.shutdown_all(&world);
            return Err("not every agent joined in time".into());
        }
        ex.telemetry.joining(&world);
        ex.collect(
            &mut world,
            (Instant::now() + Duration::from_millis(200)).min(deadline),
            false,
        );
        for &i in &missing {
            ex.handle(&mut world, i);
        }
        if ex.stop || signals::interrupted() {
            ex.ports.shutdown_all(&world);
            ex.telemetry.ended(&world, true);
            return Ok(Status::Interrupted);
        }
    }
    emit(&ToSupervisor::Joined {
        wall_s: started.elapsed().as_secs_f64(),
    });

    let recorder = Recorder::start_with(&args.run_dir, &cfg, args.write_resume, resume.as_ref())
        .map_err(|e| e.to_string())?;
    let out = driver::run(&mut world, &mut ex, recorder).map_err(|e| e.to_string())?;
    ex.telemetry
        .ended(&world, out.status == Status::Interrupted);

    ex.ports.shutdown_all(&world);
    let report = WorldReport {
        status: out.status.name().to_string(),
        world: world.stats(),
        radio: world.radio_stats(),
        collisions: world.collisions(),
        record: out.record,
        latency_us: ex.latency.latency(),
        pacing: (cfg.clock.mode == ClockMode::Realtime).then_some(ex.pacing),
        sim_s: world.time(),
        wall_s: out.wall_s,
    };
    emit(&ToSupervisor::Done {
        report: Box::new(report),
    });
    Ok(out.status)
}
