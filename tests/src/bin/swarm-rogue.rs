//! `swarm-rogue MODE --run-dir DIR --run-id ID --id N --world-pid PID`: a misbehaving
//! external agent program for the end-to-end tests of `--agent-cmd`. It takes an agent's
//! place in a run the way a third party's program would (docs/AGENT_PROTOCOL.md) and then
//! breaks the protocol in one way, chosen by MODE:
//!
//! * `bad-hello`: says hello with the wrong protocol version, again every 100 ms;
//! * `garbage`: says a valid hello, then answers every sense sample with a `Command` of
//!   random bytes, every other one with the right version, agent and sequence number so
//!   that the world's later checks see it (and says a valid hello again whenever the
//!   world puts it on failsafe); in free mode, where nothing asks, every 100 ms;
//! * `flood`: says a valid hello, then answers every sense sample with 40 commands of the
//!   right version, agent and sequence number but too fast (`TooFast`), one a
//!   millisecond (so that the world reads them all, `COMMAND_BUFFER` at a time), and
//!   never a valid one: more than `limits::REJECTED_IN_A_ROW` in a row at its first tick;
//! * `mute`: says a valid hello, then never answers (not even a failsafe's call to rejoin),
//!   ignores SIGTERM and SIGINT, the shutdown flag and the world's death: only SIGKILL
//!   ends it;
//! * `wrong-type`: opens its command service with another payload type and exits 1 with
//!   the error it got.
//!
//! The others exit on the shutdown flag, on SIGTERM (default action) or when the world is
//! gone.
//! Not for: anything but tests.

use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use swarm_ipc::{self as run_ipc, limits, RunId, Side};
use swarm_model::config::{ClockMode, Config};
use swarm_model::protocol::{
    Command, RadioMsg, SenseHeader, HELLO_SEQ, PROTOCOL_VERSION, SENSE_FLAG_REJOIN,
    SENSE_FLAG_SHUTDOWN,
};

/// `flood`: the rejected commands it sends per sense sample.
const FLOOD: usize = 40;

struct Args {
    mode: String,
    run_dir: PathBuf,
    run_id: RunId,
    id: u32,
    world_pid: u32,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let mode = args.first().ok_or("missing MODE")?.clone();
    if !matches!(
        mode.as_str(),
        "bad-hello" | "garbage" | "flood" | "mute" | "wrong-type"
    ) {
        return Err(format!(
            "unknown MODE {mode:?}; expected bad-hello, garbage, flood, mute or wrong-type"
        ));
    }
    let value = |name: &str| -> Result<String, String> {
        let i = args
            .iter()
            .position(|a| a == name)
            .ok_or(format!("missing {name}"))?;
        args.get(i + 1)
            .cloned()
            .ok_or(format!("{name} needs a value"))
    };
    Ok(Args {
        mode,
        run_dir: PathBuf::from(value("--run-dir")?),
        run_id: RunId::parse(&value("--run-id")?).map_err(|e| e.to_string())?,
        id: value("--id")?.parse().map_err(|e| format!("--id: {e}"))?,
        world_pid: value("--world-pid")?
            .parse()
            .map_err(|e| format!("--world-pid: {e}"))?,
    })
}

/// xorshift64*: the random bytes of `garbage` (any bit pattern is a valid `Command`).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn command(&mut self) -> Command {
        let mut bytes = [0u8; std::mem::size_of::<Command>()];
        for chunk in bytes.chunks_mut(8) {
            chunk.copy_from_slice(&self.next().to_le_bytes()[..chunk.len()]);
        }
        // SAFETY: Command is repr(C) of u32, u64 and f64 fields only, with no padding:
        // every bit pattern of its size is a value of it.
        unsafe { std::mem::transmute::<[u8; std::mem::size_of::<Command>()], Command>(bytes) }
    }
}

fn hello(id: u32, version: u32) -> Command {
    Command {
        version,
        agent: id,
        seq: HELLO_SEQ,
        next_tick: 0.0,
        ..Default::default()
    }
}

