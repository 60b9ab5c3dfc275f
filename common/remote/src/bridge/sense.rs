//! World → remote agents, the bridge's main thread: it opens every remote agent's sense
//! subscriber and wake listener (and in free mode the fixes blackboard), declares the
//! clock queryable and the world's liveliness token, starts the hellos thread, then
//! forwards until the end. Lockstep and realtime: it sleeps on one wait set of every
//! wake event and puts each sample on `swarm/<run>/agent/<id>/sense`. Free mode: nothing
//! wakes an agent but its own timer, so it polls, every [`free_poll_ns`] of wall time,
//! the inboxes (each sample put on the same key) and the fixes (`fixes`).
//! Not for: the other direction (see `commands`).

use super::clock;
use super::fixes::Fixes;
use super::hellos;
use super::shared::{ended, node, Shared, POLL};
use crate::error::RemoteError;
use crate::keys;
use crate::wire;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Instant;
use swarm_ipc::timer::{monotonic_ns, sleep_until};
use swarm_ipc::{self as run_ipc, limits, IpcError, Side};
use swarm_model::config::{ClockMode, Config};
use swarm_model::protocol::{RadioMsg, SenseHeader};
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;
use zenoh::Wait;

/// The shortest free-mode poll period (ns): a faster world than this is not followed
/// step by step (its fixes are superseded before they are read, as for a slow agent).
const FREE_POLL_MIN_NS: u64 = 50_000;

/// One remote agent's end of its sense service, and its zenoh key.
struct Port {
    id: u32,
    sense: Subscriber<ipc::Service, [RadioMsg], SenseHeader>,
    wake: Listener<ipc::Service>,
    publisher: Publisher<'static>,
}

/// Free mode: how often the inboxes and the fixes are polled, min(1 ms, half a world
/// step of wall time), so that a fix is put within half a step of its writing.
pub(super) fn free_poll_ns(cfg: &Config) -> u64 {
    let half_step = cfg.clock.dt / cfg.clock.speed / 2.0 * 1e9;
    (half_step.min(1e6) as u64).max(FREE_POLL_MIN_NS)
}

/// How a put waits for a congested link. Lockstep: it blocks (zenoh gives up on a dead
/// link at the end of its lease), because the world waits for every answer anyway and a
/// dropped sample would be an answer that never comes, a run that differs from the
/// in-process one. Realtime and free: it drops, because the wall clock goes on whatever
/// the link does; a sense thread blocked by one dead link would starve every other
/// remote agent, while a dropped sample is only a late answer of that one, which the
/// world handles as it does a slow local agent's (timeout, failsafe).
fn congestion(cfg: &Config) -> CongestionControl {
    match cfg.clock.mode {
        ClockMode::Lockstep => CongestionControl::Block,
        ClockMode::Realtime | ClockMode::Free => CongestionControl::Drop,
    }
}

pub(super) fn run(s: &Arc<Shared>) -> Result<(), RemoteError> {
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
            .congestion_control(congestion(&s.cfg))
            .express(true)
            .wait()
            .map_err(RemoteError::zenoh(format!(
                "cannot declare the sense publisher of agent {id}"
            )))?;
        ports.push(Port {
            id,
            sense,
            wake,
            publisher,
        });
    }
    let free = s.cfg.clock.mode == ClockMode::Free;
    let fixes = if free {
        Some(Fixes::open(s, &node)?)
    } else {
        None
    };
    let _clock = clock::declare(s)?;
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
        .spawn(move || ended(&h, hellos::run(&h)))
        .expect("spawn the hellos thread");
    swarm_ipc::debug!("bridging agents {:?} on {}", s.args.ids, s.args.listen);
    let result = match fixes {
        Some(fixes) => poll(s, &ports, fixes),
        None => wait(s, &ports),
    };
    s.stop.store(true, Ordering::Relaxed);
    let from_hellos = hellos.join().expect("the hellos thread does not panic");
    result.and(from_hellos)
}

/// Puts every sample waiting on `ports`; whether there was one.
fn forward(s: &Shared, ports: &[Port]) -> Result<bool, RemoteError> {
    let mut got = false;
    for p in ports {
        let _ = p.wake.try_wait(|_| {});
        while let Some(sample) = p
            .sense
            .receive()
            .map_err(IpcError::port("cannot receive a sense sample"))?
        {
            got = true;
            let bytes = wire::encode_sense(sample.user_header(), sample.payload());
            p.publisher
                .put(bytes)
                .wait()
                .map_err(RemoteError::zenoh("cannot put a sense sample"))?;
            if let Some(link) = s.record.link(p.id) {
                link.sent_sense();
            }
        }
    }
    Ok(got)
}

fn world_gone(s: &Shared) -> Result<(), RemoteError> {
    if run_ipc::process_alive(s.args.world_pid) {
        Ok(())
    } else {
        Err(RemoteError::WorldGone(s.args.run_id.0.clone()))
    }
}

/// Lockstep and realtime: forwards each sample as its wake event comes.
fn wait(s: &Shared, ports: &[Port]) -> Result<(), RemoteError> {
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(IpcError::port("cannot create the bridge's wait set"))?;
    let _guards = ports
        .iter()
        .map(|p| waitset.attach_notification(&p.wake))
        .collect::<Result<Vec<_>, _>>()
        .map_err(IpcError::port("cannot attach a wake event to the wait set"))?;
    while !s.stopping() {
        let _ = waitset.wait_and_process_once_with_timeout(|_| CallbackProgression::Continue, POLL);
        if !forward(s, ports)? {
            world_gone(s)?;
        }
    }
    Ok(())
}

/// Free mode: polls the inboxes and the fixes on a fixed schedule (absolute deadlines,
/// so a late wake-up does not push the next one back).
fn poll(s: &Shared, ports: &[Port], mut fixes: Fixes) -> Result<(), RemoteError> {
    let period = free_poll_ns(&s.cfg);
    let mut next = monotonic_ns();
    let mut checked = Instant::now();
    while !s.stopping() {
        next = next.saturating_add(period).max(monotonic_ns());
        let _ = sleep_until(next);
        fixes.poll()?;
        forward(s, ports)?;
        if checked.elapsed() >= POLL {
            checked = Instant::now();
            world_gone(s)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn free_mode_polls_every_half_step_of_wall_time_at_most_every_millisecond() {
        let mut cfg = Config::default();
        (cfg.clock.dt, cfg.clock.speed) = (0.01, 1.0);
        assert_eq!(free_poll_ns(&cfg), 1_000_000);
        (cfg.clock.dt, cfg.clock.speed) = (0.01, 10.0);
        assert_eq!(free_poll_ns(&cfg), 500_000);
        (cfg.clock.dt, cfg.clock.speed) = (0.001, 1000.0);
        assert_eq!(free_poll_ns(&cfg), FREE_POLL_MIN_NS);
        assert!(Duration::from_nanos(free_poll_ns(&Config::default())) <= Duration::from_millis(1));
    }

    #[test]
    fn only_lockstep_puts_block_on_a_congested_link() {
        let mut cfg = Config::default();
        for (mode, c) in [
            (ClockMode::Lockstep, CongestionControl::Block),
            (ClockMode::Realtime, CongestionControl::Drop),
            (ClockMode::Free, CongestionControl::Drop),
        ] {
            cfg.clock.mode = mode;
            assert_eq!(congestion(&cfg), c);
        }
    }
}
