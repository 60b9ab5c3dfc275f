//! The bridge (`swarm bridge`, started by the supervisor beside the world): for each
//! remote agent it takes the agent's place on the run's iceoryx2 services and carries
//! them over zenoh, byte for byte. Three threads:
//!
//! * **sense** (this one): one wait set on every remote agent's wake event; each sample
//!   of its sense service is put on `swarm/<run>/agent/<id>/sense`;
//! * **commands**: one subscriber on `swarm/<run>/agent/*/command`; a command that
//!   carries its agent's session key goes to that agent's command service and the world
//!   is notified on the answered event with the agent's id, as the agent would;
//! * **hellos**: the queryable of `swarm/*/agent/*/hello`, answered by the [`Gate`]; each
//!   admission and refusal is reported to the supervisor on standard output
//!   (`swarm_ipc::BridgeReport`).
//!
//! The hellos are answered only once the other two are in place, so that no admitted
//! agent's first command can be missed. The world is never told about zenoh: to it the
//! bridge is the remote agents' process, so lockstep over zenoh is the same run.
//! The bridge lives until SIGTERM (the supervisor's teardown) or the world's end.
//! Not for: the far end (see `agent`) or the admission rules (see `gate`).

use crate::error::RemoteError;
use crate::gate::Gate;
use crate::hello::Refusal;
use crate::keys;
use crate::session;
use crate::token;
use crate::wire;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use swarm_ipc::{self as run_ipc, limits, signals, BridgeArgs, BridgeReport, IpcError, Side};
use swarm_model::config::Config;
use swarm_model::protocol::Command;
use zenoh::qos::CongestionControl;
use zenoh::Wait;

/// How long a thread waits before it looks at the stop flag again.
const POLL: Duration = Duration::from_millis(200);

/// Entry point of the bridge role; returns the process exit code.
pub fn main(args: BridgeArgs) -> i32 {
    run_ipc::die_with_parent();
    signals::install();
    swarm_ipc::log::init("bridge");
    match run(&args) {
        Ok(()) => 0,
        Err(e) if !run_ipc::process_alive(args.world_pid) => {
            swarm_ipc::info!("{}", run_ipc::chain(&e));
            swarm_agent::process::EXIT_WORLD_GONE
        }
        Err(e) => {
            swarm_ipc::eline!("swarm bridge: {}", run_ipc::chain(&e));
            if e.is_bad_input() {
                2
            } else {
                1
            }
        }
    }
}

/// What every thread of the bridge shares.
struct Shared {
    args: BridgeArgs,
    cfg: Config,
    session: zenoh::Session,
    gate: Gate,
    /// Set by whichever thread ends first: the others end too.
    stop: AtomicBool,
}

impl Shared {
    fn stopping(&self) -> bool {
        self.stop.load(Ordering::Relaxed) || signals::interrupted()
    }
}

fn run(args: &BridgeArgs) -> Result<(), RemoteError> {
    let path = args.run_dir.join(swarm_rundir::files::CONFIG);
    let text = std::fs::read_to_string(&path).map_err(|source| RemoteError::ReadConfig {
        path: path.clone(),
        source,
    })?;
    let cfg = Config::from_toml(&text).map_err(|e| RemoteError::BadConfig(Box::new(e)))?;
    let token = token::read(&args.token_file)?;
    let session = session::listen(&args.listen)?;
    let shared = Arc::new(Shared {
        gate: Gate::new(&args.run_id.0, &token, &args.ids, &text),
        args: args.clone(),
        cfg,
        session,
        stop: AtomicBool::new(false),
    });
    // The command side first: an admitted agent's hello must find its way in.
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let s = shared.clone();
    let commands = std::thread::Builder::new()
        .name("commands".into())
        .spawn(move || ended(&s, commands(&s, ready_tx)))
        .expect("spawn the commands thread");
    let result = match ready_rx.recv() {
        Ok(()) => sense(&shared),
        // The commands thread ended before it was ready: its error is in its result.
        Err(_) => Ok(()),
    };
    shared.stop.store(true, Ordering::Relaxed);
    let from_commands = commands.join().expect("the commands thread does not panic");
    let _ = shared.session.close().wait();
    result.and(from_commands)
}

