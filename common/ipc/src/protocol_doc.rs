//! Tests only: `docs/AGENT_PROTOCOL.md` against the code. For every wire type, the page's
//! heading ``### `Type` (`type name`, N bytes)`` must state its iceoryx2 type name and
//! size, and the table under it (`field | offset | size | type | unit / meaning`) must
//! list every field in order with its offset, size and type; the page's constant table
//! must give every `PROTOCOL_VERSION`, `HELLO_SEQ`, `SENSE_FLAG_*`, `AGENT_*`,
//! `TELEMETRY_FLAG_*` and `SCENARIO_*` value, its limit table every constant of
//! `limits`; and it must name every service, the run's prefix and root for an example
//! id, and the iceoryx2 settings `iceoryx_config` builds.
//!
//! Not for: the layouts themselves (see the tests of `swarm_model::protocol`) or the
//! type names as such (see `wire_names`).

use crate::{limits, run::iceoryx_config, services, RunId};
use iceoryx2::prelude::ZeroCopySend;
use std::collections::HashMap;
use std::mem::{offset_of, size_of, size_of_val};
use swarm_model::protocol::*;

const PAGE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../docs/AGENT_PROTOCOL.md"
));

/// What the code says of one field: name, offset, size, type (last path segment).
type Field = (&'static str, usize, usize, String);

fn short_type<T>(_: &T) -> String {
    let full = std::any::type_name::<T>();
    if full.starts_with('[') {
        full.to_string()
    } else {
        full.rsplit("::").next().unwrap_or(full).to_string()
    }
}

/// The fields of a wire type in declaration order; the exhaustive pattern (no `..`)
/// stops compiling when a field is added and not listed here.
macro_rules! fields {
    ($t:ident { $($field:ident),* $(,)? }) => {{
        let v = $t::default();
        let $t { $($field: _),* } = v;
        let f: Vec<Field> = vec![$((
            stringify!($field),
            offset_of!($t, $field),
            size_of_val(&v.$field),
            short_type(&v.$field),
        )),*];
        (stringify!($t), type_name::<$t>(), size_of::<$t>(), f)
    }};
}

fn type_name<T: ZeroCopySend>() -> &'static str {
    // SAFETY: `type_name` only returns the string given to the derive.
    unsafe { <T as ZeroCopySend>::type_name() }
}

fn wire_types() -> Vec<(&'static str, &'static str, usize, Vec<Field>)> {
    vec![
        fields!(RadioMsg {
            sender,
            _reserved,
            sent_at,
            arrived_at,
            pos,
            vel
        }),
        fields!(SenseHeader {
            version,
            agent,
            seq,
            step,
            t,
            pos,
            vel,
            target,
            n_msgs,
            flags
        }),
        fields!(Broadcast {
            pos,
            vel,
            stamp,
            enabled,
            _reserved
        }),
        fields!(Command {
            version,
            agent,
            seq,
            desired_vel,
            next_tick,
            broadcast,
            tick_at,
            wake_late_ns,
            compute_ns,
            skipped_ticks,
            _reserved
        }),
        fields!(Fix {
            version,
            agent,
            step,
            t,
            pos,
            vel,
            target,
            epoch_t,
            epoch_ns,
            rejoin,
            flags
        }),
        fields!(TelemetryAgent {
            pos,
            vel,
            state,
            _reserved
        }),
        fields!(TelemetryHeader {
            version,
            flags,
            seq,
            step,
            t,
            duration,
            agents,
            alive,
            downs,
            rejoins,
            late_ticks,
            collisions,
            psi_scal,
            psi_vel,
            min_dist,
            wall_s,
            world_pid,
            dims,
            scenario,
            mode,
            arena_size,
            target,
            r_trg,
            collision_distance
        }),
    ]
}

/// The cells of a table row, without the backticks around them.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner
        .split('|')
        .map(|c| c.trim().trim_matches('`').to_string())
        .collect()
}

