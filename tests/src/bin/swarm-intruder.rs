//! `swarm-intruder RUN_ID AGENTS`: a hostile process for the end-to-end tests. It opens a
//! running run's iceoryx2 services the wrong way (wrong payload or header types, a
//! second publisher or notifier where the run allows one, an event opened as
//! publish-subscribe; in free mode a second writer on the fixes blackboard and wrong key
//! and value types) and floods the shared answered event with spurious and
//! out-of-range event ids. It prints one JSON line per attack with what happened, and
//! exits 0 once every attack ran. Not for: anything but tests; it never writes a sample.

use iceoryx2::prelude::*;
use serde_json::json;
use swarm_ipc::{self as run_ipc, RunId, Side};
use swarm_model::protocol::{RadioMsg, SenseHeader, TelemetryAgent};

fn report(attack: &str, refused: bool, detail: String) {
    println!(
        "{}",
        json!({"attack": attack, "refused": refused, "detail": detail})
    );
}

fn outcome<T, E: std::fmt::Debug>(attack: &str, r: Result<T, E>) {
    match r {
        Ok(_) => report(attack, false, "accepted".into()),
        Err(e) => report(attack, true, format!("{e:?}")),
    }
}

fn service(s: &str) -> ServiceName {
    ServiceName::new(s).expect("a valid service name")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        eprintln!("usage: swarm-intruder RUN_ID AGENTS");
        std::process::exit(2);
    }
    let run = RunId::parse(&args[1]).unwrap_or_else(|e| {
        eprintln!("swarm-intruder: {e}");
        std::process::exit(2)
    });
    let agents: usize = args[2].parse().unwrap_or_else(|e| {
        eprintln!("swarm-intruder: AGENTS: {e}");
        std::process::exit(2)
    });
    let iox = run_ipc::iceoryx_config(&run).expect("the run's iceoryx2 config");
    set_log_level(LogLevel::Fatal);
    let node = NodeBuilder::new()
        .name(&NodeName::new("intruder").expect("node name"))
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(&iox)
        .create::<ipc::Service>()
        .expect("an iceoryx2 node in the run");
    let victim = (agents as u32).saturating_sub(1);

    // Wrong payload types on an agent's command and sense services.
    outcome(
        "command service opened with payload u64",
        node.service_builder(&service(&run_ipc::command_name(victim)))
            .publish_subscribe::<u64>()
            .open(),
    );
    outcome(
        "sense service opened with payload [u8]",
        node.service_builder(&service(&run_ipc::sense_name(victim)))
            .publish_subscribe::<[u8]>()
            .user_header::<SenseHeader>()
            .open(),
    );
    outcome(
        "sense service opened with user header u32",
        node.service_builder(&service(&run_ipc::sense_name(victim)))
            .publish_subscribe::<[RadioMsg]>()
            .user_header::<u32>()
            .open(),
    );
    outcome(
        "telemetry opened with user header u64",
        node.service_builder(&service(run_ipc::TELEMETRY_NAME))
            .publish_subscribe::<[TelemetryAgent]>()
            .user_header::<u64>()
            .open(),
    );
    outcome(
        "answered event opened as publish-subscribe",
        node.service_builder(&service(run_ipc::ANSWERED_NAME))
            .publish_subscribe::<u64>()
            .open(),
    );

    // A second publisher where the agent holds the only one, a second notifier where
    // the world holds the only one.
    match run_ipc::command_service(&node, victim, Side::Agent) {
        Ok(s) => outcome(
            "second publisher on an agent's command service",
            s.publisher_builder().create(),
        ),
        Err(e) => report(
            "second publisher on an agent's command service",
            true,
            e.to_string(),
        ),
    }
    match run_ipc::wake_service(&node, victim, Side::Agent) {
        Ok(s) => outcome(
            "second notifier on an agent's wake event",
            s.notifier_builder().create(),
        ),
        Err(e) => report(
            "second notifier on an agent's wake event",
            true,
            e.to_string(),
        ),
    }
    match run_ipc::sense_service(&node, victim, swarm_ipc::limits::SENSE_BUFFER, Side::Agent) {
        Ok(s) => outcome(
            "second publisher on an agent's sense service",
            s.publisher_builder().create(),
        ),
        Err(e) => report(
            "second publisher on an agent's sense service",
            true,
            e.to_string(),
        ),
    }

    // Free mode only (the run has a fixes blackboard): a second writer where the world
    // holds the only one, the blackboard opened with another key type, and a reader's
    // entry of the wrong value type.
    if let Ok(s) = run_ipc::fixes_service(&node, agents, Side::Agent) {
        outcome(
            "second writer on the fixes blackboard",
            s.writer_builder().create(),
        );
        outcome(
            "fixes blackboard opened with key type u64",
            node.service_builder(&service(run_ipc::FIXES_NAME))
                .blackboard_opener::<u64>()
                .open(),
        );
        match s.reader_builder().create() {
            Ok(r) => outcome(
                "fixes blackboard entry read as u64",
                r.entry::<u64>(&victim),
            ),
            Err(e) => report(
                "fixes blackboard entry read as u64",
                true,
                format!("no reader: {e:?}"),
            ),
        }
    }

    // Flood the answered event: spurious ids (the world reads those agents and finds
    // nothing new), and ids beyond the run's agents (refused by iceoryx2).
    match run_ipc::answered_service(&node, agents, Side::Agent)
        .map_err(|e| run_ipc::chain(&e))
        .and_then(|s| s.notifier_builder().create().map_err(|e| format!("{e:?}")))
    {
        Ok(n) => {
            let mut sent = 0u64;
            let mut out_of_range_refused = 0u64;
            for k in 0..20_000usize {
                let id = k % (agents + 3);
                match n.notify_with_custom_event_id(EventId::new(id)) {
                    Ok(_) => sent += 1,
                    Err(_) if id > agents => out_of_range_refused += 1,
                    Err(e) => {
                        report("flood of the answered event", true, format!("{e:?}"));
                        return;
                    }
                }
            }
            report(
                "flood of the answered event",
                false,
                format!("{sent} notifications delivered, {out_of_range_refused} out-of-range ids refused"),
            );
            println!(
                "{}",
                json!({"flood_sent": sent, "flood_out_of_range_refused": out_of_range_refused})
            );
        }
        Err(e) => report("flood of the answered event", true, e.to_string()),
    }
}
