//! A remote agent in lockstep and realtime (the world steps and sends each agent its
//! sense sample; the agent answers each with a command): the same lifecycle as a local
//! agent process. Over a network it also heals by itself: after
//! `max(2 s, 2 × clock.agent_timeout)` without a sample once flying (the link cut, the
//! REJOIN sample lost with it) it says hello again, which the world always accepts; the
//! world is gone only when `world_watch` says so.
//! Not for: free mode (see `free_link`), the admission (see `join`).

use super::world_watch::WorldWatch;
use crate::error::RemoteError;
use crate::keys;
use crate::wire;
use std::sync::Arc;
use std::time::{Duration, Instant};
use swarm_agent::agent::SenseError;
use swarm_agent::{Agent, Controller};
use swarm_ipc::signals;
use swarm_model::config::Config;
use swarm_model::protocol::{Command, SENSE_FLAG_REJOIN, SENSE_FLAG_SHUTDOWN};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

/// The silence after which a flying agent says hello again: long enough that the world
/// has put its robot on failsafe (`clock.agent_timeout`) and that a slow world is not
/// mistaken for a cut link.
pub(super) fn rejoin_after(cfg: &Config) -> Duration {
    Duration::from_secs(2).max(Duration::from_secs_f64(2.0 * cfg.clock.agent_timeout))
}

/// Who this agent is: its id and its controller.
pub(super) struct Me {
    pub id: u32,
    pub controller: Arc<dyn Controller>,
}

/// Answers the world's sense samples until the run ends (or its controller fails).
pub(super) fn run(
    session: &zenoh::Session,
    run: &str,
    me: &Me,
    cfg: &Config,
    session_key: &str,
    watch: &WorldWatch,
) -> Result<(), RemoteError> {
    let id = me.id;
    let sense = session
        .declare_subscriber(keys::sense(run, id))
        .wait()
        .map_err(RemoteError::zenoh("cannot subscribe to my sense samples"))?;
    let publisher = session
        .declare_publisher(keys::command(run, id))
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(RemoteError::zenoh("cannot declare my command publisher"))?;
    let send = |c: &Command| {
        publisher
            .put(wire::encode_command(c))
            .attachment(session_key.to_string())
            .wait()
            .map_err(RemoteError::zenoh("cannot send a command"))
    };
    let quiet = rejoin_after(cfg);
    let new_agent = || Agent::with_controller(id, cfg, me.controller.clone());
    let mut agent = new_agent();
    send(&agent.hello())?;
    swarm_ipc::debug!("admitted by the world, said hello");
    // The last sample (or hello), once flying: before the first sample the world may
    // wait for others to join as long as it likes.
    let mut heard: Option<Instant> = None;
    loop {
        if signals::interrupted() {
            return Ok(());
        }
        let Some(sample) = sense
            .recv_timeout(Duration::from_millis(500))
            .ok()
            .flatten()
        else {
            watch.check()?;
            if heard.is_some_and(|t| t.elapsed() >= quiet) {
                swarm_ipc::info!(
                    "no sense sample for {:.0} s (the world {}): joining again",
                    quiet.as_secs_f64(),
                    if watch.alive() {
                        "is there"
                    } else {
                        "is out of reach"
                    }
                );
                agent = new_agent();
                send(&agent.hello())?;
                heard = Some(Instant::now());
            }
            continue;
        };
        heard = Some(Instant::now());
        let (h, msgs) = wire::decode_sense(&sample.payload().to_bytes())?;
        if h.flags & SENSE_FLAG_SHUTDOWN != 0 {
            swarm_ipc::debug!("the world says the run is over");
            return Ok(());
        }
        if h.flags & SENSE_FLAG_REJOIN != 0 {
            swarm_ipc::info!("the world put my robot on failsafe: joining again");
            agent = new_agent();
            send(&agent.hello())?;
            continue;
        }
        match agent.on_sense(&h, msgs.as_slice()) {
            Ok(c) => send(&c)?,
            Err(SenseError::Controller(e)) => return Err(e.into()),
            Err(e) => swarm_ipc::eline!("swarm agent {id}: ignoring a sense sample: {e}"),
        }
    }
}