fn run(a: &Args) -> Result<(), String> {
    let text = std::fs::read_to_string(a.run_dir.join("config.toml")).map_err(|e| e.to_string())?;
    let cfg = Config::from_toml(&text).map_err(|e| e.to_string())?;
    let iox = run_ipc::iceoryx_config(&a.run_id).map_err(|e| e.to_string())?;
    set_log_level(LogLevel::Error);
    let node = NodeBuilder::new()
        .name(&NodeName::new(&format!("agent-{}", a.id)).map_err(|e| format!("{e:?}"))?)
        .config(&iox)
        .create::<ipc::Service>()
        .map_err(|e| format!("node: {e:?}"))?;
    if a.mode == "wrong-type" {
        let r = node
            .service_builder(
                &ServiceName::new(&run_ipc::command_name(a.id)).map_err(|e| format!("{e:?}"))?,
            )
            .publish_subscribe::<u64>()
            .open();
        return Err(format!(
            "opening my command service with payload u64: {:?}",
            r.err()
        ));
    }
    let buffer = limits::sense_buffer(&cfg);
    let sense = run_ipc::sense_service(&node, a.id, buffer, Side::Agent)
        .map_err(|e| run_ipc::chain(&e))?
        .subscriber_builder()
        .buffer_size(buffer)
        .create()
        .map_err(|e| format!("sense: {e:?}"))?;
    let command = run_ipc::command_service(&node, a.id, Side::Agent)
        .map_err(|e| run_ipc::chain(&e))?
        .publisher_builder()
        .create()
        .map_err(|e| format!("command: {e:?}"))?;
    let wake = run_ipc::wake_service(&node, a.id, Side::Agent)
        .map_err(|e| run_ipc::chain(&e))?
        .listener_builder()
        .create()
        .map_err(|e| format!("wake: {e:?}"))?;
    let answered = run_ipc::answered_service(&node, cfg.agents as usize, Side::Agent)
        .map_err(|e| run_ipc::chain(&e))?
        .notifier_builder()
        .default_event_id(EventId::new(a.id as usize))
        .create()
        .map_err(|e| format!("answered: {e:?}"))?;
    let send = |c: Command| -> Result<(), String> {
        command.send_copy(c).map_err(|e| format!("send: {e:?}"))?;
        answered.notify().map_err(|e| format!("notify: {e:?}"))?;
        Ok(())
    };
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15 ^ u64::from(a.id + 1));
    let version = if a.mode == "bad-hello" {
        PROTOCOL_VERSION + 5
    } else {
        PROTOCOL_VERSION
    };
    send(hello(a.id, version))?;
    if a.mode == "mute" {
        // SAFETY: setting two signals' dispositions to SIG_IGN.
        unsafe {
            libc::signal(libc::SIGTERM, libc::SIG_IGN);
            libc::signal(libc::SIGINT, libc::SIG_IGN);
        }
        loop {
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    let mut last_hello = Instant::now();
    let mut sent = 0u64;
    loop {
        let _ = wake.timed_wait(|_| {}, Duration::from_millis(100));
        while let Some(s) = sense.receive().map_err(|e| format!("receive: {e:?}"))? {
            let h: SenseHeader = *s.user_header();
            let _: &[RadioMsg] = s.payload();
            if h.flags & SENSE_FLAG_SHUTDOWN != 0 {
                return Ok(());
            }
            if h.flags & SENSE_FLAG_REJOIN != 0 {
                if a.mode != "mute" {
                    send(hello(a.id, version))?;
                }
            } else if a.mode == "garbage" {
                let mut c = noise.command();
                if h.seq.is_multiple_of(2) {
                    // Half of them pass the first checks, to reach the later ones.
                    (c.version, c.agent, c.seq) = (PROTOCOL_VERSION, a.id, h.seq);
                }
                send(c)?;
            } else if a.mode == "flood" {
                for _ in 0..FLOOD {
                    let c = Command {
                        version: PROTOCOL_VERSION,
                        agent: a.id,
                        seq: h.seq,
                        tick_at: h.t,
                        next_tick: h.t + cfg.robot.sensor_period,
                        desired_vel: [cfg.robot.v_max * 2.0, 0.0, 0.0],
                        ..Default::default()
                    };
                    send(c)?;
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        }
        if a.mode == "garbage" && cfg.clock.mode == ClockMode::Free {
            // Free mode sends nothing to answer: garbage on its own clock, every 100 ms.
            sent += 1;
            let mut c = noise.command();
            if sent.is_multiple_of(2) {
                (c.version, c.agent, c.seq) = (PROTOCOL_VERSION, a.id, sent);
            }
            send(c)?;
        }
        if a.mode == "bad-hello" && last_hello.elapsed() > Duration::from_millis(100) {
            send(hello(a.id, version))?;
            last_hello = Instant::now();
        }
        if !run_ipc::process_alive(a.world_pid) {
            return Ok(());
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let a = match parse(&args) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("swarm-rogue: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(&a) {
        eprintln!("swarm-rogue {} {}: {e}", a.mode, a.id);
        std::process::exit(1);
    }
}
