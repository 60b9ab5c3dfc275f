//! The hidden roles a multi-process run re-executes its program in (`world`, `agent`,
//! `bridge`): their arguments parsed and handed to the role's entry point, with the exit
//! code it ends with. The `swarm` executable and the Python package's role runner
//! (`python -m swarm._role`) both start a role here, so a run's processes are the same
//! code whichever front end launched them.
//! Not for: starting a role's process (see `swarm_launch::role`), or what a role does
//! (see `swarm-world`, `swarm-agent`, `swarm-remote`).

use crate::error::SwarmError;

/// Runs role `role` (`world`, `agent` or `bridge`; anything else is bad input) with its
/// arguments and returns the process's exit code; a bad argument is reported on stderr
/// as one line, as the `swarm` command reports its errors, with exit code 2.
pub fn role_main(role: &str, args: &[String]) -> i32 {
    let result = match role {
        "world" => swarm_ipc::WorldArgs::parse(args)
            .map(swarm_world::process::main)
            .map_err(SwarmError::from),
        "agent" if args.iter().any(|a| a == "--connect") => remote_agent(args),
        "agent" => swarm_ipc::AgentArgs::parse(args)
            .map(swarm_agent::process::main)
            .map_err(SwarmError::from),
        "bridge" => bridge(args),
        other => Err(SwarmError::bad(format!(
            "unknown role {other:?}: the roles are world, agent and bridge"
        ))),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            swarm_ipc::eline!("swarm: {}", e.message());
            i32::from(e.exit_code_u8())
        }
    }
}

/// `agent --connect …`: our agent over zenoh.
#[cfg(feature = "remote")]
fn remote_agent(args: &[String]) -> Result<i32, SwarmError> {
    swarm_remote::ConnectArgs::parse(args)
        .map(swarm_remote::run_agent)
        .map_err(SwarmError::bad_input)
}

/// The bridge role of a run with remote agents, started by its supervisor.
#[cfg(feature = "remote")]
fn bridge(args: &[String]) -> Result<i32, SwarmError> {
    swarm_ipc::BridgeArgs::parse(args)
        .map(swarm_remote::run_bridge)
        .map_err(SwarmError::from)
}

#[cfg(not(feature = "remote"))]
fn remote_agent(_args: &[String]) -> Result<i32, SwarmError> {
    Err(SwarmError::bad(WITHOUT_REMOTE))
}

#[cfg(not(feature = "remote"))]
fn bridge(_args: &[String]) -> Result<i32, SwarmError> {
    Err(SwarmError::bad(WITHOUT_REMOTE))
}

#[cfg(not(feature = "remote"))]
const WITHOUT_REMOTE: &str = "this swarm was built without remote agents (the `remote` feature of swarm-tools, on by default); rebuild without --no-default-features";