/// The page's section for `ty`: its heading line and the table rows under it.
fn section(ty: &str) -> (String, Vec<Vec<String>>) {
    let start = format!("### `{ty}` (");
    let mut lines = PAGE.lines().skip_while(|l| !l.starts_with(&start));
    let heading = lines
        .next()
        .unwrap_or_else(|| panic!("the page has no heading {start:?}…"))
        .to_string();
    let rows = lines
        .take_while(|l| !l.starts_with('#'))
        .filter(|l| l.starts_with('|'))
        .skip(2) // header and separator
        .map(cells)
        .collect();
    (heading, rows)
}

#[test]
fn every_wire_type_is_on_the_page_as_in_the_code() {
    for (ty, name, size, fields) in wire_types() {
        let (heading, rows) = section(ty);
        assert!(
            heading.contains(&format!("(`{name}`, {size} bytes)")),
            "{ty}: the heading {heading:?} must state (`{name}`, {size} bytes)"
        );
        let page: Vec<(String, String, String, String)> = rows
            .iter()
            .map(|r| {
                assert!(r.len() >= 4, "{ty}: short row {r:?}");
                (r[0].clone(), r[1].clone(), r[2].clone(), r[3].clone())
            })
            .collect();
        let code: Vec<(String, String, String, String)> = fields
            .iter()
            .map(|(f, off, sz, t)| (f.to_string(), off.to_string(), sz.to_string(), t.clone()))
            .collect();
        assert_eq!(
            page, code,
            "{ty}: the page's table (field, offset, size, type) differs from the code"
        );
    }
}

/// Every `| `NAME` | value | … |` row of the page.
fn named_values() -> HashMap<String, String> {
    PAGE.lines()
        .filter(|l| l.starts_with("| `"))
        .map(cells)
        .filter(|r| r.len() >= 2)
        .map(|r| (r[0].clone(), r[1].clone()))
        .collect()
}

fn check_values(values: &[(&str, u64)]) {
    let page = named_values();
    for (name, value) in values {
        assert_eq!(
            page.get(*name).map(String::as_str),
            Some(value.to_string().as_str()),
            "the page's value of {name}"
        );
    }
}

#[test]
fn constants_are_on_the_page_as_in_the_code() {
    assert!(PAGE.contains(&format!("**Protocol version {PROTOCOL_VERSION}.**")));
    check_values(&[
        ("PROTOCOL_VERSION", PROTOCOL_VERSION as u64),
        ("HELLO_SEQ", HELLO_SEQ),
        ("SENSE_FLAG_SHUTDOWN", SENSE_FLAG_SHUTDOWN as u64),
        ("SENSE_FLAG_REJOIN", SENSE_FLAG_REJOIN as u64),
        ("AGENT_ACTIVE", AGENT_ACTIVE as u64),
        ("AGENT_WAITING", AGENT_WAITING as u64),
        ("AGENT_DOWN", AGENT_DOWN as u64),
        ("AGENT_FAILSAFE", AGENT_FAILSAFE as u64),
        ("TELEMETRY_FLAG_ENDED", TELEMETRY_FLAG_ENDED as u64),
        (
            "TELEMETRY_FLAG_INTERRUPTED",
            TELEMETRY_FLAG_INTERRUPTED as u64,
        ),
        ("TELEMETRY_FLAG_JOINING", TELEMETRY_FLAG_JOINING as u64),
        ("SCENARIO_FLOCKING", SCENARIO_FLOCKING as u64),
        ("SCENARIO_TARGET", SCENARIO_TARGET as u64),
        ("SCENARIO_HOVER", SCENARIO_HOVER as u64),
    ]);
}

