//! Our agent on another machine (`swarm agent --connect ENDPOINT --run RUN --id K
//! --token-file F [--zenoh-config FILE]`): the same `swarm_agent::Agent` as a local agent
//! process, talking to the run's bridge over zenoh instead of iceoryx2, in every mode. It
//! connects and is admitted (`join`), takes the run's configuration from the welcome,
//! measures the world's clock (`clock_client`: [`crate::clock_sync`]'s exchanges at
//! admission, then one a second), says its iceoryx2-style hello, then in lockstep and
//! realtime answers every sense sample with a command carrying its session key
//! (`lockstep`), and in free mode flies the local free agent's loop on its own timer
//! over zenoh (`free_link`), the world's epoch on this machine's clock.
//!
//! It exits on the world's shutdown flag, on SIGINT/SIGTERM, or (exit 3, as a local
//! agent) when the world's liveliness token has been gone for [`JOIN_WAIT`] (sooner if
//! the world's endpoint refuses connections: nothing listens there); a link cut for less
//! is waited out (zenoh reconnects, `world_watch`) and the agent joins again.
//!
//! [`main`] runs the controller the run's configuration names; [`main_with`] one its
//! caller builds from it once admitted (the Python package's agent helper), whose
//! failure ends the agent with exit 1.
//! Not for: the world's side (see `bridge`).

mod clock_client;
mod free_link;
mod join;
mod lockstep;
mod world_watch;

use crate::connect_args::ConnectArgs;
use crate::error::RemoteError;
use crate::session;
use crate::token;
use clock_client::ClockClient;
use free_link::ZenohLink;
use std::sync::Arc;
use swarm_agent::{Controller, ControllerError};
use swarm_ipc::{self as run_ipc, limits, signals};
use swarm_model::config::{ClockMode, Config};
use world_watch::WorldWatch;
use zenoh::Wait;

pub use join::JOIN_WAIT;

/// Entry point of `swarm agent --connect …`; returns the process exit code.
pub fn main(args: ConnectArgs) -> i32 {
    main_with(args, |cfg| Ok(swarm_agent::controllers::from_config(cfg)))
}

/// `swarm agent --connect …` with the controller `make` builds from the run's
/// configuration (once, when the welcome brings it); a failure to build it, or of the
/// controller at a tick, ends the agent with exit 1.
pub fn main_with(
    args: ConnectArgs,
    make: impl FnOnce(&Config) -> Result<Arc<dyn Controller>, ControllerError>,
) -> i32 {
    signals::install();
    swarm_ipc::log::init(&format!("agent {}", args.id));
    match run(&args, make) {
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

fn run(
    args: &ConnectArgs,
    make: impl FnOnce(&Config) -> Result<Arc<dyn Controller>, ControllerError>,
) -> Result<(), RemoteError> {
    let token = token::read(&args.token_file)?;
    let config = session::client_config(&args.connect, args.zenoh_config.as_deref())?;
    let (session, welcome) = join::join(args, &config, &token)?;
    let cfg =
        Config::from_toml(&welcome.config).map_err(|e| RemoteError::BadConfig(Box::new(e)))?;
    let (run, id) = (args.run.as_str(), args.id);
    let result = (|| {
        let controller = make(&cfg)?;
        let watch = WorldWatch::declare(&session, run, &args.connect)?;
        let clock = ClockClient::start(&session, run, id, &welcome.session);
        if cfg.clock.mode == ClockMode::Free {
            let inbox = limits::sense_buffer(&cfg);
            let mut link =
                ZenohLink::open(&session, run, id, inbox, &welcome.session, &watch, &clock)?;
            let me = swarm_agent::FreeMe {
                id,
                hostile: false,
                controller,
            };
            swarm_agent::run_free(&me, &cfg, &mut link)
        } else {
            let me = lockstep::Me { id, controller };
            lockstep::run(&session, run, &me, &cfg, &welcome.session, &watch)
        }
    })();
    let _ = session.close().wait();
    result
}
