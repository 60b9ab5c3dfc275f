//! The wire messages between the world and the agents, `#[repr(C)]` so that they cross
//! process boundaries through iceoryx2 shared memory unchanged.
//!
//! The in-process engine passes the very same structs by reference, which is what makes
//! the multi-process run reproduce it bit for bit. Every message carries
//! [`PROTOCOL_VERSION`] and an explicit iceoryx2 type name, so that two builds that
//! disagree on the layout refuse to connect instead of misreading each other.
//!
//! Not for: validation policy (the world decides what it accepts, see
//! `swarm_world::world::World::apply_command`), transport (see the `ipc` modules).

#[cfg(feature = "zero-copy")]
use iceoryx2::prelude::ZeroCopySend;

/// Bumped whenever a field of any message changes.
pub const PROTOCOL_VERSION: u32 = 2;

/// One radio message as delivered to an agent: the sender's broadcast plus the time at
/// which the medium delivered it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("swarm::RadioMsg::v1")
)]
pub struct RadioMsg {
    /// Agent id of the sender.
    pub sender: u32,
    pub _reserved: u32,
    /// Simulated time at which the sender measured and sent it (its tick time).
    pub sent_at: f64,
    /// Simulated time at which the radio delivered it to this recipient.
    pub arrived_at: f64,
    /// Sender's measured position (true + GPS noise) at `sent_at`.
    pub pos: [f64; 3],
    /// Sender's measured velocity (true + GPS noise) at `sent_at`.
    pub vel: [f64; 3],
}

/// What the world sends an agent at each of its sensor ticks. Over iceoryx2 it is the
/// user header of a `[RadioMsg]` slice that holds the delivered messages.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("swarm::SenseHeader::v1")
)]
pub struct SenseHeader {
    pub version: u32,
    /// The agent this sample is for.
    pub agent: u32,
    /// Sequence number, strictly increasing per agent; the command must echo it.
    pub seq: u64,
    /// World step index of this tick.
    pub step: u64,
    /// Simulated time of this tick (`step * dt`).
    pub t: f64,
    /// The agent's own GPS fix: true position + inner noise.
    pub pos: [f64; 3],
    /// The agent's own GPS velocity: true velocity + inner noise.
    pub vel: [f64; 3],
    /// Target position broadcast by the ground station (target scenarios).
    pub target: [f64; 3],
    /// Number of radio messages that follow.
    pub n_msgs: u32,
    /// Bit flags, see `SENSE_FLAG_*`.
    pub flags: u32,
}

/// The run is over: the agent exits without answering.
pub const SENSE_FLAG_SHUTDOWN: u32 = 1;
/// The world gave up waiting for this agent and put its robot on failsafe: the agent
/// must say hello again (a `Command` with `seq = 0`) to get its robot back.
pub const SENSE_FLAG_REJOIN: u32 = 2;

/// The `seq` of a hello: the first command of an agent process, whose `next_tick` is
/// its first tick.
pub const HELLO_SEQ: u64 = 0;

/// What an agent answers to a [`SenseHeader`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("swarm::Command::v2")
)]
pub struct Command {
    pub version: u32,
    /// The agent that sends it; must match the service it arrives on.
    pub agent: u32,
    /// Lockstep and realtime: the `seq` of the sense sample this command answers. Free
    /// mode: the agent's own tick counter since its hello, strictly increasing.
    pub seq: u64,
    /// Desired velocity `v_i^d` (m/s); the world holds it until the next command.
    pub desired_vel: [f64; 3],
    /// Simulated time at which this agent's sensor clock fires next (s).
    pub next_tick: f64,
    /// The broadcast the radio carries to the others.
    pub broadcast: Broadcast,
    /// Simulated time at which the agent sensed for this command (s): the sample's `t`
    /// in lockstep and realtime, the instant its own timer woke it in free mode.
    pub tick_at: f64,
    /// Free mode: how late the agent's OS timer woke it for this tick, actual minus
    /// nominal wake instant (wall ns). 0 in the other modes.
    pub wake_late_ns: u64,
    /// Free mode: wall time from the wake-up to the send (ns). 0 in the other modes.
    pub compute_ns: u64,
    /// Free mode: ticks the agent's clock skipped since its previous command because it
    /// woke too late to serve them. 0 in the other modes.
    pub skipped_ticks: u32,
    pub _reserved: u32,
}

