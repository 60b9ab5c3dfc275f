//! Whether the run's world is there, as the far end sees it ([`WorldWatch`]): a
//! liveliness subscriber on the bridge's token, so that asking never blocks a tick. The
//! token goes when the bridge dies or the link is lost (a partition past zenoh's lease)
//! and comes back when the client has reconnected; the world counts as gone only after
//! [`JOIN_WAIT`] without it, so a partition that heals in time is waited out.
//! Not for: what the agent does meanwhile (see `lockstep` and `free_link`).

use super::JOIN_WAIT;
use crate::error::RemoteError;
use crate::keys;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use zenoh::sample::SampleKind;
use zenoh::Wait;

/// The state of the world's token.
#[derive(Debug, Clone, Copy)]
struct Seen {
    alive: bool,
    /// Since when it is gone (or since the watch began, before it was first seen).
    since: Instant,
}

/// The far end's view of its world's liveliness token.
pub(super) struct WorldWatch {
    run: String,
    seen: Arc<Mutex<Seen>>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl WorldWatch {
    /// Watches the token of run `run` (its current state comes at once, as history).
    pub(super) fn declare(session: &zenoh::Session, run: &str) -> Result<WorldWatch, RemoteError> {
        let seen = Arc::new(Mutex::new(Seen {
            alive: false,
            since: Instant::now(),
        }));
        let to = seen.clone();
        let subscriber = session
            .liveliness()
            .declare_subscriber(keys::world(run))
            .history(true)
            .callback(move |sample| {
                let alive = sample.kind() == SampleKind::Put;
                let mut s = to.lock().expect("the world watch's lock");
                if s.alive != alive {
                    *s = Seen {
                        alive,
                        since: Instant::now(),
                    };
                }
            })
            .wait()
            .map_err(RemoteError::zenoh(
                "cannot watch the world's liveliness token",
            ))?;
        Ok(WorldWatch {
            run: run.to_string(),
            seen,
            _subscriber: subscriber,
        })
    }

    fn seen(&self) -> Seen {
        *self.seen.lock().expect("the world watch's lock")
    }

    /// Whether the world's token is there now.
    pub(super) fn alive(&self) -> bool {
        self.seen().alive
    }

    /// `Err(WorldGone)` once the token has been gone for [`JOIN_WAIT`].
    pub(super) fn check(&self) -> Result<(), RemoteError> {
        let s = self.seen();
        if !s.alive && s.since.elapsed() >= JOIN_WAIT {
            return Err(RemoteError::WorldGone(self.run.clone()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session;
    use std::time::Duration;
    use swarm_ipc::Endpoint;

    fn until(what: &str, limit: Duration, done: impl Fn() -> bool) -> Duration {
        let t = Instant::now();
        while !done() {
            assert!(t.elapsed() < limit, "{what} not within {limit:?}");
            std::thread::sleep(Duration::from_millis(20));
        }
        t.elapsed()
    }

    #[test]
    fn the_watch_sees_the_world_go_and_come_back_when_the_client_reconnects() {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let ep = Endpoint::parse(&format!("tcp/127.0.0.1:{port}")).unwrap();
        let run = "sw1x1";
        let world = session::listen(&ep).unwrap();
        let token = world
            .liveliness()
            .declare_token(keys::world(run))
            .wait()
            .unwrap();
        let client = session::connect(&session::client_config(&ep, None).unwrap(), &ep).unwrap();
        let watch = WorldWatch::declare(&client, run).unwrap();
        until("the token", Duration::from_secs(5), || watch.alive());
        // The world goes (its session closes: the tcp link drops).
        drop(token);
        world.close().wait().unwrap();
        until("the token's end", Duration::from_secs(5), || !watch.alive());
        assert!(watch.check().is_ok(), "gone for less than JOIN_WAIT");
        // A world on the same endpoint again: the client reconnects by itself and
        // declares its liveliness subscriber again, within a retry period or two.
        let world = session::listen(&ep).unwrap();
        let _token = world
            .liveliness()
            .declare_token(keys::world(run))
            .wait()
            .unwrap();
        let back = until("the token back", Duration::from_secs(10), || watch.alive());
        assert!(back < Duration::from_secs(3), "back after {back:?}");
        let _ = client.close().wait();
        let _ = world.close().wait();
    }
}
