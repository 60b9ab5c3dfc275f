//! The far end's admission: connect (retrying while nothing answers, up to
//! [`JOIN_WAIT`]) and ask the bridge with a hello query; a refusal is final.
//! Not for: deciding (the bridge's `gate`) or what follows (see `lockstep`, `free_link`).

use crate::connect_args::ConnectArgs;
use crate::error::RemoteError;
use crate::hello::{Hello, Welcome};
use crate::keys;
use crate::session;
use std::time::{Duration, Instant};
use swarm_ipc::{self as run_ipc, signals};
use swarm_model::protocol::PROTOCOL_VERSION;
use zenoh::Wait;

/// How long a remote agent tries to reach its world before it gives up: to be admitted,
/// and again when the world's token is gone (the bridge died, or the link is cut).
pub const JOIN_WAIT: Duration = Duration::from_secs(30);

/// Connects with `config` and is admitted, retrying while nothing answers.
pub(super) fn join(
    args: &ConnectArgs,
    config: &zenoh::Config,
    token: &str,
) -> Result<(zenoh::Session, Welcome), RemoteError> {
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
        let session = match session::connect(config, &args.connect) {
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
