//! Limits of the per-agent and telemetry services, identical on both sides.
//! Not for: iceoryx2's global settings (see `run::iceoryx_config`).

/// One world; one agent process (a restart happens only after the world removed the
/// dead one's ports, so a second publisher is always refused).
pub const SENSE_PUBLISHERS: usize = 1;
pub const SENSE_SUBSCRIBERS: usize = 2;
pub const SENSE_BUFFER: usize = 2;
pub const COMMAND_PUBLISHERS: usize = 1;
pub const COMMAND_SUBSCRIBERS: usize = 1;
/// Room for a burst of bad commands before the valid answer.
pub const COMMAND_BUFFER: usize = 16;
/// World + agent + a dead predecessor still being cleaned + a viewer.
pub const PER_AGENT_NODES: usize = 4;
pub const WAKE_NOTIFIERS: usize = 1;
pub const WAKE_LISTENERS: usize = 2;
/// Initial room for radio messages in one sense sample; grows by powers of two.
pub const SENSE_INITIAL_SLICE: usize = 64;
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
