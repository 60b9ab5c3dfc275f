//! The measurement behind free mode's choice of transport for the fixes (docs/DESIGN.md
//! §2): what it costs the world to publish one fix per robot per step, and an agent to
//! read it, through one blackboard with an entry per agent against one pub/sub service
//! per agent (buffer 1, safe overflow: the reader wants only the newest), both in this
//! one process with the run's iceoryx2 settings.
//! Not for: the run's own services (see `swarm_ipc::fixes_service`).

use iceoryx2::prelude::*;
use serde::Serialize;
use std::time::Instant;
use swarm_ipc::{self as ipc_run, RunId};
use swarm_model::protocol::Fix;

/// Per-agent costs (ns) of one step's fixes.
#[derive(Debug, Clone, Serialize)]
pub struct FixCost {
    pub agents: u32,
    pub steps: u32,
    pub blackboard_write_ns: f64,
    pub blackboard_read_ns: f64,
    pub pubsub_send_ns: f64,
    pub pubsub_receive_ns: f64,
}

/// Measures both transports for `n` agents over `steps` steps; removes its files.
pub fn measure(n: u32, steps: u32) -> Result<FixCost, String> {
    let ns = swarm_ipc::namespace().map_err(|e| e.to_string())?;
    let run = RunId::new(&ns);
    let r = measure_in(&run, n, steps);
    let _ = ipc_run::remove_run_files(&ipc_run::files_of(&run));
    r
}

/// An iceoryx2 error as text, after what was being done.
fn err<E: std::error::Error>(what: &str) -> impl FnOnce(E) -> String + '_ {
    move |e| format!("{what}: {}", swarm_ipc::chain(&e))
}

fn per_agent(t: Instant, n: u32, steps: u32) -> f64 {
    t.elapsed().as_secs_f64() * 1e9 / (n as f64 * steps as f64)
}

fn measure_in(run: &RunId, n: u32, steps: u32) -> Result<FixCost, String> {
    let iox = ipc_run::iceoryx_config(run).map_err(|e| ipc_run::chain(&e))?;
    let node = NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(&iox)
        .create::<ipc::Service>()
        .map_err(err("cannot create a node"))?;
    // One blackboard, n entries.
    let service = ipc_run::fixes_service(&node, n as usize, ipc_run::Side::World)
        .map_err(|e| ipc_run::chain(&e))?;
    let writer = service
        .writer_builder()
        .create()
        .map_err(err("cannot create the writer"))?;
    let reader = service
        .reader_builder()
        .create()
        .map_err(err("cannot create the reader"))?;
    let mut w = Vec::new();
    let mut rd = Vec::new();
    for i in 0..n {
        w.push(writer.entry::<Fix>(&i).map_err(err("no entry"))?);
        rd.push(reader.entry::<Fix>(&i).map_err(err("no entry"))?);
    }
    let mut fix = Fix::default();
    let t = Instant::now();
    for k in 0..steps {
        fix.step = k as u64;
        for e in &w {
            e.update_with_copy(fix);
        }
    }
    let blackboard_write_ns = per_agent(t, n, steps);
    let t = Instant::now();
    let mut sum = 0u64;
    for _ in 0..steps {
        for e in &rd {
            sum = sum.wrapping_add(e.get().step);
        }
    }
    let blackboard_read_ns = per_agent(t, n, steps);
    std::hint::black_box(sum);
    // n pub/sub services, one subscriber each.
    let mut pubs = Vec::new();
    let mut subs = Vec::new();
    for i in 0..n {
        let name = ServiceName::new(&format!("bench/fix/{i}")).map_err(err("bad name"))?;
        let s = node
            .service_builder(&name)
            .publish_subscribe::<Fix>()
            .max_publishers(1)
            .max_subscribers(1)
            .subscriber_max_buffer_size(1)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(err("cannot create a pub/sub service"))?;
        pubs.push(
            s.publisher_builder()
                .create()
                .map_err(err("cannot create a publisher"))?,
        );
        subs.push(
            s.subscriber_builder()
                .buffer_size(1)
                .create()
                .map_err(err("cannot create a subscriber"))?,
        );
    }
    let t = Instant::now();
    for k in 0..steps {
        fix.step = k as u64;
        for p in &pubs {
            p.send_copy(fix).map_err(err("cannot send"))?;
        }
    }
    let pubsub_send_ns = per_agent(t, n, steps);
    // Each receive finds the newest sample (the others were overwritten) or, after the
    // first, nothing: refill once per step so that every receive has one to take.
    let mut receive_s = 0.0;
    for k in 0..steps {
        fix.step = k as u64;
        for p in &pubs {
            p.send_copy(fix).map_err(err("cannot send"))?;
        }
        let t = Instant::now();
        for s in &subs {
            if let Some(x) = s.receive().map_err(err("cannot receive"))? {
                sum = sum.wrapping_add(x.payload().step);
            }
        }
        receive_s += t.elapsed().as_secs_f64();
    }
    std::hint::black_box(sum);
    Ok(FixCost {
        agents: n,
        steps,
        blackboard_write_ns,
        blackboard_read_ns,
        pubsub_send_ns,
        pubsub_receive_ns: receive_s * 1e9 / (n as f64 * steps as f64),
    })
}
