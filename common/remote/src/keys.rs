//! The key expressions of a run over zenoh, all under one prefix per run,
//! `swarm/<run id>/`: per remote agent `i` its `sense` (world → agent), `command`
//! (agent → world), `hello` (the agent's query that admits it), `fix` (world → agent,
//! free mode: its blackboard entry) and `clock` (the agent's query of the four-timestamp
//! clock exchange), and the world's liveliness token `world`.
//! Not for: what travels on them (see `wire` and `hello`).

/// The prefix of every key of run `run`.
pub fn prefix(run: &str) -> String {
    format!("swarm/{run}")
}

/// World → agent `id`: the sense samples, the same bytes as the iceoryx2 service's.
pub fn sense(run: &str, id: u32) -> String {
    format!("{}/agent/{id}/sense", prefix(run))
}

/// Agent `id` → world: its commands (hello included), the same bytes as iceoryx2's.
pub fn command(run: &str, id: u32) -> String {
    format!("{}/agent/{id}/command", prefix(run))
}

/// Every agent's commands of run `run` (the bridge's one subscriber).
pub fn every_command(run: &str) -> String {
    format!("{}/agent/*/command", prefix(run))
}

/// Agent `id`'s hello, a query the bridge answers.
pub fn hello(run: &str, id: u32) -> String {
    format!("{}/agent/{id}/hello", prefix(run))
}

/// World → agent `id`, free mode only: its blackboard entry (a `Fix`), put whenever it
/// changed.
pub fn fix(run: &str, id: u32) -> String {
    format!("{}/agent/{id}/fix", prefix(run))
}

/// Agent `id`'s clock exchange, a query the bridge answers with its timestamps.
pub fn clock(run: &str, id: u32) -> String {
    format!("{}/agent/{id}/clock", prefix(run))
}

/// The clock queries of every agent of run `run` (the bridge's one queryable).
pub fn every_clock(run: &str) -> String {
    format!("{}/agent/*/clock", prefix(run))
}

/// The hellos of every run: the bridge answers those of other runs too, with a refusal.
pub const EVERY_HELLO: &str = "swarm/*/agent/*/hello";

/// The world's liveliness token: there while the bridge of the run lives.
pub fn world(run: &str) -> String {
    format!("{}/world", prefix(run))
}

/// The run id and the agent id of a key `swarm/<run>/agent/<id>/<what>`.
pub fn parse(key: &str) -> Option<(&str, u32)> {
    let mut parts = key.split('/');
    let (Some("swarm"), Some(run), Some("agent"), Some(id)) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return None;
    };
    Some((run, id.parse().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_under_the_run_prefix_and_parse_back() {
        let run = "sw12x3f";
        for k in [
            sense(run, 7),
            command(run, 7),
            hello(run, 7),
            fix(run, 7),
            clock(run, 7),
        ] {
            assert!(k.starts_with(&format!("{}/agent/7/", prefix(run))), "{k}");
            assert_eq!(parse(&k), Some((run, 7)));
        }
        assert_eq!(fix(run, 7), "swarm/sw12x3f/agent/7/fix");
        assert_eq!(clock(run, 7), "swarm/sw12x3f/agent/7/clock");
        assert_eq!(every_clock(run), "swarm/sw12x3f/agent/*/clock");
        assert_eq!(world(run), "swarm/sw12x3f/world");
        assert_eq!(parse(&world(run)), None);
        assert_eq!(parse("swarm/x/agent/-1/hello"), None);
        assert_eq!(parse("other/x/agent/1/hello"), None);
    }
}