/// What the world publishes for each robot every step in free mode (`clock.mode =
/// "free"`), one entry per agent of a blackboard the agents only read: the robot's
/// newest GPS fix and the run's clock. An agent reads its own entry when its timer
/// fires; nothing notifies it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("swarm::Fix::v2")
)]
pub struct Fix {
    pub version: u32,
    /// The agent this entry is for.
    pub agent: u32,
    /// World step of this fix.
    pub step: u64,
    /// Simulated time of this fix (`step * dt`).
    pub t: f64,
    /// The robot's GPS fix: true position + inner noise.
    pub pos: [f64; 3],
    /// The robot's GPS velocity: true velocity + inner noise.
    pub vel: [f64; 3],
    /// Target position broadcast by the ground station (target scenarios).
    pub target: [f64; 3],
    /// The run's clock: simulated time `epoch_t` fell at the `CLOCK_MONOTONIC` instant
    /// `epoch_ns` (ns), and simulated time `t` falls at `epoch_ns + (t - epoch_t) /
    /// clock.speed` s. `epoch_ns` is 0 until the run starts stepping: an agent that has
    /// said hello waits for it.
    pub epoch_t: f64,
    pub epoch_ns: u64,
    /// Counts the times the world put this robot on failsafe (the agent was silent for
    /// `clock.agent_timeout`): when it changes, the agent starts over and says hello again.
    pub rejoin: u32,
    /// Bit flags, see `SENSE_FLAG_*` (only `SENSE_FLAG_SHUTDOWN` is used here).
    pub flags: u32,
}

/// An agent's radio broadcast: its measured state, stamped with its tick time.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("swarm::Broadcast::v1")
)]
pub struct Broadcast {
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    /// Tick time at which `pos` and `vel` were measured.
    pub stamp: f64,
    /// 1 to send, 0 to stay silent this tick.
    pub enabled: u32,
    pub _reserved: u32,
}

/// One robot's true state in a telemetry frame (the world → viewers service).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("swarm::TelemetryAgent::v1")
)]
pub struct TelemetryAgent {
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    /// One of `AGENT_*`.
    pub state: u32,
    pub _reserved: u32,
}

/// Flying under its own controller.
pub const AGENT_ACTIVE: u32 = 0;
/// Not joined yet (start-up): holds its initial velocity.
pub const AGENT_WAITING: u32 = 1;
/// Its process is gone: the robot hovers on failsafe until a restart rejoins.
pub const AGENT_DOWN: u32 = 2;
/// Its process is alive but stopped answering (timed out or unreachable): the robot
/// hovers on failsafe until the agent says hello again.
pub const AGENT_FAILSAFE: u32 = 3;

