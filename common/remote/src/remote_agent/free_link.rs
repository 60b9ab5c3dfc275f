//! A remote agent's free-mode link ([`ZenohLink`], a `swarm_agent::FreeLink`): the same
//! loop as a local free agent, over zenoh. Its fix is the newest sample on
//! `agent/<i>/fix` (the bridge puts its blackboard entry whenever it changed), its inbox
//! the samples on `agent/<i>/sense` (kept as the local subscriber's buffer keeps them:
//! the newest, up to its size), its commands go to `agent/<i>/command` with the session
//! key attached (dropped, never waited for, when the link is congested; a hello waits),
//! the world's start is the first fix with the epoch, the world gone is its liveliness
//! token gone for `JOIN_WAIT`, and the world's instants are put on this machine's clock
//! by the clock exchange's offset.
//! Not for: the loop (see `swarm_agent::run_free`).

use super::clock_client::ClockClient;
use super::world_watch::WorldWatch;
use crate::error::RemoteError;
use crate::keys;
use crate::wire;
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;
use swarm_agent::FreeLink;
use swarm_model::protocol::{Command, Fix, RadioMsg, SenseHeader};
use zenoh::handlers::{RingChannel, RingChannelHandler};
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;
use zenoh::Wait;

/// The newest fix and how many came.
#[derive(Default)]
struct Latest {
    fix: Fix,
    count: u64,
}

/// A remote free agent's link to its world over zenoh.
pub(super) struct ZenohLink<'a> {
    session: &'a zenoh::Session,
    latest: Arc<(Mutex<Latest>, Condvar)>,
    _fixes: zenoh::pubsub::Subscriber<()>,
    inbox: zenoh::pubsub::Subscriber<RingChannelHandler<Sample>>,
    commands: zenoh::pubsub::Publisher<'static>,
    command_key: String,
    session_key: String,
    watch: &'a WorldWatch,
    clock: &'a ClockClient,
    id: u32,
}

impl<'a> ZenohLink<'a> {
    /// Declares agent `id`'s fix and inbox subscribers (an inbox of `inbox` samples) and
    /// its command publisher on run `run`.
    pub(super) fn open(
        session: &'a zenoh::Session,
        run: &str,
        id: u32,
        inbox: usize,
        session_key: &str,
        watch: &'a WorldWatch,
        clock: &'a ClockClient,
    ) -> Result<ZenohLink<'a>, RemoteError> {
        let latest = Arc::new((Mutex::new(Latest::default()), Condvar::new()));
        let to = latest.clone();
        let fixes = session
            .declare_subscriber(keys::fix(run, id))
            .callback(
                move |sample| match wire::decode_fix(&sample.payload().to_bytes()) {
                    Ok(fix) => {
                        let (lock, cv) = &*to;
                        let mut l = lock.lock().expect("the fix's lock");
                        l.fix = fix;
                        l.count += 1;
                        cv.notify_all();
                    }
                    Err(e) => swarm_ipc::debug!("ignoring a fix: {e}"),
                },
            )
            .wait()
            .map_err(RemoteError::zenoh("cannot subscribe to my fixes"))?;
        let inbox = session
            .declare_subscriber(keys::sense(run, id))
            .with(RingChannel::new(inbox.max(1)))
            .wait()
            .map_err(RemoteError::zenoh("cannot subscribe to my inbox"))?;
        let command_key = keys::command(run, id);
        let commands = session
            .declare_publisher(command_key.clone())
            .congestion_control(CongestionControl::Drop)
            .express(true)
            .wait()
            .map_err(RemoteError::zenoh("cannot declare my command publisher"))?;
        Ok(ZenohLink {
            session,
            latest,
            _fixes: fixes,
            inbox,
            commands,
            command_key,
            session_key: session_key.to_string(),
            watch,
            clock,
            id,
        })
    }
}

impl FreeLink for ZenohLink<'_> {
    type Error = RemoteError;

    fn fix(&mut self) -> Fix {
        self.latest.0.lock().expect("the fix's lock").fix
    }

    fn drain_inbox(
        &mut self,
        each: &mut dyn FnMut(&SenseHeader, &[RadioMsg]) -> bool,
    ) -> Result<(), RemoteError> {
        while let Ok(Some(sample)) = self.inbox.try_recv() {
            match wire::decode_sense(&sample.payload().to_bytes()) {
                Ok((h, msgs)) => {
                    if !each(&h, &msgs) {
                        break;
                    }
                }
                Err(e) => {
                    swarm_ipc::eline!("swarm agent {}: ignoring an inbox sample: {e}", self.id)
                }
            }
        }
        Ok(())
    }

    fn hello(&mut self, c: &Command) -> Result<(), RemoteError> {
        // The one command that must arrive: it waits for room rather than be dropped.
        self.session
            .put(&self.command_key, wire::encode_command(c))
            .attachment(self.session_key.clone())
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(RemoteError::zenoh("cannot send my hello"))
    }

    fn publish(&mut self, c: &Command) -> Result<(), RemoteError> {
        self.commands
            .put(wire::encode_command(c))
            .attachment(self.session_key.clone())
            .wait()
            .map_err(RemoteError::zenoh("cannot send a command"))
    }

    fn wait_world(&mut self, timeout: Duration) {
        let (lock, cv) = &*self.latest;
        let l = lock.lock().expect("the fix's lock");
        let count = l.count;
        let _ = cv
            .wait_timeout_while(l, timeout, |l| l.count == count)
            .expect("the fix's lock");
    }

    fn check_world(&mut self) -> Result<(), RemoteError> {
        self.watch.check()
    }

    fn local_ns(&self, world_ns: u64) -> u64 {
        self.clock.local_ns(world_ns)
    }
}
