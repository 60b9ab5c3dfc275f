//! The bridge (`swarm bridge`, started by the supervisor beside the world): for each
//! remote agent it takes the agent's place on the run's iceoryx2 services and carries
//! them over zenoh, byte for byte. Its parts, a file each:
//!
//! * `sense` (this thread): lockstep and realtime, one wait set on every remote agent's
//!   wake event, each sample of its sense service put on `swarm/<run>/agent/<id>/sense`;
//!   free mode, a poll of the agents' inboxes (put on the same key) and of their fixes
//!   blackboard entries (`fixes`, put on `…/fix` when changed);
//! * `commands` (a thread): one subscriber on `swarm/<run>/agent/*/command`; a command
//!   that carries its agent's session key and keeps within its flood limit (`flood`) goes
//!   to that agent's command service, and the world is notified on the answered event
//!   with the agent's id, as the agent would (free mode: hellos only, as a local free
//!   agent does);
//! * `hellos` (a thread): the queryable of `swarm/*/agent/*/hello`, answered by the
//!   [`Gate`]; each admission and refusal is reported to the supervisor on standard
//!   output (`swarm_ipc::BridgeReport`);
//! * `clock`: the queryable of `swarm/<run>/agent/*/clock`, the world's half of the
//!   four-timestamp clock exchange, which also takes each agent's previous result into
//!   its `record`;
//! * `figures`: at the end, the record as the `"remote"` object of `summary.json`, one
//!   `figures` line to the supervisor.
//!
//! The hellos are answered only once the others are in place, so that no admitted
//! agent's first command or clock query can be missed. The world is never told about
//! zenoh: to it the bridge is the remote agents' process, so lockstep over zenoh is the
//! same run. The bridge lives until SIGTERM (the supervisor's teardown) or the world's
//! end, and says its figures either way.
//! Not for: the far end (see `remote_agent`) or the admission rules (see `gate`).

mod clock;
mod commands;
mod figures;
mod fixes;
mod flood;
mod hellos;
mod record;
mod sense;
mod shared;

use crate::error::RemoteError;
use crate::gate::Gate;
use crate::session;
use crate::token;
use record::Record;
use shared::{ended, Shared};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use swarm_ipc::{self as run_ipc, signals, BridgeArgs, BridgeReport};
use swarm_model::config::Config;
use zenoh::Wait;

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

fn run(args: &BridgeArgs) -> Result<(), RemoteError> {
    let path = args.run_dir.join(swarm_rundir::files::CONFIG);
    let text = std::fs::read_to_string(&path).map_err(|source| RemoteError::ReadConfig {
        path: path.clone(),
        source,
    })?;
    let cfg = Config::from_toml(&text).map_err(|e| RemoteError::BadConfig(Box::new(e)))?;
    let token = token::read(&args.token_file)?;
    let session = session::listen_with(&args.listen, args.zenoh_config.as_deref())?;
    let shared = Arc::new(Shared {
        gate: Gate::new(&args.run_id.0, &token, &args.ids, &text),
        record: Record::new(&args.ids),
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
        .spawn(move || ended(&s, commands::run(&s, ready_tx)))
        .expect("spawn the commands thread");
    let result = match ready_rx.recv() {
        Ok(()) => sense::run(&shared),
        // The commands thread ended before it was ready: its error is in its result.
        Err(_) => Ok(()),
    };
    shared.stop.store(true, Ordering::Relaxed);
    let from_commands = commands.join().expect("the commands thread does not panic");
    // The figures before the session closes (which may take a while): the supervisor
    // waits for them, for a bounded time, before it writes summary.json.
    let figures = figures::of(&shared.record);
    println!(
        "{}",
        BridgeReport::Figures(serde_json::to_string(&figures).expect("figures serialise"))
            .to_line()
    );
    let _ = shared.session.close().wait();
    result.and(from_commands)
}
