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

use crate::run::control::{emit, ToSupervisor, ToWorld};
use crate::run::driver::{self, Status};
use crate::run::error::WorldError;
use crate::run::exchange::{IpcExchange, WaitEnd};
use crate::run::ports::Ports;
use crate::run::record::Recorder;
use crate::run::report::{TransportStats, WorldReport};
use crate::run::resume::ResumePoint;
use crate::run::telemetry::Telemetry;
use crate::sim::step::{SlotState, World};
use crossbeam_channel::{unbounded, Receiver};
use iceoryx2::prelude::*;
use std::io::BufRead;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use swarm_ipc::signals;
use swarm_ipc::{self as run_ipc, IpcError, WorldArgs};
use swarm_model::config::{ClockMode, Config};

/// Entry point of the world role; returns the process exit code.
pub fn main(args: WorldArgs) -> i32 {
    run_ipc::die_with_parent();
    match run(&args) {
        Ok(Status::Completed) => 0,
        Ok(Status::Interrupted) => 130,
        Err(e) => {
            let message = run_ipc::chain(&e);
            swarm_ipc::eline!("swarm world: {message}");
            emit(&ToSupervisor::Failed { message });
            1
        }
    }
}

/// Set by the control reader when the supervisor says stop or goes away, so that work
/// that does not read the control channel yet (creating the services) can end early.
static STOP_ORDERED: AtomicBool = AtomicBool::new(false);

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
                        if m == ToWorld::Stop {
                            STOP_ORDERED.store(true, Ordering::Relaxed);
                        }
                        if tx.send(m).is_err() {
                            return;
                        }
                    }
                    Err(e) => {
                        swarm_ipc::eline!("swarm world: ignoring a bad control line {line:?}: {e}")
                    }
                }
            }
            STOP_ORDERED.store(true, Ordering::Relaxed);
            let _ = tx.send(ToWorld::Stop);
        })
        .expect("spawn the control thread");
    rx
}

/// Whether the run is to end now: a signal, or the supervisor's stop (or its absence).
fn stop_ordered() -> bool {
    signals::interrupted() || STOP_ORDERED.load(Ordering::Relaxed)
}

/// The world reports the services it has created every this many agents.
const CREATED_BATCH: usize = 16;

/// How long the world waits for every agent's hello: max(30 s, 0.05 s × N), or (for
/// tests of a join that fails) `SWARM_JOIN_TIMEOUT_S` seconds when that is set to a
/// positive number.
pub fn join_timeout(agents: u32) -> Duration {
    let set = std::env::var("SWARM_JOIN_TIMEOUT_S")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0);
    Duration::from_secs_f64(set.unwrap_or((30.0f64).max(agents as f64 * 0.05)))
}

fn run(args: &WorldArgs) -> Result<Status, WorldError> {
    signals::install();
    let _ = run_ipc::raise_fd_limit();
    let path = args.run_dir.join(swarm_rundir::files::CONFIG);
    let text = std::fs::read_to_string(&path).map_err(|source| WorldError::ReadConfig {
        path: path.clone(),
        source,
    })?;
    let cfg = Config::from_toml(&text).map_err(|e| WorldError::BadConfig {
        path: path.clone(),
        source: Box::new(e),
    })?;
    let iox = run_ipc::iceoryx_config(&args.run_id)?;
    swarm_ipc::log::init("world");
    swarm_ipc::info!(
        "run {} of {} agents, clock.mode = {}",
        args.run_id.prefix(),
        cfg.agents,
        cfg.clock.mode.name()
    );
    let node = NodeBuilder::new()
        .name(&NodeName::new("world").map_err(IpcError::port("bad node name"))?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(&iox)
        .create::<ipc::Service>()
        .map_err(IpcError::port("cannot create the world's iceoryx2 node"))?;
    let n = cfg.agents as usize;
    let t0 = Instant::now();
    // Read from here on: a Ctrl-C while the services are created ends the world at once.
    let control = control_reader();
    // The supervisor starts our agents as their services come (in batches: a line each).
    let Some(ports) = Ports::create(&node, &cfg, |k| {
        if k % CREATED_BATCH == 0 || k == n {
            emit(&ToSupervisor::Created { agents: k as u32 });
        }
        !stop_ordered()
    })?
    else {
        swarm_ipc::info!(
            "stopped while creating the services, after {:.3} s",
            t0.elapsed().as_secs_f64()
        );
        return Ok(Status::Interrupted);
    };
    swarm_ipc::info!(
        "created the services of {n} agents in {:.3} s",
        t0.elapsed().as_secs_f64()
    );
    let mut world = World::new(&cfg)?;
    let resume = if args.resume {
        let p = ResumePoint::read(&args.run_dir)?;
        p.apply(&mut world)?;
        Some(p)
    } else {
        None
    };
    if cfg.clock.mode == ClockMode::Free {
        // Free mode's pacing is measured to the µs: no timer slack.
        swarm_ipc::timer::set_timer_slack_ns(1);
    }
    let telemetry = Telemetry::create(&node, &world)?;
    emit(&ToSupervisor::Ready);

    let mut ex = IpcExchange::new(&cfg, ports, iox, control, telemetry);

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
            return Err(WorldError::JoinTimeout);
        }
        ex.telemetry.joining(&world);
        ex.collect(
            &mut world,
            (Instant::now() + Duration::from_millis(200)).min(deadline),
            WaitEnd::AllJoined,
        )?;
        for &i in &missing {
            ex.handle(&mut world, i);
        }
        if ex.stop_requested() || signals::interrupted() {
            ex.ports.shutdown_all(&world);
            ex.telemetry.ended(&world, true);
            return Ok(Status::Interrupted);
        }
    }
    emit(&ToSupervisor::Joined {
        wall_s: started.elapsed().as_secs_f64(),
    });
    swarm_ipc::info!(
        "every agent said hello after {:.3} s; stepping",
        started.elapsed().as_secs_f64()
    );
    let connecting = Instant::now();
    ex.ports.connect_all();
    swarm_ipc::debug!(
        "connected the sense publishers in {:.3} s",
        connecting.elapsed().as_secs_f64()
    );

    let recorder = Recorder::start_with(&args.run_dir, &cfg, args.write_resume, resume.as_ref())?;
    let out = driver::run(&mut world, &mut ex, recorder)?;
    ex.telemetry
        .ended(&world, out.status == Status::Interrupted);

    ex.ports.shutdown_all(&world);
    let transport = TransportStats {
        latency_us: ex.timing.run_latency(),
        pacing: cfg.clock.mode.is_paced().then_some(ex.timing.pacing()),
        free: ex.free.as_ref().map(|f| f.timing(&world)),
    };
    let report = WorldReport::new(&world, &out, transport);
    swarm_ipc::info!(
        "{} at t = {} s after {:.3} s of stepping",
        out.status.name(),
        world.time(),
        out.wall_s
    );
    emit(&ToSupervisor::Done {
        report: Box::new(report),
    });
    Ok(out.status)
}
