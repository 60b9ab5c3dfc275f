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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session;
    use std::sync::Mutex;
    use swarm_ipc::Endpoint;

    /// A world whose clock is `ahead_ns` ahead of ours answers the clock queries that
    /// carry `key`, and records what they reported.
    #[test]
    fn the_exchange_measures_a_world_clock_ahead_and_reports_each_sample_once() {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let ep = Endpoint::parse(&format!("tcp/127.0.0.1:{port}")).unwrap();
        let (run, id) = ("sw1x1", 3);
        let ahead_ns: u64 = 5_000_000_000_000;
        let world = session::listen(&ep).unwrap();
        let reported = Arc::new(Mutex::new(Vec::new()));
        let queries = Arc::new(AtomicI64::new(0));
        let (to, n) = (reported.clone(), queries.clone());
        let _queryable = world
            .declare_queryable(keys::clock(run, id))
            .callback(move |q| {
                let t2 = monotonic_ns() + ahead_ns;
                let key = q.attachment().map(|a| a.to_bytes().to_vec());
                if key.as_deref() != Some(b"k3y".as_slice()) {
                    return;
                }
                let query = ClockQuery::decode(&q.payload().unwrap().to_bytes()).unwrap();
                n.fetch_add(1, Ordering::Relaxed);
                if let Some(l) = query.last {
                    to.lock().unwrap().push(l);
                }
                let reply = ClockReply {
                    t1_ns: query.t1_ns,
                    t2_ns: t2,
                    t3_ns: monotonic_ns() + ahead_ns,
                };
                q.reply(q.key_expr().clone(), reply.encode())
                    .wait()
                    .unwrap();
            })
            .wait()
            .unwrap();
        let client = session::connect(&session::client_config(&ep, None).unwrap(), &ep).unwrap();
        // (A client's open returns once the world's declarations reached it.)
        // A query without the session key gets no answer, and counts for nothing.
        assert!(Exchange {
            session: client.clone(),
            key: keys::clock(run, id),
            session_key: "not-it".into(),
        }
        .once(None)
        .is_none());
        let c = ClockClient::start(&client, run, id, "k3y");
        // Admission: 8 exchanges at once; the offset is the world's lead, to within
        // the loopback's asymmetry (well under a few milliseconds, even loaded).
        assert_eq!(queries.load(Ordering::Relaxed), WINDOW as i64);
        let err = (c.offset_ns() - ahead_ns as i64).abs();
        assert!(err < 5_000_000, "offset off by {err} ns");
        // A world instant 1 s after the lead is 1 s on our clock, less the error.
        let one_s = 1_000_000_000;
        assert_eq!(
            c.local_ns(ahead_ns + one_s) as i64,
            one_s as i64 + ahead_ns as i64 - c.offset_ns()
        );
        // Then one a second; each query reports the previous exchange.
        std::thread::sleep(Duration::from_millis(1500));
        drop(c);
        let n = queries.load(Ordering::Relaxed) as usize;
        assert!(n == WINDOW + 1 || n == WINDOW + 2, "{n} queries");
        let r = reported.lock().unwrap();
        assert_eq!(r.len(), n - 1, "every query but the first reports one");
        // NTP's bound: the offset is off by at most half the round trip (the legs'
        // asymmetry), plus a nanosecond of rounding.
        for s in r.iter() {
            let err = (s.offset_ns - ahead_ns as i64).unsigned_abs();
            assert!(err <= s.rtt_ns / 2 + 1, "{s:?}: off by {err} ns");
        }
        let _ = client.close().wait();
        let _ = world.close().wait();
    }
}
