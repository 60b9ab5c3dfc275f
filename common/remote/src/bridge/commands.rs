//! Remote agents → world: one subscriber on `swarm/<run>/agent/*/command`. A command
//! that carries its agent's session key, is a well-formed `Command` and keeps within its
//! flood limit (`flood`) goes to that agent's command service; lockstep and realtime,
//! the world is then notified on the answered event with the agent's id, as the agent
//! would; free mode, only hellos (`seq = HELLO_SEQ`) are notified, exactly as a local
//! free agent does (the world reads free commands every step). Every other command is
//! dropped and counted for its agent; the first drop is said on stderr.
//! Not for: the world's own checks of a command (docs/AGENT_PROTOCOL.md §7), which
//! still apply to everything that passes.

use super::flood::Limit;
use super::shared::{node, Shared, POLL};
use crate::error::RemoteError;
use crate::keys;
use crate::wire;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;
use std::collections::BTreeMap;
use std::sync::atomic::Ordering;
use swarm_ipc::timer::monotonic_ns;
use swarm_ipc::{self as run_ipc, IpcError, Side};
use swarm_model::config::ClockMode;
use swarm_model::protocol::{Command, HELLO_SEQ};
use zenoh::Wait;

/// Why a command was dropped (said once, on the first drop).
enum Drop {
    NoSession,
    Malformed(crate::error::WireError),
    Flood(u32),
}

pub(super) fn run(s: &Shared, ready: std::sync::mpsc::Sender<()>) -> Result<(), RemoteError> {
    let iox = run_ipc::iceoryx_config(&s.args.run_id)?;
    let node = node(&iox)?;
    let answered = run_ipc::answered_service(&node, s.cfg.agents as usize, Side::Agent)?
        .notifier_builder()
        .create()
        .map_err(IpcError::port("cannot notify on the answered event"))?;
    let mut publishers: BTreeMap<u32, Publisher<ipc::Service, Command, ()>> = BTreeMap::new();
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
    let free = s.cfg.clock.mode == ClockMode::Free;
    let limit = Limit::commands(&s.cfg);
    let mut budgets: BTreeMap<u32, super::flood::Budget> = BTreeMap::new();
    let mut dropped = 0u64;
    while !s.stopping() {
        let Some(sample) = sub.recv_timeout(POLL).ok().flatten() else {
            continue;
        };
        let now = monotonic_ns();
        let id = keys::parse(sample.key_expr().as_str())
            .map(|(_, id)| id)
            .filter(|id| publishers.contains_key(id));
        let verdict = match id {
            None => Err(Drop::NoSession),
            Some(id) => {
                let link = s.record.link(id).expect("every remote agent has a link");
                let key = sample.attachment().map(|a| a.to_bytes());
                let passed = if !s.gate.passes(id, key.as_deref()) {
                    Err(Drop::NoSession)
                } else {
                    match wire::decode_command(&sample.payload().to_bytes()) {
                        Err(e) => Err(Drop::Malformed(e)),
                        Ok(c) => {
                            let earned = link.senses.load(Ordering::Relaxed);
                            if budgets.entry(id).or_default().take(now, earned, limit) {
                                Ok((id, c))
                            } else {
                                Err(Drop::Flood(id))
                            }
                        }
                    }
                };
                if passed.is_err() {
                    link.dropped_command();
                }
                passed
            }
        };
        match verdict {
            Ok((id, c)) => {
                publishers[&id]
                    .send_copy(c)
                    .map_err(IpcError::port("cannot send a command"))?;
                if !free || c.seq == HELLO_SEQ {
                    answered
                        .notify_with_custom_event_id(EventId::new(id as usize))
                        .map_err(IpcError::port("cannot notify the world"))?;
                }
            }
            Err(why) => {
                dropped += 1;
                if dropped == 1 {
                    let why = match why {
                        Drop::NoSession => "no admitted session".to_string(),
                        Drop::Malformed(e) => e.to_string(),
                        Drop::Flood(id) => format!(
                            "agent {id} sent more commands in a second than 16 + 4 × its {}",
                            if free { "ticks" } else { "sense samples" }
                        ),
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
