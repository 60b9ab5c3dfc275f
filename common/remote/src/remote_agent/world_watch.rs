//! Whether the run's world is there, as the far end sees it ([`WorldWatch`]): a
//! liveliness subscriber on the bridge's token, so that asking never blocks a tick. The
//! token goes when the bridge dies or the link is lost (a partition past zenoh's lease)
//! and comes back when the client has reconnected; the world counts as gone only after
//! [`JOIN_WAIT`] without it, so a partition that heals in time is waited out, or sooner
//! when the world's endpoint refuses connections ([`PROBE_AFTER`] without the token,
//! then a tcp connection refused: the machine answers and nothing listens, so the
//! bridge is dead, not out of reach; a thread of the watch asks, so a tick never waits).
//! Not for: what the agent does meanwhile (see `lockstep` and `free_link`).

use super::join::JOIN_WAIT;
use crate::error::RemoteError;
use crate::keys;
use std::net::{TcpStream, ToSocketAddrs};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use swarm_ipc::Endpoint;
use zenoh::sample::SampleKind;
use zenoh::Wait;

/// How long the token must be gone before the watch asks the world's endpoint whether
/// anything listens there (a bridge on its way down, or a link being re-established,
/// takes less).
pub(super) const PROBE_AFTER: Duration = Duration::from_secs(2);
/// How often it asks, and how long one try may take.
const PROBE_EVERY: Duration = Duration::from_millis(500);
const PROBE_WAIT: Duration = Duration::from_secs(1);

/// The state of the world's token.
#[derive(Debug, Clone, Copy)]
struct Seen {
    alive: bool,
    /// Since when it is gone (or since the watch began, before it was first seen).
    since: Instant,
    /// Gone, and the world's endpoint refused the last tcp connection the watch tried.
    refused: bool,
}

/// The far end's view of its world's liveliness token.
pub(super) struct WorldWatch {
    run: String,
    seen: Arc<Mutex<Seen>>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
    stop: Option<mpsc::Sender<()>>,
    prober: Option<JoinHandle<()>>,
}

impl WorldWatch {
    /// Watches the token of run `run` (its current state comes at once, as history),
    /// whose bridge listens on `endpoint`.
    pub(super) fn declare(
        session: &zenoh::Session,
        run: &str,
        endpoint: &Endpoint,
    ) -> Result<WorldWatch, RemoteError> {
        let seen = Arc::new(Mutex::new(Seen {
            alive: false,
            since: Instant::now(),
            refused: false,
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
                        refused: false,
                    };
                }
            })
            .wait()
            .map_err(RemoteError::zenoh(
                "cannot watch the world's liveliness token",
            ))?;
        let (stop, stopped) = mpsc::channel();
        let (to, host_port) = (
            seen.clone(),
            endpoint.to_string()["tcp/".len()..].to_string(),
        );
        let prober = std::thread::Builder::new()
            .name("world-probe".into())
            .spawn(move || {
                while let Err(mpsc::RecvTimeoutError::Timeout) = stopped.recv_timeout(PROBE_EVERY) {
                    let s = *to.lock().expect("the world watch's lock");
                    if s.alive || s.since.elapsed() < PROBE_AFTER {
                        continue;
                    }
                    let refused = refuses(&host_port);
                    let mut s = to.lock().expect("the world watch's lock");
                    if !s.alive {
                        s.refused = refused;
                    }
                }
            })
            .expect("a thread for the world probe");
        Ok(WorldWatch {
            run: run.to_string(),
            seen,
            _subscriber: subscriber,
            stop: Some(stop),
            prober: Some(prober),
        })
    }

    fn seen(&self) -> Seen {
        *self.seen.lock().expect("the world watch's lock")
    }

    /// Whether the world's token is there now.
    pub(super) fn alive(&self) -> bool {
        self.seen().alive
    }

    /// `Err(WorldGone)` once the token has been gone for [`JOIN_WAIT`], or for
    /// [`PROBE_AFTER`] with the world's endpoint refusing connections.
    pub(super) fn check(&self) -> Result<(), RemoteError> {
        let s = self.seen();
        let gone = s.since.elapsed();
        if !s.alive && (gone >= JOIN_WAIT || (s.refused && gone >= PROBE_AFTER)) {
            return Err(RemoteError::WorldGone(self.run.clone()));
        }
        Ok(())
    }
}

impl Drop for WorldWatch {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.prober.take() {
            let _ = t.join();
        }
    }
}

/// Whether every address of `host_port` refuses a tcp connection (the machine is there
/// and nothing listens); a timeout, an unreachable network or a name that does not
/// resolve is not a refusal.
fn refuses(host_port: &str) -> bool {
    let Ok(addrs) = host_port.to_socket_addrs() else {
        return false;
    };
    let mut any = false;
    for a in addrs {
        match TcpStream::connect_timeout(&a, PROBE_WAIT) {
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => any = true,
            _ => return false,
        }
    }
    any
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
        let watch = WorldWatch::declare(&client, run, &ep).unwrap();
        until("the token", Duration::from_secs(5), || watch.alive());
        // The world goes (its session closes: the tcp link drops).
        drop(token);
        world.close().wait().unwrap();
        until("the token's end", Duration::from_secs(5), || !watch.alive());
        assert!(watch.check().is_ok(), "gone for less than JOIN_WAIT");
        // Nothing listens on the endpoint: after PROBE_AFTER, the world is gone.
        let gone = until("the world gone", Duration::from_secs(10), || {
            watch.check().is_err()
        });
        assert!(gone >= PROBE_AFTER - Duration::from_millis(100), "{gone:?}");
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
