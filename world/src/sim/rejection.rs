//! Why the world refuses a command: one variant per rule the world checks, each with
//! the figures that broke it. The robot keeps its last valid command.
//! Not for: the checks themselves (see `step`, `World::submit`).

use swarm_model::protocol::PROTOCOL_VERSION;

/// Why a command was refused. The robot keeps its last valid command.
#[derive(Debug, Clone, PartialEq)]
pub enum Rejection {
    Version {
        got: u32,
    },
    UnknownAgent {
        slot: u32,
    },
    WrongAgent {
        slot: u32,
        claimed: u32,
    },
    /// No sense sample is awaiting an answer from this agent.
    NotAwaiting {
        got_seq: u64,
    },
    /// The command answers another sample than the one outstanding.
    StaleSequence {
        expected: u64,
        got: u64,
    },
    NonFinite {
        field: &'static str,
    },
    TooFast {
        speed: f64,
        v_max: f64,
    },
    /// A 2D run got a non-zero z component.
    OutOfPlane {
        field: &'static str,
    },
    /// `next_tick` is before 0 or absurdly far in the future.
    BadNextTick {
        next_tick: f64,
    },
    /// Free mode: `tick_at` is before 0, absurdly far in the future, or after
    /// `next_tick`.
    BadTickTime {
        tick_at: f64,
        next_tick: f64,
    },
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::Version { got } => {
                write!(f, "protocol version {got}, expected {PROTOCOL_VERSION}")
            }
            Rejection::UnknownAgent { slot } => write!(f, "no agent with id {slot}"),
            Rejection::WrongAgent { slot, claimed } => {
                write!(
                    f,
                    "command on agent {slot}'s service claims to be from agent {claimed}"
                )
            }
            Rejection::NotAwaiting { got_seq } => {
                write!(f, "seq {got_seq}: no sense sample is awaiting an answer")
            }
            Rejection::StaleSequence { expected, got } => {
                write!(f, "seq {got}, expected {expected}")
            }
            Rejection::NonFinite { field } => write!(f, "{field} is not finite"),
            Rejection::TooFast { speed, v_max } => {
                write!(f, "desired speed {speed} m/s exceeds v_max = {v_max} m/s")
            }
            Rejection::OutOfPlane { field } => write!(f, "{field} has a non-zero z in a 2D run"),
            Rejection::BadNextTick { next_tick } => {
                write!(f, "next_tick {next_tick} s is out of range")
            }
            Rejection::BadTickTime { tick_at, next_tick } => write!(
                f,
                "tick_at {tick_at} s is out of range (it must be in [0, now + 10000 s] and not after next_tick {next_tick} s)"
            ),
        }
    }
}
