//! The bridge's gate: which hellos are admitted (the right protocol version, run id,
//! agent id among the run's remote ones, and token), and which commands pass (those
//! that carry the session key of the agent's last admitted hello). A hello admitted
//! again for the same id (a restarted agent) replaces the session: the old process's
//! commands stop passing.
//! Not for: the zenoh side (see `bridge`) or the world's own checks of a command
//! (docs/AGENT_PROTOCOL.md §7), which still apply to everything that passes.

use crate::hello::{Hello, Refusal, Welcome};
use crate::token;
use std::collections::BTreeMap;
use std::sync::Mutex;
use swarm_model::protocol::PROTOCOL_VERSION;

/// The admission rules of one run and the sessions admitted so far.
#[derive(Debug)]
pub struct Gate {
    run: String,
    token: String,
    remote: Vec<u32>,
    config: String,
    sessions: Mutex<BTreeMap<u32, String>>,
}

impl Gate {
    /// The gate of run `run`, whose remote agents are `remote`, with its token and the
    /// `config.toml` text handed to admitted agents.
    pub fn new(run: &str, token: &str, remote: &[u32], config: &str) -> Gate {
        Gate {
            run: run.to_string(),
            token: token.to_string(),
            remote: remote.to_vec(),
            config: config.to_string(),
            sessions: Mutex::new(BTreeMap::new()),
        }
    }

    /// Checks a hello that came on the key of run `key_run`, agent `key_agent`; an
    /// admitted one gets a fresh session.
    pub fn admit(&self, key_run: &str, key_agent: u32, payload: &[u8]) -> Result<Welcome, Refusal> {
        if key_run != self.run {
            return Err(Refusal::WrongRun(key_run.to_string()));
        }
        let h: Hello = serde_json::from_slice(payload).map_err(|_| Refusal::Malformed)?;
        if h.protocol != PROTOCOL_VERSION {
            return Err(Refusal::Version {
                got: h.protocol,
                expected: PROTOCOL_VERSION,
            });
        }
        if h.run != self.run {
            return Err(Refusal::WrongRun(h.run));
        }
        if h.agent != key_agent {
            return Err(Refusal::WrongAgent {
                key: key_agent,
                body: h.agent,
            });
        }
        if !self.remote.contains(&h.agent) {
            let remote: Vec<String> = self.remote.iter().map(u32::to_string).collect();
            return Err(Refusal::NotRemote {
                id: h.agent,
                remote: remote.join(","),
            });
        }
        if !token::same(&h.token, &self.token) {
            return Err(Refusal::WrongToken);
        }
        let session = token::random_hex(16);
        self.sessions
            .lock()
            .expect("no panic while held")
            .insert(h.agent, session.clone());
        Ok(Welcome {
            session,
            config: self.config.clone(),
        })
    }

    /// Whether a command of agent `id` that carries `attachment` passes.
    pub fn passes(&self, id: u32, attachment: Option<&[u8]>) -> bool {
        let sessions = self.sessions.lock().expect("no panic while held");
        match (sessions.get(&id), attachment) {
            (Some(s), Some(a)) => token::same(s, &String::from_utf8_lossy(a)),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hello(run: &str, agent: u32, token: &str) -> Vec<u8> {
        serde_json::to_vec(&Hello {
            protocol: PROTOCOL_VERSION,
            run: run.into(),
            agent,
            token: token.into(),
        })
        .unwrap()
    }

    #[test]
    fn only_the_right_run_agent_and_token_are_admitted_and_only_the_last_session_passes() {
        let g = Gate::new("sw1x2", "secret", &[1, 3], "agents = 4\n");
        assert_eq!(
            g.admit("sw9x9", 1, &hello("sw9x9", 1, "secret")),
            Err(Refusal::WrongRun("sw9x9".into()))
        );
        assert_eq!(
            g.admit("sw1x2", 1, &hello("sw9x9", 1, "secret")),
            Err(Refusal::WrongRun("sw9x9".into()))
        );
        assert_eq!(
            g.admit("sw1x2", 1, &hello("sw1x2", 3, "secret")),
            Err(Refusal::WrongAgent { key: 1, body: 3 })
        );
        assert_eq!(
            g.admit("sw1x2", 2, &hello("sw1x2", 2, "secret")),
            Err(Refusal::NotRemote {
                id: 2,
                remote: "1,3".into()
            })
        );
        assert_eq!(
            g.admit("sw1x2", 1, &hello("sw1x2", 1, "secreT")),
            Err(Refusal::WrongToken)
        );
        assert_eq!(g.admit("sw1x2", 1, b"{}"), Err(Refusal::Malformed));
        let mut old = serde_json::from_slice::<Hello>(&hello("sw1x2", 1, "secret")).unwrap();
        old.protocol = 1;
        assert!(matches!(
            g.admit("sw1x2", 1, &serde_json::to_vec(&old).unwrap()),
            Err(Refusal::Version { got: 1, .. })
        ));
        assert!(!g.passes(1, None));
        let w = g.admit("sw1x2", 1, &hello("sw1x2", 1, "secret")).unwrap();
        assert_eq!(w.config, "agents = 4\n");
        assert!(g.passes(1, Some(w.session.as_bytes())));
        assert!(!g.passes(1, None));
        assert!(
            !g.passes(3, Some(w.session.as_bytes())),
            "another agent's session"
        );
        let again = g.admit("sw1x2", 1, &hello("sw1x2", 1, "secret")).unwrap();
        assert!(g.passes(1, Some(again.session.as_bytes())));
        assert!(
            !g.passes(1, Some(w.session.as_bytes())),
            "a replaced session"
        );
    }
}
