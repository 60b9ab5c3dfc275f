//! Our agent on another machine (`swarm agent --connect ENDPOINT --run RUN --id K
//! --token-file F`): the same `swarm_agent::Agent` as a local agent process, talking to
//! the run's bridge over zenoh instead of iceoryx2. It connects (retrying while no world
//! answers, up to [`JOIN_WAIT`]), asks to be admitted (`hello`), takes the run's
//! configuration from the welcome, says its iceoryx2-style hello, then answers every
//! sense sample with a command carrying its session key. Lockstep only in this version.
//!
//! It exits on the world's shutdown flag, on SIGINT/SIGTERM, or (exit 3, as a local
//! agent) when the world's liveliness token is gone after a wait without samples.
//! Not for: the world's side (see `bridge`).

use crate::connect_args::ConnectArgs;
use crate::error::RemoteError;
use crate::hello::{Hello, Welcome};
use crate::keys;
use crate::session;
use crate::token;
use crate::wire;
use std::time::{Duration, Instant};
use swarm_agent::Agent;
use swarm_ipc::{self as run_ipc, signals};
use swarm_model::config::Config;
use swarm_model::protocol::{Command, PROTOCOL_VERSION, SENSE_FLAG_REJOIN, SENSE_FLAG_SHUTDOWN};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

/// How long a remote agent tries to reach its world before it gives up.
pub const JOIN_WAIT: Duration = Duration::from_secs(30);

/// Entry point of `swarm agent --connect …`; returns the process exit code.
pub fn main(args: ConnectArgs) -> i32 {
    signals::install();
    swarm_ipc::log::init(&format!("agent {}", args.id));
    match run(&args) {
        Ok(()) => 0,
        Err(e) => {
            let code = match &e {
                RemoteError::WorldGone(_) => swarm_agent::process::EXIT_WORLD_GONE,
                e if e.is_bad_input() => 2,
                _ => 1,
            };
            if code == swarm_agent::process::EXIT_WORLD_GONE {
                swarm_ipc::info!("{e}");
            } else {
                swarm_ipc::eline!("swarm agent {}: {}", args.id, run_ipc::chain(&e));
            }
            code
        }
    }
}

/// Connects and is admitted, retrying while nothing answers; a refusal is final.
fn join(args: &ConnectArgs, token: &str) -> Result<(zenoh::Session, Welcome), RemoteError> {
    let started = Instant::now();
    let hello = serde_json::to_vec(&Hello {
        protocol: PROTOCOL_VERSION,
        run: args.run.clone(),
        agent: args.id,
        token: token.to_string(),
    })
    .expect("a hello serialises");
    let mut last: Option<RemoteError> = None;
    while started.elapsed() < JOIN_WAIT && !signals::interrupted() {
        let session = match session::connect(&args.connect) {
            Ok(s) => s,
            Err(e) => {
                swarm_ipc::debug!("{}", run_ipc::chain(&e));
                last = Some(e);
                std::thread::sleep(Duration::from_millis(250));
                continue;
            }
        };
        loop {
            let replies = session
                .get(keys::hello(&args.run, args.id))
                .payload(hello.clone())
                .timeout(Duration::from_secs(2))
                .wait()
                .map_err(RemoteError::zenoh("cannot send my hello"))?;
            if let Ok(reply) = replies.recv() {
                return match reply.into_result() {
                    Ok(sample) => {
                        let w = serde_json::from_slice(&sample.payload().to_bytes())
                            .map_err(RemoteError::BadWelcome)?;
                        Ok((session, w))
                    }
                    Err(refusal) => Err(RemoteError::Refused {
                        endpoint: args.connect.to_string(),
                        reason: String::from_utf8_lossy(&refusal.payload().to_bytes()).into_owned(),
                    }),
                };
            }
            // Connected, but no bridge answered yet (the world is still starting).
            if started.elapsed() >= JOIN_WAIT || signals::interrupted() {
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    if let Some(e) = last.filter(|_| !signals::interrupted()) {
        swarm_ipc::info!("the last try: {}", run_ipc::chain(&e));
    }
    Err(RemoteError::NoWorld {
        run: args.run.clone(),
        endpoint: args.connect.to_string(),
        waited_s: started.elapsed().as_secs_f64(),
    })
}

fn run(args: &ConnectArgs) -> Result<(), RemoteError> {
    let token = token::read(&args.token_file)?;
    let (session, welcome) = join(args, &token)?;
    let cfg =
        Config::from_toml(&welcome.config).map_err(|e| RemoteError::BadConfig(Box::new(e)))?;
    let run = &args.run;
    let sense = session
        .declare_subscriber(keys::sense(run, args.id))
        .wait()
        .map_err(RemoteError::zenoh("cannot subscribe to my sense samples"))?;
    let publisher = session
        .declare_publisher(keys::command(run, args.id))
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(RemoteError::zenoh("cannot declare my command publisher"))?;
    let send = |c: &Command| {
        publisher
            .put(wire::encode_command(c))
            .attachment(welcome.session.clone())
            .wait()
            .map_err(RemoteError::zenoh("cannot send a command"))
    };
    let mut agent = Agent::new(args.id, &cfg);
    send(&agent.hello())?;
    swarm_ipc::debug!("admitted by the world at {}, said hello", args.connect);
    let result = loop {
        if signals::interrupted() {
            break Ok(());
        }
        let Some(sample) = sense
            .recv_timeout(Duration::from_millis(500))
            .ok()
            .flatten()
        else {
            if !world_alive(&session, run) {
                break Err(RemoteError::WorldGone(run.clone()));
            }
            continue;
        };
        let (h, msgs) = wire::decode_sense(&sample.payload().to_bytes())?;
        if h.flags & SENSE_FLAG_SHUTDOWN != 0 {
            swarm_ipc::debug!("the world says the run is over");
            break Ok(());
        }
        if h.flags & SENSE_FLAG_REJOIN != 0 {
            swarm_ipc::info!("the world put my robot on failsafe: joining again");
            agent = Agent::new(args.id, &cfg);
            send(&agent.hello())?;
            continue;
        }
        match agent.on_sense(&h, msgs.as_slice()) {
            Ok(c) => send(&c)?,
            Err(e) => swarm_ipc::eline!("swarm agent {}: ignoring a sense sample: {e}", args.id),
        }
    };
    let _ = session.close().wait();
    result
}

/// Whether the run's bridge (and so its world) is still there.
fn world_alive(session: &zenoh::Session, run: &str) -> bool {
    match session
        .liveliness()
        .get(keys::world(run))
        .timeout(Duration::from_secs(1))
        .wait()
    {
        Ok(replies) => replies.recv().is_ok_and(|r| r.result().is_ok()),
        Err(_) => false,
    }
}