/// The user header of a telemetry frame: a `[TelemetryAgent]` slice, one per agent in
/// id order, that the world publishes every `record.interval` of simulated time (at most
/// about 30 times a wall-clock second) and once more with [`TELEMETRY_FLAG_ENDED`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("swarm::TelemetryHeader::v1")
)]
pub struct TelemetryHeader {
    pub version: u32,
    /// Bit flags, see `TELEMETRY_FLAG_*`.
    pub flags: u32,
    /// Frames published so far by this world (1 for the first).
    pub seq: u64,
    pub step: u64,
    /// Simulated time (s).
    pub t: f64,
    /// Configured duration (s).
    pub duration: f64,
    pub agents: u32,
    /// Agents whose robot flies under its own controller (`AGENT_ACTIVE`).
    pub alive: u32,
    /// Agent processes reported dead by the supervisor so far.
    pub downs: u32,
    /// Agents that said hello again after being down or on failsafe (restarts and
    /// recoveries from a stall).
    pub rejoins: u32,
    pub late_ticks: u64,
    pub collisions: u64,
    /// Eq. (11), Eq. (12) and the minimum pair distance of true states (NaN with fewer
    /// than two agents).
    pub psi_scal: f64,
    pub psi_vel: f64,
    pub min_dist: f64,
    /// Wall seconds since the world started stepping (0 while agents join).
    pub wall_s: f64,
    /// The world's process id, so a viewer can tell a dead run from a paused one.
    pub world_pid: u32,
    /// 2 or 3.
    pub dims: u32,
    /// One of `SCENARIO_*`.
    pub scenario: u32,
    /// 0 lockstep, 1 realtime, 2 free.
    pub mode: u32,
    /// Side R of the square (cube) arena centred on the origin (flocking).
    pub arena_size: f64,
    /// The target's position now and its radius r_trg (target and hover scenarios).
    pub target: [f64; 3],
    pub r_trg: f64,
    /// `metrics.collision_distance` (m).
    pub collision_distance: f64,
}

/// The run is over: this is the world's last frame.
pub const TELEMETRY_FLAG_ENDED: u32 = 1;
/// With `ENDED`: the run was stopped early (Ctrl-C, SIGTERM, the supervisor's end).
pub const TELEMETRY_FLAG_INTERRUPTED: u32 = 2;
/// Agents are still joining; the run has not started stepping.
pub const TELEMETRY_FLAG_JOINING: u32 = 4;

pub const SCENARIO_FLOCKING: u32 = 0;
pub const SCENARIO_TARGET: u32 = 1;
pub const SCENARIO_HOVER: u32 = 2;

#[cfg(test)]
mod tests {
    //! The layout other builds and other-language agents rely on, pinned against tables
    //! worked out by hand from the field order under `#[repr(C)]`: each field at the
    //! next multiple of its alignment (u32: 4, u64/f64/[f64; 3]: 8), the size rounded up
    //! to the struct's alignment (8). None of them has padding, so a reordered, inserted
    //! or resized field moves an offset or the size and fails here.
    use super::*;
    use std::mem::{align_of, offset_of, size_of};

    /// Asserts `offset_of!(T, field)` for each `(field, offset)` of the table; the
    /// exhaustive pattern (no `..`) stops compiling when the table misses a field.
    macro_rules! offsets {
        ($t:ident { $($field:ident: $off:expr),* $(,)? }) => {
            let $t { $($field: _),* } = $t::default();
            $(assert_eq!(
                offset_of!($t, $field),
                $off,
                concat!(stringify!($t), ".", stringify!($field))
            );)*
        };
    }

    #[test]
    fn radio_msg_layout() {
        offsets!(RadioMsg {
            sender: 0,      // u32
            _reserved: 4,   // u32
            sent_at: 8,     // f64
            arrived_at: 16, // f64
            pos: 24,        // [f64; 3], 24 bytes
            vel: 48,        // [f64; 3] to 72
        });
        assert_eq!(size_of::<RadioMsg>(), 72);
        assert_eq!(align_of::<RadioMsg>(), 8);
    }

    #[test]
    fn sense_header_layout() {
        offsets!(SenseHeader {
            version: 0,  // u32
            agent: 4,    // u32
            seq: 8,      // u64
            step: 16,    // u64
            t: 24,       // f64
            pos: 32,     // [f64; 3]
            vel: 56,     // [f64; 3]
            target: 80,  // [f64; 3] to 104
            n_msgs: 104, // u32
            flags: 108,  // u32 to 112
        });
        assert_eq!(size_of::<SenseHeader>(), 112);
        assert_eq!(align_of::<SenseHeader>(), 8);
    }

