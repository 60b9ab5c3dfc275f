//! Limits of the per-agent and telemetry services, identical on both sides.
//! Not for: iceoryx2's global settings (see `run::iceoryx_config`).

use swarm_model::config::{ClockMode, Config};

/// One world; one agent process (a restart happens only after the world removed the
/// dead one's ports, so a second publisher is always refused).
pub const SENSE_PUBLISHERS: usize = 1;
pub const SENSE_SUBSCRIBERS: usize = 2;
/// Lockstep and realtime: one outstanding sample (and a shutdown behind it).
pub const SENSE_BUFFER: usize = 2;
/// Free mode: the most inbox samples an agent's subscriber holds.
pub const FREE_SENSE_BUFFER_MAX: usize = 256;

/// The sense subscriber's buffer of a run. Free mode: the world sends an inbox sample
/// at each step that delivers radio copies to the agent, which reads them all when its
/// timer fires, so the buffer holds the steps of a tick period with its drift and
/// jitter (three sigma) and 4 to spare; an agent that falls further behind loses the
/// oldest (as a radio whose receive buffer overflows does).
pub fn sense_buffer(cfg: &Config) -> usize {
    if cfg.clock.mode != ClockMode::Free {
        return SENSE_BUFFER;
    }
    let period = cfg.robot.sensor_period * (1.0 + cfg.clock.drift_ppm * 1e-6);
    let steps = ((period + 3.0 * cfg.clock.jitter) / cfg.clock.dt).ceil();
    (steps.min(FREE_SENSE_BUFFER_MAX as f64) as usize + 4).clamp(8, FREE_SENSE_BUFFER_MAX)
}

/// Free mode: readers of the fixes blackboard, every agent plus room for restarts.
pub fn fixes_readers(agents: usize) -> usize {
    answered_notifiers(agents)
}
pub const COMMAND_PUBLISHERS: usize = 1;
pub const COMMAND_SUBSCRIBERS: usize = 1;
/// Room for a burst of bad commands before the valid answer.
pub const COMMAND_BUFFER: usize = 16;
/// Lockstep: an agent flying under its controller whose commands are rejected this many
/// times in a row (no accepted command between them; a hello does not break the row) is
/// put on failsafe at once, and the world stops waiting for it until it says hello
/// again. One more than [`COMMAND_BUFFER`]: a burst of bad commands that fits the buffer
/// before a valid answer (as `--hostile` sends) is harmless, so only an agent that no
/// longer answers validly reaches it.
pub const REJECTED_IN_A_ROW: u32 = COMMAND_BUFFER as u32 + 1;
/// World + agent + a dead predecessor still being cleaned + a viewer.
pub const PER_AGENT_NODES: usize = 4;
pub const WAKE_NOTIFIERS: usize = 1;
pub const WAKE_LISTENERS: usize = 2;
/// The least room for radio messages one sense sample starts with.
pub const SENSE_INITIAL_SLICE: usize = 64;
/// Free mode: an inbox sample holds one step's deliveries, so it starts smaller (its
/// buffer is deeper, see [`sense_buffer`]).
pub const FREE_SENSE_INITIAL_SLICE: usize = 16;

/// The room for radio messages in one sense sample the world's publisher starts with.
/// Lockstep and realtime: two copies from every other robot (a sender's copies in one
/// tick period: one, or two when drift, jitter or the radio's jitter bunch them). The
/// segment is static and sized for this worst case because a page of it that is never
/// written costs no memory (shared-memory pages are created on first write) and a
/// lockstep agent has one sample outstanding. Free mode: [`FREE_SENSE_INITIAL_SLICE`],
/// because an inbox holds a tick period of samples at once and each one would touch a
/// page of its own. A sample that needs more makes the world replace the publisher by
/// one with twice the room (the world's `sense_port`).
pub fn sense_initial_slice(cfg: &Config) -> usize {
    if cfg.clock.mode == ClockMode::Free {
        FREE_SENSE_INITIAL_SLICE
    } else {
        (2 * (cfg.agents as usize).saturating_sub(1)).max(SENSE_INITIAL_SLICE)
    }
}

/// The environment variable that overrides [`sense_initial_slice`], for experiments and
/// for the tests of the publisher's replacement; a run's files do not depend on it.
pub const SENSE_SLICE_VAR: &str = "SWARM_SENSE_SLICE";

/// The override of the initial room of a sense sample, if `SWARM_SENSE_SLICE` is set: a
/// whole number of radio messages, at least 1 (else bad input).
pub fn sense_slice_override() -> Result<Option<usize>, crate::error::IpcError> {
    let Ok(v) = std::env::var(SENSE_SLICE_VAR) else {
        return Ok(None);
    };
    match v.trim().parse::<usize>() {
        Ok(n) if n > 0 => Ok(Some(n)),
        _ => Err(crate::error::IpcError::BadSenseSlice(format!(
            "{SENSE_SLICE_VAR} must be a whole number of radio messages of at least 1, not {v:?}"
        ))),
    }
}

/// Notifiers on the shared answered event: every agent, plus headroom for restarts.
pub fn answered_notifiers(agents: usize) -> usize {
    agents + agents / 4 + 8
}
/// Telemetry: the world publishes; up to 8 viewers at once.
pub const TELEMETRY_PUBLISHERS: usize = 1;
pub const TELEMETRY_SUBSCRIBERS: usize = 8;
/// World + viewers + room for two dead viewers not yet cleaned.
pub const TELEMETRY_NODES: usize = 1 + TELEMETRY_SUBSCRIBERS + 2;
/// A viewer only wants the newest frame.
pub const TELEMETRY_BUFFER: usize = 2;
pub const TELEMETRY_BORROWED: usize = 2;
pub const TELEMETRY_HISTORY: usize = 1;

#[cfg(test)]
mod tests {
    use super::*;

    /// The worked examples of docs/AGENT_PROTOCOL.md §3.
    #[test]
    fn the_free_sense_buffer_is_the_pages_worked_example() {
        let mut cfg = Config::default();
        assert_eq!(sense_buffer(&cfg), SENSE_BUFFER, "lockstep");
        cfg.clock.mode = ClockMode::Realtime;
        assert_eq!(sense_buffer(&cfg), SENSE_BUFFER, "realtime");
        // The default configuration in free mode: t_s = 0.2 s, dt = 0.01 s, no drift,
        // no jitter: ⌈0.2 / 0.01⌉ + 4 = 20 + 4.
        cfg.clock.mode = ClockMode::Free;
        assert_eq!(sense_buffer(&cfg), 24);
        // drift_ppm = 100, clock.jitter = 5 ms: ⌈(0.2 · 1.0001 + 3 · 0.005) / 0.01⌉ + 4
        // = ⌈21.502⌉ + 4 = 22 + 4. `radio.jitter` plays no part.
        cfg.clock.drift_ppm = 100.0;
        cfg.clock.jitter = 0.005;
        assert_eq!(sense_buffer(&cfg), 26);
        cfg.radio.jitter = 0.5;
        assert_eq!(sense_buffer(&cfg), 26);
        // Clamped to 8..=FREE_SENSE_BUFFER_MAX: t_s = dt gives ⌈1⌉ + 4 = 5 → 8; a jitter
        // of 1 s gives ⌈320.02⌉ + 4 → 256.
        let mut short = Config::default();
        short.clock.mode = ClockMode::Free;
        short.robot.sensor_period = short.clock.dt;
        assert_eq!(sense_buffer(&short), 8);
        cfg.clock.jitter = 1.0;
        assert_eq!(sense_buffer(&cfg), FREE_SENSE_BUFFER_MAX);
    }
}