/// A thread's result, the others told to stop.
fn ended(s: &Shared, r: Result<(), RemoteError>) -> Result<(), RemoteError> {
    s.stop.store(true, Ordering::Relaxed);
    r
}

fn node(iox: &iceoryx2::config::Config) -> Result<Node<ipc::Service>, RemoteError> {
    Ok(NodeBuilder::new()
        .name(&NodeName::new("bridge").map_err(IpcError::port("bad node name"))?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(iox)
        .create::<ipc::Service>()
        .map_err(IpcError::port("cannot create the bridge's iceoryx2 node"))?)
}

/// World → remote agents: every sense sample of theirs, put on its zenoh key. Once the
/// ports are open, the hellos are answered (a thread of its own).
fn sense(s: &Arc<Shared>) -> Result<(), RemoteError> {
    let iox = run_ipc::iceoryx_config(&s.args.run_id)?;
    let node = node(&iox)?;
    let buffer = limits::sense_buffer(&s.cfg);
    let run = &s.args.run_id.0;
    let mut ports = Vec::new();
    for &id in &s.args.ids {
        let sense = run_ipc::sense_service(&node, id, buffer, Side::Agent)?
            .subscriber_builder()
            .buffer_size(buffer)
            .create()
            .map_err(IpcError::port(
                "cannot subscribe to a remote agent's sense service",
            ))?;
        let wake = run_ipc::wake_service(&node, id, Side::Agent)?
            .listener_builder()
            .create()
            .map_err(IpcError::port(
                "cannot listen on a remote agent's wake event",
            ))?;
        let publisher = s
            .session
            .declare_publisher(keys::sense(run, id))
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(RemoteError::zenoh(format!(
                "cannot declare the sense publisher of agent {id}"
            )))?;
        ports.push((sense, wake, publisher));
    }
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(IpcError::port("cannot create the bridge's wait set"))?;
    let _guards = ports
        .iter()
        .map(|(_, wake, _)| waitset.attach_notification(wake))
        .collect::<Result<Vec<_>, _>>()
        .map_err(IpcError::port("cannot attach a wake event to the wait set"))?;
    let _alive = s
        .session
        .liveliness()
        .declare_token(keys::world(run))
        .wait()
        .map_err(RemoteError::zenoh(
            "cannot declare the world's liveliness token",
        ))?;
    let h = s.clone();
    let hellos = std::thread::Builder::new()
        .name("hellos".into())
        .spawn(move || ended(&h, hellos(&h)))
        .expect("spawn the hellos thread");
    swarm_ipc::debug!("bridging agents {:?} on {}", s.args.ids, s.args.listen);
    let result = (|| {
        while !s.stopping() {
            let _ =
                waitset.wait_and_process_once_with_timeout(|_| CallbackProgression::Continue, POLL);
            let mut got = false;
            for (sense, wake, publisher) in &ports {
                let _ = wake.try_wait(|_| {});
                while let Some(sample) = sense
                    .receive()
                    .map_err(IpcError::port("cannot receive a sense sample"))?
                {
                    got = true;
                    let bytes = wire::encode_sense(sample.user_header(), sample.payload());
                    publisher
                        .put(bytes)
                        .wait()
                        .map_err(RemoteError::zenoh("cannot put a sense sample"))?;
                }
            }
            if !got && !run_ipc::process_alive(s.args.world_pid) {
                return Err(RemoteError::WorldGone(s.args.run_id.0.clone()));
            }
        }
        Ok(())
    })();
    s.stop.store(true, Ordering::Relaxed);
    let from_hellos = hellos.join().expect("the hellos thread does not panic");
    result.and(from_hellos)
}

/// Remote agents → world: each command that passes the gate, on its agent's service.
fn commands(s: &Shared, ready: std::sync::mpsc::Sender<()>) -> Result<(), RemoteError> {
    let iox = run_ipc::iceoryx_config(&s.args.run_id)?;
    let node = node(&iox)?;
    let answered = run_ipc::answered_service(&node, s.cfg.agents as usize, Side::Agent)?
        .notifier_builder()
        .create()
        .map_err(IpcError::port("cannot notify on the answered event"))?;
    let mut publishers: std::collections::BTreeMap<u32, Publisher<ipc::Service, Command, ()>> =
        Default::default();
    for &id in &s.args.ids {
        let p = run_ipc::command_service(&node, id, Side::Agent)?
            .publisher_builder()
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(IpcError::port(
                "cannot publish on a remote agent's command service (another process holds it?)",
            ))?;
        publishers.insert(id, p);
    }
    let run = &s.args.run_id.0;
    let sub = s
        .session
        .declare_subscriber(keys::every_command(run))
        .wait()
        .map_err(RemoteError::zenoh(
            "cannot subscribe to the remote agents' commands",
        ))?;
    let _ = ready.send(());
    let mut dropped = 0u64;
    while !s.stopping() {
        let Some(sample) = sub.recv_timeout(POLL).ok().flatten() else {
            continue;
        };
        let id = keys::parse(sample.key_expr().as_str()).map(|(_, id)| id);
        let passes = id.filter(|id| {
            publishers.contains_key(id)
                && s.gate
                    .passes(*id, sample.attachment().map(|a| a.to_bytes()).as_deref())
        });
        let command = passes.map(|id| (id, wire::decode_command(&sample.payload().to_bytes())));
        match command {
            Some((id, Ok(c))) => {
                publishers[&id]
                    .send_copy(c)
                    .map_err(IpcError::port("cannot send a command"))?;
                answered
                    .notify_with_custom_event_id(EventId::new(id as usize))
                    .map_err(IpcError::port("cannot notify the world"))?;
            }
            other => {
                dropped += 1;
                if dropped == 1 {
                    let why = match other {
                        Some((_, Err(e))) => e.to_string(),
                        _ => "no admitted session".to_string(),
                    };
                    swarm_ipc::eline!(
                        "swarm bridge: dropped a command on {} ({why}); further drops are counted",
                        sample.key_expr()
                    );
                }
            }
        }
    }
    if dropped > 0 {
        swarm_ipc::eline!("swarm bridge: dropped {dropped} command(s) in all");
    }
    Ok(())
}

/// The hellos of every run that reach this endpoint, each admitted or refused.
fn hellos(s: &Shared) -> Result<(), RemoteError> {
    let q = s
        .session
        .declare_queryable(keys::EVERY_HELLO)
        .wait()
        .map_err(RemoteError::zenoh("cannot declare the hello queryable"))?;
    while !s.stopping() {
        let Some(query) = q.recv_timeout(POLL).ok().flatten() else {
            continue;
        };
        let key = query.key_expr().clone();
        let payload = query
            .payload()
            .map(|p| p.to_bytes().to_vec())
            .unwrap_or_default();
        let (agent, answer) = match keys::parse(key.as_str()) {
            None => (None, Err(Refusal::Malformed)),
            Some((run, id)) => (Some(id), s.gate.admit(run, id, &payload)),
        };
        // A hello of another run names none of this run's agents.
        let agent = agent.filter(|_| !matches!(answer, Err(Refusal::WrongRun(_))));
        let report = match answer {
            Ok(welcome) => {
                let body = serde_json::to_vec(&welcome).expect("a welcome serialises");
                query
                    .reply(key, body)
                    .wait()
                    .map_err(RemoteError::zenoh("cannot answer a hello"))?;
                BridgeReport::Admitted(agent.expect("admitted agents have an id"))
            }
            Err(refusal) => {
                let reason = refusal.to_string();
                query
                    .reply_err(reason.clone())
                    .wait()
                    .map_err(RemoteError::zenoh("cannot refuse a hello"))?;
                BridgeReport::Refused { agent, reason }
            }
        };
        println!("{}", report.to_line());
    }
    Ok(())
}