    #[test]
    fn broadcast_layout() {
        offsets!(Broadcast {
            pos: 0,        // [f64; 3]
            vel: 24,       // [f64; 3]
            stamp: 48,     // f64
            enabled: 56,   // u32
            _reserved: 60, // u32 to 64
        });
        assert_eq!(size_of::<Broadcast>(), 64);
        assert_eq!(align_of::<Broadcast>(), 8);
    }

    #[test]
    fn command_layout() {
        offsets!(Command {
            version: 0,         // u32
            agent: 4,           // u32
            seq: 8,             // u64
            desired_vel: 16,    // [f64; 3]
            next_tick: 40,      // f64
            broadcast: 48,      // Broadcast, 64 bytes, to 112
            tick_at: 112,       // f64
            wake_late_ns: 120,  // u64
            compute_ns: 128,    // u64
            skipped_ticks: 136, // u32
            _reserved: 140,     // u32 to 144
        });
        assert_eq!(size_of::<Command>(), 144);
        assert_eq!(align_of::<Command>(), 8);
    }

    #[test]
    fn fix_layout() {
        offsets!(Fix {
            version: 0,    // u32
            agent: 4,      // u32
            step: 8,       // u64
            t: 16,         // f64
            pos: 24,       // [f64; 3]
            vel: 48,       // [f64; 3]
            target: 72,    // [f64; 3] to 96
            epoch_t: 96,   // f64
            epoch_ns: 104, // u64
            rejoin: 112,   // u32
            flags: 116,    // u32 to 120
        });
        assert_eq!(size_of::<Fix>(), 120);
        assert_eq!(align_of::<Fix>(), 8);
    }

    #[test]
    fn telemetry_agent_layout() {
        offsets!(TelemetryAgent {
            pos: 0,        // [f64; 3]
            vel: 24,       // [f64; 3]
            state: 48,     // u32
            _reserved: 52, // u32 to 56
        });
        assert_eq!(size_of::<TelemetryAgent>(), 56);
        assert_eq!(align_of::<TelemetryAgent>(), 8);
    }

    #[test]
    fn telemetry_header_layout() {
        offsets!(TelemetryHeader {
            version: 0,              // u32
            flags: 4,                // u32
            seq: 8,                  // u64
            step: 16,                // u64
            t: 24,                   // f64
            duration: 32,            // f64
            agents: 40,              // u32
            alive: 44,               // u32
            downs: 48,               // u32
            rejoins: 52,             // u32
            late_ticks: 56,          // u64
            collisions: 64,          // u64
            psi_scal: 72,            // f64
            psi_vel: 80,             // f64
            min_dist: 88,            // f64
            wall_s: 96,              // f64
            world_pid: 104,          // u32
            dims: 108,               // u32
            scenario: 112,           // u32
            mode: 116,               // u32
            arena_size: 120,         // f64
            target: 128,             // [f64; 3]
            r_trg: 152,              // f64
            collision_distance: 160, // f64 to 168
        });
        assert_eq!(size_of::<TelemetryHeader>(), 168);
        assert_eq!(align_of::<TelemetryHeader>(), 8);
    }

    #[test]
    fn version_and_flag_values() {
        assert_eq!(PROTOCOL_VERSION, 2);
        assert_eq!(HELLO_SEQ, 0);
        assert_eq!(SENSE_FLAG_SHUTDOWN, 1);
        assert_eq!(SENSE_FLAG_REJOIN, 2);
        assert_eq!(AGENT_ACTIVE, 0);
        assert_eq!(AGENT_WAITING, 1);
        assert_eq!(AGENT_DOWN, 2);
        assert_eq!(AGENT_FAILSAFE, 3);
        assert_eq!(TELEMETRY_FLAG_ENDED, 1);
        assert_eq!(TELEMETRY_FLAG_INTERRUPTED, 2);
        assert_eq!(TELEMETRY_FLAG_JOINING, 4);
        assert_eq!(SCENARIO_FLOCKING, 0);
        assert_eq!(SCENARIO_TARGET, 1);
        assert_eq!(SCENARIO_HOVER, 2);
    }
}