#[test]
fn limits_are_on_the_page_as_in_the_code() {
    use limits::*;
    let v = |x: usize| x as u64;
    check_values(&[
        ("SENSE_PUBLISHERS", v(SENSE_PUBLISHERS)),
        ("SENSE_SUBSCRIBERS", v(SENSE_SUBSCRIBERS)),
        ("SENSE_BUFFER", v(SENSE_BUFFER)),
        ("FREE_SENSE_BUFFER_MAX", v(FREE_SENSE_BUFFER_MAX)),
        ("COMMAND_PUBLISHERS", v(COMMAND_PUBLISHERS)),
        ("COMMAND_SUBSCRIBERS", v(COMMAND_SUBSCRIBERS)),
        ("COMMAND_BUFFER", v(COMMAND_BUFFER)),
        ("REJECTED_IN_A_ROW", u64::from(REJECTED_IN_A_ROW)),
        ("PER_AGENT_NODES", v(PER_AGENT_NODES)),
        ("WAKE_NOTIFIERS", v(WAKE_NOTIFIERS)),
        ("WAKE_LISTENERS", v(WAKE_LISTENERS)),
        ("SENSE_INITIAL_SLICE", v(SENSE_INITIAL_SLICE)),
        ("FREE_SENSE_INITIAL_SLICE", v(FREE_SENSE_INITIAL_SLICE)),
        ("TELEMETRY_PUBLISHERS", v(TELEMETRY_PUBLISHERS)),
        ("TELEMETRY_SUBSCRIBERS", v(TELEMETRY_SUBSCRIBERS)),
        ("TELEMETRY_NODES", v(TELEMETRY_NODES)),
        ("TELEMETRY_BUFFER", v(TELEMETRY_BUFFER)),
        ("TELEMETRY_BORROWED", v(TELEMETRY_BORROWED)),
        ("TELEMETRY_HISTORY", v(TELEMETRY_HISTORY)),
    ]);
    // The formulas the page gives for N agents, checked at a few N.
    for n in [1usize, 4, 10, 1000] {
        assert_eq!(answered_notifiers(n), n + n / 4 + 8);
        assert_eq!(fixes_readers(n), n + n / 4 + 8);
    }
    assert!(PAGE.contains("N + N/4 + 8"));
}

#[test]
fn services_and_run_identity_are_on_the_page_as_in_the_code() {
    let per_agent = |f: fn(u32) -> String| f(7).replace("/7/", "/<i>/");
    for name in [
        per_agent(services::sense_name),
        per_agent(services::command_name),
        per_agent(services::wake_name),
        services::ANSWERED_NAME.to_string(),
        services::FIXES_NAME.to_string(),
        services::TELEMETRY_NAME.to_string(),
    ] {
        assert!(
            PAGE.contains(&format!("| `{name}` |")),
            "the page's service table has no row for `{name}`"
        );
    }
    assert!(PAGE.contains(&format!("`{}`", services::VIEWER_NODE_NAME)));
    let run = RunId("sw4242x1a2b".to_string());
    assert_eq!(run.supervisor_pid(), Some(4242));
    assert!(PAGE.contains(&format!("`{}`", run.prefix())));
    assert!(PAGE.contains(&format!("`{}/`", run.root().display())));
    let cfg = iceoryx_config(&run).unwrap();
    let setting = |name: &str, value: String| {
        assert!(
            PAGE.contains(&format!("`{name} = {value}`")),
            "the page must state `{name} = {value}`"
        );
    };
    setting(
        "global.node.cleanup_dead_nodes_on_creation",
        cfg.global.node.cleanup_dead_nodes_on_creation.to_string(),
    );
    setting(
        "global.node.cleanup_dead_nodes_on_destruction",
        cfg.global
            .node
            .cleanup_dead_nodes_on_destruction
            .to_string(),
    );
    setting(
        "global.service.cleanup_dead_nodes_on_open",
        cfg.global.service.cleanup_dead_nodes_on_open.to_string(),
    );
    setting(
        "defaults.publish_subscribe.subscriber_expired_connection_buffer",
        cfg.defaults
            .publish_subscribe
            .subscriber_expired_connection_buffer
            .to_string(),
    );
}
