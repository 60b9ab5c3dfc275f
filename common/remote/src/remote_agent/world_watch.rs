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
