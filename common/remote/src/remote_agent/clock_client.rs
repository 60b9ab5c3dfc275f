//! The far end's half of the clock exchange ([`ClockClient`]): at admission
//! [`WINDOW`] exchanges in a row, then one a second on a thread of its own (a tick never
//! waits for one), each a query on `agent/<i>/clock` with the session key attached and
//! the previous exchange's sample for the world's record. The estimate (the smallest-rtt
//! sample of the last [`WINDOW`], module `clock_sync`) is published for the tick loop to
//! read without a lock: free mode puts the world's epoch on this machine's clock with it.
//! Not for: the arithmetic (see `clock_sync`) or the bytes (see `wire`).

use crate::clock_sync::{local_of, ClockEstimator, ClockSample, WINDOW};
use crate::keys;
use crate::wire::{ClockQuery, ClockReply};
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;
use swarm_ipc::timer::monotonic_ns;
use zenoh::Wait;

/// How often the estimate is refreshed after admission.
const PERIOD: Duration = Duration::from_secs(1);
/// How long one exchange may take before it counts as lost.
const REPLY_WAIT: Duration = Duration::from_secs(1);

/// One exchange's query: where and with what key.
#[derive(Clone)]
struct Exchange {
    session: zenoh::Session,
    key: String,
    session_key: String,
}

impl Exchange {
    /// One exchange, `None` when no valid reply came within [`REPLY_WAIT`].
    fn once(&self, last: Option<ClockSample>) -> Option<ClockSample> {
        let t1 = monotonic_ns();
        let query = ClockQuery { t1_ns: t1, last };
        let replies = self
            .session
            .get(&self.key)
            .payload(query.encode())
            .attachment(self.session_key.clone())
            .timeout(REPLY_WAIT)
            .wait()
            .ok()?;
        let reply = replies.recv().ok()?;
        let t4 = monotonic_ns();
        let sample = reply.into_result().ok()?;
        let r = ClockReply::decode(&sample.payload().to_bytes()).ok()?;
        // A reply to another query (an earlier one, late) says nothing of this one.
        (r.t1_ns == t1).then(|| ClockSample::from_timestamps(t1, r.t2_ns, r.t3_ns, t4))
    }
}

/// The running clock exchange and its estimate of the world's clock.
pub(super) struct ClockClient {
    offset_ns: Arc<AtomicI64>,
    stop: Option<mpsc::Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl ClockClient {
    /// Makes the admission exchanges (giving up at the first lost one: the estimate is
    /// then 0, the hosts' clocks taken as one, until an exchange succeeds), then starts
    /// the periodic ones.
    pub(super) fn start(
        session: &zenoh::Session,
        run: &str,
        id: u32,
        session_key: &str,
    ) -> ClockClient {
        let x = Exchange {
            session: session.clone(),
            key: keys::clock(run, id),
            session_key: session_key.to_string(),
        };
        let mut estimate = ClockEstimator::new();
        let mut last = None;
        for _ in 0..WINDOW {
            // Each sample is reported once, with the next query.
            last = x.once(last.take());
            match last {
                Some(s) => estimate.push(s),
                None => break,
            }
        }
        match estimate.best() {
            Some(b) => swarm_ipc::debug!(
                "clock: {} exchanges, the world's clock is {:+.3} ms from mine (rtt {:.3} ms)",
                estimate.len(),
                b.offset_ns as f64 / 1e6,
                b.rtt_ns as f64 / 1e6
            ),
            None => swarm_ipc::info!(
                "clock: the world did not answer my clock query; taking its clock as mine until it does"
            ),
        }
        let offset_ns = Arc::new(AtomicI64::new(estimate.offset_ns()));
        let (stop, stopped) = mpsc::channel();
        let shared = offset_ns.clone();
        let thread = std::thread::Builder::new()
            .name("clock".into())
            .spawn(move || {
                while let Err(mpsc::RecvTimeoutError::Timeout) = stopped.recv_timeout(PERIOD) {
                    last = x.once(last.take());
                    if let Some(s) = last {
                        estimate.push(s);
                        shared.store(estimate.offset_ns(), Ordering::Relaxed);
                    }
                }
            })
            .expect("a thread for the clock exchange");
        ClockClient {
            offset_ns,
            stop: Some(stop),
            thread: Some(thread),
        }
    }

    /// The world's clock minus mine (ns), as now estimated.
    pub(super) fn offset_ns(&self) -> i64 {
        self.offset_ns.load(Ordering::Relaxed)
    }

    /// The world's instant `world_ns` on my clock: `world − offset`.
    pub(super) fn local_ns(&self, world_ns: u64) -> u64 {
        local_of(world_ns, self.offset_ns())
    }
}

impl Drop for ClockClient {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
