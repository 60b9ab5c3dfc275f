//! The agent as an OS process (`swarm agent` / `swarm-agent`): the robot's on-board
//! computer, talking to the world only through iceoryx2. It says hello with its first
//! tick. In lockstep and realtime it then answers every `Sense` sample with a `Command`
//! and notifies the world; in free mode it runs on its own timer (module `free`).
//!
//! It exits on the world's shutdown flag, on SIGINT/SIGTERM, when its parent dies, or
//! when the world process is gone. A `--hostile` agent sends a burst of malformed
//! commands before each valid one: it exists to test that the world refuses them.
//!
//! [`main`] runs the controller the configuration names (the registry's); [`main_with`]
//! runs one its caller builds from the run's configuration (the Python package's agent
//! helper: a Python object as the controller), which may fail and so end the agent.
//! Not for: anything the world decides (range, delay, physics).

use crate::agent::{Agent, SenseError};
use crate::controller::{Controller, ControllerError};
use crate::controllers;
use crate::error::AgentError;
use crate::free_ipc::IpcLink;
use crate::hostile::garbage;
use crate::ports::Ports;
use iceoryx2::prelude::*;
use std::sync::Arc;
use std::time::Duration;
use swarm_ipc::signals;
use swarm_ipc::{self as run_ipc, AgentArgs, IpcError};
use swarm_model::config::{ClockMode, Config};
use swarm_model::protocol::{SENSE_FLAG_REJOIN, SENSE_FLAG_SHUTDOWN};

/// The exit code of an agent that stopped because the world process is gone: its
/// supervisor, which saw the world die, says so once for every agent (and keeps each
/// agent's line in `events.log`); the agent's own line shows at `-v`.
pub const EXIT_WORLD_GONE: i32 = 3;

/// Entry point of the agent role; returns the process exit code.
pub fn main(args: AgentArgs) -> i32 {
    main_with(args, |cfg| Ok(controllers::from_config(cfg)))
}

/// The agent role with the controller `make` builds from the run's configuration (once,
/// before the ports open; a restart on failsafe keeps it). A failure to build it, or of
/// the controller at a tick, ends the agent with exit 1 and its one line on stderr.
pub fn main_with(
    args: AgentArgs,
    make: impl FnOnce(&Config) -> Result<Arc<dyn Controller>, ControllerError>,
) -> i32 {
    run_ipc::die_with_parent();
    signals::install();
    match run(&args, make) {
        Ok(()) => 0,
        // Whatever failed, the world's death is why (a send to it fails too).
        Err(e) if !run_ipc::process_alive(args.world_pid) => {
            swarm_ipc::info!("{e}");
            EXIT_WORLD_GONE
        }
        Err(e) => {
            swarm_ipc::eline!("swarm agent {}: {}", args.id, run_ipc::chain(&e));
            1
        }
    }
}

fn run(
    args: &AgentArgs,
    make: impl FnOnce(&Config) -> Result<Arc<dyn Controller>, ControllerError>,
) -> Result<(), AgentError> {
    let path = args.run_dir.join("config.toml");
    let text = std::fs::read_to_string(&path).map_err(|source| AgentError::ReadConfig {
        path: path.clone(),
        source,
    })?;
    let cfg = Config::from_toml(&text).map_err(|e| AgentError::BadConfig {
        path: path.clone(),
        source: Box::new(e),
    })?;
    if args.id >= cfg.agents {
        return Err(AgentError::IdOutOfRange {
            id: args.id,
            agents: cfg.agents,
        });
    }
    let controller = make(&cfg)?;
    let iox = run_ipc::iceoryx_config(&args.run_id)?;
    swarm_ipc::log::init(&format!("agent {}", args.id));
    let node = NodeBuilder::new()
        .name(
            &NodeName::new(&format!("agent-{}", args.id))
                .map_err(IpcError::port("bad node name"))?,
        )
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(&iox)
        .create::<ipc::Service>()
        .map_err(IpcError::port("cannot create my iceoryx2 node"))?;
    let ports = Ports::open(&node, args.id, &cfg)?;
    if cfg.clock.mode == ClockMode::Free {
        let me = crate::free::Me {
            id: args.id,
            hostile: args.hostile,
            controller,
        };
        let mut link = IpcLink::open(&node, &ports, args.id, cfg.agents as usize, args.world_pid)?;
        return crate::free::run(&me, &cfg, &mut link);
    }
    let new_agent = || Agent::with_controller(args.id, &cfg, controller.clone());
    let mut agent = new_agent();
    ports.send(&agent.hello())?;
    swarm_ipc::debug!(
        "ports open, said hello; clock.mode = {}",
        cfg.clock.mode.name()
    );
    loop {
        if signals::interrupted() {
            return Ok(());
        }
        ports.wait_woken(Duration::from_millis(500));
        let mut got = false;
        while let Some(sample) = ports
            .sense
            .receive()
            .map_err(IpcError::port("cannot receive a sense sample"))?
        {
            got = true;
            let h = *sample.user_header();
            if h.flags & SENSE_FLAG_SHUTDOWN != 0 {
                swarm_ipc::debug!("the world says the run is over");
                return Ok(());
            }
            if h.flags & SENSE_FLAG_REJOIN != 0 {
                swarm_ipc::info!("the world put my robot on failsafe: joining again");
                // The world put this robot on failsafe: start over on a clean slate.
                agent = new_agent();
                ports.send(&agent.hello())?;
                continue;
            }
            match agent.on_sense(&h, sample.payload()) {
                Ok(c) => {
                    swarm_ipc::trace!(
                        "tick at t = {}: {} radio messages, command v = {:?}",
                        h.t,
                        sample.payload().len(),
                        c.desired_vel
                    );
                    if args.hostile {
                        for g in garbage(&c, cfg.robot.v_max, false) {
                            ports.send(&g)?;
                        }
                    }
                    ports.send(&c)?;
                }
                Err(SenseError::Controller(e)) => return Err(e.into()),
                Err(e) => {
                    swarm_ipc::eline!("swarm agent {}: ignoring a sense sample: {e}", args.id)
                }
            }
        }
        if !got && !run_ipc::process_alive(args.world_pid) {
            return Err(AgentError::WorldGone(args.world_pid));
        }
    }
}
