//! The world's half of the clock exchange: the queryable of
//! `swarm/<run>/agent/*/clock`. A query that carries its agent's session key, holds a
//! well-formed [`ClockQuery`] and keeps within [`CLOCK_QUERIES_PER_S`](super::flood::CLOCK_QUERIES_PER_S) a second
//! is answered `t1` (the agent's, given back), `t2` (this machine's `CLOCK_MONOTONIC`
//! when the query reached the bridge) and `t3` (when the reply leaves); the result of
//! the agent's previous exchange that the query carries goes into the record. Any other
//! query gets no answer at all (a query without a session key learns nothing, not even
//! the world's clock). It is answered in zenoh's own callback, so that `t2` is taken
//! as the query arrives and not after a queue.
//! Not for: the arithmetic of the exchange (see `clock_sync`).

use super::flood::Limit;
use super::shared::Shared;
use crate::error::RemoteError;
use crate::keys;
use crate::wire::{ClockQuery, ClockReply};
use std::sync::{Arc, Weak};
use swarm_ipc::timer::monotonic_ns;
use zenoh::query::{Query, Queryable};
use zenoh::Wait;

/// Declares the clock queryable of the run; it answers until it is dropped.
pub(super) fn declare(s: &Arc<Shared>) -> Result<Queryable<()>, RemoteError> {
    // Weak: the session holds the callback, the callback must not hold the session.
    let weak: Weak<Shared> = Arc::downgrade(s);
    s.session
        .declare_queryable(keys::every_clock(&s.args.run_id.0))
        .callback(move |q| {
            let t2 = monotonic_ns();
            if let Some(s) = weak.upgrade() {
                answer(&s, &q, t2);
            }
        })
        .wait()
        .map_err(RemoteError::zenoh("cannot declare the clock queryable"))
}

fn answer(s: &Shared, q: &Query, t2: u64) {
    let Some((_, id)) = keys::parse(q.key_expr().as_str()) else {
        return;
    };
    let Some(link) = s.record.link(id) else {
        return;
    };
    let key = q.attachment().map(|a| a.to_bytes());
    if !s.gate.passes(id, key.as_deref()) {
        return;
    }
    let payload = q
        .payload()
        .map(|p| p.to_bytes().to_vec())
        .unwrap_or_default();
    let Ok(query) = ClockQuery::decode(&payload) else {
        return;
    };
    {
        let mut clock = link.clock();
        if !clock.budget.take(t2, 0, Limit::clock_queries()) {
            clock.dropped += 1;
            return;
        }
        if let Some(last) = query.last {
            clock.samples.push(last);
            s.record.add_to_total(last);
        }
    }
    let reply = ClockReply {
        t1_ns: query.t1_ns,
        t2_ns: t2,
        t3_ns: monotonic_ns(),
    };
    if let Err(e) = q.reply(q.key_expr().clone(), reply.encode()).wait() {
        swarm_ipc::debug!("cannot answer agent {id}'s clock query: {e}");
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_clock_budget_is_the_admission_exchanges_twice_over() {
        assert!(crate::bridge::flood::CLOCK_QUERIES_PER_S >= 2 * crate::clock_sync::WINDOW as u64);
    }
}
