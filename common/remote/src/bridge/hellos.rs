//! The hellos of every run that reach this endpoint: the queryable of
//! `swarm/*/agent/*/hello`, each hello admitted (a welcome: the session key and the
//! run's configuration) or refused (the reason) by the [`Gate`](crate::Gate), and
//! reported to the supervisor on standard output (`swarm_ipc::BridgeReport`).
//! Not for: the admission rules (see `gate`).

use super::shared::{Shared, POLL};
use crate::error::RemoteError;
use crate::hello::Refusal;
use crate::keys;
use swarm_ipc::BridgeReport;
use zenoh::Wait;

pub(super) fn run(s: &Shared) -> Result<(), RemoteError> {
    let q = s
        .session
        .declare_queryable(keys::EVERY_HELLO)
        .wait()
        .map_err(RemoteError::zenoh("cannot declare the hello queryable"))?;
    while !s.stopping() {
        let Some(query) = q.recv_timeout(POLL).ok().flatten() else {
            continue;
        };
        let key = query.key_expr().clone();
        let payload = query
            .payload()
            .map(|p| p.to_bytes().to_vec())
            .unwrap_or_default();
        let (agent, answer) = match keys::parse(key.as_str()) {
            None => (None, Err(Refusal::Malformed)),
            Some((run, id)) => (Some(id), s.gate.admit(run, id, &payload)),
        };
        // A hello of another run names none of this run's agents.
        let agent = agent.filter(|_| !matches!(answer, Err(Refusal::WrongRun(_))));
        let report = match answer {
            Ok(welcome) => {
                let body = serde_json::to_vec(&welcome).expect("a welcome serialises");
                query
                    .reply(key, body)
                    .wait()
                    .map_err(RemoteError::zenoh("cannot answer a hello"))?;
                BridgeReport::Admitted(agent.expect("admitted agents have an id"))
            }
            Err(refusal) => {
                let reason = refusal.to_string();
                query
                    .reply_err(reason.clone())
                    .wait()
                    .map_err(RemoteError::zenoh("cannot refuse a hello"))?;
                BridgeReport::Refused { agent, reason }
            }
        };
        println!("{}", report.to_line());
    }
    Ok(())
}
